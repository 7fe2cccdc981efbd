"""3D deformable microchannel: a rectangular duct H x W whose top wall has a membrane
L x W x t over its middle section, spanning the width and clamped on its four sides.

x along the channel, y across its width, z up: channel [-(Lu + L/2), L/2 + Ld] x [y0, W/2] x
[0, H], membrane [-L/2, L/2] x [y0, W/2] x [H, H + t]; origin on the floor below the membrane
centre. y0 = -W/2 for the whole width, or 0 for the half y >= 0 (the device is symmetric about
y = 0; that plane is then tagged SYMMETRY).

The plan (z = 0) is triangulated, fine over the membrane and coarser towards the ends
(build_channel_3d), or made of rectangles graded toward the membrane's clamped edges
(build_channel_3d_hex), and extruded through the height in layers, then the membrane's part
of the roof through t: a thin duct needs few cells across its height but many along it, and
the extrusion keeps the fluid and the membrane conforming on their shared face.

A rounded duct (RoundedFloor) is the same mesh with its fluid nodes moved up, after meshing,
onto a parabolic floor: z -> f(y) + z (H - f(y)) / H, so every tag and the membrane stay as
they are and the cells keep their layers between the floor and the roof.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from mpi4py import MPI

import gmsh

from geometry.channel2d import ChannelDims, Marker
from geometry.meshing import MeshResult, add_groups, gmsh_session, to_dolfinx


@dataclass(frozen=True)
class RoundedFloor:
    """A duct's floor rising as a parabola across the width from z = 0 on its centreline to
    `edge` below the roof (z = H) at the side walls y = +-W/2: the cross-section of a valve's
    flow channel moulded on reflowed resist, whose rounded edges the membrane can seal
    against. A real channel's depth goes to 0 at its edges; `edge` > 0 keeps a cell there."""

    H: float
    W: float
    edge: float  # the depth left at the side walls

    def height(self, y):
        """The floor's height at y (numpy arrays and UFL expressions alike)."""
        return (self.H - self.edge) * (2.0 * y / self.W) ** 2

    def slope(self, y):
        """d height / dy."""
        return (self.H - self.edge) * 8.0 * y / self.W**2


def _raise_floor(model, floor: Optional[RoundedFloor]) -> None:
    """Move the generated mesh's fluid nodes (z <= H) onto `floor`, each keeping its fraction
    of the height between the floor and the roof."""
    if floor is None:
        return
    tags, xyz, _ = model.mesh.getNodes()
    xyz = xyz.reshape(-1, 3)
    below = xyz[:, 2] <= floor.H * (1.0 + 1e-12)
    f = floor.height(xyz[below, 1])
    z = xyz[below, 2]
    xyz[below, 2] = f + z * (floor.H - f) / floor.H
    for tag, point in zip(tags[below], xyz[below]):
        model.mesh.setNode(int(tag), point.tolist(), [])


def build_channel_3d(dims: ChannelDims, W: float, h_membrane: float, h_far: float,
                     fluid_layers: int, membrane_layers: int, half: bool = True,
                     comm: MPI.Comm = MPI.COMM_WORLD,
                     floor: Optional[RoundedFloor] = None) -> MeshResult:
    H, L, t, Lu, Ld = dims.H, dims.L, dims.t, dims.Lu, dims.Ld
    xs = [-(Lu + L / 2), -L / 2, L / 2, L / 2 + Ld]
    ys = [0.0, W / 2] if half else [-W / 2, 0.0, W / 2]  # a line on y = 0: centreline nodes
    sizes = [h_far, h_membrane, h_membrane, h_far]
    eps = 1e-3 * min(H, L, t, W)
    with gmsh_session(comm) as model:
        if comm.rank == 0:
            geo = model.geo
            pts = [[geo.addPoint(x, y, 0.0, h) for y in ys] for x, h in zip(xs, sizes)]
            along = [[geo.addLine(pts[i][j], pts[i + 1][j]) for j in range(len(ys))]
                     for i in range(3)]
            across = [[geo.addLine(pts[i][j], pts[i][j + 1]) for j in range(len(ys) - 1)]
                      for i in range(4)]
            plan = {}  # (i, j) -> surface of the plan between xs[i..i+1], ys[j..j+1]
            for i in range(3):
                for j in range(len(ys) - 1):
                    loop = geo.addCurveLoop([along[i][j], across[i + 1][j],
                                             -along[i][j + 1], -across[i][j]])
                    plan[i, j] = geo.addPlaneSurface([loop])
            roofs = []
            for (i, j), s in plan.items():
                out = geo.extrude([(2, s)], 0, 0, H, numElements=[fluid_layers])
                if i == 1:
                    roofs.append(out[0])  # the top face of the extruded volume
            for roof in roofs:
                geo.extrude([roof], 0, 0, t, numElements=[membrane_layers])
            geo.synchronize()

            _tag(model, xs, ys, H, L, t, half, eps)
            gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
            model.mesh.generate(3)
            _raise_floor(model, floor)
        return to_dolfinx(model, comm, gdim=3)


