"""Function spaces, measures and Dirichlet conditions shared by the discretisations."""

from __future__ import annotations

import basix.ufl
import numpy as np
import ufl
from dolfinx import fem, la

from geometry import Marker, MeshResult

VECTOR_DEGREE = 2  # Taylor-Hood P2/P1 for both (v, p) and (u, pi)


def p2_vector(mesh):
    return basix.ufl.element("Lagrange", mesh.basix_cell(), VECTOR_DEGREE,
                             shape=(mesh.geometry.dim,))


def p1(mesh):
    return basix.ufl.element("Lagrange", mesh.basix_cell(), VECTOR_DEGREE - 1)


def mixed_space(mesh, elements):
    return fem.functionspace(mesh, basix.ufl.mixed_element(elements))


def measures(result: MeshResult, quadrature_degree: int):
    md = {"quadrature_degree": quadrature_degree}
    dx = ufl.Measure("dx", domain=result.mesh, subdomain_data=result.cell_tags, metadata=md)
    ds = ufl.Measure("ds", domain=result.mesh, subdomain_data=result.facet_tags, metadata=md)
    return dx, ds


def facets(result: MeshResult, *markers: Marker) -> np.ndarray:
    found = [result.facet_tags.find(m) for m in markers]
    return np.unique(np.concatenate(found)).astype(np.int32)


def boundary_condition(W_sub, result: MeshResult, markers, value=None):
    """u = value (a Function on the collapsed subspace, zero if None) on the marked facets."""
    V, _ = W_sub.collapse()
    g = fem.Function(V) if value is None else value
    fdim = result.mesh.topology.dim - 1
    dofs = fem.locate_dofs_topological((W_sub, V), fdim, facets(result, *markers))
    return fem.dirichletbc(g, dofs, W_sub)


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


def poiseuille(y):
    """Plane Poiseuille flow of unit mean on y in [0, 1]."""
    return 6.0 * y * (1.0 - y)


def inlet_profile(W_sub, coefficients, shape=poiseuille):
    """The fully developed velocity v_x = U shape(y), U = `coefficients.inflow` (the mean
    inlet velocity of a channel, the lid speed of a Couette cell; shape(1) = 1 for the lid).
    Re-interpolated whenever a coefficient changes."""
    V, _ = W_sub.collapse()
    g = fem.Function(V)

    def update():
        U = coefficients.inflow_value()
        g.interpolate(lambda x: np.vstack([U * shape(x[1]), 0.0 * x[0]]))

    update()
    coefficients.on_change(update)
    return g
