"""Validation report: the paper's appendix cases against their references.

    scripts/fsi-env python benchmarks/validate.py [--quick] [--out results/validation]
                                                  [--docs docs/validation.md]
    make validate

Each case prints and writes a table (quantity, reference, computed, error, tolerance, pass),
figures (PNG) and its JSON; with --docs the tables replace the generated part of
docs/validation.md. `--quick` runs coarse versions (what the tests run). Exit code 1 if a
check fails.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


@dataclass
class Check:
    quantity: str
    reference: float
    computed: float
    tolerance: float  # on `error`
    relative: bool = True
    note: str = ""

    @property
    def error(self) -> float:
        diff = abs(self.computed - self.reference)
        return diff / abs(self.reference) if self.relative else diff

    @property
    def passed(self) -> bool:
        return bool(math.isfinite(self.computed) and self.error <= self.tolerance)

    def row(self) -> dict:
        return {**asdict(self), "computed": float(self.computed), "reference": float(self.reference), "error": float(self.error), "passed": self.passed}


@dataclass
class CaseResult:
    name: str
    checks: list[Check]
    text: str = ""  # findings in words, measured numbers only
    figures: tuple[str, ...] = ()
    rate: str = ""  # the observed mesh-convergence rate where it applies


def _scene(path: str, overrides: dict):
    from fsi import scene as scenes

    return scenes.apply_overrides(scenes.load(ROOT / path), overrides)


def _max_deflection(scene) -> tuple[float, bool, str]:
    """Solve from rest; (max deflection m, converged, reason)."""
    from fsi.solve.continuation import ContinuationError
    from fsi.report.observables import observables
    from fsi.solve import build, solve_scene

    solver = build(scene)
    try:
        solve_scene(solver)
    except ContinuationError as err:
        return math.nan, False, err.report.message
    finally:
        solver.problem.destroy()
    return observables(solver.disc)["max_deflection"], True, "converged"


# -- case 1: Couette flow over a neo-Hookean layer (Gkanis & Kumar) -------------------------
COUETTE = "demos/couette_layer.toml"


def couette_errors(scene) -> dict:
    """Solve and compare the middle of the layer (|X - L/2| <= t/2) with simple shear."""
    import ufl
    from dolfinx import fem

    from forms.solid import incompressible_neo_hookean_cauchy
    from fsi.solve import build, solve_scene
    from geometry import Marker

    g, f = scene.geometry, scene.fluid
    G = scene.wall.youngs_modulus / 3
    gamma = f.viscosity * f.inlet_velocity / (G * g.H)
    solver = build(scene)
    solve_scene(solver)
    disc = solver.disc
    s = disc.scales
    msh = disc.mesh.mesh
    tdim = msh.topology.dim
    solid_cells = disc.mesh.cell_tags.find(Marker.SOLID)
    u = disc.state.sub(disc.parts["displacement"]).collapse()
    V = u.function_space
    dofs = fem.locate_dofs_topological(V, tdim, solid_cells)
    X = V.tabulate_dof_coordinates()[dofs] * s.length
    middle = np.abs(X[:, 0] - g.L / 2) <= g.t / 2
    values = u.x.array.reshape(-1, 2)[dofs] * s.length
    exact_x = gamma * (X[:, 1] + g.t)
    disp_error = np.max(np.hypot(values[middle, 0] - exact_x[middle], values[middle, 1])) \
        / (gamma * g.t)
    _, _, uu, pi = ufl.split(disc.state)
    sigma = incompressible_neo_hookean_cauchy(uu, pi, disc.coefficients.G)
    expr = fem.Expression(ufl.as_vector([sigma[0, 1], sigma[0, 0] - sigma[1, 1]]),
                          np.array([[1 / 3, 1 / 3]]))
    centres = np.array([np.mean(msh.geometry.x[msh.geometry.dofmap[c], :2], axis=0)
                        for c in solid_cells]) * s.length
    window = solid_cells[np.abs(centres[:, 0] - g.L / 2) <= g.t / 2]
    stresses = expr.eval(msh, window).reshape(-1, 2) * s.stress
    shear, normal_difference = stresses[:, 0], stresses[:, 1]
    solver.problem.destroy()
    return {"gamma": gamma, "displacement_error": float(disp_error),
            "shear_error": float(np.max(np.abs(shear - G * gamma)) / (G * gamma)),
            "normal_difference_error": float(np.max(np.abs(normal_difference - G * gamma**2))
                                             / (G * gamma**2)),
            "slide": float(np.max(values[middle, 0]))}


def couette_case(out: Path, quick: bool) -> CaseResult:
    gammas = (0.1, 0.175) if quick else (0.1, 0.125, 0.15, 0.175)
    lengths = (10.0, 20.0) if quick else (10.0, 20.0, 30.0)
    G = 0.01
    checks, rows = [], []
    for ends in ("simple-shear", "free"):
        for L in lengths:
            for gamma in (gammas if ends == "simple-shear" else gammas[:1]):
                r = couette_errors(_scene(COUETTE, {"geometry.L": L,
                                                    "geometry.layer_ends": ends,
                                                    "fluid.inlet_velocity": gamma * G}))
                rows.append({"ends": ends, "L": L, **r})
                if ends == "simple-shear":
                    checks.append(Check(f"layer displacement against X + Γ(Y + t), Γ = "
                                        f"{gamma:g}, L = {L:g} m (max error / Γt)", 0.0,
                                        r["displacement_error"], 1e-8, relative=False))
                    checks.append(Check(f"shear stress against G Γ (max error / GΓ), Γ = "
                                        f"{gamma:g}, L = {L:g} m", 0.0, r["shear_error"], 1e-8,
                                        relative=False))
                    checks.append(Check(f"first normal stress difference against G Γ² (max "
                                        f"error / GΓ²), Γ = {gamma:g}, L = {L:g} m", 0.0,
                                        r["normal_difference_error"], 1e-8, relative=False))
    (out / "couette.json").write_text(json.dumps(rows, indent=1))
    lines = [f"| {r['ends']} | {r['L']:g} | {r['gamma']:g} | {r['displacement_error']:.2e} | "
             f"{r['shear_error']:.2e} | {r['normal_difference_error']:.2e} |" for r in rows]
    text = ("Errors in the middle of the layer (|X − L/2| ≤ t/2), relative to Γt and GΓ. With "
            "the layer's ends held at the infinite layer's shear the P2 solution is exact at "
            "every length up to the scene's solver.mesh_weight (1e-12); with free ends the ends disturb the shear "
            "and the error in the middle falls with the length of the domain:\n\n"
            "| layer ends | L (m) | Γ | displacement error | shear stress error | N1 error |\n"
            "|---|---|---|---|---|---|\n" + "\n".join(lines))
    return CaseResult("Couette flow over a neo-Hookean layer (Gkanis & Kumar 2003)", checks,
                      text)


# -- case 2: FEM-N against FEM-C (Appendix A) ----------------------------------------------
BEAM = "demos/beam_fem_n_vs_c.toml"
POISSON_REFERENCE = (0.45, 0.49, 0.495, 0.499)


def extrapolate_to_incompressible(nus, values) -> float:
    """Least-squares quadratic in (0.5 - nu) through the compressible results, at nu = 0.5."""
    x = 0.5 - np.asarray(nus)
    return float(np.polyval(np.polyfit(x, np.asarray(values), 2), 0.0))


def beam_case(out: Path, quick: bool) -> CaseResult:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    moduli = (6000.0, 12000.0, 24000.0)
    scales = (1.0, 1000.0) if quick else (1.0, 100.0, 1000.0, 10000.0)
    # membrane_cells of M1-M3. Finer than 8 the clamped corners' cells fail first at the
    # largest load (as near collapse in the channel, docs/robustness.md).
    meshes = (2, 4) if quick else (2, 4, 8)
    steps = {"solver.load_steps": 4, "solver.max_retries": 10}
    checks, data = [], []
    for scale in scales:
        for G in moduli:
            load = {"load.external_pressure": 1.1 * scale, "load.underside_pressure": scale}
            finest = {"mesh.membrane_cells": meshes[-1], **steps, **load}
            compressible = []
            for nu in POISSON_REFERENCE:
                d, ok, _ = _max_deflection(_scene(BEAM, {
                    **finest, "wall.poisson_ratio": nu, "wall.youngs_modulus": 2 * G * (1 + nu)}))
                compressible.append(d)
            reference = extrapolate_to_incompressible(POISSON_REFERENCE, compressible)
            row = {"G": G, "scale": scale, "reference": reference, "compressible": compressible}
            for form in ("FEM-N", "FEM-C"):
                per_mesh = []
                for m in meshes:
                    d, ok, reason = _max_deflection(_scene(BEAM, {
                        **steps, **load, "mesh.membrane_cells": m, "wall.youngs_modulus": 3 * G,
                        "wall.formulation": form}))
                    per_mesh.append({"cells": m, "max_deflection": d, "converged": ok,
                                     "reason": reason})
                row[form] = per_mesh
            data.append(row)
            n_fine = row["FEM-N"][-1]["max_deflection"]
            checks.append(Check(f"FEM-N max deflection, G = {G:g} Pa, load ×{scale:g}",
                                reference, n_fine, 1e-3,
                                note="reference: compressible nu = 0.45-0.499 extrapolated"))
    rate = _observed_rate([r["FEM-N"] for r in data if r["scale"] == scales[-1]])
    # FEM-C departs from FEM-N more as G falls, at every load scale where both converge.
    for scale in scales:
        rows = [r for r in data if r["scale"] == scale]  # G ascending
        deps = [abs(r["FEM-C"][-1]["max_deflection"] / r["FEM-N"][-1]["max_deflection"] - 1)
                for r in rows]
        if not all(math.isfinite(d) for d in deps):
            continue
        ordered = all(a >= b for a, b in zip(deps, deps[1:]))
        checks.append(Check(f"FEM-C departure grows as G falls, load ×{scale:g} (1 = yes)",
                            1.0, float(ordered), 0.0, relative=False,
                            note="departures " + ", ".join(
                                f"{d:.3g}" for d in deps) + " at G = 6, 12, 24 kPa"))
    (out / "beam.json").write_text(json.dumps(data, indent=1))

    fig, ax = plt.subplots(figsize=(6, 4))
    for scale, marker in zip(scales, "osd"):
        rows = [r for r in data if r["scale"] == scale]
        Gs = [r["G"] / 1e3 for r in rows]
        ax.plot(Gs, [r["reference"] * 1e6 for r in rows], "k" + marker + "-",
                label=f"reference ×{scale:g}")
        ax.plot(Gs, [r["FEM-N"][-1]["max_deflection"] * 1e6 for r in rows], "b" + marker + "--",
                label=f"FEM-N ×{scale:g}")
        ax.plot(Gs, [r["FEM-C"][-1]["max_deflection"] * 1e6 for r in rows], "r" + marker + ":",
                label=f"FEM-C ×{scale:g}")
    ax.set_xlabel("G (kPa)")
    ax.set_ylabel("max deflection (µm)")
    ax.set_yscale("log")
    ax.legend(fontsize=7)
    ax.set_title("clamped beam, pressures 1.1 / 1.0 Pa × scale")
    fig.tight_layout()
    fig.savefig(out / "beam.png", dpi=120)
    plt.close(fig)

    lines = []
    for r in data:
        n, c = r["FEM-N"][-1], r["FEM-C"][-1]
        cdesc = (f"{c['max_deflection'] * 1e6:.6g} µm ({(c['max_deflection'] / n['max_deflection'] - 1) * 100:+.3g} %)"
                 if c["converged"] else f"did not converge ({c['reason']})")
        lines.append(f"| {r['G']:g} | ×{r['scale']:g} | {r['reference'] * 1e6:.6g} | "
                     f"{n['max_deflection'] * 1e6:.6g} | {cdesc} |")
    solves = [m for r in data for m in r["FEM-C"]]
    failed = [m for m in solves if not m["converged"]]
    verdict = (f"FEM-C converged in {len(solves) - len(failed)} of {len(solves)} solves (all "
               "meshes, moduli and load scales)")
    if not failed:
        verdict += (": the paper's report that FEM-C does not converge at G = 6 kPa is not "
                    "reproduced here; it converges, to the wrong deflection")
    text = (f"{verdict}. With the pressures read as pascals (×1) FEM-N and FEM-C differ by "
            "0.03–0.13 %, too little to separate them; scaled up, FEM-C falls short of FEM-N "
            "by more the softer the beam, as the paper describes.\n\n"
            "Max deflection (µm) on the finest mesh; FEM-C relative to FEM-N:\n\n"
            "| G (Pa) | load | reference (ν → 0.5) | FEM-N | FEM-C |\n|---|---|---|---|---|\n"
            + "\n".join(lines))
    return CaseResult("FEM-N vs FEM-C clamped beam (Appendix A)", checks, text, ("beam.png",),
                      rate)


def _observed_rate(series: list[list[dict]]) -> str:
    """Observed order of FEM-N from three meshes halving the cell size, per G."""
    rates = []
    for per_mesh in series:
        d = [m["max_deflection"] for m in per_mesh]
        if len(d) == 3 and all(math.isfinite(x) for x in d) and (d[1] - d[0]) * (d[2] - d[1]) > 0:
            rates.append(math.log2(abs(d[1] - d[0]) / abs(d[2] - d[1])))
    return ", ".join(f"{r:.2f}" for r in rates)


# -- case 6: rigid rectangular channel (Mortensen) -----------------------------------------
def rigid_case(out: Path, quick: bool) -> CaseResult:
    from fsi.theory.rigid_channel import mortensen_factor
    from fsi.report.observables import observables
    from fsi.solve import build, solve_scene

    table = {1: 0.42173104, 2: 0.68604503, 5: 0.87395026, 10: 0.93697511, 15: 0.95798341,
             20: 0.96848756}
    # The table is rounded to 8 decimals: half a unit of the last one, absolute.
    checks = [Check(f"c(W/H = {r})", c, mortensen_factor(float(r)), 5e-9, relative=False,
                    note="PHYSICS.md table") for r, c in table.items()]
    scene = _scene("demos/rigid_channel.toml", {})
    solver = build(scene)
    solve_scene(solver)
    dp = observables(solver.disc)["pressure_drop"]
    g, f = scene.geometry, scene.fluid
    exact = 12 * f.viscosity * f.inlet_velocity * (g.Lu + g.L + g.Ld) / g.H**2
    checks.append(Check("2D solver pressure drop against c = 1 (Pa)", exact, dp, 1e-6,
                        note="plane Poiseuille, 12 η U0 L / H²"))
    return CaseResult("Rigid rectangular channel (Mortensen et al. 2005)", checks)


# -- case 7: nanoindentation -----------------------------------------------------------------
def indentation_case(out: Path, quick: bool) -> CaseResult:
    from fsi.analysis.indentation import oliver_pharr, read_curve, synthetic_curve, write_curve

    checks = []
    for E, nu, noise in [(1.95e6, 0.5, 0.0), (1.95e6, 0.5, 2e-3), (0.8e6, 0.5, 2e-3),
                         (70e9, 0.17, 2e-3)]:
        h_max = 2e-6 if E < 1e9 else 200e-9
        h, P = synthetic_curve(E, nu, h_max=h_max, noise=noise, seed=3)
        write_curve(out / "curve.csv", h, P)
        result = oliver_pharr(*read_curve(out / "curve.csv"), poisson_ratio=nu)
        checks.append(Check(f"E from a synthetic curve, E = {E:g} Pa, noise {noise:g}", E,
                            result.youngs_modulus_Pa, 0.01 if noise else 1e-6))
    h, P = read_curve(ROOT / "demos" / "indentation_pdms.csv")
    demo = oliver_pharr(h, P)
    checks.append(Check("E of demos/indentation_pdms.csv (made with E = 1.95 MPa)", 1.95e6,
                        demo.youngs_modulus_Pa, 0.01))
    return CaseResult("Nanoindentation, Oliver–Pharr (Appendix B)", checks)


# -- 3D clamped plate, small deflection (PHYSICS.md) ------------------------------------------
PLATE_ALPHA = {1.0: 0.00126532, 1.5: 0.00219652, 2.0: 0.00253296}


def plate_case(out: Path, quick: bool) -> CaseResult:
    """w_max = alpha q a^4 / D of a thin clamped rectangular plate (t/a = 0.02, w = t/20)."""
    E, nu, t, a = 2e6, 0.3, 20e-6, 1e-3
    D = E * t**3 / (12 * (1 - nu**2))
    ratios = (1.0,) if quick else (1.0, 1.5, 2.0)
    meshes = (8, 16) if quick else (8, 16, 32)
    checks, rates, lines = [], [], []
    for ratio in ratios:
        alpha = PLATE_ALPHA[ratio]
        q = 0.05 * t * D / (alpha * a**4)
        coefficient = []
        for cells in meshes:
            d, ok, reason = _max_deflection(_scene("demos/membrane_3d.toml", {
                "geometry.t": t, "geometry.W": ratio * a, "wall.poisson_ratio": nu,
                "wall.youngs_modulus": E, "load.external_pressure": q,
                "mesh.plane_cells": cells}))
            coefficient.append(d * D / (q * a**4))
        checks.append(Check(f"clamped plate coefficient alpha, b/a = {ratio:g}, "
                            f"{meshes[-1]} cells across a", alpha, coefficient[-1], 0.02,
                            note="Kirchhoff plate theory (Timoshenko), t/a = 0.02"))
        errors = [abs(c / alpha - 1) for c in coefficient]
        lines.append(f"| {ratio:g} | " + " | ".join(f"{e:.2e}" for e in errors) + " |")
        if len(coefficient) == 3:  # from the changes between meshes: the plate theory the
            c0, c1, c2 = coefficient  # errors are measured against is itself off by O((t/a)^2)
            rates.append(math.log2(abs(c1 - c0) / abs(c2 - c1)))
    text = ("Error of alpha against the in-plane cells across the short side a (two layers of "
            "P2 tetrahedra through t):\n\n| b/a | " + " | ".join(str(m) for m in meshes)
            + " |\n|---|" + "---|" * len(meshes) + "\n" + "\n".join(lines))
    return CaseResult("3D clamped plate, small deflection", checks, text,
                      rate=", ".join(f"{r:.2f}" for r in rates))


# -- case 5: Luo & Pedley 1995 membrane; finite-thickness walls extrapolated to t -> 0 ------
LP1995 = "demos/luo_pedley_1995.toml"
LP_THICKNESS = (0.01, 0.05, 0.1)  # t / H
LP_CELL = 2e-4  # m: the cell size along the walls (the membrane's gap is converged to 6 digits)


def _solved(scene):
    from fsi.solve import build, solve_scene

    solver = build(scene)
    solve_scene(solver)
    return solver


def _arc_check() -> Check:
    """No flow: uniform pressure on a membrane of constant tension bends it into a circular
    arc of radius T/pe, whose sagitta is exact."""
    from fsi.report.observables import observables

    scene = _scene(LP1995, {"fluid.inlet_velocity": 0.0, "load.external_pressure": 1e4,
                            "geometry.Ld": 0.05})
    g, T, pe = scene.geometry, scene.wall.tension, scene.load.external_pressure
    R = T / pe
    sagitta = R - math.sqrt(R**2 - g.L**2 / 4)
    solver = _solved(scene)
    value = observables(solver.disc)["max_deflection"]
    solver.problem.destroy()
    return Check("membrane, no flow: sagitta of the circular arc R = T/pe (m)", sagitta, value,
                 1e-4, note="pe = 10 kPa, T = 675 N/m, L = 5 cm")


def _wall_matching_gap(t_over_H: float, target_gap: float):
    """The finite-thickness incompressible wall of thickness t whose minimum gap is the
    membrane's: secant iterations on log E, each reached by continuation in E."""
    from fsi.solve.continuation import StepControl, natural
    from fsi.report.observables import observables
    from fsi.solve import ParameterSystem

    H = 0.01
    t = t_over_H * H
    E = [3 * 6250.0 / t]  # G ~ T / (4 t strain), strain ~ 8/3 (deflection / L)^2 = 0.027
    overrides = {"wall.model": "neo-hookean", "geometry.t": t, "wall.youngs_modulus": E[0],
                 "mesh.membrane_cells": max(1, round(t / LP_CELL))}
    solver = _solved(_scene(LP1995, overrides))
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


