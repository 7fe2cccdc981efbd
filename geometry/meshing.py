"""gmsh session handling and the hand-over of a gmsh model to dolfinx (built on rank 0)."""

from __future__ import annotations

import contextlib
import math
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


def add_groups(model: gmsh.model, dim: int, cells: list[tuple], facets: list[tuple]) -> None:
    """Physical groups (tag, entities, name) of cells (of dimension dim) and of facets."""
    for tag, entities, name in cells:
        model.addPhysicalGroup(dim, entities, tag, name)
    for tag, entities, name in facets:
        model.addPhysicalGroup(dim - 1, entities, tag, name)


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


# Growth of a graded mesh's cells away from the edge they are refined toward.
GRADING_RATIO = 1.25


def graded_fractions(length: float, h: float, h_edge: float,
                     ratio: float = GRADING_RATIO) -> list[float]:
    """Node positions (cumulative fractions of `length`) of a 1D grading symmetric about the
    middle: cells of size h_edge at both ends growing by `ratio` per cell up to h, uniform
    (at most h) between, and a node at the middle (a centreline for the profile). Where less
    than h is left at the middle, the graded cells are stretched to fill it instead (an edge
    cell somewhat larger than h_edge, never a sliver in the middle)."""
    half = length / 2
    sizes, s, total = [], min(h_edge, h), 0.0
    while s < h and total + s < half:
        sizes.append(s)
        total += s
        s *= ratio
    rest = half - total
    if rest < h and sizes:  # no room for a full cell: stretch the graded ones to fill it
        sizes = [x * half / total for x in sizes]
    else:
        n_mid = max(1, math.ceil(rest / h - 1e-9))
        sizes += [rest / n_mid] * n_mid
    full = sizes + sizes[::-1]
    run, out = 0.0, []
    for size in full:
        run += size
        out.append(run / (2 * half))
    out[-1] = 1.0
    return out


def power_fractions(n: int, beta: float) -> list[float]:
    """Node positions (fractions of a side) graded toward both ends by the power map x = s^beta
    / 2 over each half, s uniform in n cells: end cells (1/n)^beta / 2 of the side, middle ones
    about beta / (2 n). Doubling n keeps every node (the meshes are nested) and shrinks the end
    cells 2^beta times, not 2: the grading steepens toward the ends as it refines, which is
    what keeps the full order where an edge is singular (Babuska's graded meshes)."""
    half = _power_zone(0.5, n, beta)
    return half + [1.0 - x for x in half[-2::-1]] + [1.0]


def _power_zone(zone: float, n: int, beta: float) -> list[float]:
    """The nodes after 0 of a zone `zone` long graded toward 0: zone (k/n)^beta, k = 1 .. n."""
    return [zone * (k / n) ** beta for k in range(1, n + 1)]


def power_edge_fractions(length: float, zone: float, n: int, beta: float,
                         middle_cells: int) -> list[float]:
    """Node positions (fractions of `length`) with power_fractions' grading over a zone `zone`
    long at each end (n cells each, the nodes of a side 2 zone long) and `middle_cells`
    uniform cells between; zone = length / 2 is power_fractions itself. Nested when n and
    middle_cells double together."""
    if middle_cells == 0 or length <= 2 * zone:
        return power_fractions(n, beta)
    end = _power_zone(zone, n, beta)
    middle = [zone + (length - 2 * zone) * k / middle_cells for k in range(1, middle_cells)]
    nodes = end + middle + [length - x for x in end[::-1]] + [length]
    return [x / length for x in nodes]


def subdivided(fractions: list[float], times: int) -> list[float]:
    """The same nodes with every cell split into 2**times equal cells: refinement that keeps
    a graded mesh's shape, so that a sequence of them is nested."""
    out, start = [], 0.0
    n = 2**times
    for end in fractions:
        out += [start + (end - start) * (k + 1) / n for k in range(n)]
        start = end
    return out
