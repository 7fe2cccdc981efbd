"""The scene values that continuation changes, as scaled `fem.Constant`s updated in place.

Forms are compiled once; a new value of a continuable key only changes a constant (and the
inlet profile, which follows the inlet velocity). `ramp` scales every load - external pressure
and inflow - from rest (0) to the scene (1) for the first solve.
"""

from __future__ import annotations

from typing import Callable

import ufl
from dolfinx import fem
from petsc4py import PETSc

from fsi.scene import Scene
from fsi.scene.physics import Scales


def shear_modulus(E: float, nu: float) -> float:
    return E / (2.0 * (1.0 + nu))


class Coefficients:
    def __init__(self, mesh, scene: Scene, scales: Scales, duct: float = 1.0):
        self.scales = scales
        c = lambda: fem.Constant(mesh, PETSc.ScalarType(0.0))  # noqa: E731
        self.eta, self.rho, self.G, self.pe, self.U0, self.ramp = c(), c(), c(), c(), c(), c()
        self.p_under, self.gravity, self.rho_s, self.tension = c(), c(), c(), c()
        self.p_in = c()  # a pressure-controlled inlet's pressure
        self.pressure_inlet = scene.pressure_controlled
        self.ramp.value = 1.0
        # The rigid channel's pressure gradient over plane Poiseuille flow's (the device's:
        # 1/c(W/H) in a duct).
        self.duct = duct
        self.nu = scene.wall.poisson_ratio
        # 1/kappa (scaled) of a compressible wall; None keeps the incompressible form exact.
        self.compliance = c() if self.nu < 0.5 else None
        self.lam = c()  # Lame's first parameter (scaled; Saint Venant-Kirchhoff)
        self._listeners: list[Callable[[], None]] = []
        for key in ("fluid.viscosity", "fluid.density", "wall.youngs_modulus",
                    "load.external_pressure", "load.underside_pressure",
                    "fluid.inlet_velocity", "fluid.inlet_pressure", "load.gravity",
                    "wall.density", "wall.tension"):
            self.set(key, scene.get(key))

    def on_change(self, listener: Callable[[], None]) -> None:
        """Call listener (e.g. re-interpolate the inlet profile) after every change."""
        self._listeners.append(listener)

    def set(self, key: str, value: float) -> None:
        s = self.scales
        if key == "fluid.viscosity":
            self.eta.value = value * s.velocity / (s.length * s.stress)
        elif key == "fluid.density":
            self.rho.value = value * s.velocity**2 / s.stress
        elif key == "wall.youngs_modulus":
            self.G.value = shear_modulus(value, self.nu) / s.stress
            if self.compliance is not None:
                self.compliance.value = 3.0 * (1.0 - 2.0 * self.nu) / value * s.stress
                self.lam.value = value * self.nu / ((1 + self.nu) * (1 - 2 * self.nu)) / s.stress
        elif key == "load.external_pressure":
            self.pe.value = value / s.stress
        elif key == "load.underside_pressure":
            self.p_under.value = value / s.stress
        elif key == "load.gravity":
            self.gravity.value = value * s.length / s.stress
        elif key == "wall.density":
            self.rho_s.value = value
        elif key == "wall.tension":
            self.tension.value = value / (s.stress * s.length)
        elif key == "fluid.inlet_velocity":
            self.U0.value = value / s.velocity
        elif key == "fluid.inlet_pressure":
            self.p_in.value = value / s.stress
        elif key == "ramp":
            self.ramp.value = value
        else:
            raise KeyError(key)
        for listener in self._listeners:
            listener()

    def derivatives(self, key: str, value: float) -> list:
        """[(constant, d constant / d key)] at `value`, for every scaled constant that
        set(key, value) changes: the right-hand side of the exact tangent (sensitivity) of a
        solution to the key. KeyError for a key that moves more than constants (the inlet
        velocity also sets the inflow's boundary values)."""
        s = self.scales
        if key == "fluid.viscosity":
            return [(self.eta, s.velocity / (s.length * s.stress))]
        if key == "fluid.density":
            return [(self.rho, s.velocity**2 / s.stress)]
        if key == "wall.youngs_modulus":
            out = [(self.G, shear_modulus(1.0, self.nu) / s.stress)]
            if self.compliance is not None:
                nu = self.nu
                out += [(self.compliance, -3.0 * (1.0 - 2.0 * nu) / value**2 * s.stress),
                        (self.lam, nu / ((1 + nu) * (1 - 2 * nu)) / s.stress)]
            return out
        if key == "load.external_pressure":
            return [(self.pe, 1.0 / s.stress)]
        if key == "load.underside_pressure":
            return [(self.p_under, 1.0 / s.stress)]
        if key == "fluid.inlet_pressure":
            return [(self.p_in, 1.0 / s.stress)]
        if key == "load.gravity":
            return [(self.gravity, s.length / s.stress)]
        if key == "wall.density":
            return [(self.rho_s, 1.0)]
        raise KeyError(key)

    # Loads as they act (ramped).
    @property
    def pe_load(self):
        return self.ramp * self.pe

    @property
    def inlet_pressure_load(self):
        return self.ramp * self.p_in

    @property
    def underside_load(self):
        return self.ramp * self.p_under

    def weight(self, dim: int):
        """The wall's weight per unit reference volume, rho_s g along -y (-z in 3D), ramped."""
        down = [0.0] * (dim - 1) + [-1.0]
        return self.ramp * self.rho_s * self.gravity * ufl.as_vector(down)

    @property
    def inflow(self):
        return self.ramp * self.U0

    def inflow_value(self) -> float:
        return float(self.ramp.value) * float(self.U0.value)

    def poiseuille_drop(self, length: float):
        """Plane Poiseuille pressure drop over a (scaled) channel length, 12 eta U L / H^2 with
        H = 1 (in a duct divided by Mortensen's c(W/H)): what a rigid section that is not
        meshed contributes."""
        return 12.0 * self.duct * self.eta * self.inflow * length

    def poiseuille_drop_value(self, length: float) -> float:
        return 12.0 * self.duct * float(self.eta.value) * self.inflow_value() * length
