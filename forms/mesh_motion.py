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


def spine(u, phi, k, dx, along=1e-2):
    """int k (Grad u K) : Grad phi dX, K = e e + along (I - e e), e the last axis (across the
    channel).

    A Laplace law that hardly couples neighbouring columns across the channel: each column
    moves as a spine, its displacement nearly linear between the floor and the wall above it,
    so a column the wall presses to the floor is squeezed evenly (every cell to the gap's
    fraction of H) where an isotropic law folds its top cells over each other. With the floor
    held it still shears the squeezed columns (the wall's underside slides along the floor
    while the floor's nodes stay), so it is meant with the floor's nodes free to slide
    (fsi.devices.base.channel_conditions); then `along` between 1e-4 and 1e-2 makes no
    difference to how far a valve goes (docs/valve.md), and 1 (isotropic) fails early.
    """
    d = len(u)
    e = ufl.unit_vector(d - 1, d)
    K = ufl.outer(e, e) + along * (ufl.Identity(d) - ufl.outer(e, e))
    return k * ufl.inner(ufl.grad(u) * K, ufl.grad(phi)) * dx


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
