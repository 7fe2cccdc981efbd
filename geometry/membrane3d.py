"""3D membrane: a plate L x W x t with its four side faces clamped (the paper's §II.B).

[-L/2, L/2] x [-W/2, W/2] x [0, t]: pressure on the top face z = t, the bottom z = 0 free.
The in-plane triangulation (split along y = 0, so the centreline has nodes) is extruded
through the thickness in `layers` layers of tetrahedra: thin plates need few cells across
their thickness but many along it.
"""

from __future__ import annotations

from mpi4py import MPI

from geometry.channel2d import Marker
from geometry.meshing import MeshResult, generate_uniform, gmsh_session, to_dolfinx


def build_membrane_3d(L: float, W: float, t: float, h: float, layers: int,
                      comm: MPI.Comm = MPI.COMM_WORLD) -> MeshResult:
    eps = 1e-3 * min(L, W, t)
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

            def entities(box, dim):
                xa, ya, za, xb, yb, zb = box
                return [e[1] for e in model.getEntitiesInBoundingBox(
                    xa - eps, ya - eps, za - eps, xb + eps, yb + eps, zb + eps, dim=dim)]

            model.addPhysicalGroup(3, [v[1] for v in model.getEntities(3)], Marker.SOLID,
                                   "solid")
            top = entities((-L / 2, -W / 2, t, L / 2, W / 2, t), 2)
            bottom = entities((-L / 2, -W / 2, 0, L / 2, W / 2, 0), 2)
            # The four outer faces (not the interior face y = 0 that the split leaves).
            sides = (entities((-L / 2, -W / 2, 0, -L / 2, W / 2, t), 2)
                     + entities((L / 2, -W / 2, 0, L / 2, W / 2, t), 2)
                     + entities((-L / 2, -W / 2, 0, L / 2, -W / 2, t), 2)
                     + entities((-L / 2, W / 2, 0, L / 2, W / 2, t), 2))
            model.addPhysicalGroup(2, top, Marker.TOP, "top")
            model.addPhysicalGroup(2, bottom, Marker.INTERFACE, "interface")  # free underside
            model.addPhysicalGroup(2, sides, Marker.CLAMP, "clamp")
            generate_uniform(model, 3, h)
        return to_dolfinx(model, comm, gdim=3)
