"""Shallow 3D channel: a rectangular channel H x W x L moulded into PDMS and bonded to glass,
whose roof (thickness t) is compliant over its whole length.

x along the flow, y across the width, z up: fluid [-L/2, L/2] x [y0, W/2] x [0, H], roof
[-L/2, L/2] x [y0, W/2 + side] x [H, H + t]; y0 = -W/2 (whole width) or 0 (the half y >= 0,
y = 0 tagged SYMMETRY). walls = "roof": only the roof is solid, clamped on its side faces
y = +-W/2 and at both ends. walls = "block": the roof and side walls of thickness `side` are
one PDMS body, bonded to the glass (z = 0) under the side walls and clamped at both ends; the
channel's side faces are then wetted and deform too, and the block's outer faces are loaded.

Structured hexahedra (a plan of rectangles extruded in layers through H and t): the thin
directions need few cells, the long one cells many times longer than wide, and the roof's
bending boundary layers (width ~ t at the side walls, ~ W at the ends) graded cells.
"""

from __future__ import annotations

from mpi4py import MPI

from geometry.channel2d import Marker
from geometry.meshing import (
    MeshResult,
    add_groups,
    gmsh_session,
    graded_fractions,
    to_dolfinx,
)


def build_shallow_channel(H: float, W: float, L: float, t: float, side: float,
                          cross: list[float], along: list[float], through_side: list[float],
                          fluid_layers: int, roof_layers: int, block: bool, half: bool = True,
                          comm: MPI.Comm = MPI.COMM_WORLD) -> MeshResult:
    """`cross`: node fractions across the meshed channel width (0 at y0, 1 at W/2); `along`:
    node fractions along L; `through_side`: node fractions through a side wall (block; 0 at
    the channel, 1 at the block's outer face)."""
    y0 = 0.0 if half else -W / 2
    eps = 1e-3 * min(H, t, W, L)
    with gmsh_session(comm) as model:
        if comm.rank == 0:
            geo = model.geo
            start = geo.addPoint(-L / 2, y0, 0.0)
            line = [e for e in geo.extrude([(0, start)], L, 0, 0,
                                           numElements=[1] * len(along), heights=along)
                    if e[0] == 1]
            # The plan: the channel strip, then (block) the side wall's strip beside it.
            out = geo.extrude(line, 0, W / 2 - y0, 0, numElements=[1] * len(cross),
                              heights=cross, recombine=True)
            plan = [e for e in out if e[0] == 2]
            if block:
                edge = [e for e in out if e[0] == 1][0]  # the far edge, y = W/2
                plan += [e for e in geo.extrude([edge], 0, side, 0,
                                                numElements=[1] * len(through_side),
                                                heights=through_side, recombine=True)
                         if e[0] == 2]
            # One extrusion of all strips keeps their shared faces single and conforming.
            lower = geo.extrude(plan, 0, 0, H, numElements=[fluid_layers], recombine=True)
            tops = [lower[i - 1] for i, e in enumerate(lower) if e[0] == 3]
            geo.extrude(tops, 0, 0, t, numElements=[roof_layers], recombine=True)
            geo.synchronize()

            def inside(xa, ya, za, xb, yb, zb, dim):
                return [e[1] for e in model.getEntitiesInBoundingBox(
                    xa - eps, ya - eps, za - eps, xb + eps, yb + eps, zb + eps, dim=dim)]

            x0, x1, yw = -L / 2, L / 2, W / 2
            yo = yw + side if block else yw  # the solid's outer side
            fluid = inside(x0, y0, 0, x1, yw, H, 3)
            solid = [v for v in inside(x0, y0, 0, x1, yo, H + t, 3) if v not in fluid]
            ends = inside(x0, y0, 0, x0, yo, H + t, 2) + inside(x1, y0, 0, x1, yo, H + t, 2)
            inlet = inside(x0, y0, 0, x0, yw, H, 2)
            outlet = inside(x1, y0, 0, x1, yw, H, 2)
            interface = inside(x0, y0, H, x1, yw, H, 2)
            floor = inside(x0, y0, 0, x1, yw, 0, 2)
            channel_sides = inside(x0, yw, 0, x1, yw, H, 2)
            if not half:
                channel_sides += inside(x0, -yw, 0, x1, -yw, H, 2)
            top = inside(x0, y0, H + t, x1, yo, H + t, 2)
            if block:
                interface += channel_sides
                walls = floor
                outer = inside(x0, yo, 0, x1, yo, H + t, 2)
                bonded = inside(x0, yw, 0, x1, yo, 0, 2)
                if not half:
                    outer += inside(x0, -yo, 0, x1, -yo, H + t, 2)
                    bonded += inside(x0, -yo, 0, x1, -yw, 0, 2)
                top += outer
                clamp = bonded + [s for s in ends if s not in inlet + outlet]
            else:
                walls = floor + channel_sides
                roof_sides = inside(x0, yw, H, x1, yw, H + t, 2)
                if not half:
                    roof_sides += inside(x0, -yw, H, x1, -yw, H + t, 2)
                clamp = roof_sides + [s for s in ends if s not in inlet + outlet]
            groups = [(Marker.INLET, inlet, "inlet"), (Marker.OUTLET, outlet, "outlet"),
                      (Marker.WALL, walls, "wall"), (Marker.INTERFACE, interface, "interface"),
                      (Marker.CLAMP, clamp, "clamp"), (Marker.TOP, top, "top")]
            if half:
                groups.append((Marker.SYMMETRY, inside(x0, 0, 0, x1, 0, H + t, 2),
                               "symmetry"))
            add_groups(model, 3, [(Marker.FLUID, fluid, "fluid"), (Marker.SOLID, solid, "solid")],
                       groups)
            model.mesh.generate(3)
        return to_dolfinx(model, comm, gdim=3)


def cross_fractions(W: float, h: float, h_edge: float, half: bool) -> list[float]:
    """Node fractions across the channel: cells h_edge at the side walls growing to h, a node
    on the centreline; for the half width, the upper half of the whole width's grading."""
    full = graded_fractions(W, h, h_edge)
    if not half:
        return full
    upper = [f for f in full if f > 0.5 + 1e-12]
    return [2 * f - 1 for f in upper]


def side_fractions(side: float, h: float, h_edge: float) -> list[float]:
    """Node fractions through a side wall: cells h_edge at the channel growing to h (the
    lower half of a symmetric grading over twice the thickness)."""
    lower = [f for f in graded_fractions(2 * side, h, h_edge) if f < 0.5 - 1e-12]
    return [2 * f for f in lower] + [1.0]


__all__ = ["build_shallow_channel", "cross_fractions", "side_fractions"]
