"""Luo & Pedley 2007 at Re = 300 (paper Appendix C2): the beam model against Timoshenko's
clamped beam, then finite walls t = 0.01H-0.1H against the beam model."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .report import CaseResult, Check, plot_wall_shapes
from .scenes import load, solved

SCENE = "demos/luo_pedley_2007.toml"


def timoshenko_check() -> Check:
    """No flow, a tiny uniform load: the clamped plane-strain Timoshenko beam's centre
    deflection q L^4/(384 E'I) + q L^2/(8 k G A) (E' = 4G for nu = 0.5, k = 5/6)."""
    from fsi.report.observables import observables

    q = 1.5e-4
    scene = load(SCENE, {"wall.model": "beam", "fluid.inlet_velocity": 0.0,
                         "load.external_pressure": q, "sweep.parameter": "",
                         "sweep.values": [], "mesh.truncate": True})
    g, G = scene.geometry, scene.wall.youngs_modulus / 3
    exact = q * g.L**4 / (384 * 4 * G * g.t**3 / 12) + q * g.L**2 / (8 * 5 / 6 * G * g.t)
    solver = solved(scene)
    value = observables(solver.disc)["max_deflection"]
    solver.problem.destroy()
    return Check("beam model, no flow: clamped Timoshenko beam, centre deflection (m)", exact,
                 value, 1e-3, note="load 1.5e-4 Pa: deflection 1 % of t")


def run(out: Path, quick: bool) -> CaseResult:
    from fsi.report.observables import membrane_profile, observables

    checks = [timoshenko_check()]
    if quick:
        return CaseResult("Luo & Pedley 2007: finite walls and the beam model", checks)
    H = 0.01
    rows, curves = [], []
    for k in (0.01, 0.05, 0.1):
        shapes = {}
        for model in ("neo-hookean", "beam"):
            solver = solved(load(SCENE, {"geometry.t": k * H, "wall.model": model}))
            obs = observables(solver.disc)
            shapes[model] = (*membrane_profile(solver.disc, deformed=True), obs)
            solver.problem.destroy()
        (Xs, ds, os_), (Xb, db, ob) = shapes["neo-hookean"], shapes["beam"]
        diff = float(np.max(np.abs(np.interp(Xb, Xs, ds) - db))) / H
        rows.append(f"| {k:g} H | {os_['min_gap'] / H:.4f} | {ob['min_gap'] / H:.4f} | "
                    f"{(ob['min_gap'] - os_['min_gap']) / os_['min_gap']:+.2%} | {diff:.2e} | "
                    f"{os_['pressure_drop']:.4f} | {ob['pressure_drop']:.4f} |")
        curves.append((k, Xs, ds, Xb, db))
    plot_wall_shapes(out / "luo_pedley_2007.png", [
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
