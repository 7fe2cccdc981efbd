"""The paper's device in 3D: a duct H x W (y across, z up) whose roof has the membrane
L x W x t over its middle section, clamped on its four sides. Optionally only the half y >= 0
is meshed, with mirror conditions on y = 0; the truncated rigid ends are exact duct flow."""

from __future__ import annotations

from mpi4py import MPI

from fsi.devices.base import Device, Domain, size_factor
from fsi.devices.channel import ROLES, channel_dims
from fsi.scene import Scene
from fsi.scene.physics import Scales
from fsi.theory.rigid_channel import mortensen_factor
from geometry import Marker, build_channel_3d


def build(scene: Scene, scales: Scales, comm: MPI.Comm) -> Domain:
    """mesh.plane_cells along the membrane's shorter side (twice that size at the channel's
    ends), mesh.fluid_cells layers across H, membrane_cells through t."""
    g, m = scene.geometry, scene.mesh
    dims, up, down = channel_dims(scene, scales)
    f = size_factor(scene)
    h = min(g.L, g.W) / scales.length / m.plane_cells * f
    mesh = build_channel_3d(dims, g.W / scales.length, h, 2 * h, m.fluid_cells * 2**m.refinement,
                            m.membrane_cells * 2**m.refinement, m.half_width, comm)
    # Rigid duct flow needs 1/c(W/H) times plane Poiseuille flow's pressure gradient.
    return Domain(DEVICE, dims, mesh, removed_upstream=up, removed_downstream=down,
                  half_width=m.half_width, duct=1.0 / mortensen_factor(g.W / g.H))


DEVICE = Device(
    name="channel-3d",
    summary="the channel device in 3D: a duct H x W, the membrane L x W x t over its middle "
            "section, clamped on its four sides",
    build=build,
    geometry_keys=("H", "L", "t", "W", "Lu", "Ld"),
    mesh_keys=("fluid_cells", "plane_cells", "half_width", "truncate", "rigid_length"),
    roles=ROLES + (Marker.SYMMETRY,),
)
