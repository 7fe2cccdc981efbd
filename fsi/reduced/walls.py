"""A cross-section's linear response to the channel's pressure: the gap change per unit
pressure across the width (and the side walls' spreading), from the clamped Kirchhoff plate
in closed form, or from a plane-strain elastic strip of the wall's real cross-section solved
once (thick roofs, and side walls that deform with the roof)."""

from __future__ import annotations

import functools

import numpy as np

from fsi.reduced.lubrication import Section
from fsi.theory.rigid_channel import mortensen_factor
from fsi.theory.shallow_channel import bending_stiffness

# Gauss points across the width: the plate's bulge is a quartic in y, so its cube (degree 12)
# is integrated exactly by 7; the strip's P2 trace takes GAUSS_PER_EDGE on each edge.
PLATE_POINTS = 8
GAUSS_PER_EDGE = 4


def plate_section(E: float, nu: float, t: float, W: float, H: float,
                  drag: bool = False) -> Section:
    """Kirchhoff plate clamped at y = +-W/2: c(y) = W^4/(24 B) (1/4 - (y/W)^2)^2."""
    s, w = np.polynomial.legendre.leggauss(PLATE_POINTS)
    y, weights = s * W / 2, w * W / 2
    centre = W**4 / (384.0 * bending_stiffness(E, nu, t))
    c = centre * 16.0 * (0.25 - (y / W) ** 2) ** 2
    return Section(W, H, weights, c, drag=mortensen_factor(W / H) if drag else 1.0,
                   peak=centre)


@functools.lru_cache(maxsize=8)  # a sweep of another key solves it once
def strip_section(E: float, nu: float, t: float, W: float, H: float, side: float,
                  block: bool, drag: bool = False, cells_through: int = 4) -> Section:
    """The wall's cross-section (geometry.cross_section) in plane strain under unit pressure
    on its wetted faces: u-p mixed P2/P1, so nu = 0.5 is exact. Solved on every rank alone
    (it is small), so every rank has the same answer."""
    import ufl
    from dolfinx import fem
    from dolfinx.fem.petsc import LinearProblem
    from mpi4py import MPI

    from fsi.fem.spaces import mixed_space, p1, p2_vector
    from geometry import Marker
    from geometry.cross_section import build_cross_section

    # Meshed in units of H (gmsh's tolerances are absolute): displacements come out in
    # units of H per Pa.
    unit = H
    H, W, t, side = H / unit, W / unit, t / unit, side / unit
    h = t / cells_through
    result = build_cross_section(H, W, t, side, block, h, max(h, min(W, side) / 8) if block
                                 else h, half=True, comm=MPI.COMM_SELF)
    msh = result.mesh
    Wsp = mixed_space(msh, [p2_vector(msh), p1(msh)])
    (u, p), (v, q) = ufl.TrialFunctions(Wsp), ufl.TestFunctions(Wsp)
    G = E / (2 * (1 + nu))
    inv_lambda = (1 - 2 * nu) / (2 * G * nu)  # 1/lambda: 0 when incompressible
    eps = ufl.sym
    ds = ufl.Measure("ds", domain=msh, subdomain_data=result.facet_tags)
    a = (2 * G * ufl.inner(eps(ufl.grad(u)), eps(ufl.grad(v))) - p * ufl.div(v)
         - q * ufl.div(u)) * ufl.dx
    if inv_lambda:
        a -= inv_lambda * p * q * ufl.dx
    n = ufl.FacetNormal(msh)
    L = -ufl.dot(n, v) * ds(Marker.INTERFACE)  # unit pressure pushing into the wall
    fdim = msh.topology.dim - 1
    V0, _ = Wsp.sub(0).collapse()
    zero = fem.Function(V0)
    clamp = result.facet_tags.find(Marker.CLAMP)
    bcs = [fem.dirichletbc(zero, fem.locate_dofs_topological((Wsp.sub(0), V0), fdim, clamp),
                           Wsp.sub(0))]
    V1, _ = Wsp.sub(0).sub(0).collapse()
    sym = result.facet_tags.find(Marker.SYMMETRY)
    bcs.append(fem.dirichletbc(fem.Function(V1), fem.locate_dofs_topological(
        (Wsp.sub(0).sub(0), V1), fdim, sym), Wsp.sub(0).sub(0)))
    uh = LinearProblem(a, L, bcs=bcs, petsc_options={
        "ksp_type": "preonly", "pc_type": "lu", "pc_factor_mat_solver_type": "mumps"}).solve()
    disp = uh.sub(0).collapse()
    y, c = _trace(disp, result, component=1, along=0, at=H)
    weights, bulge = _gauss(y, c)
    # Both halves: the trace is over y >= 0.
    weights, bulge = np.concatenate([weights, weights]), np.concatenate([bulge, bulge])
    widening = 0.0
    if block:
        z, uy = _trace(disp, result, component=0, along=1, at=W / 2)
        zw, spread = _gauss(z, uy)
        widening = float((zw * spread).sum() / H)  # the side face's mean outward move
    return Section(W * unit, H * unit, weights * unit, bulge * unit, widening=widening * unit,
                   drag=mortensen_factor(W / H) if drag else 1.0, peak=float(c.max()) * unit)


def _trace(disp, result, component: int, along: int, at: float):
    """The P2 nodes of the wetted face where coordinate 1 - along is `at`: their coordinate
    `along` (sorted) and displacement `component`."""
    from dolfinx import fem

    from geometry import Marker

    V, parent = disp.function_space.sub(component).collapse()
    fdim = V.mesh.topology.dim - 1
    dofs = fem.locate_dofs_topological(V, fdim, result.facet_tags.find(Marker.INTERFACE))
    X = V.tabulate_dof_coordinates()[dofs]
    keep = np.abs(X[:, 1 - along] - at) <= 1e-9 * max(abs(at), 1.0)
    s = X[keep, along]
    values = disp.x.array[np.asarray(parent)[dofs[keep]]]
    order = np.argsort(s)
    return s[order], values[order]


def _gauss(s: np.ndarray, values: np.ndarray):
    """Gauss points' weights and values of the P2 trace through sorted nodes (vertex, mid,
    vertex, ...): each triple is one quadratic edge."""
    g, gw = np.polynomial.legendre.leggauss(GAUSS_PER_EDGE)
    weights, out = [], []
    for k in range(0, len(s) - 2, 2):
        a, m, b = s[k : k + 3]
        x = (a + b) / 2 + g * (b - a) / 2
        la = (x - m) * (x - b) / ((a - m) * (a - b))
        lm = (x - a) * (x - b) / ((m - a) * (m - b))
        lb = (x - a) * (x - m) / ((b - a) * (b - m))
        out.append(la * values[k] + lm * values[k + 1] + lb * values[k + 2])
        weights.append(gw * (b - a) / 2)
    return np.concatenate(weights), np.concatenate(out)
