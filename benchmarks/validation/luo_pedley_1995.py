"""Luo & Pedley 1995 (paper Appendix C3): the membrane wall against the exact circular arc,
finite-thickness walls matched to its gap and extrapolated to t -> 0 against it, and its gap
beside the published one at several downstream lengths (the paper gives none)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .report import CaseResult, Check, Comparison, plot_wall_shapes
from .scenes import load, solved

SCENE = "demos/luo_pedley_1995.toml"
H = 0.01
THICKNESS = (0.01, 0.05, 0.1)  # t / H
CELL = 2e-4  # m: the cell size along the walls (the membrane's gap is converged to 6 digits)
PUBLISHED_GAP = 0.125  # h/H
DOWNSTREAM = (5, 10, 20, 30)  # Ld / H beside the published gap; 30 H is the demo's
# The quick run's mesh for that comparison: cells along the walls 10 times longer, a quarter
# of the fluid cells: gaps about 1.1e-4 below the demo mesh's, a few seconds for all four.
COARSE = {"geometry.t": 2e-3, "mesh.fluid_cells": 2}


def arc_check() -> Check:
    """No flow: uniform pressure on a membrane of constant tension bends it into a circular
    arc of radius T/pe, whose sagitta is exact."""
    from fsi.report.observables import observables

    scene = load(SCENE, {"fluid.inlet_velocity": 0.0, "load.external_pressure": 1e4,
                         "geometry.Ld": 0.05})
    g, T, pe = scene.geometry, scene.wall.tension, scene.load.external_pressure
    R = T / pe
    sagitta = R - math.sqrt(R**2 - g.L**2 / 4)
    solver = solved(scene)
    value = observables(solver.disc)["max_deflection"]
    solver.problem.destroy()
    return Check("membrane, no flow: sagitta of the circular arc R = T/pe (m)", sagitta, value,
                 1e-4, note="pe = 10 kPa, T = 675 N/m, L = 5 cm")


def gap_against_downstream_length(overrides: dict) -> Comparison:
    """The membrane's minimum gap h/H for each downstream length in DOWNSTREAM, beside the
    published h/H: the paper does not say which length it used."""
    from fsi.report.observables import observables

    rows = []
    for Ld in DOWNSTREAM:
        solver = solved(load(SCENE, {**overrides, "geometry.Ld": Ld * H}))
        rows.append((Ld, observables(solver.disc)["min_gap"] / H))
        solver.problem.destroy()
    bracket = [(a, b) for (a, gap_a), (b, gap_b) in zip(rows, rows[1:])
               if (gap_a - PUBLISHED_GAP) * (gap_b - PUBLISHED_GAP) <= 0]
    met = (f"the published value lies between Ld = {bracket[0][0]} H and {bracket[0][1]} H"
           if bracket else "the published value is outside this range")
    text = (f"The membrane model's minimum gap beside the published h/H = {PUBLISHED_GAP:g} "
            "(3 digits: ±0.4 %), compared and not checked: the paper does not give the "
            "channel lengths, and the gap depends on the downstream length Ld, which sets the "
            "pressure under the membrane. Upstream length and membrane 5H each, as in Luo & "
            f"Pedley 2007; {met}:")
    return Comparison("membrane h/H", PUBLISHED_GAP, "Ld (H)", rows, text)


def _wall_matching_gap(t_over_H: float, target_gap: float):
    """The finite-thickness incompressible wall of thickness t whose minimum gap is the
    membrane's: secant iterations on log E, each reached by continuation in E."""
    from fsi.report.observables import observables
    from fsi.solve import ParameterSystem
    from fsi.solve.continuation import StepControl, natural

    t = t_over_H * H
    E = [3 * 6250.0 / t]  # G ~ T / (4 t strain), strain ~ 8/3 (deflection / L)^2 = 0.027
    overrides = {"wall.model": "neo-hookean", "geometry.t": t, "wall.youngs_modulus": E[0],
                 "mesh.membrane_cells": max(1, round(t / CELL))}
    solver = solved(load(SCENE, overrides))
    system = ParameterSystem(solver.problem, solver.disc.coefficients, "wall.youngs_modulus")
    gaps = [observables(solver.disc)["min_gap"]]
    E.append(E[0] * 1.5)
    for _ in range(12):
        natural(system, E[-2], [E[-1]], StepControl(initial_fraction=1.0),
                name="wall.youngs_modulus")
        gaps.append(observables(solver.disc)["min_gap"])
        if abs(gaps[-1] / target_gap - 1) < 1e-5:
            break
        # secant in log E (the gap grows with E)
        slope = (gaps[-1] - gaps[-2]) / (math.log(E[-1]) - math.log(E[-2]))
        E.append(E[-1] * math.exp((target_gap - gaps[-1]) / slope))
    return solver, E[-1], gaps[-1]


