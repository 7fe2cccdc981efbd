"""Your own device: a gmsh .geo or .msh file whose physical groups are named by role.

Cell roles (the model's dimension): fluid, solid. Facet roles (one below): inlet, outlet,
wall (rigid, no slip), obstacle (rigid, no slip; its drag and lift are reported), interface
(where fluid meets solid), clamp (solid held fixed), top (the solid's surface loaded by the
external pressure). The built-in builders name their groups the same way, so a mesh they
write (`fsi mesh`) reads back unchanged.
"""

from __future__ import annotations

from pathlib import Path

import gmsh
from mpi4py import MPI

from geometry.channel2d import Marker
from geometry.meshing import MeshResult, gmsh_session, to_dolfinx

CELL_ROLES = {"fluid": Marker.FLUID, "solid": Marker.SOLID}
FACET_ROLES = {"inlet": Marker.INLET, "outlet": Marker.OUTLET, "wall": Marker.WALL,
               "obstacle": Marker.OBSTACLE, "interface": Marker.INTERFACE,
               "clamp": Marker.CLAMP, "top": Marker.TOP}


class MeshFileError(ValueError):
    """The file cannot be read, or its physical groups do not map to roles."""


def read_mesh_file(path: Path, comm: MPI.Comm = MPI.COMM_WORLD) -> MeshResult:
    """Load (and for a .geo, mesh) the file on rank 0, re-tag its groups by role, and
    distribute it. Errors are raised on every rank with the same message."""
    with gmsh_session(comm) as model:
        problem, dim = None, 0
        if comm.rank == 0:
            try:
                gmsh.open(str(path))
                dim = model.getDimension()
                _retag(model, dim)
                if len(model.mesh.getNodes()[0]) == 0:
                    model.mesh.generate(dim)
            except MeshFileError as err:
                problem = str(err)
            except Exception as err:  # gmsh reports parse and meshing failures as Exception
                problem = f"gmsh cannot read it: {err}"
        problem, dim = comm.bcast((problem, dim), root=0)
        if problem:
            raise MeshFileError(problem)
        return to_dolfinx(model, comm, gdim=dim)


def _retag(model, dim: int) -> None:
    """Replace the file's physical groups by ours (same entities, our tags), checking that
    every group is a role of the right dimension, named once, and that no two overlap."""
    if dim not in (2, 3):
        raise MeshFileError(f"the model is {dim}-dimensional; 2D and 3D models are supported")
    groups = {}
    for gdim, tag in model.getPhysicalGroups():
        name = model.getPhysicalName(gdim, tag) or f"(unnamed, tag {tag})"
        roles = CELL_ROLES if gdim == dim else FACET_ROLES if gdim == dim - 1 else None
        if roles is None or name not in roles:
            known = CELL_ROLES if gdim == dim else FACET_ROLES
            raise MeshFileError(
                f"physical group '{name}' (dimension {gdim}) is not a role; "
                f"{'cell' if gdim == dim else 'facet'} roles are {', '.join(known)}"
                if gdim in (dim, dim - 1) else
                f"physical group '{name}' has dimension {gdim}; only dimensions {dim} (cells) "
                f"and {dim - 1} (facets) carry roles")
        if name in groups:
            raise MeshFileError(f"physical group '{name}' is defined twice")
        groups[name] = (gdim, list(model.getEntitiesForPhysicalGroup(gdim, tag)))
    for names in (CELL_ROLES, FACET_ROLES):
        present = [n for n in names if n in groups]
        for i, a in enumerate(present):
            for b in present[i + 1:]:
                shared = set(groups[a][1]) & set(groups[b][1])
                if shared:
                    raise MeshFileError(f"physical groups '{a}' and '{b}' overlap "
                                        f"({len(shared)} shared entities)")
    if not any(n in groups for n in CELL_ROLES):
        raise MeshFileError("no 'fluid' or 'solid' physical group: nothing to mesh")
    model.removePhysicalGroups()
    for name, (gdim, entities) in groups.items():
        marker = (CELL_ROLES | FACET_ROLES)[name]
        model.addPhysicalGroup(gdim, entities, int(marker), name)


def roles_present(result: MeshResult) -> set[str]:
    """The role names with at least one cell or facet anywhere in the distributed mesh."""
    comm = result.mesh.comm
    found = set()
    for roles, tags in ((CELL_ROLES, result.cell_tags), (FACET_ROLES, result.facet_tags)):
        for name, marker in roles.items():
            if comm.allreduce(len(tags.find(marker)), op=MPI.SUM):
                found.add(name)
    return found
