"""The wall's constitutive law as the scene asks for it, shared by the coupled and the
solid-only discretisations."""

from __future__ import annotations

import ufl

from forms import loads, solid
from fsi.scene.physics import wall_has_pressure


def has_pressure(scene) -> bool:
    """Whether the scene's wall has a pressure unknown pi (fsi.scene.physics)."""
    return wall_has_pressure(scene.wall.model)


def wall_residual(u, pi, psi, r, c, scene, dx):
    """Static equilibrium of the wall under its weight, plus the volume constraint of a
    mixed law; pi and r are None for a pure-displacement law."""
    if has_pressure(scene):
        P = solid.neo_hookean_piola(u, pi, c.G, isochoric=c.compliance is not None)
        R = solid.equilibrium(P, psi, dx, solid.Pairing(scene.wall.formulation))
        R += solid.volume_constraint(u, pi, r, dx, c.compliance)
    else:
        P = solid.saint_venant_kirchhoff_piola(u, c.G, c.lam)
        R = solid.equilibrium(P, psi, dx, solid.Pairing(scene.wall.formulation))
    if scene.load.gravity or scene.sweep.parameter == "load.gravity":
        R += loads.body_force(c.weight(len(u)), psi, dx)
    return R


def split_state(state, test, scene, extra: int = 0):
    """(fields, tests) of a mixed state whose last part is pi when the law has one, with
    None in pi's place otherwise; `extra` parts after pi (or its place) follow it."""
    fields, tests = list(ufl.split(state)), list(ufl.split(test))
    if not has_pressure(scene):
        at = len(fields) - extra
        fields.insert(at, None)
        tests.insert(at, None)
    return fields, tests
