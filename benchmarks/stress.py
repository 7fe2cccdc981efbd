"""Stress matrix: hard scenes, one row each, every one run by `fsi run` in its own process.

    scripts/fsi-env python benchmarks/stress.py [--quick] [--out results/stress]
                                                [--docs docs/robustness.md]
    make stress

A row is a scene with overrides (often a sweep toward the hard end) and a goal. It prints one
line per row (scene, parameter reached, converged or the reason it stopped, Newton iterations,
min mesh Jacobian and shape quality, min gap / H, wall time, goal) and writes stress.json and,
with --docs, the table in docs/robustness.md. `--quick` runs coarse versions (the CI subset).
Exit code 1 if any row misses its goal.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional

ROOT = Path(__file__).resolve().parents[1]
PAPER = "demos/microchannel_2d.toml"
LUO_PEDLEY = "demos/luo_pedley_2007.toml"
COARSE = {"mesh.membrane_cells": 1, "mesh.fluid_cells": 1, "mesh.corner_factor": 2.0}
CHANNEL_3D = "demos/channel_3d.toml"
WIDE_3D = {"geometry.W": 3e-3, "mesh.plane_cells": 4}


def values(start: float, stop: float, n: int) -> list[float]:
    return [start + (stop - start) * k / (n - 1) for k in range(n)]


def sweep(key: str, vals: list[float], method: str = "natural") -> dict:
    return {"sweep.parameter": key, "sweep.values": vals, "sweep.method": method}


@dataclass
class Row:
    name: str
    scene: str
    overrides: dict
    goal: str  # in words, for the table
    check: Callable[[dict, dict], bool]  # (summary, all summaries by name) -> goal met
    ranks: int = 1
    quick: Optional[dict] = None  # overrides for --quick (None: not in the quick subset)
    result: dict = field(default_factory=dict)


def gap_at_most(fraction: float):
    return lambda s, _all: s["min_gap"] is not None and s["min_gap"] <= fraction * s["H"]


def reached_end(s, _all) -> bool:
    return bool(s["converged"])


def close_to(other: str, rtol: float):
    def check(s, all_summaries):
        ref = all_summaries.get(other, {}).get("max_deflection")
        mine = s.get("max_deflection")
        return bool(s["converged"]) and ref is not None and mine is not None and \
            abs(mine - ref) <= rtol * abs(ref)

    return check


CORNERS_2 = {"mesh.corner_factor": 2.0}
ROWS = [
    Row("collapse with flow (pe to 90 kPa, corner factor 2)", PAPER,
        {**CORNERS_2, **sweep("load.external_pressure", values(10e3, 90e3, 9))},
        "min gap <= 5 % of H", gap_at_most(0.05),
        quick={**CORNERS_2, **sweep("load.external_pressure", values(10e3, 90e3, 5))}),
    Row("collapse with flow, default mesh (pe to 72 kPa)", PAPER,
        sweep("load.external_pressure", values(8e3, 72e3, 17)),
        "stops with a reason past 50 kPa (corner cells, see below)",
        lambda s, _all: not s["converged"] and (s.get("reached") or 0) >= 50e3),
    Row("collapse with flow, Laplace mesh law first", PAPER,
        {"solver.mesh_motion": "laplace", **sweep("load.external_pressure", values(8e3, 40e3, 9))},
        "reaches 40 kPa (falls back to stiffer laws)", reached_end,
        quick={"solver.mesh_motion": "laplace",
               **sweep("load.external_pressure", values(8e3, 40e3, 5))}),
    Row("collapse without flow (solid only), pe to 20 kPa", PAPER,
        {**CORNERS_2, "fluid.inlet_velocity": 0.0,
         **sweep("load.external_pressure", values(4e3, 20e3, 5))},
        "min gap <= 5 % of H", gap_at_most(0.05),
        quick={**COARSE, "fluid.inlet_velocity": 0.0,
               **sweep("load.external_pressure", values(4e3, 20e3, 5))}),
    Row("Re = 300, Luo & Pedley channel, t = 0.05 H", LUO_PEDLEY, {},
        "reaches Re = 300", reached_end,
        quick={"mesh.fluid_cells": 3, "mesh.membrane_cells": 1}),
    Row("very thin wall t = 0.01 H, Re = 300", LUO_PEDLEY, {"geometry.t": 1e-4},
        "reaches Re = 300", reached_end),
    Row("soft wall E = 0.1 MPa (pe to 2 kPa)", PAPER,
        {"wall.youngs_modulus": 1e5, **sweep("load.external_pressure", values(250, 2e3, 8))},
        "reaches 2 kPa", reached_end,
        quick={**COARSE, "wall.youngs_modulus": 1e5,
               **sweep("load.external_pressure", values(500, 2e3, 4))}),
    Row("paper scene (reference for the rows below)", PAPER, {}, "converges", reached_end,
        quick=COARSE),
    Row("compressible neo-Hookean nu = 0.495", PAPER, {"wall.poisson_ratio": 0.495},
        "within 2 % of nu = 0.5", close_to("paper scene (reference for the rows below)", 0.02),
        quick={**COARSE, "wall.poisson_ratio": 0.495}),
    Row("coarse mesh m1 f1 c2", PAPER, COARSE, "within 1 % of the default mesh",
        close_to("paper scene (reference for the rows below)", 0.01)),
    Row("fine mesh (refinement 2)", PAPER, {"mesh.refinement": 2},
        "within 0.1 % of the default mesh",
        close_to("paper scene (reference for the rows below)", 1e-3)),
    Row("2 MPI ranks", PAPER, {}, "same max deflection as 1 rank (1e-8)",
        close_to("paper scene (reference for the rows below)", 1e-8), ranks=2, quick=COARSE),
    Row("3D channel, W = 3 mm, 4 plane cells, pe to 16 kPa with flow", CHANNEL_3D,
        {**WIDE_3D, **sweep("load.external_pressure", values(4e3, 16e3, 4))},
        "reaches 16 kPa (fails near 17 kPa: uniform layers across H)", reached_end),
    Row("3D channel, pe = 8 kPa (reference for the row below)", CHANNEL_3D,
        {"load.external_pressure": 8e3}, "converges", reached_end),
    Row("3D channel, pe = 8 kPa, 2 MPI ranks", CHANNEL_3D, {"load.external_pressure": 8e3},
        "same max deflection as 1 rank (1e-8)",
        close_to("3D channel, pe = 8 kPa (reference for the row below)", 1e-8), ranks=2),
]


def run_row(row: Row, out: Path, quick: bool) -> dict:
    overrides = row.quick if quick else row.overrides
    cmd = ["fsi", "run", row.scene, "--out", str(out), "--no-fields", "--quiet"]
    for key, value in overrides.items():
        cmd += ["--set", f"{key}={json.dumps(value)}"]
    if row.ranks > 1:
        cmd = ["mpirun", "-n", str(row.ranks)] + cmd
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    summary_path = out / "summary.json"
    if not summary_path.exists():  # the run did not even start: a bug, say what happened
        tail = (proc.stderr.strip().splitlines() or ["(no output)"])[-1]
        return {"converged": False, "reason": f"exit {proc.returncode}: {tail}",
                "wall_s": wall, "max_deflection": None, "min_gap": None, "H": None}
    s = json.loads(summary_path.read_text())
    rows = s.get("sweep") or []
    scene = _scene_values(out)
    last = rows[-1] if rows else s
    reached = rows[-1]["value"] if rows else (scene["value"] if s["converged"] else None)
    return {
        "converged": bool(s["converged"]),
        "reason": s.get("reason") or ("converged" if s["converged"] else "stopped"),
        "parameter": s.get("sweep_parameter") or "",
        "reached": reached,
        "newton_iterations": s["newton_iterations"],
        "min_mesh_jacobian": last.get("min_mesh_jacobian"),
        "min_mesh_quality": last.get("min_mesh_quality"),
        "max_deflection": s.get("max_deflection"),
        "min_gap": s.get("min_gap"),
        "H": scene["H"],
        "dofs": s["dofs"],
        "mesh_motion": s.get("mesh_motion"),
        "fallbacks": s.get("mesh_motion_fallbacks") or [],
        "wall_s": wall,
        "exit_code": proc.returncode,
    }


def _scene_values(out: Path) -> dict:
    import tomllib

    scene = tomllib.loads((out / "scene.toml").read_text())
    return {"H": scene["geometry"]["H"],
            "value": scene["load"]["external_pressure"]}


def _fmt(x, spec):
    return "–" if x is None else format(x, spec)


def table(rows: list[Row]) -> str:
    lines = ["| scene | parameter reached | status | Newton its | min det F | min quality | "
             "min gap / H | dofs | wall s | goal | met |", "|" + "---|" * 11]
    for row in rows:
        r = row.result
        status = "converged" if r["converged"] else f"stopped: {r['reason']}"
        if r.get("fallbacks"):
            laws = " → ".join([r["fallbacks"][0]["from"]] + [f["to"] for f in r["fallbacks"]])
            status += f" (mesh law {laws})"
        reached = f"{r.get('parameter') or 'pe'} = {_fmt(r.get('reached'), '.6g')}"
        gap = None if r["min_gap"] is None else r["min_gap"] / r["H"]
        lines.append(
            f"| {row.name} | {reached} | {status} | {r.get('newton_iterations', '–')} | "
            f"{_fmt(r.get('min_mesh_jacobian'), '.3f')} | {_fmt(r.get('min_mesh_quality'), '.3f')} | "
            f"{_fmt(gap, '.4f')} | {r.get('dofs', '–')} | {r['wall_s']:.1f} | {row.goal} | "
            f"{'yes' if r['met'] else '**no**'} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--out", type=Path, default=ROOT / "results" / "stress")
    p.add_argument("--docs", type=Path, default=None)
    p.add_argument("--quick", action="store_true", help="coarse versions (the CI subset)")
    p.add_argument("--only", default="", help="run only the rows whose name contains this "
                   "(and the reference rows they compare with); no --docs update")
    args = p.parse_args(argv)
    rows = [r for r in ROWS if r.quick is not None] if args.quick else ROWS
    if args.only:
        rows = [r for r in rows if args.only in r.name or "reference" in r.name]
        args.docs = None
    done: dict[str, dict] = {}
    for k, row in enumerate(rows):
        row.result = run_row(row, args.out / f"row{k:02d}", args.quick)
        row.result["met"] = bool(row.check(row.result, done))
        done[row.name] = row.result
        r = row.result
        print(f"{row.name:46s} {'ok ' if r['met'] else 'NO '} "
              f"{'converged' if r['converged'] else r['reason']:40s} {r['wall_s']:6.1f} s",
              flush=True)
    text = table(rows)
    print(text)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "stress.json").write_text(json.dumps(
        {"quick": args.quick, "rows": [{"name": r.name, "scene": r.scene, "overrides":
                                        r.quick if args.quick else r.overrides, "goal": r.goal,
                                        **r.result} for r in rows]}, indent=1))
    if args.docs:
        from fsi.report.scripts import replace_generated

        replace_generated(args.docs, "stress", text)
    return 0 if all(r.result["met"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
