"""Boundary loads on the deformed configuration."""

from __future__ import annotations

import ufl

from forms.kinematics import nanson_normal


def follower_pressure(u, psi, pe, N, ds):
    """Pressure pe on the deformed surface: traction -pe n da = -pe J F^-T N dA.

    Residual contribution: -int t . psi = int pe J F^-T N . psi dA.
    """
    return pe * ufl.dot(nanson_normal(u, N), psi) * ds


def body_force(b, psi, dx):
    """A force b per unit reference volume (rho_0 g): residual -int b . psi dX."""
    return -ufl.dot(b, psi) * dx
