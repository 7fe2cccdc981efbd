"""The paper's Sec. II.B membrane: a plate L x W x t clamped on its four side faces, pressure on
top, no fluid."""

from __future__ import annotations

from mpi4py import MPI

from fsi.devices.base import Device, Domain, scaled_dims, size_factor
from fsi.scene import Scene
from fsi.scene.physics import Scales
from geometry import Marker, build_membrane_3d


def build(scene: Scene, scales: Scales, comm: MPI.Comm) -> Domain:
    g, m, s = scene.geometry, scene.mesh, scales.length
    dims = scaled_dims(scene, scales)
    mesh = build_membrane_3d(dims.L, g.W / s, dims.t,
                             min(g.L, g.W) / s / m.plane_cells * size_factor(scene),
                             m.membrane_cells * 2**m.refinement, comm)
    return Domain(DEVICE, dims, mesh)


DEVICE = Device(
    name="membrane-3d",
    summary="a plate L x W x t clamped on its four sides, pressure on top, no fluid",
    build=build,
    # H is the length scale of the scaled units (and of min_gap).
    geometry_keys=("H", "L", "t", "W"),
    mesh_keys=("plane_cells",),
    roles=(Marker.SOLID, Marker.INTERFACE, Marker.CLAMP, Marker.TOP),
    fluid=False,
    wall_models=("neo-hookean", "saint-venant-kirchhoff"),
)
