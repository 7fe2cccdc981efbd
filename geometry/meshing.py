"""gmsh session handling and the hand-over of a gmsh model to dolfinx (built on rank 0)."""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from typing import Iterator

import gmsh
from dolfinx import mesh as dmesh
from dolfinx.io import gmshio
from mpi4py import MPI


@dataclass(frozen=True)
class MeshResult:
    """A distributed dolfinx mesh with its gmsh physical groups as cell and facet tags."""

    mesh: dmesh.Mesh
    cell_tags: dmesh.MeshTags
    facet_tags: dmesh.MeshTags


@contextlib.contextmanager
def gmsh_session(comm: MPI.Comm) -> Iterator[gmsh.model]:
    """Initialise gmsh quietly (unless already running) and clear the model afterwards."""
    owns = not gmsh.isInitialized()
    if owns:
        gmsh.initialize(interruptible=False)
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.option.setNumber("General.NumThreads", 1)
    gmsh.model.add("fsi")
    try:
        yield gmsh.model
    finally:
        gmsh.model.remove()
        if owns:
            gmsh.finalize()


def generate_uniform(model: gmsh.model, dim: int, h: float) -> None:
    """Mesh the model with cells of size h everywhere (gmsh options outlive the model, so
    the bounds are put back afterwards)."""
    gmsh.option.setNumber("Mesh.MeshSizeMin", h)
    gmsh.option.setNumber("Mesh.MeshSizeMax", h)
    model.mesh.generate(dim)
    gmsh.option.setNumber("Mesh.MeshSizeMin", 0.0)
    gmsh.option.setNumber("Mesh.MeshSizeMax", 1e22)


_export: list = []  # where `exporting` asked the next meshes to be written (rank 0)


@contextlib.contextmanager
def exporting(path) -> Iterator[None]:
    """Inside this context, every mesh handed to dolfinx is also written to `path` (gmsh's
    format by its suffix, e.g. .msh), physical groups and their names included."""
    _export.append(str(path))
    try:
        yield
    finally:
        _export.pop()


def to_dolfinx(model: gmsh.model, comm: MPI.Comm, gdim: int) -> MeshResult:
    """Distribute the rank-0 gmsh mesh; cells are partitioned with a shared ghost layer."""
    if _export and comm.rank == 0:
        gmsh.write(_export[-1])
    partitioner = dmesh.create_cell_partitioner(dmesh.GhostMode.shared_facet)
    msh, cell_tags, facet_tags = gmshio.model_to_mesh(
        model, comm, 0, gdim=gdim, partitioner=partitioner
    )
    tdim = msh.topology.dim
    msh.topology.create_connectivity(tdim, tdim)
    msh.topology.create_connectivity(tdim - 1, tdim)
    return MeshResult(msh, cell_tags, facet_tags)
