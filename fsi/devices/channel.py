"""The paper's device: a 2D channel H high whose top wall has a clamped membrane L x t, with
rigid channel Lu upstream and Ld downstream. Only mesh.rigid_length H of each rigid section is
meshed by default (mesh.truncate); the rest is exact plane Poiseuille flow."""

from __future__ import annotations

import math

from mpi4py import MPI

from fsi.devices.base import Device, Domain, cell_type, membrane_sections, size_factor
from fsi.devices.sizes import Cells, graded, lengths_in, size_at, triangles
from fsi.scene import Scene
from fsi.scene.physics import Scales
from geometry import ChannelDims, ChannelSizing, Marker, build_channel_2d, build_channel_2d_quads
from geometry.meshing import graded_fractions, subdivided
from geometry.shallow3d import side_fractions

ROLES = (Marker.FLUID, Marker.SOLID, Marker.INLET, Marker.OUTLET, Marker.WALL,
         Marker.INTERFACE, Marker.CLAMP, Marker.TOP)


# Its cells where the scene leaves them to the device (mesh.cell_type = 'auto'): the graded
# triangles every 2D measurement of the paper scene was made on.
CELLS = "triangle"


def channel_dims(scene: Scene, scales: Scales) -> tuple[ChannelDims, float, float]:
    """The meshed dimensions (scaled) and the scaled rigid lengths left out up- and
    downstream."""
    g, m = scene.geometry, scene.mesh
    s = scales.length
    Lu, Ld = g.Lu / s, g.Ld / s
    keep = m.rigid_length * g.H / s
    # A pressure-controlled inlet meshes the rigid channel whole: the drop of a part not
    # meshed would depend on the flow rate the run finds. So does a transient run: while the
    # wall moves, the outflow differs from the inflow the left-out part's drop is computed for.
    truncate = m.truncate and not scene.pressure_controlled and not scene.transient
    Lu_m, Ld_m = (min(Lu, keep), min(Ld, keep)) if truncate else (Lu, Ld)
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


def along_fractions(dims: ChannelDims, h: float, far: float, edge: float) -> list[list[float]]:
    """Node fractions along the upstream channel, the membrane and the downstream channel,
    each from its upstream end: `edge` at the membrane's clamped ends (and in the fluid beside
    them), growing by 1.25 a cell to h over the membrane and to `far` along the channel."""
    downstream = side_fractions(dims.Ld, far, edge) if dims.Ld > 0 else []
    upstream = ([1.0 - f for f in side_fractions(dims.Lu, far, edge)[-2::-1]] + [1.0]
                if dims.Lu > 0 else [])
    return [upstream, graded_fractions(dims.L, h, edge), downstream]


# The quadrilaterals' cells along the rigid channel grow to this many channel heights: its
# Poiseuille flow is exact on Q2/Q1 columns of any length (the valve demo's flow at every
# control pressure identical in sweep.csv, 11 digits, with cells growing to H and to 10 H:
# 30.9k and 16.7k dofs, 37 s and 23 s of solve).
QUAD_FAR = 10.0


def _quad_plan(scene: Scene, dims: ChannelDims) -> tuple[list[list[float]], int, int, float]:
    """The quadrilaterals' node fractions along the channel, layers across H and through t,
    and the clamps' cell length, before mesh.refinement splits every cell: h = t /
    membrane_cells along the membrane's middle, h / corner_factor at its clamped ends,
    QUAD_FAR H far along the rigid channel; layers about h thick across H."""
    m = scene.mesh
    h = dims.t / m.membrane_cells
    edge = h / m.corner_factor
    along = along_fractions(dims, h, QUAD_FAR * dims.H, edge)
    return along, math.ceil(dims.H / h - 1e-9), m.membrane_cells, edge


def cells(scene: Scene) -> Cells:
    """build_channel_2d's triangles counted from its size fields (fsi.devices.sizes), or the
    quadrilaterals of its plan."""
    unit = lengths_in(scene.geometry.H)
    dims, _, _ = channel_dims(scene, unit)
    if cell_type(scene, CELLS) == "quadrilateral":
        along, layers, through, edge = _quad_plan(scene, dims)
        n = 2**scene.mesh.refinement  # counted, not split: a refusal must come at once
        columns = sum(len(f) for f in along) * n
        smallest = min(edge, dims.H / layers, dims.t / through) / n
        return Cells(fluid=columns * layers * n, solid=len(along[1]) * n * through * n,
                     kind="quadrilateral", smallest=smallest / (dims.Lu + dims.L + dims.Ld))
    s = channel_sizing(scene, unit)
    H, L, t = dims.H, dims.L, dims.t
    # Each corner grades from h_corner over corner_radius: a quarter disc in the membrane at
    # all four, a half disc in the fluid under the lower two; a disc's worth in each.
    disc, disc_area = graded(0.0, 2 * math.pi, s.corner_radius, s.h_corner, s.h_solid)
    corners = disc - triangles(disc_area, s.h_solid)
    # The fluid grades from h_solid under the membrane (and round its two ends) to h_fluid.
    band, band_area = graded(L, math.pi, min(s.fluid_grading, H), s.h_solid, s.h_fluid)
    length = dims.Lu + L + dims.Ld
    fluid = band + corners + triangles(max(H * length - band_area, 0.0), s.h_fluid)
    # The membrane grades the same way from its two faces to its middle.
    middle = size_at(t / 2, s.h_solid, s.h_fluid, s.fluid_grading)
    membrane, _ = graded(2 * L, 0.0, t / 2, s.h_solid, middle)
    return Cells(fluid=fluid, solid=membrane + corners, kind="triangle",
                 smallest=min(s.h_corner, s.h_solid, s.h_fluid) / length)


def build(scene: Scene, scales: Scales, comm: MPI.Comm) -> Domain:
    dims, up, down = channel_dims(scene, scales)
    if cell_type(scene, CELLS) == "quadrilateral":
        along, layers, through, _ = _quad_plan(scene, dims)
        k = scene.mesh.refinement  # every cell split 2**k times: nested meshes
        result = build_channel_2d_quads(dims, [subdivided(f, k) for f in along], layers * 2**k,
                                        through * 2**k, comm)
    else:
        result = build_channel_2d(dims, channel_sizing(scene, scales), comm)
    return Domain(DEVICE, dims, result, removed_upstream=up, removed_downstream=down)


DEVICE = Device(
    name="channel",
    summary="a membrane L x t in the top wall of a channel H high, rigid channel Lu "
            "upstream and Ld downstream (the paper's device, 2D plane strain)",
    build=build,
    geometry_keys=("H", "L", "t", "Lu", "Ld"),
    mesh_keys=("corner_factor", "fluid_cells", "truncate", "rigid_length", "cell_type"),
    unread=lambda scene: ({"fluid_cells": "its quadrilaterals' layers across H are about "
                                          "t / mesh.membrane_cells thick"}
                          if cell_type(scene, CELLS) == "quadrilateral" else {}),
    cell_types=("triangle", "quadrilateral"),
    roles=ROLES,
    wall_models=("neo-hookean", "saint-venant-kirchhoff", "membrane", "beam", "rigid"),
    cells=cells,
    pressure_inlet=True,
    floor=True,
    columns=lambda scene: cell_type(scene, CELLS) == "quadrilateral",
    sections=membrane_sections,
    roof_bends="along",
    # Halving every cell of the paper scene (m1 f1 -> m2 -> m4 -> m8, corner factor 8):
    # max deflection and pressure drop both converge at 1.5 (docs/error_estimate.md).
    # Quadrilaterals (membrane_cells 1, refinement 0-2): 1.41 and 1.49.
    order=1.5,
)
