"""Function spaces, measures and Dirichlet conditions shared by the discretisations."""

from __future__ import annotations

import basix.ufl
import numpy as np
import ufl
from dolfinx import fem, la
from dolfinx.mesh import entities_to_geometry
from mpi4py import MPI

from fsi.rigid_channel import duct_profile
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


def poiseuille(y):
    """Plane Poiseuille flow of unit mean on y in [0, 1]."""
    return 6.0 * y * (1.0 - y)


def inlet_profile(W_sub, coefficients, result: MeshResult | None = None, shape=None,
                  mirror: bool = False):
    """The fully developed velocity v_x = U shape(x), U = `coefficients.inflow` (the mean
    inlet velocity of a channel, the lid speed of a Couette cell; shape = 1 on the lid).
    Without a shape: plane Poiseuille flow across the y-extent of `result`'s INLET facets,
    in 3D rigid duct flow across their y- and z-extents (mirror: the facets are the half
    y >= 0 of a duct symmetric about y = 0). Re-interpolated whenever a coefficient changes."""
    V, _ = W_sub.collapse()
    g = fem.Function(V)
    dim = V.mesh.geometry.dim
    scale = 1.0
    if shape is None:
        shape = _fully_developed(result, dim, mirror)
        scale = 1.0 / _discrete_mean(g, shape, result)

    def update():
        U = coefficients.inflow_value() * scale
        g.interpolate(lambda x: np.vstack([U * shape(x)] + [0.0 * x[0]] * (dim - 1)))

    update()
    coefficients.on_change(update)
    return g


def _discrete_mean(g: fem.Function, shape, result: MeshResult) -> float:
    """The mean over the INLET facets of `shape` interpolated into g's space. The profile is
    divided by it, so the discrete inflow is exactly U times the inlet's area: the duct's
    series is not a polynomial, and its interpolant alone carries 4 % too little flux on a
    coarse mesh (exactly 1 for plane Poiseuille flow, which P2 holds exactly)."""
    dim = g.function_space.mesh.geometry.dim
    g.interpolate(lambda x: np.vstack([shape(x)] + [0.0 * x[0]] * (dim - 1)))
    ds = ufl.Measure("ds", domain=result.mesh, subdomain_data=result.facet_tags)
    comm = result.mesh.comm
    flux, area = (comm.allreduce(fem.assemble_scalar(fem.form(f * ds(Marker.INLET))),
                                 op=MPI.SUM) for f in (g[0], fem.Constant(result.mesh, 1.0)))
    return flux / area


def _fully_developed(result: MeshResult, dim: int, mirror: bool):
    """Unit-mean inflow across the INLET facets: plane Poiseuille (2D) or duct flow (3D)."""
    y0, y1 = facet_extent(result, Marker.INLET, axis=1)
    if not y1 > y0:
        raise ValueError("the inlet facets span no height: no inflow profile across them")
    if dim == 2:
        return lambda x: poiseuille((x[1] - y0) / (y1 - y0))
    z0, z1 = facet_extent(result, Marker.INLET, axis=2)
    height = z1 - z0
    centre, width = (0.0, 2 * y1) if mirror else ((y0 + y1) / 2, y1 - y0)
    return lambda x: duct_profile((x[1] - centre) / height, (x[2] - z0) / height,
                                  width / height)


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
