"""The paper's device: a 2D channel H high whose top wall has a clamped membrane L x t, with
rigid channel Lu upstream and Ld downstream. Only mesh.rigid_length H of each rigid section is
meshed by default (mesh.truncate); the rest is exact plane Poiseuille flow."""

from __future__ import annotations

from mpi4py import MPI

from fsi.devices.base import Device, Domain, size_factor
from fsi.scene import Scene
from fsi.scene.physics import Scales
from geometry import ChannelDims, ChannelSizing, Marker, build_channel_2d

ROLES = (Marker.FLUID, Marker.SOLID, Marker.INLET, Marker.OUTLET, Marker.WALL,
         Marker.INTERFACE, Marker.CLAMP, Marker.TOP)


def channel_dims(scene: Scene, scales: Scales) -> tuple[ChannelDims, float, float]:
    """The meshed dimensions (scaled) and the scaled rigid lengths left out up- and
    downstream."""
    g, m = scene.geometry, scene.mesh
    s = scales.length
    Lu, Ld = g.Lu / s, g.Ld / s
    keep = m.rigid_length * g.H / s
    Lu_m, Ld_m = (min(Lu, keep), min(Ld, keep)) if m.truncate else (Lu, Ld)
    dims = ChannelDims(H=g.H / s, L=g.L / s, t=g.t / s, Lu=Lu_m, Ld=Ld_m)
    return dims, Lu - Lu_m, Ld - Ld_m


def channel_sizing(scene: Scene, scales: Scales) -> ChannelSizing:
    g, m = scene.geometry, scene.mesh
    f = size_factor(scene)
    h_solid = g.t / m.membrane_cells / scales.length * f
    return ChannelSizing(
        h_solid=h_solid,
        h_corner=h_solid / m.corner_factor,
        h_fluid=g.H / m.fluid_cells / scales.length * f,
        corner_radius=g.t / scales.length,
        fluid_grading=g.H / scales.length,
    )


def build(scene: Scene, scales: Scales, comm: MPI.Comm) -> Domain:
    dims, up, down = channel_dims(scene, scales)
    result = build_channel_2d(dims, channel_sizing(scene, scales), comm)
    return Domain(DEVICE, dims, result, removed_upstream=up, removed_downstream=down)


DEVICE = Device(
    name="channel",
    summary="a membrane L x t in the top wall of a channel H high, rigid channel Lu "
            "upstream and Ld downstream (the paper's device, 2D plane strain)",
    build=build,
    geometry_keys=("H", "L", "t", "Lu", "Ld"),
    mesh_keys=("corner_factor", "fluid_cells", "truncate", "rigid_length"),
    roles=ROLES,
    wall_models=("neo-hookean", "saint-venant-kirchhoff", "membrane", "beam", "rigid"),
)