def luo_pedley_1995_case(out: Path, quick: bool) -> CaseResult:
    from fsi.report.observables import mean_wall_tension, membrane_profile, observables

    checks = [_arc_check()]
    if quick:
        return CaseResult("Luo & Pedley 1995 membrane wall", checks)
    membrane = _solved(_scene(LP1995, {}))
    obs = observables(membrane.disc)
    H = 0.01
    Xm, dm = membrane_profile(membrane.disc, deformed=True)
    checks.append(Check("membrane model: minimum gap h/H", 0.125, obs["min_gap"] / H, 0.004,
                        note="published h/H = 0.125 (3 digits: ±0.4 %); lengths 5H, 5H, 30H "
                        "assumed as in Luo & Pedley 2007"))
    ld = {}
    for Ld in (5, 10, 20):
        solver = _solved(_scene(LP1995, {"geometry.Ld": Ld * H}))
        ld[Ld] = observables(solver.disc)["min_gap"] / H
        solver.problem.destroy()
    lengths = sorted(ld)
    bracket = [(a, b) for a, b in zip(lengths, lengths[1:])
               if (ld[a] - 0.125) * (ld[b] - 0.125) <= 0]
    met = (f"the published value lies between Ld = {bracket[0][0]} H and {bracket[0][1]} H"
           if bracket else "the published value is outside this range")
    rows, shapes, tensions = [], [], []
    for k in LP_THICKNESS:
        solver, E, gap = _wall_matching_gap(k, obs["min_gap"])
        X, d = membrane_profile(solver.disc, deformed=True)  # the wall's points move along x
        shapes.append(np.interp(Xm, X, d))
        tensions.append(mean_wall_tension(solver.disc))
        rows.append(f"| {k:g} H | {E:.4g} | {E / 3:.4g} | {gap / H:.5f} | {tensions[-1]:.2f} |")
        solver.problem.destroy()
    t = np.asarray(LP_THICKNESS)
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
    _plot_wall_shapes(out / "luo_pedley_1995.png", [
        *[(Xm, d, f"t = {k:g} H", {"lw": 0.8}) for k, d in zip(LP_THICKNESS, shapes)],
        (Xm, shape0, "extrapolated to t = 0", {"color": "k", "ls": "--"}),
        (Xm, dm, "membrane model", {"color": "r", "ls": ":", "lw": 2})], H)
    text = ("Each finite-thickness wall (incompressible neo-Hookean, the same fluid mesh) has "
            "its Young's modulus found by secant iterations, continued in E, so that its "
            "minimum gap is the membrane model's "
            f"({obs['min_gap'] / H:.5f} H); membrane model mean tension "
            f"{obs['mean_tension']:.2f} N/m, pressure drop {obs['pressure_drop']:.1f} Pa. "
            "The membrane's gap depends on the downstream length, which sets the pressure "
            "under it (h/H with Ld = " + ", ".join(f"{k} H: {v:.4f}" for k, v in ld.items())
            + f"; 30 H is assumed above): {met}.\n\n"
            "| t | E (Pa) | G (Pa) | h/H | mean tension (N/m) |\n|---|---|---|---|---|\n"
            + "\n".join(rows) + f"\n| t → 0 (extrapolated) | | | | {T0:.2f} |")
    return CaseResult("Luo & Pedley 1995 membrane wall, and finite walls as t → 0", checks,
                      text=text, figures=("luo_pedley_1995.png",))


