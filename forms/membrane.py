"""A zero-thickness membrane under tension on a boundary of the mesh (Luo & Pedley 1995).

The membrane is the deformed curve x = X + u(X) of a reference boundary segment with unit
tangent T0. With tau the deformed unit tangent, T the tension and f the load per reference
length, equilibrium is d(T tau)/dS + f = 0, i.e. in components
    normal and vertical:  int T tau . dphi/dS - f . phi dS = 0,
    along the membrane:   dT/dS = -f . tau       (tau . dtau/dS = 0),
so the tension follows the shear load, and only its value at one end is prescribed.
"""

from __future__ import annotations

import ufl

from forms.kinematics import deformation_gradient, nanson_normal


def tangent(N):
    """The reference unit tangent of a 2D boundary with unit normal N (N rotated by -90°)."""
    return ufl.as_vector([N[1], -N[0]])


def deformed_tangent(u, T0):
    """(tau, stretch): the unit tangent of the deformed curve and |dx/dS|."""
    a = deformation_gradient(u) * T0
    stretch = ufl.sqrt(ufl.dot(a, a))
    return a / stretch, stretch


def load_from_fluid(sigma, pe, u, N):
    """Force per reference length on the membrane from the fluid below (Cauchy stress sigma,
    N the fluid's outward normal) and the external pressure pe above: -(sigma + pe I) n da."""
    return -(sigma + pe * ufl.Identity(len(u))) * nanson_normal(u, N)


def equilibrium(u, T, phi, chi, f, N, ds):
    """Residual of the membrane's two balances (tested with phi for its position, chi for
    its tension), integrated over its reference length."""
    T0 = tangent(N)
    tau, _ = deformed_tangent(u, T0)
    position = (T * ufl.dot(tau, ufl.grad(phi) * T0) - ufl.dot(f, phi)) * ds
    tension = (ufl.dot(ufl.grad(T), T0) + ufl.dot(f, tau)) * chi * ds
    return position + tension
