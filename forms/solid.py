"""Hyperelastic solids in the reference configuration, Lagrangian (Grad = d/dX).

Stresses come from strain energies by differentiation. The neo-Hookean law is written as
sigma = -pi I + G (B - I)/J, i.e. P = G (F - F^-T) - pi J F^-T, so that pi = 0 at rest (the
paper's pi* = pi + G); pi is the Lagrange multiplier of J = 1, or for a compressible wall the
pressure kappa (1 - J) kept as an unknown.
"""

from __future__ import annotations

from enum import Enum

import ufl

from forms.kinematics import deformation_gradient


class Pairing(Enum):
    """How the first Piola-Kirchhoff stress meets the test-function gradient.

    NOMINAL (paper's FEM-N, Eq. A3): int P : Grad psi, P_iJ dpsi_i/dX_J - the correct one.
    CARVALHO (FEM-C): int P^T : Grad psi, the transposed pairing of Carvalho & Scriven (1997);
    it is wrong for large rotations and exists for the comparison of the paper's Appendix A.
    """

    NOMINAL = "FEM-N"
    CARVALHO = "FEM-C"


def neo_hookean_deviatoric_energy(F, G):
    """W = G/2 (tr F^T F - d) - G ln J: stress-free at F = I; the J = 1 part is G/2 (I1 - d)."""
    d = F.ufl_shape[0]
    return G / 2 * (ufl.tr(F.T * F) - d) - G * ufl.ln(ufl.det(F))


def neo_hookean_isochoric_energy(F, G):
    """W = G/2 (I1_bar - 3), I1_bar = J^(-2/3) I1 of the 3D deformation (in plane strain
    F_zz = 1): ANSYS's compressible neo-Hookean without its volumetric part."""
    d = F.ufl_shape[0]
    I1 = ufl.tr(F.T * F) + (3 - d)
    return G / 2 * (ufl.det(F) ** (-2.0 / 3.0) * I1 - 3)


def neo_hookean_piola(u, pi, G, isochoric: bool = False):
    """P = dW/dF - pi J F^-T; pi is the pressure of the volume constraint (incompressible, or
    kappa (1 - J) for a compressible wall, whose W is then the isochoric energy, so that the
    law is ANSYS's G/2 (I1_bar - 3) + kappa/2 (J - 1)^2)."""
    F = ufl.variable(deformation_gradient(u))
    energy = neo_hookean_isochoric_energy if isochoric else neo_hookean_deviatoric_energy
    P_elastic = ufl.diff(energy(F, G), F)
    return P_elastic - pi * ufl.det(F) * ufl.inv(F).T


def saint_venant_kirchhoff_piola(u, mu, lam):
    """P = dW/dF, W = mu E:E + lam/2 (tr E)^2, E = (F^T F - I)/2 (Green-Lagrange; in plane
    strain E_zz = 0). Pure displacement: no pressure unknown."""
    F = ufl.variable(deformation_gradient(u))
    E = (F.T * F - ufl.Identity(len(u))) / 2
    energy = mu * ufl.inner(E, E) + lam / 2 * ufl.tr(E) ** 2
    return ufl.diff(energy, F)


def equilibrium(P, psi, dx, pairing: Pairing = Pairing.NOMINAL):
    """Weak static equilibrium Div P = 0: int P : Grad psi (or its transposed pairing)."""
    if pairing is Pairing.CARVALHO:
        return ufl.inner(P.T, ufl.grad(psi)) * dx
    return ufl.inner(P, ufl.grad(psi)) * dx


def volume_constraint(u, pi, r, dx, compliance=None):
    """int (J - 1 + pi / kappa) r dX: incompressible (J = 1) when compliance = 1/kappa is None.

    With a finite bulk modulus kappa the stored energy gains kappa/2 (J - 1)^2 and pi is its
    pressure -kappa (J - 1); kept as an unknown, it stays free of locking as nu -> 0.5.
    """
    residual = ufl.det(deformation_gradient(u)) - 1
    if compliance is not None:
        residual = residual + compliance * pi
    return residual * r * dx


def steady_kinematics(v, phi, dx):
    """int v . phi dX: the solid is at rest in a steady state, v = 0."""
    return ufl.inner(v, phi) * dx


def kinematics(v, u_rate, phi, dx):
    """int (v - du/dt) . phi dX: v is the solid's velocity."""
    return ufl.inner(v - u_rate, phi) * dx


def inertia(v_rate, psi, rho_s, dx):
    """int rho_s dv/dt . psi dX (reference density: mass is conserved by the Lagrangian
    description)."""
    return rho_s * ufl.inner(v_rate, psi) * dx


def incompressible_neo_hookean_cauchy(u, pi, G):
    """In-plane Cauchy stress sigma = -pi I + G (B - I)/J (J = 1 at the solution)."""
    F = deformation_gradient(u)
    B = F * F.T
    return -pi * ufl.Identity(len(u)) + G * (B - ufl.Identity(len(u))) / ufl.det(F)


def von_mises_plane_strain(sigma, sigma_zz):
    """sqrt(3/2 s:s) of the 3D stress whose in-plane part is sigma and out-of-plane sigma_zz."""
    trace = ufl.tr(sigma) + sigma_zz
    s = sigma - trace / 3 * ufl.Identity(2)
    szz = sigma_zz - trace / 3
    return ufl.sqrt(1.5 * (ufl.inner(s, s) + szz**2))


def von_mises(sigma):
    """sqrt(3/2 s:s), s the deviator of the full (3D) stress sigma."""
    s = ufl.dev(sigma)
    return ufl.sqrt(1.5 * ufl.inner(s, s))