def _plot_wall_shapes(path: Path, curves, H) -> None:
    """Wall position y/H against x/H; curves are (X, deflection, label, matplotlib style)."""
    from fsi.report.plots import finish, pyplot

    fig, ax = pyplot().subplots(figsize=(6.4, 3.6))
    for X, d, label, style in curves:
        ax.plot(X / H, 1 - d / H, label=label, **style)
    ax.set_ylabel("wall position y / H")
    finish(fig, [ax], path, "x / H", legend_size=7)


# -- cases 3 and 4: Luo & Pedley 2007 at Re = 300, finite walls against the beam model -----
LP2007 = "demos/luo_pedley_2007.toml"


def _timoshenko_check() -> Check:
    """No flow, a tiny uniform load: the clamped plane-strain Timoshenko beam's centre
    deflection q L^4/(384 E'I) + q L^2/(8 k G A) (E' = 4G for nu = 0.5, k = 5/6)."""
    from fsi.report.observables import observables

    q = 1.5e-4
    scene = _scene(LP2007, {"wall.model": "beam", "fluid.inlet_velocity": 0.0,
                            "load.external_pressure": q, "sweep.parameter": "",
                            "sweep.values": [], "mesh.truncate": True})
    g, G = scene.geometry, scene.wall.youngs_modulus / 3
    exact = q * g.L**4 / (384 * 4 * G * g.t**3 / 12) + q * g.L**2 / (8 * 5 / 6 * G * g.t)
    solver = _solved(scene)
    value = observables(solver.disc)["max_deflection"]
    solver.problem.destroy()
    return Check("beam model, no flow: clamped Timoshenko beam, centre deflection (m)", exact,
                 value, 1e-3, note="load 1.5e-4 Pa: deflection 1 % of t")


