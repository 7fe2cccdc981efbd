"""3D membrane: a plate L x W x t with its four side faces clamped (the paper's §II.B).

[-L/2, L/2] x [-W/2, W/2] x [0, t]: pressure on the top face z = t, the bottom z = 0 free.
Thin plates need few cells across their thickness but many along it, so the in-plane mesh is
extruded through the thickness in `layers` layers: of hexahedra, structured and graded toward
the clamped edges geometrically (`build_membrane_3d_hex`) or by a power map
(`build_membrane_3d_power`), or of tetrahedra on a uniform triangulation split
along y = 0 so that the centreline has nodes (`build_membrane_3d`).
"""

from __future__ import annotations

import math

from mpi4py import MPI

from geometry.channel2d import Marker
from geometry.meshing import (
    MeshResult,
    generate_uniform,
    gmsh_session,
    graded_fractions,
    power_edge_fractions,
    power_fractions,
    subdivided,
    to_dolfinx,
)


def build_membrane_3d(L: float, W: float, t: float, h: float, layers: int,
                      comm: MPI.Comm = MPI.COMM_WORLD) -> MeshResult:
    with gmsh_session(comm) as model:
        if comm.rank == 0:
            occ = model.occ
            halves = [occ.addRectangle(-L / 2, -W / 2, 0.0, L, W / 2),
                      occ.addRectangle(-L / 2, 0.0, 0.0, L, W / 2)]
            occ.fragment([(2, halves[0])], [(2, halves[1])])
            occ.synchronize()
            base = [s for s in model.getEntities(2)]
            occ.extrude(base, 0, 0, t, numElements=[layers], recombine=False)
            occ.synchronize()
            _tag_plate(model, L, W, t)
            generate_uniform(model, 3, h)
        return to_dolfinx(model, comm, gdim=3)


def build_membrane_3d_hex(L: float, W: float, t: float, h: float, h_edge: float, layers: int,
                          refinement: int = 0, long_aspect: float = 4.0,
                          comm: MPI.Comm = MPI.COMM_WORLD) -> MeshResult:
    """Structured hexahedra: in each in-plane direction cells of size h_edge at the clamped
    edges, growing by 1.25 a cell (graded_fractions) to h across the shorter side and to
    min(long_aspect, longer/shorter) h along the longer one, whose middle varies slowly;
    `layers` layers through t. The clamped edges carry the bending boundary layers (width ~t)
    and the clamped-free corner singularities of the cross-section that limit the accuracy.
    `refinement` splits every cell of that mesh in two that many times (nested meshes).
    """
    short, long_ = min(L, W), max(L, W)
    h_long = h * min(long_aspect, long_ / short)
    hx, hy = (h, h_long) if L <= W else (h_long, h)
    fx, fy = (subdivided(graded_fractions(side, size, h_edge), refinement)
              for side, size in ((L, hx), (W, hy)))
    return _extruded_plate(L, W, t, fx, fy, layers * 2**refinement, comm)


def power_plan(L: float, W: float, n: int, beta: float, long_aspect: float = 2.0
               ) -> tuple[int, int]:
    """(cells in each end zone, uniform cells between) along the longer side of the power-graded
    plan: its end zones, half the shorter side long, graded as the shorter side's halves (the
    same cells at the clamped edges and corners), and between them uniform cells at most
    long_aspect times the shorter side's middle cells (about beta / (2 n) of it), an even
    number of them so that the middle has a node."""
    short, long_ = min(L, W), max(L, W)
    if long_ - short <= 1e-9 * short:
        return n, 0
    h_cap = long_aspect * beta * short / (2 * n)
    middle = math.ceil((long_ - short) / h_cap - 1e-9)
    return n, middle + middle % 2


def build_membrane_3d_power(L: float, W: float, t: float, n: int, beta: float, layers: int,
                            refinement: int = 0, long_aspect: float = 2.0,
                            comm: MPI.Comm = MPI.COMM_WORLD) -> MeshResult:
    """Structured hexahedra graded toward the clamped edges by a power map (power_fractions):
    n cells over each half of the shorter side, x = s^beta, and the longer side as power_plan
    says; `layers` layers through t. `refinement` doubles n, the longer side's middle cells
    and the layers that many times: nested meshes whose end cells shrink 2^beta times a
    refinement, so the clamped edges' corner singularities do not hold the order down (the
    fixed grading of build_membrane_3d_hex, split uniformly, does: 1.5 on the thin plate at
    nu = 0.5, against 3 with beta = 2; docs/performance.md)."""
    short, long_ = min(L, W), max(L, W)
    k = 2**refinement
    n_zone, middle = power_plan(L, W, n, beta, long_aspect)
    across = power_fractions(n * k, beta)
    along = power_edge_fractions(long_, short / 2, n_zone * k, beta, middle * k)
    fx, fy = (across, along) if L <= W else (along, across)
    return _extruded_plate(L, W, t, fx, fy, layers * k, comm)


def _extruded_plate(L: float, W: float, t: float, fx: list[float], fy: list[float],
                    layers: int, comm: MPI.Comm) -> MeshResult:
    """The plate's hexahedra: nodes at the fractions fx of L and fy of W, uniform layers."""
    with gmsh_session(comm) as model:
        if comm.rank == 0:
            geo = model.geo
            corner = geo.addPoint(-L / 2, -W / 2, 0.0)
            line = [e for e in geo.extrude([(0, corner)], L, 0, 0, numElements=[1] * len(fx),
                                           heights=fx) if e[0] == 1]
            face = [e for e in geo.extrude(line, 0, W, 0, numElements=[1] * len(fy),
                                           heights=fy, recombine=True) if e[0] == 2]
            geo.extrude(face, 0, 0, t, numElements=[layers], recombine=True)
            geo.synchronize()
            _tag_plate(model, L, W, t)
            model.mesh.generate(3)
        return to_dolfinx(model, comm, gdim=3)


def _tag_plate(model, L: float, W: float, t: float) -> None:
    """The plate's solid, top (loaded), bottom (free underside) and its four clamped sides."""
    eps = 1e-3 * min(L, W, t)

    def entities(box, dim):
        xa, ya, za, xb, yb, zb = box
        return [e[1] for e in model.getEntitiesInBoundingBox(
            xa - eps, ya - eps, za - eps, xb + eps, yb + eps, zb + eps, dim=dim)]

    model.addPhysicalGroup(3, [v[1] for v in model.getEntities(3)], Marker.SOLID, "solid")
    top = entities((-L / 2, -W / 2, t, L / 2, W / 2, t), 2)
    bottom = entities((-L / 2, -W / 2, 0, L / 2, W / 2, 0), 2)
    # The four outer faces (not an interior face y = 0 that a split leaves).
    sides = (entities((-L / 2, -W / 2, 0, -L / 2, W / 2, t), 2)
             + entities((L / 2, -W / 2, 0, L / 2, W / 2, t), 2)
             + entities((-L / 2, -W / 2, 0, L / 2, -W / 2, t), 2)
             + entities((-L / 2, W / 2, 0, L / 2, W / 2, t), 2))
    model.addPhysicalGroup(2, top, Marker.TOP, "top")
    model.addPhysicalGroup(2, bottom, Marker.INTERFACE, "interface")  # free underside
    model.addPhysicalGroup(2, sides, Marker.CLAMP, "clamp")
