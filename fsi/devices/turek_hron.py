"""Turek & Hron's (2006) benchmark: a channel 2.5 x 0.41 m, a rigid cylinder (r = 0.05) and a
flag 0.35 x 0.02 behind it, point A at its tail. Its dimensions are the benchmark's; the
length scale is the cylinder's diameter (Re = U D / nu)."""

from __future__ import annotations

from mpi4py import MPI

from fsi.devices.base import Device, Domain, size_factor
from fsi.scene import Scene
from fsi.scene.physics import Scales
from geometry import ChannelDims, Marker, TurekHronDims, TurekHronSizing, build_turek_hron

# The benchmark's length scale: the cylinder's diameter (Re = U D / nu = 20 in FSI1).
LENGTH = 0.1
# Distance (m) over which the mesh grows from the flag's cell size to the far one.
GRADING = 0.1


def build(scene: Scene, scales: Scales, comm: MPI.Comm) -> Domain:
    """mesh.membrane_cells cells across the flag (and that size on the cylinder),
    mesh.fluid_cells across the channel far from them."""
    m, s = scene.mesh, scales.length
    d = TurekHronDims().scaled(s)
    f = size_factor(scene)
    h = d.flag_thickness / m.membrane_cells * f
    sizing = TurekHronSizing(h_flag=h, h_cylinder=h, h_far=d.height / m.fluid_cells * f,
                             grading=GRADING / s)
    dims = ChannelDims(H=d.height, L=d.length, t=d.flag_thickness, Lu=0.0, Ld=0.0)
    return Domain(DEVICE, dims, build_turek_hron(d, sizing, comm), probes={"A": d.point_a})


DEVICE = Device(
    name="turek-hron",
    summary="Turek & Hron's cylinder and flag (its dimensions are the benchmark's)",
    build=build,
    geometry_keys=(),
    mesh_keys=("fluid_cells",),
    roles=(Marker.FLUID, Marker.SOLID, Marker.INLET, Marker.OUTLET, Marker.WALL,
           Marker.OBSTACLE, Marker.INTERFACE, Marker.CLAMP),
    profile=False,
    length=lambda scene: LENGTH,
    why_fixed=" (its dimensions are the benchmark's)",
)
