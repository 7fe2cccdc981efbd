"""2D deformable microchannel: a rigid channel with a clamped membrane in its top wall.

The layout is the paper's Fig. 2(a): channel [-(Lu + L/2), L/2 + Ld] x [0, H]; membrane
[-L/2, L/2] x [H, H + t]; origin on the channel floor below the membrane centre. Lengths are in
whatever unit the caller uses (the solver passes lengths scaled by H).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import gmsh
from mpi4py import MPI

from geometry.meshing import MeshResult, add_groups, gmsh_session, to_dolfinx


class Marker(IntEnum):
    """Physical group tags of the channel model."""

    FLUID = 1
    SOLID = 2
    INLET = 11
    OUTLET = 12
    WALL = 13  # rigid walls: channel floor and the top wall up- and downstream of the membrane
    INTERFACE = 14  # membrane underside, wetted by the fluid
    CLAMP = 15  # membrane ends x = -L/2, x = L/2
    TOP = 16  # membrane top, loaded by the external pressure
    LID = 17  # a moving rigid wall (the Couette cell's lid)
    SIDE = 18  # the ends of the Couette cell's solid layer
    OBSTACLE = 19  # a rigid body in the flow whose drag and lift are reported (a cylinder)
    SYMMETRY = 20  # a mirror plane of the device (the 3D channel's y = 0 when half is meshed)


@dataclass(frozen=True)
class ChannelDims:
    H: float  # channel height
    L: float  # membrane length
    t: float  # membrane thickness
    Lu: float  # rigid channel length upstream of the membrane (meshed part)
    Ld: float  # rigid channel length downstream of the membrane (meshed part)


@dataclass(frozen=True)
class ChannelSizing:
    h_solid: float  # cell size in the membrane
    h_corner: float  # cell size at the four membrane corners (stress singularities at the clamps)
    h_fluid: float  # cell size in the fluid far from the membrane
    corner_radius: float  # distance over which the corner refinement grades to h_solid
    fluid_grading: float  # distance over which the fluid grades from h_solid to h_fluid


def build_channel_2d(
    dims: ChannelDims,
    sizing: ChannelSizing,
    comm: MPI.Comm = MPI.COMM_WORLD,
    order: int = 1,
) -> MeshResult:
    """Mesh fluid and membrane (conforming on the interface) with graded triangles."""
    H, L, t, Lu, Ld = dims.H, dims.L, dims.t, dims.Lu, dims.Ld
    x0, x1 = -(Lu + L / 2), L / 2 + Ld
    with gmsh_session(comm) as model:
        if comm.rank == 0:
            occ = model.occ
            fluid = occ.addRectangle(x0, 0.0, 0.0, x1 - x0, H)
            solid = occ.addRectangle(-L / 2, H, 0.0, L, t)
            occ.fragment([(2, fluid)], [(2, solid)])
            occ.synchronize()

            interface, top = _tag(model, dims)
            _size_fields(model, dims, sizing, interface, top)
            model.mesh.generate(2)
            if order > 1:
                model.mesh.setOrder(order)
        return to_dolfinx(model, comm, gdim=2)


def build_channel_2d_quads(dims: ChannelDims, along: list[list[float]], layers: int,
                           membrane_layers: int, comm: MPI.Comm = MPI.COMM_WORLD) -> MeshResult:
    """Structured quadrilaterals: columns along the channel at the node fractions `along` (of
    the upstream channel, the membrane and the downstream channel, each from its upstream
    end), `layers` equal cells across H and `membrane_layers` through t. Each column keeps
    its cells stacked between floor and membrane, so a membrane pressed toward the floor
    squeezes whole columns evenly instead of folding the few triangles under it."""
    H, L, t, Lu, Ld = dims.H, dims.L, dims.t, dims.Lu, dims.Ld
    xs = [-(Lu + L / 2), -L / 2, L / 2, L / 2 + Ld]
    with gmsh_session(comm) as model:
        if comm.rank == 0:
            geo = model.geo
            point, lines = (0, geo.addPoint(xs[0], 0.0, 0.0)), []
            for k, fractions in enumerate(along):
                if xs[k + 1] - xs[k] <= 0.0:
                    continue  # no channel on that side
                out = geo.extrude([point], xs[k + 1] - xs[k], 0, 0,
                                  numElements=[1] * len(fractions), heights=fractions)
                point, lines = out[0], lines + [(out[1], k)]
            # One extrusion of all segments keeps their shared edges single (conforming).
            out = geo.extrude([line for line, _ in lines], 0, H, 0, numElements=[layers],
                              recombine=True)
            tops = [out[4 * i] for i in range(len(lines))]  # top, surface, two sides each
            membrane = [top for top, (_, k) in zip(tops, lines) if k == 1]
            geo.extrude(membrane, 0, t, 0, numElements=[membrane_layers], recombine=True)
            geo.synchronize()
            _tag(model, dims)
            model.mesh.generate(2)
        return to_dolfinx(model, comm, gdim=2)


def _tag(model, dims: ChannelDims) -> tuple[list[int], list[int]]:
    """The channel's fluid and membrane, inlet, outlet, rigid walls, the membrane's wetted
    underside, clamped ends and loaded top, found by place; returns (interface, top)."""
    H, L, t, Lu, Ld = dims.H, dims.L, dims.t, dims.Lu, dims.Ld
    x0, x1 = -(Lu + L / 2), L / 2 + Ld
    eps = 1e-3 * min(H, L, t)  # OCC bounding boxes carry a tolerance margin

    def inside(xa, ya, xb, yb, dim):
        return [e[1] for e in model.getEntitiesInBoundingBox(
            xa - eps, ya - eps, -eps, xb + eps, yb + eps, eps, dim=dim)]

    interface = inside(-L / 2, H, L / 2, H, 1)
    top = inside(-L / 2, H + t, L / 2, H + t, 1)
    clamp = inside(-L / 2, H, -L / 2, H + t, 1) + inside(L / 2, H, L / 2, H + t, 1)
    top_wall = [c for c in inside(x0, H, x1, H, 1) if c not in interface]
    add_groups(model, 2, [(Marker.FLUID, inside(x0, 0.0, x1, H, 2), "fluid"),
                          (Marker.SOLID, inside(-L / 2, H, L / 2, H + t, 2), "solid")],
               [(Marker.INLET, inside(x0, 0.0, x0, H, 1), "inlet"),
                (Marker.OUTLET, inside(x1, 0.0, x1, H, 1), "outlet"),
                (Marker.WALL, inside(x0, 0.0, x1, 0.0, 1) + top_wall, "wall"),
                (Marker.INTERFACE, interface, "interface"),
                (Marker.CLAMP, clamp, "clamp"),
                (Marker.TOP, top, "top")])
    return interface, top


def _size_fields(model, dims: ChannelDims, sizing: ChannelSizing, interface, top) -> None:
    """Fine in the membrane, finer at its corners, graded out into the fluid."""
    H, L, t = dims.H, dims.L, dims.t
    f = model.mesh.field
    e = 1e-3 * min(H, L, t)
    corners = [
        p[1]
        for x, y in [(-L / 2, H), (L / 2, H), (-L / 2, H + t), (L / 2, H + t)]
        for p in model.getEntitiesInBoundingBox(
            x - e, y - e, -e, x + e, y + e, e, dim=0
        )
    ]
    d_corner = f.add("Distance")
    f.setNumbers(d_corner, "PointsList", corners)
    t_corner = f.add("Threshold")
    f.setNumber(t_corner, "InField", d_corner)
    f.setNumber(t_corner, "SizeMin", sizing.h_corner)
    f.setNumber(t_corner, "SizeMax", sizing.h_solid)
    f.setNumber(t_corner, "DistMin", 0.0)
    f.setNumber(t_corner, "DistMax", sizing.corner_radius)
    f.setNumber(t_corner, "StopAtDistMax", 1)  # no constraint beyond the corners' radius

    d_membrane = f.add("Distance")
    f.setNumbers(d_membrane, "CurvesList", list(interface) + list(top))
    f.setNumber(d_membrane, "Sampling", 400)
    t_membrane = f.add("Threshold")
    f.setNumber(t_membrane, "InField", d_membrane)
    f.setNumber(t_membrane, "SizeMin", sizing.h_solid)
    f.setNumber(t_membrane, "SizeMax", sizing.h_fluid)
    f.setNumber(t_membrane, "DistMin", 0.0)
    f.setNumber(t_membrane, "DistMax", sizing.fluid_grading)

    both = f.add("Min")
    f.setNumbers(both, "FieldsList", [t_corner, t_membrane])
    f.setAsBackgroundMesh(both)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)


def build_straight_channel_2d(
    length: float, H: float, h: float, comm: MPI.Comm = MPI.COMM_WORLD
) -> MeshResult:
    """A rigid straight channel [0, length] x [0, H] with uniform cell size h.

    Tags: FLUID; INLET (x = 0), OUTLET (x = length), WALL (y = 0 and y = H).
    """
    eps = 1e-3 * min(length, H)
    with gmsh_session(comm) as model:
        if comm.rank == 0:
            model.occ.addRectangle(0.0, 0.0, 0.0, length, H)
            model.occ.synchronize()

            def at(xa, ya, xb, yb):
                return [
                    c[1]
                    for c in model.getEntitiesInBoundingBox(
                        xa - eps, ya - eps, -eps, xb + eps, yb + eps, eps, dim=1
                    )
                ]

            model.addPhysicalGroup(2, [1], Marker.FLUID, "fluid")
            model.addPhysicalGroup(1, at(0, 0, 0, H), Marker.INLET, "inlet")
            model.addPhysicalGroup(1, at(length, 0, length, H), Marker.OUTLET, "outlet")
            model.addPhysicalGroup(
                1, at(0, 0, length, 0) + at(0, H, length, H), Marker.WALL, "wall"
            )
            gmsh.option.setNumber("Mesh.MeshSizeMin", h)
            gmsh.option.setNumber("Mesh.MeshSizeMax", h)
            model.mesh.generate(2)
        return to_dolfinx(model, comm, gdim=2)
