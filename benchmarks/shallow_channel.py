"""Shallow PDMS channel whose roof the flow bulges (demos/shallow_channel_3d.toml): the full 3D
FSI beside the reduced model (fsi.reduced) and the plate-lubrication closed form of Christov
et al. (2018).

    scripts/fsi-env python benchmarks/shallow_channel.py [--coarse] [--out results/shallow]
                                                         [--docs docs/shallow_channel.md]
    make shallow

1. Mesh convergence of the 3D solve at the demo's largest flow rate: in-plane cells halved
   twice (the layers through H and t apart), observed order, Richardson value.
2. The demo's flow-controlled Delta p-Q sweep (8 flow rates) and a pressure-controlled one:
   3D, reduced model (plate sections with the rigid duct's side-wall drag), closed form; the
   time of each.
3. The local check at mid-length: the 3D roof across the width against the clamped plate's
   shape for the local pressure.
   The roof alone (no flow) under a uniform pressure: the mesh's and the stretching's share.
4. How they differ as L/W, t/W and H/W vary, and with walls = 'block'.
5. Gervais et al.'s (2006) fit coefficient alpha: predicted by the plate model, and fitted to
   the 3D sweep.
6. 1 against 2 MPI ranks (the demo mesh, largest flow rate).
Prints the tables, writes shallow.json and shallow.png; with --docs the tables replace the
generated block of that file. --coarse: a smoke version (what the tests run).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
DEMO = ROOT / "demos" / "shallow_channel_3d.toml"

# In-plane meshes (plane_cells, length_cells), each halving the other's cells.
SERIES = [(8, 4), (16, 8), (32, 16)]
# Geometry variations at one bulge: (label, overrides).
VARIATIONS = [
    ("L/W = 5", {"geometry.L": 5e-3}),
    ("L/W = 10", {"geometry.L": 10e-3}),
    ("L/W = 20 (demo)", {}),
    ("L/W = 40", {"geometry.L": 40e-3}),
    ("t/W = 0.05", {"geometry.t": 50e-6}),
    ("t/W = 0.1", {"geometry.t": 100e-6}),
    ("H/W = 0.01", {"geometry.H": 10e-6}),
    ("H/W = 0.05", {"geometry.H": 50e-6}),
    ("walls = block", {"geometry.walls": "block"}),
]
TARGET_BULGE = 0.2  # of H, at the inlet by the reduced model: where each variation is solved


def scene(**overrides):
    from fsi import scene as scenes

    return scenes.apply_overrides(scenes.load(DEMO), {"solver.error_estimate": "off",
                                                      **overrides})


def single(**overrides):
    return scene(**{"sweep.parameter": "", "sweep.values": [], **overrides})


def run(sc, folder: Path) -> tuple[dict, float]:
    from fsi.run import run as run_scene

    t0 = time.perf_counter()
    summary = run_scene(sc, folder, write_fields=False)
    return summary, time.perf_counter() - t0


def theory_dp(sc, Q: float) -> float:
    from fsi.reduced.model import theory_pressure_drop

    return theory_pressure_drop(sc, Q)


def convergence(out: Path, series, layers: bool = True) -> dict:
    rows = []
    for plane, length in series:
        s, seconds = run(single(**{"mesh.plane_cells": plane, "mesh.length_cells": length}),
                         out / f"conv_{plane}_{length}")
        rows.append({"plane_cells": plane, "length_cells": length, "dofs": s["dofs"],
                     "pressure_drop": s["pressure_drop"],
                     "max_outward_deflection": s["max_outward_deflection"],
                     "seconds": seconds})
    doubled = []
    for key in ("mesh.fluid_cells", "mesh.membrane_cells") if layers else ():
        plane, length = series[min(1, len(series) - 1)]
        s, seconds = run(single(**{"mesh.plane_cells": plane, "mesh.length_cells": length,
                                   key: 2}), out / f"layers_{key.split('.')[1]}")
        doubled.append({"key": key, "value": 2, "dofs": s["dofs"],
                       "pressure_drop": s["pressure_drop"],
                       "max_outward_deflection": s["max_outward_deflection"]})
    result = {"rows": rows, "layers": doubled}
    if len(rows) >= 3:
        for q in ("pressure_drop", "max_outward_deflection"):
            a, b, c = (r[q] for r in rows[-3:])
            if (a - b) * (b - c) > 0 and abs(b - c) > 0:
                p = float(np.log2(abs(a - b) / abs(b - c)))
                result[f"order_{q}"] = p
                result[f"extrapolated_{q}"] = c + (c - b) / (2**p - 1)
    return result


def sweeps(out: Path, coarse: bool) -> dict:
    from fsi.reduced import model

    mesh = {"mesh.plane_cells": 8, "mesh.length_cells": 4} if coarse else {}
    flow_scene = scene(**mesh)
    if coarse:
        flow_scene = scene(**mesh, **{"sweep.values": flow_scene.sweep.values[-2:]})
    flow, flow_s = run(flow_scene, out / "sweep_flow")
    t0 = time.perf_counter()
    repeats = 20
    for _ in range(repeats):
        reduced = model.estimate(flow_scene)
    reduced_s = (time.perf_counter() - t0) / repeats
    W, H = flow_scene.geometry.W, flow_scene.geometry.H
    rows = []
    for r, m in zip(flow["sweep"], reduced["sweep"]):
        Q = r["value"] * W * H
        rows.append({"Q": Q, "dp_3d": r["pressure_drop"], "dp_reduced": m["pressure_drop"],
                     "dp_theory": m["theory_pressure_drop"],
                     "dp_rigid": 12 * flow_scene.fluid.viscosity * flow_scene.geometry.L * Q
                     / (W * H**3),
                     "bulge_3d": r["max_outward_deflection"],
                     "bulge_reduced": m["max_outward_deflection"],
                     "newton_iterations": r["newton_iterations"]})
    # Pressure control: the inlet held at the flow-controlled run's pressure drops.
    pressures = [r["dp_3d"] for r in rows]
    pressure_scene = scene(**mesh, **{"fluid.inlet_pressure": pressures[-1],
                                      "sweep.parameter": "fluid.inlet_pressure",
                                      "sweep.values": pressures})
    pressure, pressure_s = run(pressure_scene, out / "sweep_pressure")
    preduced = model.estimate(pressure_scene)
    prow = [{"dp": r["value"], "Q_3d": r["flow_rate"], "Q_reduced": m["flow_rate"],
             "Q_flow_controlled": f["Q"]}
            for r, m, f in zip(pressure["sweep"], preduced["sweep"], rows)]
    return {"flow": rows, "pressure": prow, "flow_seconds": flow_s,
            "flow_solve_seconds": flow["solve_time_s"], "pressure_seconds": pressure_s,
            "reduced_sweep_seconds": reduced_s, "dofs": flow["dofs"],
            "newton_iterations": flow["newton_iterations"], "folder": str(out / "sweep_flow")}


def local_check(folder: Path, sc) -> dict:
    """The roof across the width at x = 0 against the clamped plate under the local
    pressure: w(y) = p W^4 / (24 B) (1/4 - (y/W)^2)^2."""
    from fsi.report.plots import read_rows
    from fsi.theory.shallow_channel import bending_stiffness

    g, w = sc.geometry, sc.wall
    span = [r for r in read_rows(folder / "profile_spanwise.csv") if r["x_m"] == 0.0]
    along = read_rows(folder / "pressure_along.csv")
    p = float(np.interp(0.0, [r["x_m"] for r in along], [r["pressure_Pa"] for r in along]))
    y = np.array([r["y_m"] for r in span])
    bulge = -np.array([r["deflection_m"] for r in span])
    plate = p * g.W**4 / (24 * bending_stiffness(w.youngs_modulus, w.poisson_ratio, g.t)) \
        * (0.25 - (y / g.W) ** 2) ** 2
    return {"pressure_Pa": p, "y": y.tolist(), "bulge_3d": bulge.tolist(),
            "bulge_plate": plate.tolist(), "centre_ratio": float(bulge[0] / plate[0]),
            "shape_error": float(np.max(np.abs(bulge / bulge[0] - plate / plate[0])))}


def roof_alone(out: Path, sc, pressure: float) -> dict:
    """The 3D roof without flow under a uniform pressure on its underside, at the local
    pressure of the mid-length check and at 1/100 of it, against the clamped plate: the
    linear ratio is the discretisation's, the rest the roof's stretching (the plate theory
    is linear)."""
    from fsi.theory.shallow_channel import bending_stiffness

    g, w = sc.geometry, sc.wall
    plate = g.W**4 / (384 * bending_stiffness(w.youngs_modulus, w.poisson_ratio, g.t))
    mesh = {"mesh.plane_cells": sc.mesh.plane_cells, "mesh.length_cells": sc.mesh.length_cells}
    ratios = {}
    for name, p in (("linear", pressure / 100), ("at_local_pressure", pressure)):
        s, _ = run(single(**mesh, **{"fluid.inlet_velocity": 0.0,
                                     "load.underside_pressure": p}), out / f"roof_{name}")
        ratios[name] = s["max_outward_deflection"] / (plate * p)
    return ratios


def variations(out: Path, coarse: bool) -> list[dict]:
    from fsi.reduced import model

    chosen = VARIATIONS[2:3] if coarse else VARIATIONS
    mesh = {"mesh.plane_cells": 8, "mesh.length_cells": 4} if coarse else {}
    rows = []
    for label, overrides in chosen:
        sc = single(**mesh, **overrides)
        # The inlet velocity that bulges the roof by TARGET_BULGE H by the reduced model.
        from fsi.scene import apply_overrides

        lo, hi = 1e-9, 1.0
        for _ in range(60):
            mid = (lo * hi) ** 0.5
            r = model.solve(apply_overrides(sc, {"fluid.inlet_velocity": mid}))
            ok = r["status"] == "ok" and r["max_outward_deflection"] < TARGET_BULGE * sc.geometry.H
            lo, hi = (mid, hi) if ok else (lo, mid)
        sc = apply_overrides(sc, {"fluid.inlet_velocity": lo})
        s, seconds = run(sc, out / f"variation_{len(rows)}")
        plate = model.solve(sc, wall="plate")
        strip = model.solve(sc, wall="strip")
        Q = s["flow_rate"]
        rows.append({"label": label, "inlet_velocity": lo, "dofs": s["dofs"],
                     "seconds": seconds, "dp_3d": s["pressure_drop"],
                     "dp_plate": plate["pressure_drop"], "dp_strip": strip["pressure_drop"],
                     "dp_theory": theory_dp(sc, Q) if sc.geometry.walls == "roof" else None,
                     "bulge_3d": s["max_outward_deflection"],
                     "bulge_plate": plate["max_outward_deflection"],
                     "bulge_strip": strip["max_outward_deflection"],
                     "outside_validity": plate["outside_validity"]})
    return rows


def gervais(rows: list[dict], sc) -> dict:
    """Gervais et al.: h = H + alpha W p / E, so Q L = E / (48 eta alpha) [(H + alpha W dp /
    E)^4 - H^4]. The plate model predicts alpha = (1 - nu^2) (W/t)^3 / 60 (its Delta p^2 term);
    fitted to the 3D Delta p-Q points by least squares on Q."""
    from scipy.optimize import least_squares

    g, w, eta = sc.geometry, sc.wall, sc.fluid.viscosity
    E, nu = w.youngs_modulus, w.poisson_ratio
    predicted = (1 - nu**2) * (g.W / g.t) ** 3 / 60.0
    Q = np.array([r["Q"] for r in rows])
    dp = np.array([r["dp_3d"] for r in rows])

    def model(alpha):
        return E / (48 * eta * alpha * g.L) * ((g.H + alpha * g.W * dp / E) ** 4 - g.H**4)

    fit = least_squares(lambda a: (model(a[0]) - Q) / Q, [predicted])
    return {"predicted": predicted, "fitted": float(fit.x[0]),
            "rms": float(np.sqrt(np.mean(fit.fun**2)))}


def ranks() -> dict:
    """The demo's largest flow rate on 1 and 2 ranks (fresh processes)."""
    out = {}
    for n in (1, 2):
        folder = Path("/tmp") / f"fsi_shallow_ranks_{n}"
        cmd = ["mpirun", "-n", str(n), sys.executable, "-m", "fsi.cli", "run", str(DEMO),
               "--set", "sweep.parameter=", "--set", "sweep.values=[]", "--set",
               "mesh.plane_cells=8", "--set", "mesh.length_cells=4", "--out", str(folder),
               "--no-fields", "--quiet"]
        if n == 1:
            cmd = cmd[3:]
        done = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
        if done.returncode:
            raise RuntimeError(done.stderr)
        out[n] = json.loads((folder / "summary.json").read_text())
    return {q: abs(out[2][q] / out[1][q] - 1) for q in ("pressure_drop", "flow_rate",
                                                        "max_outward_deflection")}


