"""The discretised system: unknowns, residual and conditions for the physics the scene needs,
on the device's domain."""

from __future__ import annotations

from fsi.discretisation import coupled, single, thin_walls
from fsi.discretisation.coefficients import Coefficients
from fsi.discretisation.system import Discretisation
from fsi.scene.physics import Physics, Scales


def build(domain, coefficients: Coefficients, physics: Physics, scales: Scales,
          scene) -> Discretisation:
    """The discretisation for the physics the scene needs (fsi.scene.physics): fluid and
    wall coupled, one of them alone, or a wall of no thickness on the fluid's boundary."""
    if scene.wall.model in ("membrane", "beam"):
        return thin_walls.build(domain, coefficients, physics, scales, scene)
    if physics.fluid and physics.solid:
        return coupled.build(domain, coefficients, physics, scales, scene)
    if physics.solid:
        return single.build_solid(domain, coefficients, physics, scales, scene)
    return single.build_fluid(domain, coefficients, physics, scales, scene)


__all__ = ["Coefficients", "Discretisation", "build"]
