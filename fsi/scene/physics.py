"""What a scene needs solved, and the scales the solver works in - decided here, once.

The solver works in scaled units: lengths by the device's length scale (H, or the cylinder's
diameter for Turek-Hron),
stresses by the wall's shear modulus G (by T/H for a membrane wall, by the viscous stress
eta U/H for a rigid channel), velocities by the largest inlet velocity of the
run. Scaled Jacobians are well conditioned and the Newton tolerances mean the same in every
scene.
"""

from __future__ import annotations

from dataclasses import dataclass

from fsi.scene.model import Scene

# Below this Reynolds number (rho U0 H / eta) the convective term changes the deflection by
# far less than the discretisation error; "auto" drops it.
STOKES_REYNOLDS = 1e-3


@dataclass(frozen=True)
class Physics:
    fluid: bool  # velocity and pressure are solved
    solid: bool  # the membrane deforms (displacement, solid pressure, mesh motion)
    convection: bool  # Navier-Stokes rather than Stokes
    wall: str = "neo-hookean"  # wall.model

    @property
    def label(self) -> str:
        if self.fluid and self.solid:
            flow = "navier-stokes" if self.convection else "stokes"
            return f"fsi ({flow} + {self.wall}, ALE)"
        if self.solid:
            return f"solid only, {self.wall} (no flow: the fluid is at rest at the outlet pressure)"
        return f"fluid only, rigid walls ({'navier-stokes' if self.convection else 'stokes'})"


@dataclass(frozen=True)
class Scales:
    length: float  # m
    stress: float  # Pa
    velocity: float  # m/s

    @property
    def time(self) -> float:
        """s: the time a fluid particle takes to travel one length scale."""
        return self.length / self.velocity


def wall_has_pressure(model: str) -> bool:
    """Neo-Hookean walls are u-pi mixed (pi the pressure of J = 1, or kappa (1 - J));
    Saint Venant-Kirchhoff is pure displacement, so its scenes carry no pi unknown."""
    return model == "neo-hookean"


def _run_values(scene: Scene, key: str) -> list[float]:
    """Every value key takes during the run (the scene's own, the swept ones, a time
    history's extremes)."""
    return scene.run_values(key)


def inlet_velocities(scene: Scene) -> list[float]:
    """The mean inlet velocities of the run: the ones given, or with a pressure-controlled
    inlet the plane Poiseuille estimate p H^2 / (12 eta (Lu + L + Ld)) of each pressure."""
    if not scene.pressure_controlled:
        return _run_values(scene, "fluid.inlet_velocity")
    g = scene.geometry
    length = g.Lu + g.L + g.Ld
    return [p * g.H**2 / (12.0 * eta * length)
            for p in _run_values(scene, "fluid.inlet_pressure")
            for eta in _run_values(scene, "fluid.viscosity")]


def choose_physics(scene: Scene, length: float) -> Physics:
    """What the scene needs solved; `length` is the device's length scale (its Reynolds
    number's, fsi.devices)."""
    solid = scene.wall.model != "rigid"
    # A membrane or beam wall is a boundary of the fluid: the fluid is always solved.
    fluid = (max(inlet_velocities(scene)) > 0 or scene.wall.model in ("membrane", "beam"))
    if not (solid or fluid):
        fluid = True  # a rigid channel without flow still solves (trivially) for the fluid
    mode = scene.fluid.convection
    if mode == "auto":
        reynolds = max(
            rho * u * length / eta
            for rho in _run_values(scene, "fluid.density")
            for u in inlet_velocities(scene)
            for eta in _run_values(scene, "fluid.viscosity")
        )
        convection = fluid and reynolds >= STOKES_REYNOLDS
    else:
        convection = fluid and mode == "on"
    return Physics(fluid=fluid, solid=solid, convection=convection, wall=scene.wall.model)


def choose_scales(scene: Scene, physics: Physics, length: float) -> Scales:
    H = length
    velocity = max(inlet_velocities(scene)) or 1.0
    if scene.wall.model == "membrane":
        stress = scene.wall.tension / H  # the pressure a unit curvature (1/H) holds
    elif physics.solid:
        stress = scene.wall.youngs_modulus / (2.0 * (1.0 + scene.wall.poisson_ratio))
    else:
        stress = scene.fluid.viscosity * velocity / H
    return Scales(length=H, stress=stress, velocity=velocity)
