"""Whole-command time of `fsi run` on the paper scene against the imports it cannot avoid.

    scripts/fsi-env python benchmarks/command_time.py [--repeats 7] [--out DIR] [--docs FILE]

Interleaves, `repeats` times each (after one untimed run of each, so the JIT cache is warm):
the bare imports (dolfinx with its PETSc layer, ufl, basix, gmsh, petsc4py, mpi4py), the
whole `fsi run demos/microchannel_2d.toml` as a user types it (fields written, its error
estimate made: a second solve on the coarser mesh), and the same without the estimate. Prints
the medians, the difference of the run without the estimate from the imports (the project's
own cost: meshing, forms, solve, results, pictures; the bound is on it), what the estimate
adds, and the run's own split from summary.json (build, solve, output, estimate); writes
command_time.json and, with --docs, its table in docs/performance.md. Interleaving makes the
difference robust to the machine's load drifting during the run; the spread says how noisy
it was.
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
    plain = ["fsi", "run", str(SCENE), "--quiet", "--out", str(out / "plain"),
             "--set", "solver.error_estimate=off"]
    commands = {"bare": bare, "run": run, "plain": plain}
    for cmd in commands.values():  # warm: JIT cache, page cache, font-free pictures
        _timed(cmd)
    times = {k: [] for k in commands}
    for _ in range(repeats):
        for k, cmd in commands.items():
            times[k].append(_timed(cmd))
    summary = json.loads((out / "run" / "summary.json").read_text())
    med = {k: statistics.median(v) for k, v in times.items()}
    return {
        "repeats": repeats,
        "bare_imports_s": med["bare"],
        "fsi_run_s": med["run"],
        "fsi_run_without_estimate_s": med["plain"],
        "difference_s": med["plain"] - med["bare"],
        "estimate_adds_s": med["run"] - med["plain"],
        "target_difference_s": TARGET_S,
        "spread_s": {k: [min(v), max(v)] for k, v in times.items()},
        "run_split_s": {k: summary[f"{k}_time_s"]
                        for k in ("build", "solve", "output", "estimate")},
        "run_wall_in_process_s": summary["wall_time_s"],
    }


def table(r: dict) -> str:
    split = r["run_split_s"]
    return "\n".join([
        "| what | median | range |", "|---|---|---|",
        f"| bare imports (dolfinx, ufl, basix, gmsh, petsc4py, mpi4py) | "
        f"{r['bare_imports_s']:.2f} s | {r['spread_s']['bare'][0]:.2f}–"
        f"{r['spread_s']['bare'][1]:.2f} s |",
        f"| `fsi run demos/microchannel_2d.toml` (whole command, fields written, its error "
        f"estimate made) | {r['fsi_run_s']:.2f} s | {r['spread_s']['run'][0]:.2f}–"
        f"{r['spread_s']['run'][1]:.2f} s |",
        f"| the same with `--set solver.error_estimate=off` | "
        f"{r['fsi_run_without_estimate_s']:.2f} s | {r['spread_s']['plain'][0]:.2f}–"
        f"{r['spread_s']['plain'][1]:.2f} s |",
        f"| difference without the estimate: the project's own cost (target ≤ "
        f"{r['target_difference_s']:.1f} s) | {r['difference_s']:.2f} s | |",
        f"| what the error estimate adds | {r['estimate_adds_s']:.2f} s | |",
        "",
        f"Inside the run with its estimate (summary.json of the last one): build "
        f"{split['build']:.2f} s, solve {split['solve']:.2f} s, output {split['output']:.2f} s, "
        f"estimate {split['estimate']:.2f} s; {r['repeats']} interleaved runs of each.",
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