def tables(result: dict) -> str:
    c, s = result["convergence"], result["sweeps"]
    lines = ["### Mesh convergence (largest flow rate, one layer through H and t)", "",
             "| plane cells | length cells | dofs | Δp (Pa) | bulge (µm) | solve (s) |",
             "|---|---|---|---|---|---|"]
    for r in c["rows"]:
        lines.append(f"| {r['plane_cells']} | {r['length_cells']} | {r['dofs']} | "
                     f"{r['pressure_drop']:.5f} | {r['max_outward_deflection'] * 1e6:.4f} | "
                     f"{r['seconds']:.0f} |")
    if "order_pressure_drop" in c:
        ref = c["extrapolated_pressure_drop"]
        demo = c["rows"][1]["pressure_drop"]
        lines += ["", f"Observed order: Δp {c['order_pressure_drop']:.2f}, bulge "
                  f"{c.get('order_max_outward_deflection', float('nan')):.2f}; "
                  f"Richardson Δp {ref:.5f} Pa; the demo mesh (16, 8) is "
                  f"{demo / ref - 1:+.3%} from it."]
    for r in c["layers"]:
        base = c["rows"][min(1, len(c["rows"]) - 1)]
        dp = r["pressure_drop"] / base["pressure_drop"] - 1
        bulge = r["max_outward_deflection"] / base["max_outward_deflection"] - 1
        lines.append(f"{r['key']} = 2 (plane 16, length 8): Δp {dp:+.3%}, bulge {bulge:+.3%}.")
    lines += ["", f"### Δp–Q, flow-controlled ({s['dofs']} dofs, {s['newton_iterations']} "
              f"Newton iterations, whole sweep {s['flow_seconds']:.0f} s of which solve "
              f"{s['flow_solve_seconds']:.0f} s; reduced model's sweep "
              f"{s['reduced_sweep_seconds'] * 1e3:.1f} ms)", "",
              "| Q (nl/s) | Δp 3D (Pa) | Δp reduced | Δp theory | Δp rigid | 3D vs theory | "
              "reduced vs theory | 3D vs reduced | bulge 3D / reduced (µm) |",
              "|---|---|---|---|---|---|---|---|---|"]
    for r in s["flow"]:
        lines.append(f"| {r['Q'] * 1e12:.3f} | {r['dp_3d']:.4f} | {r['dp_reduced']:.4f} | "
                     f"{r['dp_theory']:.4f} | {r['dp_rigid']:.4f} | "
                     f"{r['dp_3d'] / r['dp_theory'] - 1:+.2%} | "
                     f"{r['dp_reduced'] / r['dp_theory'] - 1:+.2%} | "
                     f"{r['dp_3d'] / r['dp_reduced'] - 1:+.2%} | "
                     f"{r['bulge_3d'] * 1e6:.3f} / {r['bulge_reduced'] * 1e6:.3f} |")
    lines += ["", f"### Pressure-controlled ({s['pressure_seconds']:.0f} s)", "",
              "| Δp (Pa) | Q 3D (nl/s) | Q reduced | Q flow-controlled run | "
              "3D vs flow-controlled | 3D vs reduced |", "|---|---|---|---|---|---|"]
    for r in s["pressure"]:
        lines.append(f"| {r['dp']:.4f} | {r['Q_3d'] * 1e12:.4f} | {r['Q_reduced'] * 1e12:.4f} | "
                     f"{r['Q_flow_controlled'] * 1e12:.4f} | "
                     f"{r['Q_3d'] / r['Q_flow_controlled'] - 1:+.1e} | "
                     f"{r['Q_3d'] / r['Q_reduced'] - 1:+.2%} |")
    loc = result["local"]
    roof = result["roof_alone"]
    lines += ["", f"### Mid-length cross-section: local pressure {loc['pressure_Pa']:.4f} Pa; "
              f"3D centre bulge / clamped plate's {loc['centre_ratio']:.4f}; largest difference "
              f"of the normalised shapes {loc['shape_error']:.2%}. The roof alone (no flow) "
              f"under that pressure, uniform: {roof['at_local_pressure']:.4f} of the plate's "
              f"bulge; under 1/100 of it: {roof['linear']:.4f} (the mesh's share; the rest is "
              "the roof's stretching, which the linear plate leaves out).", "",
              "### Geometry variations (each at the flow rate that bulges the roof by 0.2 H at "
              "the inlet by the reduced model)", "",
              "| case | dofs | Δp 3D (Pa) | Δp plate | Δp strip | Δp theory | 3D vs theory | "
              "3D vs plate | 3D vs strip | bulge 3D / plate / strip (µm) | outside validity |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in result["variations"]:
        th = r["dp_theory"]
        theory = f"{th:.4f} | {r['dp_3d'] / th - 1:+.2%}" if th else "- | -"
        lines.append(
            f"| {r['label']} | {r['dofs']} | {r['dp_3d']:.4f} | {r['dp_plate']:.4f} | "
            f"{r['dp_strip']:.4f} | {theory} | {r['dp_3d'] / r['dp_plate'] - 1:+.2%} | "
            f"{r['dp_3d'] / r['dp_strip'] - 1:+.2%} | {r['bulge_3d'] * 1e6:.3f} / "
            f"{r['bulge_plate'] * 1e6:.3f} / {r['bulge_strip'] * 1e6:.3f} | "
            f"{'; '.join(r['outside_validity']) or '-'} |")
    gv = result["gervais"]
    lines += ["", f"Gervais et al.'s α: predicted by the plate model {gv['predicted']:.1f}, "
              f"fitted to the 3D sweep {gv['fitted']:.1f} (rms misfit of Q {gv['rms']:.1e})."]
    if result.get("ranks"):
        lines.append("1 vs 2 ranks (relative): " + ", ".join(
            f"{k} {v:.1e}" for k, v in result["ranks"].items()) + ".")
    return "\n".join(lines)


def plot(result: dict, path: Path) -> None:
    from fsi.report.plots import finish, pyplot

    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4))
    s = result["sweeps"]
    Q = [r["Q"] * 1e12 for r in s["flow"]]
    ax = axes[0]
    ax.plot(Q, [r["dp_3d"] for r in s["flow"]], "o", label="3D FSI (flow-controlled)")
    ax.plot([r["Q_3d"] * 1e12 for r in s["pressure"]], [r["dp"] for r in s["pressure"]], "x",
            label="3D FSI (pressure-controlled)")
    ax.plot(Q, [r["dp_reduced"] for r in s["flow"]], "-", label="reduced model")
    ax.plot(Q, [r["dp_theory"] for r in s["flow"]], "--", label="Christov et al. (2018)")
    ax.plot(Q, [r["dp_rigid"] for r in s["flow"]], ":k", label="rigid, plane Poiseuille")
    ax.set_xlabel("Q [nl/s]")
    ax.set_ylabel("Δp [Pa]")
    ax = axes[1]
    ax.plot(Q, [100 * (r["dp_3d"] / r["dp_theory"] - 1) for r in s["flow"]], "o-",
            label="3D vs theory")
    ax.plot(Q, [100 * (r["dp_reduced"] / r["dp_theory"] - 1) for r in s["flow"]], "s-",
            label="reduced vs theory")
    ax.set_xlabel("Q [nl/s]")
    ax.set_ylabel("Δp difference [%]")
    loc = result["local"]
    ax = axes[2]
    ax.plot(np.array(loc["y"]) * 1e3, np.array(loc["bulge_3d"]) * 1e6, "o", ms=3,
            label="3D roof at x = 0")
    ax.plot(np.array(loc["y"]) * 1e3, np.array(loc["bulge_plate"]) * 1e6, "-",
            label="clamped plate, local p")
    ax.set_ylabel("bulge [µm]")
    ax.set_xlabel("y [mm]")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    finish(fig, axes[:2], path, "Q [nl/s]", legend_size=7)


