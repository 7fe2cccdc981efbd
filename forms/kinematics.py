"""Kinematics of the ALE map and of the solid, written once for every term.

The displacement u maps the reference (mesh) configuration X to x = X + u. In the fluid, u is
the mesh displacement of the ALE map; in the solid, it is the material displacement.
"""

from __future__ import annotations

import ufl


def deformation_gradient(u):
    """F = I + Grad u."""
    return ufl.Identity(len(u)) + ufl.grad(u)


def jacobian(u):
    """J = det F."""
    return ufl.det(deformation_gradient(u))


def spatial_grad(w, u):
    """grad_x w = Grad w F^-1: the spatial gradient of w pulled back to the reference mesh."""
    return ufl.grad(w) * ufl.inv(deformation_gradient(u))


def nanson_normal(u, N):
    """J F^-T N: the deformed area-weighted normal (n da) of a reference facet with normal N."""
    F = deformation_gradient(u)
    return ufl.det(F) * ufl.inv(F).T * N
