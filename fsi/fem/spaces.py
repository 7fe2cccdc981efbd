"""Function spaces and measures of the discretisations (Taylor-Hood P2/P1 throughout)."""

from __future__ import annotations

import basix.ufl
import ufl
from dolfinx import fem

from geometry import MeshResult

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
