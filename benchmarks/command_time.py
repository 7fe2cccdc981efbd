"""Whole-command time of `fsi run` on the paper scene against the imports it cannot avoid.

    scripts/fsi-env python benchmarks/command_time.py [--repeats 7] [--out DIR] [--docs FILE]

Interleaves, `repeats` times each (after one untimed run of each, so the JIT cache is warm):
the bare imports (dolfinx with its PETSc layer, ufl, basix, gmsh, petsc4py, mpi4py) and the
whole `fsi run demos/microchannel_2d.toml` as a user types it (fields written). Prints the
medians, their difference (the project's own cost: meshing, forms, solve, results, pictures),
and the run's own split from summary.json (build, solve, output); writes command_time.json and,
with --docs, its table in docs/performance.md. Interleaving makes the difference robust to
the machine's load drifting during the run; the spread says how noisy it was.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "demos" / "microchannel_2d.toml"
BARE = ("import dolfinx, dolfinx.fem.petsc, ufl, basix, gmsh; "
        "from petsc4py import PETSc; from mpi4py import MPI")
TARGET_S = 0.5  # the bound on the difference


def _timed(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def measure(repeats: int, out: Path) -> dict:
    bare = [sys.executable, "-c", BARE]
    run = ["fsi", "run", str(SCENE), "--quiet", "--out", str(out / "run")]
    for cmd in (bare, run):  # warm: JIT cache, page cache, font-free pictures
        _timed(cmd)
    times = {"bare": [], "run": []}
    for _ in range(repeats):
        times["bare"].append(_timed(bare))
        times["run"].append(_timed(run))
    summary = json.loads((out / "run" / "summary.json").read_text())
    med = {k: statistics.median(v) for k, v in times.items()}
    return {
        "repeats": repeats,
        "bare_imports_s": med["bare"],
        "fsi_run_s": med["run"],
        "difference_s": med["run"] - med["bare"],
        "target_difference_s": TARGET_S,
        "spread_s": {k: [min(v), max(v)] for k, v in times.items()},
        "run_split_s": {k: summary[f"{k}_time_s"] for k in ("build", "solve", "output")},
        "run_wall_in_process_s": summary["wall_time_s"],
    }


def table(r: dict) -> str:
    split = r["run_split_s"]
    return "\n".join([
        "| what | median | range |", "|---|---|---|",
        f"| bare imports (dolfinx, ufl, basix, gmsh, petsc4py, mpi4py) | "
        f"{r['bare_imports_s']:.2f} s | {r['spread_s']['bare'][0]:.2f}–"
        f"{r['spread_s']['bare'][1]:.2f} s |",
        f"| `fsi run demos/microchannel_2d.toml` (whole command, fields written) | "
        f"{r['fsi_run_s']:.2f} s | {r['spread_s']['run'][0]:.2f}–"
        f"{r['spread_s']['run'][1]:.2f} s |",
        f"| difference: the project's own cost (target ≤ {r['target_difference_s']:.1f} s) | "
        f"{r['difference_s']:.2f} s | |",
        "",
        f"Inside the run (summary.json of the last one): build {split['build']:.2f} s, solve "
        f"{split['solve']:.2f} s, output {split['output']:.2f} s; {r['repeats']} interleaved "
        "runs of each.",
    ])


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--out", type=Path, default=ROOT / "results" / "command_time")
    p.add_argument("--docs", type=Path, default=None)
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    result = measure(args.repeats, args.out)
    from fsi.report.scripts import publish

    publish(result, table(result), args.out / "command_time.json", args.docs, "command-time")
    return result


if __name__ == "__main__":
    main()
