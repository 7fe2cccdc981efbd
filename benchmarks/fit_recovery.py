"""How well `fsi fit` recovers a known Young's modulus: the paper scene's membrane profile
(E = 1.95 MPa, with its flow) sampled at 10 points, with 1 % noise (of the max deflection,
Gaussian) in 20 seeded trials and without noise, each fitted from E = 1.5 MPa. Counts how
often the 95 % interval holds the true E, the error without noise, and the time per fit.

    scripts/fsi-env python benchmarks/fit_recovery.py [--trials N] [--out DIR] [--docs FILE]

Prints a table, writes fit_recovery.json and, with --docs, the table in
docs/error_estimate.md. About 2 minutes.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

E_TRUE, E_START = 1.95e6, 1.5e6
POINTS, NOISE = 10, 0.01


def measure(trials: int) -> dict:
    from fsi.accuracy import data as measured
    from fsi.accuracy.fit import fit
    from fsi.accuracy.sensitivity import model_values
    from fsi.report.observables import membrane_profile
    from fsi.run import load_scene
    from fsi.solve import build, solve_scene

    scene = load_scene(ROOT / "demos" / "microchannel_2d.toml",
                       [f"wall.youngs_modulus={E_TRUE}"])
    solver = build(scene)
    solve_scene(solver)
    x = np.linspace(-0.45, 0.45, POINTS) * scene.geometry.L
    clean = model_values(solver.disc, "profile", x)
    d_max = membrane_profile(solver.disc)[1].max()
    start = scene.with_value("wall.youngs_modulus", E_START)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for seed in [None] + list(range(trials)):
            y = clean if seed is None else (
                clean + NOISE * d_max * np.random.default_rng(seed).standard_normal(POINTS))
            path = Path(tmp) / "profile.csv"
            path.write_text("x_m,deflection_m\n" + "".join(
                f"{float(a)!r},{float(b)!r}\n" for a, b in zip(x, y)))
            t0 = time.perf_counter()
            result = fit(start, measured.read(path, 1), ["wall.youngs_modulus"])
            elapsed = time.perf_counter() - t0
            E = result["parameters"]["wall.youngs_modulus"]
            lo, hi = E["interval95"]
            rows.append({"seed": seed, "E": E["value"], "low": lo, "high": hi,
                         "holds": lo <= E_TRUE <= hi, "error": E["value"] / E_TRUE - 1,
                         "iterations": result["iterations"], "time_s": elapsed,
                         "mesh_shift": result["discretisation"].get(
                             "relative_parameter_shift", {}).get("wall.youngs_modulus")})
            print(f"  seed {seed}: E = {E['value']:.6g} [{lo:.6g}, {hi:.6g}] "
                  f"{'holds' if rows[-1]['holds'] else 'MISSES'} the true E, "
                  f"{elapsed:.1f} s", flush=True)
    noisy = rows[1:]
    return {"true_E": E_TRUE, "start_E": E_START, "points": POINTS, "noise": NOISE,
            "rows": rows, "holds": sum(r["holds"] for r in noisy), "trials": len(noisy),
            "noise_free_error": rows[0]["error"],
            "median_time_s": float(np.median([r["time_s"] for r in rows]))}


def table(result: dict) -> str:
    noisy = result["rows"][1:]
    widths = [(r["high"] - r["low"]) / 2 / r["E"] for r in noisy]
    return "\n".join([
        f"`fsi fit` of Young's modulus to the paper scene's profile ({result['points']} "
        f"points, true E = {result['true_E'] / 1e6:g} MPa, start {result['start_E'] / 1e6:g} "
        "MPa, default mesh, with flow):", "",
        "| data | trials | 95 % interval holds the true E | error of E | interval half-width "
        "| mesh's shift of E | time per fit |",
        "|---|---|---|---|---|---|---|",
        "| no noise | 1 | - (no residual: an interval of zero width) | "
        f"{result['noise_free_error']:+.1e} | - | {result['rows'][0]['mesh_shift']:+.1e} | "
        f"{result['rows'][0]['time_s']:.1f} s |",
        f"| {result['noise']:.0%} noise | {result['trials']} | {result['holds']} of "
        f"{result['trials']} | rms {np.sqrt(np.mean([r['error']**2 for r in noisy])):.1e} | "
        f"median {np.median(widths):.1e} | {noisy[0]['mesh_shift']:+.1e} | median "
        f"{np.median([r['time_s'] for r in noisy]):.1f} s |"])


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--trials", type=int, default=20)
    p.add_argument("--out", type=Path, default=ROOT / "results" / "fit_recovery")
    p.add_argument("--docs", type=Path, default=None)
    p.add_argument("--table-only", action="store_true",
                   help="redo the table from the last run's fit_recovery.json")
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    if args.table_only:
        import json

        result = json.loads((args.out / "fit_recovery.json").read_text())
    else:
        result = measure(args.trials)
    from fsi.report.scripts import publish

    publish(result, table(result), args.out / "fit_recovery.json", args.docs, "fit-recovery")
    return result


if __name__ == "__main__":
    main()