def main(out: str = "results/shallow", docs: str | None = None, coarse: bool = False) -> dict:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    result = {"convergence": convergence(out, SERIES[:1] if coarse else SERIES,
                                         layers=not coarse)}
    result["sweeps"] = sweeps(out, coarse)
    sc = scene(**({"mesh.plane_cells": 8, "mesh.length_cells": 4} if coarse else {}))
    result["local"] = local_check(Path(result["sweeps"]["folder"]), sc)
    result["roof_alone"] = roof_alone(out, sc, result["local"]["pressure_Pa"])
    result["variations"] = variations(out, coarse)
    result["gervais"] = gervais(result["sweeps"]["flow"], sc)
    result["ranks"] = None if coarse else ranks()
    result["seconds"] = time.perf_counter() - t0
    text = tables(result)
    from fsi.report.scripts import publish

    publish(result, text, out / "shallow.json", Path(docs) if docs else None, "shallow")
    plot(result, out / "shallow.png")
    if docs:
        target = Path(docs).parent / Path(docs).stem / "shallow.png"
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes((out / "shallow.png").read_bytes())
    return result


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/shallow")
    parser.add_argument("--docs", default=None)
    parser.add_argument("--coarse", action="store_true")
    args = parser.parse_args()
    main(args.out, args.docs, args.coarse)
