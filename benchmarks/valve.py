"""The 2D valve (demos/valve_2d.toml): its closing curve, the closing pressure's mesh
convergence, and how far each mesh motion and contact gap carry it; writes docs/valve.md.

    scripts/fsi-env python benchmarks/valve.py [--smoke] [--out results/valve] [--docs F]
    make valve

Closing pressure: where the membrane first touches (the floor's penalty starts to push), by
inverse interpolation of min_gap(pe) over the sweep values before contact
(fsi.report.contact.closing_pressure); the convergence runs sweep densely around it.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEMO = ROOT / "demos" / "valve_2d.toml"
NEAR = [0.0, 10e3, 16e3, 20e3, 21e3, 22e3, 22.5e3, 23e3, 23.5e3, 24e3, 24.5e3, 25e3]
MESHES = [("coarse (membrane_cells 1)", {"mesh.membrane_cells": 1}),
          ("default", {}),
          ("refinement 1", {"mesh.refinement": 1})]
# How far the demo's sweep goes, by (solver.mesh_motion, wall.contact_gap, solver.stiffening):
# the demo's first; then the neo-Hookean mesh motion (with the Poisson ratio 0 that serves it
# best here) at the default gap and at the larger ones it needs (3 %: the demo before).
NEO = {"solver.mesh_motion": "hyperelastic", "solver.mesh_poisson_ratio": 0.0}
GAPS = [({}, 0.005, 0.0), ({}, 0.03, 0.0), (NEO, 0.005, 0.0), (NEO, 0.005, 0.5),
        (NEO, 0.01, 0.5), (NEO, 0.02, 0.5), (NEO, 0.03, 0.5)]
# Past 3 times: the demo swept on until it stops, and with a 3.9 times softer wall.
BEYOND = [("demo", {"sweep.values": [0.0, 10e3, 20e3, 23e3, 26e3, 30e3, 40e3, 50e3, 60e3,
                                      70e3, 75e3, 80e3, 85e3, 90e3]}),
          ("wall.youngs_modulus = 0.5e6", {
              "wall.youngs_modulus": 0.5e6,
              "sweep.values": [0.0, 4e3, 6e3, 7e3, 8e3, 9e3, 10e3, 12e3, 14e3, 16e3, 18e3,
                               20e3, 22e3, 24e3, 26e3]})]
SMOKE = {"mesh.membrane_cells": 1, "geometry.Lu": 2e-3, "geometry.Ld": 2e-3,
         "sweep.values": [0.0, 15e3, 21e3, 23e3, 30e3]}
# The flow against a mesh with every cell halved, up to where that mesh goes (its smaller cells
# at the wall's clamped corners stop it at 46.6 kPa); the other runs without the demo's error
# estimate, which doubles a run.
REFINED_TO = 45e3
NO_ESTIMATE = {"solver.error_estimate": "off"}


def fsi_run(out: Path, sets: dict, ranks: int = 1, demo: Path = DEMO) -> tuple[dict, float]:
    """`fsi run demo` with `sets` in a process: (its summary, the wall time)."""
    cmd = (["mpirun", "-n", str(ranks)] if ranks > 1 else []) + [
        "fsi", "run", str(demo), "--out", str(out), "--quiet", "--no-fields"]
    for k, v in sets.items():
        cmd += ["--set", f"{k}={json.dumps(v)}"]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=False)
    return json.loads((out / "summary.json").read_text()), time.perf_counter() - t0


def reach(out: Path, sets: dict) -> dict:
    """How far `fsi run` of the demo with `sets` goes: the last value it reached, its closing
    pressure, their ratio, the least gap and what stopped it."""
    s, _ = fsi_run(out, sets)
    reached = s["sweep"][-1]["value"] if s["converged"] else s.get("last_converged")
    closing = s.get("closing_pressure")
    return {"converged": s["converged"], "reached_Pa": reached, "closing_pressure_Pa": closing,
            "reached_over_closing": reached / closing if closing and reached else None,
            "min_gap_m": min((r["min_gap"] for r in s["sweep"]), default=None),
            "reason": s.get("reason"), "solve_time_s": s["solve_time_s"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "valve")
    ap.add_argument("--docs", type=Path, default=None)
    args = ap.parse_args(argv)
    out = args.out
    report: dict = {}

    # The demo as it is: the closing curve.
    base = SMOKE if args.smoke else {}  # every run on the smoke's coarse mesh and sweep
    s, wall = fsi_run(out / "demo", base)
    curve = [{"control_pressure_Pa": r["value"], "flow_rate_m2_s": r["flow_rate"],
              "estimated_error_flow": r.get("error_flow_rate"),
              "min_gap_m": r["min_gap"], "contact_length_m": r.get("contact_length"),
              "contact_force_N_m": r.get("contact_force")} for r in s["sweep"]]
    # Lubrication through the contact, an estimate: Q = g^3 dp / (12 eta l) for the gap g
    # held over the contact length l with the whole pressure drop dp across it (the gap is
    # a little larger toward the contact's ends, and a little of dp is spent outside it).
    lubrication = s.get("lubrication_flow")
    report["demo"] = {"converged": s["converged"], "closing_pressure_Pa":
                      s.get("closing_pressure"), "leakage_m2_s": s.get("leakage"),
                      "lubrication_m2_s": lubrication,
                      "solve_time_s": s["solve_time_s"], "wall_time_s": wall,
                      "dofs": s["dofs"], "newton_iterations": s["newton_iterations"],
                      "curve": curve}
    print(f"demo: converged {s['converged']}, closing pressure {s.get('closing_pressure')}, "
          f"solve {s['solve_time_s']:.1f} s")

    # The flow on a mesh with every cell halved: how far from converged the demo's is.
    if not args.smoke:
        values = [r["control_pressure_Pa"] for r in curve if r["control_pressure_Pa"] <= REFINED_TO]
        fine, _ = fsi_run(out / "refinement_1", {"mesh.refinement": 1, "sweep.values": values,
                                                  **NO_ESTIMATE})
        refined = {r["value"]: r["flow_rate"] for r in fine["sweep"]}
        for row in curve:
            q = refined.get(row["control_pressure_Pa"])
            row["refined_flow_m2_s"] = q
            row["vs_refined_percent"] = (None if q is None
                                         else 100.0 * (row["flow_rate_m2_s"] - q) / q)
        report["demo"]["refined_dofs"] = fine["dofs"]
        report["demo"]["refined_solve_time_s"] = fine["solve_time_s"]

    # The same on two MPI ranks: every reported number alike.
    if not args.smoke:
        s2, _ = fsi_run(out / "demo_2_ranks", base, ranks=2)
        keys = ["closing_pressure", "leakage", "contact_length", "contact_force",
                "max_deflection", "flow_rate"]
        report["demo"]["two_ranks_max_relative_difference"] = max(
            abs(s2[k] - s[k]) / abs(s[k]) for k in keys)
        report["demo"]["two_ranks_solve_time_s"] = s2["solve_time_s"]

    # The closing pressure on three meshes, swept densely around it.
    conv = []
    for label, sets in MESHES[:2] if args.smoke else MESHES:
        s, wall = fsi_run(out / label.split()[0], {"sweep.values": NEAR, **base, **sets,
                                                   **NO_ESTIMATE})
        conv.append({"mesh": label, "dofs": s["dofs"], "closing_pressure_Pa":
                     s.get("closing_pressure"), "converged": s["converged"],
                     "solve_time_s": s["solve_time_s"]})
        print(conv[-1])
    finest = conv[-1]["closing_pressure_Pa"]  # (the smoke's: the default mesh)
    for row in conv:
        p = row["closing_pressure_Pa"]
        row["vs_finest_percent"] = (None if p is None or finest is None
                                    else 100.0 * (p - finest) / finest)
    report["closing_pressure_convergence"] = conv

    # The mesh motion and the contact gap: how far the sweep goes, where it closes.
    gaps = []
    for law, gap, chi in GAPS[:1] if args.smoke else GAPS:
        sets = {**base, **law, "wall.contact_gap": gap, "solver.stiffening": chi, **NO_ESTIMATE}
        name = law.get("solver.mesh_motion", "spine")
        gaps.append({"mesh_motion": name, "contact_gap": gap, "stiffening": chi,
                     **reach(out / f"gap_{gap}_{name}_chi_{chi}", sets)})
        print(gaps[-1])
    report["contact_gap"] = gaps
    if not args.smoke:
        report["beyond"] = [{"run": label, **reach(out / f"beyond_{k}", {**sets, **NO_ESTIMATE})}
                            for k, (label, sets) in enumerate(BEYOND)]
        print(report["beyond"])
    out.mkdir(parents=True, exist_ok=True)
    (out / "valve.json").write_text(json.dumps(report, indent=1))
    if args.docs:
        write_docs(args.docs, report)
    return 0


REACH_COLUMNS = [("contact_gap", "contact gap / H"), ("stiffening", "stiffening"),
                 ("converged", "whole sweep"), ("reached_Pa", "reached (Pa)"),
                 ("closing_pressure_Pa", "closing pressure (Pa)"),
                 ("reached_over_closing", "reached / closing"), ("min_gap_m", "least gap (m)"),
                 ("reason", "stopped by"), ("solve_time_s", "solve s")]


def write_docs(path: Path, report: dict) -> None:
    from fsi.report.scripts import cell as _fmt
    from fsi.report.scripts import markdown_table as table

    demo = report["demo"]
    text = path.read_text() if path.exists() else ""
    begin, end = "<!-- valve:begin -->", "<!-- valve:end -->"
    block = "\n".join([
        begin, "",
        f"Demo (default mesh, {demo['dofs']} dofs): converged {_fmt(demo['converged'])}, "
        f"closing pressure {_fmt(demo['closing_pressure_Pa'])} Pa, leakage at the last value "
        f"{_fmt(demo['leakage_m2_s'])} m^2/s (lubrication through the contact, "
        f"g^3 p_in / (12 eta l): {_fmt(demo['lubrication_m2_s'])} m^2/s), "
        f"{demo['newton_iterations']} Newton iterations, "
        f"solve {demo['solve_time_s']:.1f} s (whole `fsi run` {demo['wall_time_s']:.1f} s)."
        + (f" On 2 MPI ranks every reported number is the same to "
           f"{demo['two_ranks_max_relative_difference']:.1e} (relative; solve "
           f"{demo['two_ranks_solve_time_s']:.1f} s)."
           if "two_ranks_max_relative_difference" in demo else ""),
        "", "Closing curve (the flow's estimated relative error from the run's coarse solve; "
        + (f"refinement 1: every cell halved, {demo['refined_dofs']} dofs, solve "
           f"{demo['refined_solve_time_s']:.0f} s, swept to {REFINED_TO:g} Pa):"
           if "refined_dofs" in demo else "no refinement in the smoke run):"), "",
        table(demo["curve"], [("control_pressure_Pa", "control pressure (Pa)"),
                              ("flow_rate_m2_s", "flow rate (m^2/s)"),
                              ("estimated_error_flow", "estimated error"),
                              ("refined_flow_m2_s", "refinement 1"),
                              ("vs_refined_percent", "vs refinement 1 (%)"),
                              ("min_gap_m", "min gap (m)"),
                              ("contact_length_m", "contact length (m)"),
                              ("contact_force_N_m", "contact force (N/m)")]),
        "", "Closing pressure against the mesh (sweep 0 ... 25 kPa, dense around closure; no "
        "error estimate):", "",
        table(report["closing_pressure_convergence"],
              [("mesh", "mesh"), ("dofs", "dofs"), ("closing_pressure_Pa", "closing pressure (Pa)"),
               ("vs_finest_percent", "vs the finest (%)"), ("solve_time_s", "solve s")]),
        "", "The mesh motion and the contact gap (the demo's sweep to 70 kPa; mesh motion: "
        "solver.mesh_motion, 'hyperelastic' with solver.mesh_poisson_ratio = 0; stiffening: "
        "solver.stiffening; no error estimate):", "",
        table(report["contact_gap"], [("mesh_motion", "mesh motion")] + REACH_COLUMNS),
        *(["", "Past 3 times its closing pressure (the demo swept on until it stops):", "",
           table(report["beyond"], [("run", "run")] + REACH_COLUMNS[2:])]
          if "beyond" in report else []),
        "", end,
    ])
    if begin in text:
        text = text[:text.index(begin)] + block + text[text.index(end) + len(end):]
    else:
        text += "\n" + block + "\n"
    path.write_text(text)


if __name__ == "__main__":
    sys.exit(main())
