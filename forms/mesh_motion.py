"""Pseudo-solid extensions of the interface displacement into the fluid mesh.

All are homogeneous in u, so a constant factor on them leaves the fluid mesh unchanged; the
coupling uses that to make them negligible on rows they share with the solid's kinematics.
"""

from __future__ import annotations

import ufl


def jacobian_stiffening(mesh, reference_volume, chi):
    """(V_ref / V_cell)^chi: small cells (near the membrane) are stiffer and distort less."""
    return (reference_volume / cell_volume(mesh)) ** chi


def cell_volume(mesh):
    """The cell's volume; on quadrilaterals and hexahedra, which the form compiler gives no
    cell volume (they are not affine), the local volume |det J| of the map from the unit
    reference cell instead, pointwise: the same on a parallelepiped."""
    if ufl.domain.as_domain(mesh).ufl_cell().is_simplex():
        return ufl.CellVolume(mesh)
    return abs(ufl.JacobianDeterminant(mesh))


def laplace(u, phi, k, dx):
    """int k Grad u : Grad phi dX."""
    return k * ufl.inner(ufl.grad(u), ufl.grad(phi)) * dx


def linear_elastic(u, phi, k, nu, dx):
    """int k sigma(u) : Grad phi dX, sigma = 2 eps + 2 nu/(1 - 2 nu) tr(eps) I (unit shear modulus)."""
    eps = ufl.sym(ufl.grad(u))
    lam = 2 * nu / (1 - 2 * nu)
    sigma = 2 * eps + lam * ufl.tr(eps) * ufl.Identity(len(u))
    return k * ufl.inner(sigma, ufl.grad(phi)) * dx


def hyperelastic(u, phi, k, nu, dx):
    """int k P(u) : Grad phi dX with P from W = 1/2 (I1 - d - 2 ln J) + lam/2 (ln J)^2.

    A compressible neo-Hookean pseudo-solid (unit shear modulus): its energy grows without
    bound as J -> 0, so cells squeezed under a collapsing membrane resist inversion, where a
    linear law lets them fold.
    """
    d = len(u)
    F = ufl.variable(ufl.Identity(d) + ufl.grad(u))
    J = ufl.det(F)
    lam = 2 * nu / (1 - 2 * nu)
    W = (ufl.tr(F.T * F) - d - 2 * ufl.ln(J)) / 2 + lam / 2 * ufl.ln(J) ** 2
    return k * ufl.inner(ufl.diff(W, F), ufl.grad(phi)) * dx
