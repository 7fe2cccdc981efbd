"""Each device's declaration matches what its builder makes: the boundary roles its mesh
carries are the ones it declares (no more, no fewer), on 1 and on 2 ranks."""

import numpy as np
import pytest
from mpi4py import MPI

from fsi import scene as scenes
from fsi.devices import DEVICES, device_for

from conftest import ROOT

# A coarse scene of each built-in device (mesh-file reads the user's groups instead).
COARSE = {
    "channel": ("microchannel_2d.toml", {"mesh.membrane_cells": 1, "mesh.fluid_cells": 1}),
    "channel-3d": ("channel_3d.toml", {"mesh.plane_cells": 2, "mesh.fluid_cells": 1,
                                       "mesh.membrane_cells": 1}),
    "couette": ("couette_layer.toml", {"mesh.membrane_cells": 1}),
    "membrane-3d": ("membrane_3d.toml", {"mesh.plane_cells": 2, "mesh.membrane_cells": 1}),
    "turek-hron": ("turek_fsi1.toml", {"mesh.membrane_cells": 2, "mesh.fluid_cells": 4}),
}


def test_every_built_in_device_has_a_coarse_scene_here():
    assert set(COARSE) == set(DEVICES) - {"mesh-file"}


@pytest.mark.parametrize("name", sorted(COARSE))
def test_mesh_carries_the_declared_roles(name):
    path, overrides = COARSE[name]
    scene = scenes.apply_overrides(scenes.load(ROOT / "demos" / path), overrides)
    device = device_for(scene)
    assert device.name == name
    domain = device.build(scene, device.scales(scene, device.physics(scene)), MPI.COMM_WORLD)
    local = np.concatenate([domain.mesh.cell_tags.values, domain.mesh.facet_tags.values])
    present = set().union(*MPI.COMM_WORLD.allgather({int(v) for v in local}))
    assert present == {int(role) for role in device.roles}
