"""Own geometry: a gmsh file whose physical groups are named by role runs like a built-in
device; missing, misnamed and overlapping groups are refused with one line naming them."""

import re

import pytest
from mpi4py import MPI

from fsi import scene as scenes
from fsi.devices.export import export_mesh
from fsi.report.observables import observables
from fsi.solve import build, solve_scene

from conftest import coarse

STRAIGHT_CHANNEL = """SetFactory("OpenCASCADE");
Rectangle(1) = {{0, 0, 0, 2000, 200}};
Physical Surface("fluid") = {{1}};
Physical Curve("{inlet}") = {{4}};
{outlet}
Physical Curve("wall") = {{1, 3{extra_wall}}};
Mesh.MeshSizeMax = 50;
"""


def _solve(scene):
    solver = build(scene)
    solve_scene(solver)
    return observables(solver.disc)


def _file_scene(base, path, unit):
    return scenes.apply_overrides(base, {"geometry.device": "mesh-file",
                                         "geometry.mesh_file": str(path),
                                         "geometry.mesh_unit": unit})


def test_exported_msh_reads_back_to_the_same_solution(shared_tmp):
    """`fsi mesh` writes the built-in channel as a .msh; read back as a user's file (in the
    solver's own length unit, so gmsh meshes the same numbers) it gives the same answer."""
    base = coarse(**{"mesh.truncate": False})
    path = shared_tmp / "channel.msh"
    export_mesh(base, path, unit=base.geometry.H)
    builtin, own = _solve(base), _solve(_file_scene(base, path, base.geometry.H))
    for key in ("max_deflection", "pressure_drop", "flow_rate"):
        assert own[key] == pytest.approx(builtin[key], rel=1e-9), key


def _channel_geo(folder, name="channel.geo", inlet="inlet", outlet=True, extra_wall=""):
    """The straight channel's .geo, written by rank 0 into a folder every rank sees."""
    path = folder / name
    if MPI.COMM_WORLD.rank == 0:
        path.write_text(STRAIGHT_CHANNEL.format(
            inlet=inlet, extra_wall=extra_wall,
            outlet='Physical Curve("outlet") = {2};' if outlet else ""))
    MPI.COMM_WORLD.barrier()
    return path


def _rigid(path):
    return scenes.from_dict({
        "geometry": {"device": "mesh-file", "mesh_file": str(path), "mesh_unit": 1e-6,
                     "H": 200e-6},
        "fluid": {"viscosity": 0.05, "inlet_velocity": 6.6e-3},
        "wall": {"model": "rigid"}, "mesh": {"truncate": False},
    })


def test_geo_file_gives_plane_poiseuille_pressure_drop(shared_tmp):
    """A .geo (meshed on reading) of a straight channel 2000 x 200 µm: P2/P1 holds the
    parabola exactly, so the pressure drop is 12 eta U L / H^2 to round-off."""
    values = _solve(_rigid(_channel_geo(shared_tmp)))
    assert values["pressure_drop"] == pytest.approx(12 * 0.05 * 6.6e-3 * 2e-3 / 200e-6**2,
                                                    rel=1e-8)


@pytest.mark.parametrize("change, message", [
    ({"inlet": "inflow"}, "physical group 'inflow' (dimension 1) is not a role"),
    ({"outlet": False}, "has no physical group 'outlet'"),
    ({"extra_wall": ", 4"}, "physical groups 'inlet' and 'wall' overlap"),
])
def test_bad_groups_are_refused_by_name(shared_tmp, change, message):
    path = _channel_geo(shared_tmp, name=f"bad_{len(message)}.geo", **change)
    with pytest.raises(scenes.SceneError, match=re.escape(message)) as err:
        _solve(_rigid(path))
    assert "\n" not in str(err.value)


def test_mesh_file_key_needs_the_device(tmp_path):
    from fsi.devices import device_for
    from fsi.scene.model import mesh_file_from

    with pytest.raises(scenes.SceneError, match="geometry.mesh_file"):
        device_for(scenes.from_dict({"geometry": {"mesh_file": "x.msh"}}))
    with pytest.raises(scenes.SceneError, match="no such file"):
        mesh_file_from(_rigid("missing.msh"), tmp_path)
