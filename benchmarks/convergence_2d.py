"""Mesh convergence of the paper scene's max_deflection under uniform refinement of the
default graded mesh, with the observed order and the Richardson-extrapolated value.

    scripts/fsi-env python benchmarks/convergence_2d.py [--levels 3] [--out results/bench]

Prints a table and writes convergence_2d.json. Level 2 is about 0.8 M dofs and 2.5 minutes.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

from mpi4py import MPI

from fsi import scene as scenes
from fsi.report.observables import observables
from fsi.solve import build, solve_scene

ROOT = Path(__file__).resolve().parents[1]


def main(levels: int = 3, out: str = "results/bench") -> dict:
    demo = scenes.load(ROOT / "demos" / "microchannel_2d.toml")
    rows = []
    for k in range(levels):
        t0 = time.perf_counter()
        solver = build(demo.with_value("mesh.refinement", k))
        solve_scene(solver)
        rows.append({"refinement": k, "dofs": solver.dofs,
                     "max_deflection": observables(solver.disc)["max_deflection"],
                     "time_s": time.perf_counter() - t0})
    result = {"rows": rows, "jit_cache": "warm after the first level"}
    if levels >= 3:
        d0, d1, d2 = (r["max_deflection"] for r in rows[-3:])
        ratio = (d1 - d0) / (d2 - d1)
        order = math.log2(ratio)
        extrapolated = d2 + (d2 - d1) / (ratio - 1)
        result.update(order=order, extrapolated=extrapolated,
                      default_error=abs(rows[0]["max_deflection"] - extrapolated) / extrapolated)
    if MPI.COMM_WORLD.rank == 0:
        print(f"{'level':>5} {'dofs':>9} {'max deflection (um)':>20} {'time (s)':>9}")
        for r in rows:
            print(f"{r['refinement']:5d} {r['dofs']:9d} {r['max_deflection'] * 1e6:20.5f} "
                  f"{r['time_s']:9.1f}")
        if "order" in result:
            print(f"observed order {result['order']:.2f}; Richardson "
                  f"{result['extrapolated'] * 1e6:.5f} um; default mesh error "
                  f"{result['default_error'] * 100:.4f} %")
        Path(out).mkdir(parents=True, exist_ok=True)
        (Path(out) / "convergence_2d.json").write_text(json.dumps(result, indent=2) + "\n")
    return result


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--levels", type=int, default=3)
    p.add_argument("--out", default="results/bench")
    a = p.parse_args()
    main(a.levels, a.out)