def run(out: Path, quick: bool) -> CaseResult:
    from fsi.report.observables import mean_wall_tension, membrane_profile, observables

    checks = [arc_check()]
    if quick:
        return CaseResult("Luo & Pedley 1995 membrane wall", checks,
                          comparisons=[gap_against_downstream_length(COARSE)])
    comparison = gap_against_downstream_length({})
    scene = load(SCENE, {})
    membrane = solved(scene)
    obs = observables(membrane.disc)
    Xm, dm = membrane_profile(membrane.disc, deformed=True)
    rows, shapes, tensions = [], [], []
    for k in THICKNESS:
        solver, E, gap = _wall_matching_gap(k, obs["min_gap"])
        X, d = membrane_profile(solver.disc, deformed=True)  # the wall's points move along x
        shapes.append(np.interp(Xm, X, d))
        tensions.append(mean_wall_tension(solver.disc))
        rows.append(f"| {k:g} H | {E:.4g} | {E / 3:.4g} | {gap / H:.5f} | {tensions[-1]:.2f} |")
        solver.problem.destroy()
    t = np.asarray(THICKNESS)
    at_zero = lambda values: float(np.polyval(np.polyfit(t, values, 2), 0.0))  # noqa: E731
    shape0 = np.array([at_zero([s[i] for s in shapes]) for i in range(len(Xm))])
    T0 = at_zero(tensions)
    checks.append(Check("finite walls, t -> 0: largest shape difference from the membrane / H",
                        0.0, float(np.max(np.abs(shape0 - dm))) / H, 0.02, relative=False,
                        note="quadratic extrapolation in t through t = 0.01H, 0.05H, 0.1H"))
    checks.append(Check("finite walls, t -> 0: mean tension (N/m) against the membrane's",
                        obs["mean_tension"], T0, 0.03))
    checks.append(Check("finite walls, t -> 0: mean tension (N/m) against T = 675 N/m", 675.0,
                        T0, 0.03))
    plot_wall_shapes(out / "luo_pedley_1995.png", [
        *[(Xm, d, f"t = {k:g} H", {"lw": 0.8}) for k, d in zip(THICKNESS, shapes)],
        (Xm, shape0, "extrapolated to t = 0", {"color": "k", "ls": "--"}),
        (Xm, dm, "membrane model", {"color": "r", "ls": ":", "lw": 2})], H)
    text = ("Each finite-thickness wall (incompressible neo-Hookean, the same fluid mesh) has "
            "its Young's modulus found by secant iterations, continued in E, so that its "
            f"minimum gap is the membrane model's at Ld = {scene.geometry.Ld / H:g} H "
            f"({obs['min_gap'] / H:.5f} H); membrane model mean tension "
            f"{obs['mean_tension']:.2f} N/m, pressure drop {obs['pressure_drop']:.1f} Pa.\n\n"
            "| t | E (Pa) | G (Pa) | h/H | mean tension (N/m) |\n|---|---|---|---|---|\n"
            + "\n".join(rows) + f"\n| t → 0 (extrapolated) | | | | {T0:.2f} |")
    membrane.problem.destroy()
    return CaseResult("Luo & Pedley 1995 membrane wall, and finite walls as t → 0", checks,
                      text=text, figures=("luo_pedley_1995.png",), comparisons=[comparison])
