"""Pseudo-solid extensions of the interface displacement into the fluid mesh.

All are homogeneous in u, so a constant factor on them leaves the fluid mesh unchanged; the
coupling uses that to make them negligible on rows they share with the solid's kinematics.
"""

from __future__ import annotations

import ufl


def jacobian_stiffening(mesh, reference_volume, chi):
    """(V_ref / V_cell)^chi: small cells (near the membrane) are stiffer and distort less."""
    return (reference_volume / ufl.CellVolume(mesh)) ** chi


def laplace(u, phi, k, dx):
    """int k Grad u : Grad phi dX."""
    return k * ufl.inner(ufl.grad(u), ufl.grad(phi)) * dx


def linear_elastic(u, phi, k, nu, dx):
    """int k sigma(u) : Grad phi dX, sigma = 2 eps + 2 nu/(1 - 2 nu) tr(eps) I (unit shear modulus)."""
    eps = ufl.sym(ufl.grad(u))
    lam = 2 * nu / (1 - 2 * nu)
    sigma = 2 * eps + lam * ufl.tr(eps) * ufl.Identity(len(u))
    return k * ufl.inner(sigma, ufl.grad(phi)) * dx
