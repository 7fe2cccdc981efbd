"""Dirichlet conditions and boundary indicators on the tagged facets of a mesh, the same on
every rank."""

from __future__ import annotations

import numpy as np
from dolfinx import fem, la
from dolfinx.mesh import entities_to_geometry
from mpi4py import MPI

from geometry import Marker, MeshResult


def facets(result: MeshResult, *markers: Marker) -> np.ndarray:
    found = [result.facet_tags.find(m) for m in markers]
    return np.unique(np.concatenate(found)).astype(np.int32)


def boundary_condition(W_sub, result: MeshResult, markers, value=None):
    """u = value (a Function on the collapsed subspace, zero if None) on the marked facets."""
    return held_on(W_sub, result, facets(result, *markers), value)


def split_facets(result: MeshResult, marker: Marker, height) -> tuple[np.ndarray, np.ndarray]:
    """The marked facets split into those on the surface x[-1] = height(x[1]) (a channel's
    floor: height 0 where flat) and the rest."""
    msh = result.mesh
    found = facets(result, marker)
    if not len(found):  # (entities_to_geometry divides by the entity count)
        return found, found
    nodes = msh.geometry.x[entities_to_geometry(msh, msh.topology.dim - 1, found, False)]
    on = np.all(np.abs(nodes[..., msh.geometry.dim - 1] - height(nodes[..., 1])) < 1e-9, axis=1)
    return found[on], found[~on]


def held_on(W_sub, result: MeshResult, found: np.ndarray, value=None):
    """u = value (a Function on the collapsed subspace, zero if None) on the given facets."""
    V, _ = W_sub.collapse()
    g = fem.Function(V) if value is None else value
    fdim = result.mesh.topology.dim - 1
    dofs = fem.locate_dofs_topological((W_sub, V), fdim, found)
    return fem.dirichletbc(g, dofs, W_sub)


def mirror_conditions(vector_spaces, result) -> list:
    """No flux through the mirror plane y = 0 (zero y-component of each vector field); its
    tangential traction vanishes naturally, as on a plane of symmetry."""
    return [boundary_condition(V.sub(1), result, [Marker.SYMMETRY]) for V in vector_spaces]


def pin_dofs_outside(W_sub, result: MeshResult, inside: Marker, outside: Marker):
    """Fix to zero the dofs of W_sub on `outside` cells that no `inside` cell touches.

    Which dofs those are is decided on the owning rank and copied to the ghosts, so every rank
    pins the same set (a rank may see a vertex's `outside` cells and none of its `inside` ones).
    """
    V, _ = W_sub.collapse()
    tdim = result.mesh.topology.dim
    touched = fem.Function(V)
    inside_dofs = fem.locate_dofs_topological(V, tdim, result.cell_tags.find(inside))
    touched.x.array[inside_dofs] = 1.0
    touched.x.scatter_reverse(la.InsertMode.add)
    touched.x.scatter_forward()
    W_dofs, V_dofs = fem.locate_dofs_topological(
        (W_sub, V), tdim, result.cell_tags.find(outside)
    )
    free = touched.x.array[V_dofs] == 0.0
    return fem.dirichletbc(fem.Function(V), [W_dofs[free], V_dofs[free]], W_sub)


def on_facets(V, result: MeshResult, markers) -> fem.Function:
    """1 at every dof (every component) of V on the marked facets, 0 elsewhere, the same on
    every rank: marked where any rank sees such a facet, then the owner's value is copied to
    the ghosts (a rank may hold a dof without the facet that carries it)."""
    on = fem.Function(V)
    fdim = result.mesh.topology.dim - 1
    dofs = fem.locate_dofs_topological(V, fdim, facets(result, *markers))
    on.x.array.reshape(-1, V.dofmap.index_map_bs)[dofs] = 1.0
    on.x.scatter_reverse(la.InsertMode.add)
    on.x.array[:] = np.minimum(on.x.array, 1.0)
    on.x.scatter_forward()
    return on


def pin_dofs_off(W_sub, result: MeshResult, markers):
    """Fix to zero the dofs of W_sub that lie on none of the marked facets (a field that
    lives on a boundary only)."""
    V, to_W = W_sub.collapse()
    off = np.flatnonzero(on_facets(V, result, markers).x.array == 0.0).astype(np.int32)
    return fem.dirichletbc(fem.Function(V), [np.asarray(to_W, dtype=np.int32)[off], off],
                           W_sub)


def facet_extent(result: MeshResult, marker: Marker, axis: int) -> tuple[float, float]:
    """(min, max) of coordinate `axis` over the vertices of the marked facets, on every rank."""
    msh = result.mesh
    found = result.facet_tags.find(marker)
    # (entities_to_geometry divides by the entity count: a rank without such facets skips it)
    nodes = entities_to_geometry(msh, msh.topology.dim - 1, found) if len(found) else []
    x = msh.geometry.x[np.asarray(nodes, dtype=np.int64).reshape(-1), axis]
    comm = msh.comm
    lo = comm.allreduce(float(x.min()) if len(x) else np.inf, op=MPI.MIN)
    hi = comm.allreduce(float(x.max()) if len(x) else -np.inf, op=MPI.MAX)
    return lo, hi
