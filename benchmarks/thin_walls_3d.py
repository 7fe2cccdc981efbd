"""3D thin walls: which discretisation of a thin, nearly incompressible plate converges, and at
what cost. Candidates measured against each other on one machine in one run:

- P2/P1 tetrahedra on a uniform triangulation extruded through t (the earlier default);
- Q2/Q1 hexahedra, structured, graded toward the clamped edges (mesh.edge_factor), at fixed
  edge factor 8 under plane-cell refinement, and under nested refinement (mesh.refinement
  splits every cell: the family whose observed order is the discretisation's own), two
  layers through t;
- three layers, edge factor 16 (the demo's from 2026-12-23), under plane-cell refinement;
- the power grading (mesh.edge_grading = 'power', beta = 2: the demo's since 2026-12-24) under
  nested refinement from 4 plane cells and one layer (every count doubled, the end cells four
  times smaller), and with the demo's three layers under plane-cell refinement;
against the thin clamped square plate's Kirchhoff coefficient (t/a = 0.02, small deflection,
nu = 0.495 and the incompressible u-pi wall nu = 0.5), and the wide membrane (W = 6 mm = 6L,
pe = 10 kPa, the paper's material) against the 2D plane-strain model (refined twice).

    scripts/fsi-env python benchmarks/thin_walls_3d.py [--quick] [--out DIR] [--docs FILE]

Each case runs in its own process (peak memory is its own); prints a table, writes
thin_walls_3d.json and, with --docs, the table in docs/performance.md.
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MEMBRANE = ROOT / "demos" / "membrane_3d.toml"
PAPER = ROOT / "demos" / "microchannel_2d.toml"
ALPHA = 0.00126532  # clamped square plate, Kirchhoff (Timoshenko)
E, T, A = 2e6, 20e-6, 1e-3

TET = {"mesh.cell_type": "tetrahedron", "mesh.membrane_cells": 2}
GEOMETRIC = {"mesh.cell_type": "hexahedron", "mesh.edge_grading": "geometric"}
HEX = {**GEOMETRIC, "mesh.edge_factor": 8.0, "mesh.membrane_cells": 2}
LAYERS3 = {**GEOMETRIC, "mesh.edge_factor": 16.0, "mesh.membrane_cells": 3}
POWER = {"mesh.cell_type": "hexahedron", "mesh.edge_grading": "power",
         "mesh.grading_exponent": 2.0}
POWER3 = {**POWER, "mesh.membrane_cells": 3}
DEFAULT = "power grading, 3 layers (demo)"
PLATE_CASES = (
    [("tetrahedra", n, {**TET, "mesh.plane_cells": n}) for n in (8, 16, 32)]
    + [("geometric, edge factor 8", n, {**HEX, "mesh.plane_cells": n}) for n in (4, 8, 16)]
    + [("geometric, nested from 2 cells", r, {**HEX, "mesh.plane_cells": 2,
                                              "mesh.refinement": r}) for r in (0, 1, 2)]
    + [("geometric, 3 layers, edge factor 16", n, {**LAYERS3, "mesh.plane_cells": n})
       for n in (4, 8, 16)]
    + [("power, nested from 4 cells, 1 layer", r, {**POWER, "mesh.plane_cells": 4,
                                                   "mesh.membrane_cells": 1,
                                                   "mesh.refinement": r}) for r in (0, 1, 2)]
    + [(DEFAULT, n, {**POWER3, "mesh.plane_cells": n}) for n in (12, 16, 20, 28)]
)
WIDE_CASES = ([("tetrahedra", 16, {**TET, "mesh.plane_cells": 16})]
              + [("geometric, edge factor 8", n, {**HEX, "mesh.plane_cells": n})
                 for n in (4, 8, 16)]
              + [("geometric, 3 layers, edge factor 16", n, {**LAYERS3, "mesh.plane_cells": n})
                 for n in (4, 6, 8)]
              + [(DEFAULT, n, {**POWER3, "mesh.plane_cells": n}) for n in (12, 16, 20)])
QUICK = {"plate": [PLATE_CASES[0], PLATE_CASES[3], PLATE_CASES[12], PLATE_CASES[13],
                   PLATE_CASES[14]],
         "wide": [WIDE_CASES[7]]}


def plate_overrides(nu: float) -> tuple[dict, float, float]:
    D = E * T**3 / (12 * (1 - nu**2))
    q = 0.05 * T * D / (ALPHA * A**4)  # deflection t/20: the small-deflection limit
    return ({"geometry.t": T, "geometry.W": A, "geometry.L": A, "wall.poisson_ratio": nu,
             "wall.youngs_modulus": E, "load.external_pressure": q}, D, q)


WIDE = {"geometry.W": 6e-3, "wall.youngs_modulus": 2e6, "wall.poisson_ratio": 0.495,
        "load.external_pressure": 10e3}


def child(scene: str, overrides: dict) -> dict:
    """One solve in this process: max deflection, dofs, time, peak memory."""
    from fsi import scene as scenes
    from fsi.report.observables import observables
    from fsi.solve import build, solve_scene

    s = scenes.apply_overrides(scenes.load(scene), overrides)
    t0 = time.perf_counter()
    solver = build(s)
    solve_scene(solver)
    return {"max_deflection": observables(solver.disc)["max_deflection"],
            "dofs": solver.dofs, "time_s": time.perf_counter() - t0,
            "peak_memory_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def run_child(scene: Path, overrides: dict) -> dict:
    cmd = [sys.executable, __file__, "--child", str(scene), json.dumps(overrides)]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def measure(quick: bool) -> dict:
    plate_cases = QUICK["plate"] if quick else PLATE_CASES
    wide_cases = QUICK["wide"] if quick else WIDE_CASES
    rows = []
    for nu in (0.495, 0.5):
        base, D, q = plate_overrides(nu)
        for family, n, mesh in plate_cases:
            r = run_child(MEMBRANE, {**base, **mesh})
            alpha = r["max_deflection"] * D / (q * A**4)
            rows.append({"case": "plate", "nu": nu, "family": family, "n": n, **r,
                         "alpha": alpha, "error": alpha / ALPHA - 1})
            print(f"  plate nu={nu} {family:32s} {n:3d}: {r['dofs']:7d} dofs "
                  f"{r['time_s']:6.1f} s  error {alpha / ALPHA - 1:+.3%}", flush=True)
    plane = {k: v for k, v in WIDE.items() if k != "geometry.W"}  # the 2D wall is as wide
    reference = run_child(PAPER, {**plane, "fluid.inlet_velocity": 0.0, "mesh.refinement": 2})
    for family, n, mesh in wide_cases:
        r = run_child(MEMBRANE, {**WIDE, **mesh})
        error = r["max_deflection"] / reference["max_deflection"] - 1
        rows.append({"case": "wide", "family": family, "n": n, **r, "error": error})
        print(f"  wide {family:32s} {n:3d}: {r['dofs']:7d} dofs {r['time_s']:6.1f} s  "
              f"error {error:+.3%}", flush=True)
    return {"rows": rows, "wide_reference_2d_m": reference["max_deflection"],
            "quick": quick}


def table(result: dict) -> str:
    lines = ["Thin clamped square plate (t/a = 0.02, small deflection) against Kirchhoff "
             "theory, and the wide membrane (W = 6L, 10 kPa) against the 2D plane-strain "
             f"model ({result['wide_reference_2d_m'] * 1e6:.3f} µm, refined twice); one core:",
             "", "| case | ν | mesh | cells / refinement | dofs | time | peak memory | error |",
             "|---|---|---|---|---|---|---|---|"]
    for r in result["rows"]:
        nu = f"{r['nu']:g}" if "nu" in r else "0.495"
        what = "plate" if r["case"] == "plate" else "wide membrane"
        lines.append(f"| {what} | {nu} | {r['family']} | {r['n']} | {r['dofs']:,} | "
                     f"{r['time_s']:.1f} s | {r['peak_memory_mb']:.0f} MB | "
                     f"{r['error']:+.3%} |")
    orders = nested_orders(result["rows"])
    if orders:
        lines += ["", "Observed order of the nested families (log2 of the ratio of successive "
                  "differences of alpha, refinement 0-1-2): " + "; ".join(orders) + "."]
    return "\n".join(lines)


def nested_orders(rows: list[dict]) -> list[str]:
    out = []
    for family in dict.fromkeys(r["family"] for r in rows if "nested" in r["family"]):
        for nu in (0.495, 0.5):
            a = [r["alpha"] for r in rows if r["family"] == family and r.get("nu") == nu]
            if len(a) == 3 and a[2] != a[1]:
                out.append(f"{family}, ν = {nu:g}: "
                           f"{math.log2(abs(a[1] - a[0]) / abs(a[2] - a[1])):.2f}")
    return out


def main(argv=None) -> dict:
    if argv is None and len(sys.argv) > 1 and sys.argv[1] == "--child":
        print(json.dumps(child(sys.argv[2], json.loads(sys.argv[3]))))
        return {}
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help="a few coarse cases (smoke test)")
    p.add_argument("--out", type=Path, default=ROOT / "results" / "thin_walls_3d")
    p.add_argument("--docs", type=Path, default=None)
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    result = measure(args.quick)
    from fsi.report.scripts import publish

    publish(result, table(result), args.out / "thin_walls_3d.json", args.docs, "thin-walls-3d")
    return result


if __name__ == "__main__":
    main()
