"""A geometrically exact (Reissner) plane beam on a boundary of the mesh: bending and
extension, no pre-tension (the extensible beam wall of Luo & Pedley 2007).

The beam's line is the deformed curve x = X + u(X) of a reference boundary segment with unit
tangent T0 and normal N0; theta is the rotation of its cross-sections. In the rotated frame
the strains are the stretch eps = cos(theta) x'.T0 + sin(theta) x'.N0 - 1, the shear
gamma = -sin(theta) x'.T0 + cos(theta) x'.N0 and the curvature kappa = dtheta/dS, with
x' = dx/dS = F T0; the energy is EA/2 eps^2 + GA/2 gamma^2 + EI/2 kappa^2 per reference length.
"""

from __future__ import annotations

import ufl

from forms.kinematics import deformation_gradient


def strains(u, theta, T0):
    """(eps, gamma, kappa) of the beam along the boundary with reference tangent T0."""
    N0 = ufl.as_vector([-T0[1], T0[0]])
    a = deformation_gradient(u) * T0
    at, an = ufl.dot(a, T0), ufl.dot(a, N0)
    c, s = ufl.cos(theta), ufl.sin(theta)
    return c * at + s * an - 1, -s * at + c * an, ufl.dot(ufl.grad(theta), T0)


def energy(u, theta, T0, EA, GA, EI, ds, ds_shear):
    """The beam's strain energy; the shear part on its own (reduced) quadrature, ds_shear,
    against shear locking of thin beams."""
    eps, gamma, kappa = strains(u, theta, T0)
    return (EA / 2 * eps**2 + EI / 2 * kappa**2) * ds + GA / 2 * gamma**2 * ds_shear
