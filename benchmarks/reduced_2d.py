"""The plane channel's reduced model (fsi.reduced.beam: a clamped Timoshenko beam that
stretches, over lubrication flow) against the 2D FSI solve, on the paper's device and walls
thinner and thicker than it; writes results/reduced_2d/reduced_2d.json and, with --docs, the
tables of docs/reduced_2d.md.

    scripts/fsi-env python benchmarks/reduced_2d.py [--smoke] [--out DIR] [--docs F]
    make reduced-2d

Every case is one `fsi run` sweep; its summary.json carries the reduced model's answer at the
same values (`reduced_model.sweep`), so the two are compared row by row.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import time
import tomllib
from pathlib import Path

from fsi.report.scripts import markdown_table as table
from fsi.report.scripts import publish

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "demos" / "microchannel_2d.toml"
PE = [0.0, 2e3, 4e3, 6e3, 8e3]
# (name, overrides, the swept key and values): the wall's bending stiffness goes as t^3, so
# the thin and thick walls' pressures are scaled to deflect them about as far.
CASES = [
    ("paper device (t/L = 0.06)", {}, "load.external_pressure", PE),
    ("thin wall (t = 20 um, t/L = 0.02; flow and pressures / 27)",
     {"geometry.t": 20e-6, "fluid.inlet_velocity": 6.6e-3 / 27},
     "load.external_pressure", [p / 27 for p in PE]),
    ("thick wall (t = 120 um, t/L = 0.12)", {"geometry.t": 120e-6},
     "load.external_pressure", [p * 8 for p in PE]),
    ("flow rate, pe = 8 kPa", {}, "fluid.inlet_velocity", [0.0, 2.2e-3, 4.4e-3, 6.6e-3]),
    ("inlet pressure 3 kPa held", {"fluid.inlet_pressure": 3e3},
     "load.external_pressure", PE),
    ("compressible wall (nu = 0.45)", {"wall.poisson_ratio": 0.45},
     "load.external_pressure", PE),
    ("the solve's own beam wall (wall.model = beam)", {"wall.model": "beam"},
     "load.external_pressure", PE),
]
SMOKE = {"mesh.membrane_cells": 1, "geometry.Lu": 2e-3, "geometry.Ld": 2e-3}


def run_case(out: Path, sets: dict, key: str, values: list[float]) -> dict:
    cmd = ["fsi", "run", str(PAPER), "--out", str(out), "--quiet", "--no-fields",
           "--set", f"sweep.parameter={json.dumps(key)}",
           "--set", f"sweep.values={json.dumps(values)}",
           "--set", "solver.error_estimate=\"off\""]
    for k, v in sets.items():
        cmd += ["--set", f"{k}={json.dumps(v)}"]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True)
    summary = json.loads((out / "summary.json").read_text())
    summary["wall_s"] = time.perf_counter() - t0
    return summary


def signed(r: dict) -> float:
    """The wall's largest deflection (µm), into the channel > 0, out of it < 0."""
    inward, outward = r["max_deflection"], r.get("max_outward_deflection") or 0.0
    return 1e6 * (inward if inward >= outward else -outward)


def over_the_wall(r: dict, scene: dict) -> float:
    """The pressure drop less the rigid ducts' (plane Poiseuille at the row's flow rate): the
    part across the wall segment, which the model's lubrication describes."""
    g = scene["geometry"]
    ducts = 12 * scene["fluid"]["viscosity"] * r["flow_rate"] * (g["Lu"] + g["Ld"]) / g["H"]**3
    return r["pressure_drop"] - ducts


def compare(summary: dict, scene: dict) -> list[dict]:
    reduced = {r["value"]: r for r in summary["reduced_model"]["sweep"]}
    rows = []
    for r in summary["sweep"]:
        m = reduced.get(r["value"], {})
        row = {"value": r["value"], "fsi_deflection_um": signed(r),
               "fsi_dp_Pa": r["pressure_drop"], "fsi_wall_dp_Pa": over_the_wall(r, scene),
               "fsi_q_m2_s": r["flow_rate"]}
        if m.get("status") == "ok":
            row.update(model_deflection_um=signed(m), model_dp_Pa=m["pressure_drop"],
                       slope=m["max_slope"],
                       model_wall_dp_Pa=over_the_wall(m, scene), model_q_m2_s=m["flow_rate"])
            for a, b, name in (("model_deflection_um", "fsi_deflection_um", "deflection_err"),
                               ("model_dp_Pa", "fsi_dp_Pa", "dp_err"),
                               ("model_wall_dp_Pa", "fsi_wall_dp_Pa", "wall_dp_err"),
                               ("model_q_m2_s", "fsi_q_m2_s", "q_err")):
                if abs(row[b]) > 1e-12 * max(1.0, abs(row[a])):
                    row[name] = 100 * (row[a] / row[b] - 1)
        else:
            row["model"] = m.get("status", "-")
        rows.append(row)
    return rows


COLUMNS = [("value", "value"), ("slope", "model's max slope"),
           ("fsi_deflection_um", "FSI deflection µm"),
           ("model_deflection_um", "model µm"), ("deflection_err", "err %"),
           ("fsi_dp_Pa", "FSI Δp Pa"), ("model_dp_Pa", "model Pa"), ("dp_err", "err %"),
           ("fsi_wall_dp_Pa", "FSI Δp over the wall Pa"), ("wall_dp_err", "err %"),
           ("fsi_q_m2_s", "FSI q m²/s"), ("q_err", "q err %")]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help="two cases on a coarse, short mesh")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "reduced_2d")
    ap.add_argument("--docs", type=Path, default=None)
    args = ap.parse_args(argv)
    report = {"cases": []}
    for k, (name, sets, key, values) in enumerate(CASES[:2] if args.smoke else CASES):
        s = run_case(args.out / f"case{k}", {**sets, **(SMOKE if args.smoke else {})},
                     key, values)
        block = s["reduced_model"]
        scene = tomllib.loads((args.out / f"case{k}" / "scene.toml").read_text())
        case = {"name": name, "sweep_parameter": key, "rows": compare(s, scene),
                "fsi_solve_s": s["solve_time_s"], "model_s": block["time_s"],
                "outside_validity": block.get("outside_validity", [])}
        report["cases"].append(case)
    args.out.mkdir(parents=True, exist_ok=True)
    publish(report, docs_text(report), args.out / "reduced_2d.json", args.docs, "reduced-2d")
    return 0


def docs_text(report: dict) -> str:
    parts = []
    for case in report["cases"]:
        parts += ["", f"**{case['name']}** (`{case['sweep_parameter']}`; the FSI solve "
                  f"{case['fsi_solve_s']:.2f} s for the sweep, the model "
                  f"{case['model_s'] * 1e3:.0f} ms)", "", table(case["rows"], COLUMNS)]
        if case["outside_validity"]:
            parts += ["", "The model's own check at the last value: "
                      + "; ".join(case["outside_validity"]) + "."]
    return "\n".join(parts + [""])


if __name__ == "__main__":
    raise SystemExit(main())
