"""The cross-section of a shallow channel's PDMS wall (2D, coordinates (y, z)): what the
reduced model's elastic strip is solved on.

walls = "roof": the roof [y0, W/2] x [H, H + t], clamped on y = W/2 (and y = -W/2).
walls = "block": the roof [y0, W/2 + side] x [H, H + t] and the side wall
[W/2, W/2 + side] x [0, H] as one body, bonded to the glass on z = 0.
y0 = 0 (the half, y = 0 tagged SYMMETRY) or -(W/2 [+ side]). Cells of size h at the channel,
growing to h_far at the block's far corners.
"""

from __future__ import annotations

import gmsh
from mpi4py import MPI

from geometry.channel2d import Marker
from geometry.meshing import MeshResult, gmsh_session, to_dolfinx


def build_cross_section(H: float, W: float, t: float, side: float, block: bool, h: float,
                        h_far: float, half: bool = True,
                        comm: MPI.Comm = MPI.COMM_SELF) -> MeshResult:
    yw = W / 2
    yo = yw + side if block else yw
    y0 = 0.0 if half else -yo
    eps = 1e-3 * min(H, W, t)
    with gmsh_session(comm) as model:
        if comm.rank == 0:
            occ = model.occ
            parts = [occ.addRectangle(y0, H, 0.0, yo - y0, t)]
            if block:
                parts.append(occ.addRectangle(yw, 0.0, 0.0, side, H))
                if not half:
                    parts.append(occ.addRectangle(-yo, 0.0, 0.0, side, H))
                occ.fragment([(2, parts[0])], [(2, p) for p in parts[1:]])
            occ.synchronize()

            def inside(ya, za, yb, zb, dim=1):
                return [e[1] for e in model.getEntitiesInBoundingBox(
                    ya - eps, za - eps, -eps, yb + eps, zb + eps, eps, dim=dim)]

            wetted = inside(-yw if not half else 0.0, H, yw, H)
            if block:
                wetted += inside(yw, 0.0, yw, H)
                clamp = inside(yw, 0.0, yo, 0.0)
                if not half:
                    wetted += inside(-yw, 0.0, -yw, H)
                    clamp += inside(-yo, 0.0, -yw, 0.0)
            else:
                clamp = inside(yw, H, yw, H + t) + ([] if half else inside(-yw, H, -yw, H + t))
            model.addPhysicalGroup(2, [s[1] for s in model.getEntities(2)], Marker.SOLID,
                                   "solid")
            model.addPhysicalGroup(1, wetted, Marker.INTERFACE, "interface")
            model.addPhysicalGroup(1, clamp, Marker.CLAMP, "clamp")
            if half:
                model.addPhysicalGroup(1, inside(0.0, 0.0, 0.0, H + t), Marker.SYMMETRY,
                                       "symmetry")
            # Small cells along the wetted faces, growing away from them.
            dist = model.mesh.field.add("Distance")
            model.mesh.field.setNumbers(dist, "CurvesList", wetted)
            model.mesh.field.setNumber(dist, "Sampling", 200)
            grow = model.mesh.field.add("Threshold")
            model.mesh.field.setNumber(grow, "InField", dist)
            model.mesh.field.setNumber(grow, "SizeMin", h)
            model.mesh.field.setNumber(grow, "SizeMax", h_far)
            model.mesh.field.setNumber(grow, "DistMin", t)
            model.mesh.field.setNumber(grow, "DistMax", t + 4 * (h_far - h))
            model.mesh.field.setAsBackgroundMesh(grow)
            for key in ("Mesh.MeshSizeExtendFromBoundary", "Mesh.MeshSizeFromPoints",
                        "Mesh.MeshSizeFromCurvature"):
                gmsh.option.setNumber(key, 0)
            model.mesh.generate(2)
            for key in ("Mesh.MeshSizeExtendFromBoundary", "Mesh.MeshSizeFromPoints"):
                gmsh.option.setNumber(key, 1)
        return to_dolfinx(model, comm, gdim=2)
