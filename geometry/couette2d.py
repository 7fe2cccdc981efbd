"""2D Couette cell over an elastic layer (Gkanis & Kumar 2003; the paper's Appendix C1).

Solid layer [0, L] x [-t, 0] clamped at its base, fluid [0, L] x [0, H] below a lid that slides
at the flow speed. The solid's ends x = 0, L are free. Markers are those of the channel model;
the lid and the layer's ends have their own (LID, SIDE).
"""

from __future__ import annotations

from mpi4py import MPI

from geometry.channel2d import Marker
from geometry.meshing import MeshResult, generate_uniform, gmsh_session, to_dolfinx


def build_couette_2d(L: float, H: float, t: float, h: float,
                     comm: MPI.Comm = MPI.COMM_WORLD) -> MeshResult:
    """Uniform triangles of size h, conforming on the interface y = 0."""
    eps = 1e-3 * min(H, L, t)
    with gmsh_session(comm) as model:
        if comm.rank == 0:
            occ = model.occ
            fluid = occ.addRectangle(0.0, 0.0, 0.0, L, H)
            solid = occ.addRectangle(0.0, -t, 0.0, L, t)
            occ.fragment([(2, fluid)], [(2, solid)])
            occ.synchronize()

            def entities(xa, ya, xb, yb, dim):
                return [e[1] for e in model.getEntitiesInBoundingBox(
                    xa - eps, ya - eps, -eps, xb + eps, yb + eps, eps, dim=dim)]

            model.addPhysicalGroup(2, entities(0, 0, L, H, 2), Marker.FLUID, "fluid")
            model.addPhysicalGroup(2, entities(0, -t, L, 0, 2), Marker.SOLID, "solid")
            for tag, box, name in [
                (Marker.INLET, (0, 0, 0, H), "inlet"),
                (Marker.OUTLET, (L, 0, L, H), "outlet"),
                (Marker.LID, (0, H, L, H), "lid"),
                (Marker.INTERFACE, (0, 0, L, 0), "interface"),
                (Marker.CLAMP, (0, -t, L, -t), "clamp"),
            ]:
                model.addPhysicalGroup(1, entities(*box, 1), tag, name)
            model.addPhysicalGroup(1, entities(0, -t, 0, 0, 1) + entities(L, -t, L, 0, 1),
                                   Marker.SIDE, "side")
            generate_uniform(model, 2, h)
        return to_dolfinx(model, comm, gdim=2)