def build_channel_3d_hex(dims: ChannelDims, W: float, along: list[list[float]],
                         cross: list[float], fluid_layers: int, membrane_layers: int,
                         half: bool = True, comm: MPI.Comm = MPI.COMM_WORLD,
                         floor: Optional[RoundedFloor] = None) -> MeshResult:
    """Structured hexahedra: a plan of rectangles extruded through H in `fluid_layers`
    layers, then the membrane's part of the roof through t in `membrane_layers`. `along`:
    the node fractions of the upstream duct, the membrane and the downstream duct, each from
    its upstream end; `cross`: node fractions across the meshed width (0 at y0). Graded
    toward the clamped edges, they resolve the membrane's bending boundary layers and the
    fluid beside them with few cells."""
    H, L, t, Lu, Ld = dims.H, dims.L, dims.t, dims.Lu, dims.Ld
    xs = [-(Lu + L / 2), -L / 2, L / 2, L / 2 + Ld]
    ys = [0.0, W / 2] if half else [-W / 2, W / 2]
    eps = 1e-3 * min(H, L, t, W)
    with gmsh_session(comm) as model:
        if comm.rank == 0:
            geo = model.geo
            point, lines = (0, geo.addPoint(xs[0], ys[0], 0.0)), []
            for k, fractions in enumerate(along):
                if xs[k + 1] - xs[k] <= 0.0:
                    continue  # no duct on that side
                out = geo.extrude([point], xs[k + 1] - xs[k], 0, 0,
                                  numElements=[1] * len(fractions), heights=fractions)
                point, lines = out[0], lines + [out[1]]
            # One extrusion of all segments (and then of all strips) keeps their shared
            # edges and faces single, so the cells conform across them.
            out = geo.extrude(lines, 0, ys[1] - ys[0], 0, numElements=[1] * len(cross),
                              heights=cross, recombine=True)
            plan = [e for e in out if e[0] == 2]
            out = geo.extrude(plan, 0, 0, H, numElements=[fluid_layers], recombine=True)
            tops = [out[i - 1] for i, e in enumerate(out) if e[0] == 3]
            geo.synchronize()
            roof = [e for e in tops if _centre_x(model, e) ** 2 < (L / 2) ** 2]
            geo.extrude(roof, 0, 0, t, numElements=[membrane_layers], recombine=True)
            geo.synchronize()
            _tag(model, xs, ys, H, L, t, half, eps)
            model.mesh.generate(3)
            _raise_floor(model, floor)
        return to_dolfinx(model, comm, gdim=3)


def _centre_x(model, entity) -> float:
    xa, _, _, xb, _, _ = model.getBoundingBox(*entity)
    return 0.5 * (xa + xb)


def _tag(model, xs: list[float], ys: list[float], H: float, L: float, t: float, half: bool,
         eps: float) -> None:
    """The duct's fluid and membrane, its inlet, outlet, walls, the membrane's wetted
    underside, clamped sides and loaded top (and the symmetry plane of a half width)."""
    def inside(xa, ya, za, xb, yb, zb, dim):
        return [e[1] for e in model.getEntitiesInBoundingBox(
            xa - eps, ya - eps, za - eps, xb + eps, yb + eps, zb + eps, dim=dim)]

    x0, x1, y0, y1 = xs[0], xs[-1], ys[0], ys[-1]
    fluid = inside(x0, y0, 0, x1, y1, H, 3)
    solid = inside(-L / 2, y0, H, L / 2, y1, H + t, 3)
    interface = inside(-L / 2, y0, H, L / 2, y1, H, 2)
    roof = [s for s in inside(x0, y0, H, x1, y1, H, 2) if s not in interface]
    sidewalls = inside(x0, y1, 0, x1, y1, H, 2)
    if not half:
        sidewalls += inside(x0, y0, 0, x1, y0, H, 2)
    clamp = (inside(-L / 2, y0, H, -L / 2, y1, H + t, 2)
             + inside(L / 2, y0, H, L / 2, y1, H + t, 2)
             + inside(-L / 2, y1, H, L / 2, y1, H + t, 2))
    if not half:
        clamp += inside(-L / 2, y0, H, L / 2, y0, H + t, 2)
    groups = [
        (Marker.INLET, inside(x0, y0, 0, x0, y1, H, 2), "inlet"),
        (Marker.OUTLET, inside(x1, y0, 0, x1, y1, H, 2), "outlet"),
        (Marker.WALL, inside(x0, y0, 0, x1, y1, 0, 2) + roof + sidewalls, "wall"),
        (Marker.INTERFACE, interface, "interface"),
        (Marker.CLAMP, clamp, "clamp"),
        (Marker.TOP, inside(-L / 2, y0, H + t, L / 2, y1, H + t, 2), "top"),
    ]
    if half:
        groups.append((Marker.SYMMETRY, inside(x0, 0, 0, x1, 0, H + t, 2),
                       "symmetry"))
    add_groups(model, 3, [(Marker.FLUID, fluid, "fluid"), (Marker.SOLID, solid, "solid")],
               groups)