def luo_pedley_2007_case(out: Path, quick: bool) -> CaseResult:
    from fsi.report.observables import membrane_profile, observables

    checks = [_timoshenko_check()]
    if quick:
        return CaseResult("Luo & Pedley 2007: finite walls and the beam model", checks)
    H = 0.01
    rows, curves = [], []
    for k in (0.01, 0.05, 0.1):
        shapes = {}
        for model in ("neo-hookean", "beam"):
            solver = _solved(_scene(LP2007, {"geometry.t": k * H, "wall.model": model}))
            obs = observables(solver.disc)
            shapes[model] = (*membrane_profile(solver.disc, deformed=True), obs)
            solver.problem.destroy()
        (Xs, ds, os_), (Xb, db, ob) = shapes["neo-hookean"], shapes["beam"]
        diff = float(np.max(np.abs(np.interp(Xb, Xs, ds) - db))) / H
        rows.append(f"| {k:g} H | {os_['min_gap'] / H:.4f} | {ob['min_gap'] / H:.4f} | "
                    f"{(ob['min_gap'] - os_['min_gap']) / os_['min_gap']:+.2%} | {diff:.2e} | "
                    f"{os_['pressure_drop']:.4f} | {ob['pressure_drop']:.4f} |")
        curves.append((k, Xs, ds, Xb, db))
    _plot_wall_shapes(out / "luo_pedley_2007.png", [
        curve for (k, Xs, ds, Xb, db), colour in zip(curves, ("C0", "C1", "C2"))
        for curve in ((Xs, ds, f"finite wall, t = {k:g} H", {"color": colour}),
                      (Xb, db, f"beam, t = {k:g} H", {"color": colour, "ls": "--"}))], H)
    text = ("Re = 300 reached by continuation in the inlet velocity (the demo's sweep) for "
            "each wall thickness; the finite wall (incompressible neo-Hookean, meshed) against "
            "the extensible beam on the fluid's boundary (same fluid mesh; E' = 4G, A = t, "
            "I = t³/12). Shapes compared at the deformed positions.\n\n"
            "| t | h/H finite wall | h/H beam | gap difference | largest shape difference / H "
            "| Δp finite (Pa) | Δp beam (Pa) |\n|---|---|---|---|---|---|---|\n"
            + "\n".join(rows))
    return CaseResult("Luo & Pedley 2007: finite walls and the beam model, Re = 300", checks,
                      text=text, figures=("luo_pedley_2007.png",))


