"""How good the error estimate is: on each benchmark family, the run's own estimate
(solver.error_estimate = "on", at the demo mesh) against the true error, measured against a
published value (Turek & Hron) or, where there is none, against the Richardson extrapolation
of finer meshes of the same family (every cell halved, observed order from the last three).
Also the observed order of each family, which is what Device.order should be, and the
estimate's cost against the run's.

    scripts/fsi-env python benchmarks/error_estimate.py [--quick] [--out DIR] [--docs FILE]

Prints a table, writes error_estimate.json and, with --docs, the table in
docs/error_estimate.md. About 7 minutes (--quick: the paper scene alone, 20 s).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from fsi.theory.references import TUREK_HRON  # noqa: E402

# Turek & Hron (2006), CFD2 (Re = 100, steady): drag and lift on cylinder and flag.
CFD2 = {"drag": 136.7, "lift": 10.53}


@dataclass(frozen=True)
class Family:
    name: str
    scene: str  # demo scene, relative to the checkout
    overrides: dict
    finer: list  # overrides of the finer meshes, each with every cell halved
    published: dict = field(default_factory=dict)  # quantity -> published value
    quantities: tuple = ("max_deflection", "pressure_drop")


FAMILIES = [
    Family("paper scene (2D channel, 8 kPa)", "demos/microchannel_2d.toml", {},
           [{"mesh.membrane_cells": 4, "mesh.fluid_cells": 4},
            {"mesh.membrane_cells": 8, "mesh.fluid_cells": 8}]),
    Family("Turek-Hron FSI1", "demos/turek_fsi1.toml", {},
           [{"mesh.refinement": 1}],
           {k: v for k, (v, _) in TUREK_HRON["fsi1"].items()},
           ("displacement_A_x", "displacement_A_y", "drag", "lift")),
    Family("Turek-Hron CFD2 (Re = 100)", "demos/turek_cfd1.toml",
           {"fluid.inlet_velocity": 1.0}, [{"mesh.refinement": 1}], CFD2, ("drag", "lift")),
    # The two-layer mesh (the demo's until 2026-12-23): its coarse mesh, itself and its
    # refinement are one nested family, whose extrapolation is the reference. The demo's three
    # layers coarsen to one (not nested): docs/error_estimate.md has their estimate measured
    # against the 2D model instead.
    Family("3D membrane, W = L = 1 mm, 10 kPa", "demos/membrane_3d.toml",
           {"geometry.W": 1e-3, "mesh.membrane_cells": 2, "mesh.plane_cells": 16,
            "mesh.edge_factor": 8.0, "mesh.edge_grading": "geometric"},
           [{"mesh.refinement": 1}], {}, ("max_deflection",)),
]


def solve(scene) -> dict:
    from fsi.report.observables import observables
    from fsi.solve import build, solve_scene

    t0 = time.perf_counter()
    solver = build(scene)
    solve_scene(solver)
    out = observables(solver.disc)
    out.update(dofs=solver.dofs, time_s=time.perf_counter() - t0)
    solver.problem.destroy()
    return out


def observed_order(a: float, b: float, c: float) -> float:
    """From three meshes, each with every cell halved: log2 |a - b| / |b - c|."""
    if b == c or a == b:
        return math.nan
    return math.log2(abs(a - b) / abs(b - c))


def measure_family(fam: Family) -> dict:
    from fsi.run import load_scene, run

    scene = load_scene(ROOT / fam.scene, [f"{k}={json.dumps(v)}" for k, v in
                                          {**fam.overrides,
                                           "solver.error_estimate": "on"}.items()])
    with tempfile.TemporaryDirectory() as tmp:
        summary = run(scene, Path(tmp), write_fields=False)
    est = summary["error_estimate"]
    plain = _with(scene, {"solver.error_estimate": "off"})
    finer = [solve(_with(plain, o)) for o in fam.finer]
    rows = []
    p_dev = est["order"]
    for q in fam.quantities:
        if q not in est["relative"]:
            continue
        Q = _value(summary, q)
        series = [est["coarse"][q], Q] + [f[q] for f in finer]
        p = observed_order(*series[-3:])
        extrapolated = series[-1] + (series[-1] - series[-2]) / (2**p - 1)
        # Against the published value where there is one (it carries its own uncertainty,
        # 0.1-0.5 % for Turek & Hron), and always against the family's own finer meshes.
        reference = fam.published.get(q, extrapolated)
        true = abs(Q - reference) / abs(reference)
        own = abs(Q - extrapolated) / abs(extrapolated)
        estimate = est["relative"][q]
        rows.append({"quantity": q, "value": Q, "reference": reference,
                     "source": "published" if q in fam.published else "extrapolated",
                     "extrapolated": extrapolated, "true_error": true, "own_error": own,
                     "estimate": estimate, "observed_order": p,
                     "ratio": estimate / true if true > 0 else math.inf,
                     "own_ratio": estimate / own if own > 0 else math.inf, "series": series})
    return {"family": fam.name, "dofs": summary["dofs"], "coarse_dofs": est["coarse_dofs"],
            "order": p_dev, "run_s": summary["build_time_s"] + summary["solve_time_s"],
            "estimate_s": est["time_s"], "cost_fraction": est["cost_fraction"],
            "finer_dofs": [f["dofs"] for f in finer], "rows": rows}


def _with(scene, overrides: dict):
    from fsi.scene import apply_overrides

    return apply_overrides(scene, overrides)


def _value(summary: dict, q: str) -> float:
    if q.startswith("displacement_"):
        name, axis = q[len("displacement_"):-2], q[-1]
        return summary[f"displacement_{name}"]["xy".index(axis)]
    return summary[q]


def _ratio(r: float) -> str:
    return f"{r:.2f}" + ("" if 0.5 <= r <= 2.0 else " (outside 0.5-2)")


def table(result: dict) -> str:
    lines = ["| family | quantity | dofs (coarse) | estimate | true error (reference) | "
             "estimate / true | error against its own finer meshes | estimate / that | "
             "observed order | estimate cost |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for fam in result["families"]:
        for r in fam["rows"]:
            lines.append(
                f"| {fam['family']} | {r['quantity']} | {fam['dofs']:,} "
                f"({fam['coarse_dofs']:,}) | {r['estimate']:.2e} | {r['true_error']:.2e} "
                f"({r['source']}) | {_ratio(r['ratio'])} | {r['own_error']:.2e} | "
                f"{_ratio(r['own_ratio'])} | {r['observed_order']:.2f} | "
                f"{fam['estimate_s']:.2f} s = {fam['cost_fraction']:.0%} |")
    lines += ["", "Orders assumed (Device.order): " + ", ".join(
        f"{f['family']} {f['order']:g}" for f in result["families"]) + ". Finer meshes: "
        "every cell halved once more than the demo mesh (the paper scene: twice); the "
        "observed order is that of the coarse, demo and finer meshes (the paper scene: the "
        "last three)."]
    return "\n".join(lines)


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help="the paper scene alone")
    p.add_argument("--out", type=Path, default=ROOT / "results" / "error_estimate")
    p.add_argument("--docs", type=Path, default=None)
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    families = FAMILIES[:1] if args.quick else FAMILIES
    result = {"families": []}
    for fam in families:
        r = measure_family(fam)
        result["families"].append(r)
        for row in r["rows"]:
            print(f"  {fam.name}: {row['quantity']} estimate {row['estimate']:.2e} true "
                  f"{row['true_error']:.2e} ratio {row['ratio']:.2f}", flush=True)
    from fsi.report.scripts import publish

    publish(result, table(result), args.out / "error_estimate.json", args.docs,
            "error-estimate")
    return result


if __name__ == "__main__":
    main()
