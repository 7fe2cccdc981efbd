"""The rigid rectangular channel (Mortensen et al. 2005): the duct-flow factor c(W/H) against
its published table, and the 2D solver's pressure drop against plane Poiseuille (c = 1)."""

from __future__ import annotations

from pathlib import Path

from .report import CaseResult, Check
from .scenes import load, solved

# c(W/H) as PHYSICS.md tabulates it
TABLE = {1: 0.42173104, 2: 0.68604503, 5: 0.87395026, 10: 0.93697511, 15: 0.95798341,
         20: 0.96848756}


def run(out: Path, quick: bool) -> CaseResult:
    from fsi.report.observables import observables
    from fsi.theory.rigid_channel import mortensen_factor

    # The table is rounded to 8 decimals: half a unit of the last one, absolute.
    checks = [Check(f"c(W/H = {r})", c, mortensen_factor(float(r)), 5e-9, relative=False,
                    note="PHYSICS.md table") for r, c in TABLE.items()]
    scene = load("demos/rigid_channel.toml", {})
    solver = solved(scene)
    dp = observables(solver.disc)["pressure_drop"]
    g, f = scene.geometry, scene.fluid
    exact = 12 * f.viscosity * f.inlet_velocity * (g.Lu + g.L + g.Ld) / g.H**2
    checks.append(Check("2D solver pressure drop against c = 1 (Pa)", exact, dp, 1e-6,
                        note="plane Poiseuille, 12 η U0 L / H²"))
    return CaseResult("Rigid rectangular channel (Mortensen et al. 2005)", checks)