# -- Turek & Hron 2006 (PHYSICS.md §3) -----------------------------------------------------
_TUREK_LABEL = {"displacement_A_x": "ux(A) (m)", "displacement_A_y": "uy(A) (m)",
                "drag": "drag (N/m)", "lift": "lift (N/m)"}


def _turek(case: str, mesh) -> tuple[dict, int]:
    from fsi.report.observables import observables
    from fsi.solve import build, solve_scene

    m, f, r = mesh
    solver = build(_scene(f"demos/turek_{case}.toml", {
        "mesh.membrane_cells": m, "mesh.fluid_cells": f, "mesh.refinement": r}))
    solve_scene(solver)
    values, dofs = observables(solver.disc), solver.dofs
    solver.problem.destroy()
    return values, dofs


def turek_case(out: Path, quick: bool) -> CaseResult:
    from fsi.theory.references import TUREK_HRON, TUREK_HRON_DEMO_MESH, TUREK_HRON_MESHES

    checks, lines = [], []
    for case in ("csm1",) if quick else ("csm1", "cfd1", "fsi1"):
        keys = TUREK_HRON[case]
        values, _ = _turek(case, TUREK_HRON_DEMO_MESH)
        checks += [Check(f"{case.upper()} {_TUREK_LABEL[k]}", ref, values[k], tol,
                         note="demo mesh m16 f10 (demos/turek_*.toml)")
                   for k, (ref, tol) in keys.items()]
        if quick:
            continue
        lines += [f"\n{case.upper()} on other meshes (m/f/r = mesh.membrane_cells, "
                  "mesh.fluid_cells, mesh.refinement; error against the reference):\n",
                  "| mesh | dofs | " + " | ".join(_TUREK_LABEL[k] for k in keys) + " |",
                  "|---|---|" + "---|" * len(keys)]
        for mesh in TUREK_HRON_MESHES:
            v, dofs = _turek(case, mesh)
            lines.append(f"| m{mesh[0]} f{mesh[1]} r{mesh[2]} | {dofs} | " + " | ".join(
                f"{v[k]:.5g} ({v[k] / ref - 1:+.2%})" for k, (ref, _) in keys.items()) + " |")
    text = ("Drag and lift are the fluid's momentum residual tested with the unit vector on "
            "cylinder and flag (no interior-facet restriction, so no partition can pick the "
            "solid side; 1 and 2 ranks agree to 1e-8 in tests/test_turek_hron.py).\n"
            + "\n".join(lines))
    return CaseResult("Turek & Hron 2006: CSM1, CFD1, FSI1", checks, text=text)


