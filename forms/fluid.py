"""Incompressible Navier-Stokes in ALE form on the reference (mesh) configuration.

Unknowns: velocity v, pressure p; test functions psi (momentum) and q (continuity); u is the
mesh displacement. With F = I + Grad u and J = det F the spatial integrals are pulled back,
dx_spatial = J dX, grad_x = Grad F^-1. Sign convention: residual forms, R(v, p) = 0.
"""

from __future__ import annotations

import ufl

from forms.kinematics import deformation_gradient, spatial_grad


def cauchy_stress(v, p, u, eta):
    """sigma = -p I + eta (grad_x v + grad_x v^T)."""
    L = spatial_grad(v, u)
    return -p * ufl.Identity(len(v)) + eta * (L + L.T)


def viscous_momentum(v, p, psi, u, eta, dx):
    """int J sigma F^-T : Grad psi dX  (the weak divergence of sigma, integrated by parts)."""
    F = deformation_gradient(u)
    J = ufl.det(F)
    return ufl.inner(J * cauchy_stress(v, p, u, eta) * ufl.inv(F).T, ufl.grad(psi)) * dx


def convection(v, psi, u, rho, dx, w=None):
    """int rho J (grad_x v)(v - w) . psi dX, w the mesh velocity (None: a mesh at rest, as in
    a steady state)."""
    J = ufl.det(deformation_gradient(u))
    relative = v if w is None else v - w
    return rho * J * ufl.dot(spatial_grad(v, u) * relative, psi) * dx


def acceleration(v_rate, psi, u, rho, dx):
    """int rho J (dv/dt at fixed X) . psi dX: the ALE time derivative, taken at a point of the
    moving mesh; with the mesh velocity's part of convection() it is the material one."""
    J = ufl.det(deformation_gradient(u))
    return rho * J * ufl.dot(v_rate, psi) * dx


def continuity(v, q, u, dx):
    """int q J div_x v dX."""
    J = ufl.det(deformation_gradient(u))
    return q * J * ufl.tr(spatial_grad(v, u)) * dx


def outflow(v, psi, eta, p_out, n, ds):
    """Fully developed outflow, n.grad v - p n = -p_out n, on an undeformed boundary.

    The natural condition of the symmetric stress form is sigma n = t; a fully developed profile
    has sigma n = eta (grad v)^T n - p n, so the shear part is added back here. p_out is the
    pressure the outlet must hold (0 at the real outlet, the Poiseuille drop of the part of the
    channel not meshed when it is truncated).
    """
    traction = eta * ufl.grad(v).T * n - p_out * n
    return -ufl.inner(traction, psi) * ds


def pressure_mass(p, q, dx):
    """int p q dX: the fluid's pressure Schur complement at short wavelengths, times eta."""
    return p * q * dx


def pressure_stiffness(p, q, dx):
    """int Grad p . Grad q dX: at wavelengths long beside the channel's height the Schur
    complement is the lubrication operator, this times eta H^2 / 12 (times the duct's c(W/H))."""
    return ufl.inner(ufl.grad(p), ufl.grad(q)) * dx
