"""Fully developed inflow profiles: plane Poiseuille flow in 2D, rigid-duct flow in 3D, with
the discrete flux exactly the one asked for."""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from fsi.fem.conditions import boundary_condition, facet_extent
from fsi.theory.rigid_channel import duct_profile
from geometry import Marker, MeshResult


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


def inlet_conditions(Wv, result: MeshResult, coefficients, mirror: bool = False) -> list:
    """The inflow: fully developed at the inlet velocity, or, with a pressure-controlled inlet
    (its pressure a natural condition of the fluid's rows), parallel to the axis."""
    if coefficients.pressure_inlet:
        dim = result.mesh.geometry.dim
        return [boundary_condition(Wv.sub(k), result, [Marker.INLET]) for k in range(1, dim)]
    return [boundary_condition(Wv, result, [Marker.INLET],
                               inlet_profile(Wv, coefficients, result, mirror=mirror))]


def _discrete_mean(g: fem.Function, shape, result: MeshResult) -> float:
    """The mean over the INLET facets of `shape` interpolated into g's space. The profile is
    divided by it, so the discrete inflow is exactly U times the inlet's area: the duct's
    series is not a polynomial, and its interpolant alone carries 4 % too little flux on a
    coarse mesh (exactly 1 for plane Poiseuille flow, which P2 holds exactly)."""
    dim = g.function_space.mesh.geometry.dim
    g.interpolate(lambda x: np.vstack([shape(x)] + [0.0 * x[0]] * (dim - 1)))
    return _inlet_integral(g[0], result) / inlet_area(result)


def _inlet_integral(f, result: MeshResult) -> float:
    ds = ufl.Measure("ds", domain=result.mesh, subdomain_data=result.facet_tags)
    return result.mesh.comm.allreduce(fem.assemble_scalar(fem.form(f * ds(Marker.INLET))),
                                      op=MPI.SUM)


def inlet_area(result: MeshResult) -> float:
    """The INLET facets' area (length in 2D), in the mesh's units: what the discrete inflow
    carries per unit mean velocity."""
    return _inlet_integral(fem.Constant(result.mesh, 1.0), result)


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