CASES = {"couette": couette_case, "plate": plate_case, "beam": beam_case, "rigid": rigid_case,
         "indentation": indentation_case, "turek": turek_case,
         "lp2007": luo_pedley_2007_case, "lp1995": luo_pedley_1995_case}


def markdown(results: list[CaseResult]) -> str:
    parts = ["| case | checks | passed |\n|---|---|---|"]
    for r in results:
        parts.append(f"| {r.name} | {len(r.checks)} | "
                     f"{sum(c.passed for c in r.checks)}/{len(r.checks)} |")
    for r in results:
        parts.append(f"\n### {r.name}\n")
        parts.append("| quantity | reference | computed | error | tolerance | pass |\n"
                     "|---|---|---|---|---|---|")
        for c in r.checks:
            kind = "" if c.relative else " (abs)"
            parts.append(f"| {c.quantity} | {c.reference:.8g} | {c.computed:.8g} | "
                         f"{c.error:.2e}{kind} | {c.tolerance:.0e} | "
                         f"{'pass' if c.passed else '**FAIL**'} |")
        notes = [c.note for c in r.checks if c.note]
        if r.rate:
            parts.append(f"\nObserved mesh-convergence order (from three meshes): {r.rate}.")
        if r.text:
            parts.append("\n" + r.text)
        if notes:
            parts.append("\nNotes: " + "; ".join(dict.fromkeys(notes)) + ".")
        for fig in r.figures:
            parts.append(f"\n![{fig}](validation/{fig})")
    return "\n".join(parts)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--out", type=Path, default=ROOT / "results" / "validation")
    p.add_argument("--docs", type=Path, default=None)
    p.add_argument("--quick", action="store_true")
    p.add_argument("--cases", default=",".join(CASES))
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    results = []
    for name in args.cases.split(","):
        t0 = time.perf_counter()
        result = CASES[name](args.out, args.quick)
        results.append(result)
        print(f"{result.name}: {sum(c.passed for c in result.checks)}/{len(result.checks)} "
              f"passed, {time.perf_counter() - t0:.1f} s", flush=True)
    text = markdown(results)
    print(text)
    (args.out / "validation.json").write_text(json.dumps(
        {"quick": args.quick, "cases": [{"name": r.name, "checks": [c.row() for c in r.checks],
                                         "rate": r.rate} for r in results]}, indent=1))
    if args.docs:
        figures = args.docs.parent / "validation"
        figures.mkdir(exist_ok=True)
        for r in results:
            for fig in r.figures:
                (figures / fig).write_bytes((args.out / fig).read_bytes())
        from fsi.report.scripts import replace_generated

        replace_generated(args.docs, "validation", text)
    return 0 if all(c.passed for r in results for c in r.checks) else 1


if __name__ == "__main__":
    sys.exit(main())
