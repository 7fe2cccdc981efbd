"""Turek & Hron's (2006) benchmark: a channel 2.5 x 0.41 m, a rigid cylinder (r = 0.05) and a
flag 0.35 x 0.02 behind it, point A at its tail. Its dimensions are the benchmark's; the
length scale is the cylinder's diameter (Re = U D / nu)."""

from __future__ import annotations

import math

from mpi4py import MPI

from fsi.devices.base import Device, Domain, size_factor
from fsi.devices.sizes import Cells, graded, size_at, triangles
from fsi.scene import Scene
from fsi.scene.physics import Scales
from geometry import ChannelDims, Marker, TurekHronDims, TurekHronSizing, build_turek_hron

# The benchmark's length scale: the cylinder's diameter (Re = U D / nu = 20 in FSI1).
LENGTH = 0.1
# Distance (m) over which the mesh grows from the flag's cell size to the far one.
GRADING = 0.1


def _sizing(scene: Scene, d: TurekHronDims, s: float) -> TurekHronSizing:
    m, f = scene.mesh, size_factor(scene)
    h = d.flag_thickness / m.membrane_cells * f
    return TurekHronSizing(h_flag=h, h_cylinder=h, h_far=d.height / m.fluid_cells * f,
                           grading=GRADING / s)


def build(scene: Scene, scales: Scales, comm: MPI.Comm) -> Domain:
    """mesh.membrane_cells cells across the flag (and that size on the cylinder),
    mesh.fluid_cells across the channel far from them."""
    s = scales.length
    d = TurekHronDims().scaled(s)
    sizing = _sizing(scene, d, s)
    dims = ChannelDims(H=d.height, L=d.length, t=d.flag_thickness, Lu=0.0, Ld=0.0)
    return Domain(DEVICE, dims, build_turek_hron(d, sizing, comm), probes={"A": d.point_a})


def cells(scene: Scene) -> Cells:
    """build_turek_hron's triangles: the flag at its size, the fluid graded from it round
    cylinder and flag taken as one body (Steiner's formula, fsi.devices.sizes) to h_far."""
    d = TurekHronDims().scaled(LENGTH)
    s = _sizing(scene, d, LENGTH)
    r, t = d.radius, d.flag_thickness
    flag = d.tail - d.centre[0] - math.sqrt(r**2 - (t / 2) ** 2)  # its length out of the disc
    band, band_area = graded(2 * math.pi * r + 2 * flag + t, 2 * math.pi, s.grading, s.h_flag,
                             s.h_far)
    fluid_area = d.length * d.height - math.pi * r**2 - flag * t
    # The flag grades the same way from its two long sides to its middle.
    solid, _ = graded(2 * flag, 0.0, t / 2, s.h_flag,
                      size_at(t / 2, s.h_flag, s.h_far, s.grading))
    return Cells(fluid=band + triangles(max(fluid_area - band_area, 0.0), s.h_far),
                 solid=solid, kind="triangle", smallest=min(s.h_flag, s.h_far) / d.length)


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
    cells=cells,
    # Drag converges at 2.0-2.9 (CFD2, FSI1); the flag's displacement and the lift less
    # regularly (docs/error_estimate.md): 2 is the family's typical order.
    order=2.0,
)
