"""The 3D valve over a rectangular duct (demos/valve_3d.toml): its closing curve — flow,
contact area, width and force against the control pressure — and the closing pressure and
the flow past closure on three meshes; the same valve over a rounded duct
(demos/valve_3d_rounded.toml): its closing curve, where it seals, and its leakage against the
lubrication flow through the gap it leaves, and its first contact on the three meshes; writes
its blocks of docs/valve.md.

    scripts/fsi-env python benchmarks/valve_3d.py [--smoke] [--out results/valve_3d] [--docs F]
        [--rounded-meshes]
    make valve-3d

The meshes sweep to 30 kPa (1.3 times the closing pressure), the demo to 70 kPa (3 times); the
rounded duct's meshes to 10 kPa, a little past its first contact.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEMO = ROOT / "demos" / "valve_3d.toml"
ROUNDED = ROOT / "demos" / "valve_3d_rounded.toml"
NEAR = [0.0, 10e3, 20e3, 22e3, 23e3, 24e3, 26e3, 30e3]
MESHES = [("1 plane cell", {"mesh.plane_cells": 1}),
          ("2 plane cells (the demo's)", {}),
          ("3 plane cells, 2 fluid layers", {"mesh.plane_cells": 3, "mesh.fluid_cells": 2})]
SMOKE = {"mesh.plane_cells": 1, "sweep.values": [0.0, 20e3]}
# The rounded duct touches below 10 kPa, and its contact onset takes a minute on one core.
ROUNDED_SMOKE = {"mesh.plane_cells": 1, "sweep.values": [0.0, 5e3]}
# The rounded duct's mesh series: up to a little past its first contact (7.7 kPa on the demo's).
ROUNDED_NEAR = [0.0, 5e3, 7e3, 8e3, 9e3, 10e3]
FIGURE = "valve_3d_contact.png"
ROUNDED_FIGURE = "valve_3d_rounded_contact.png"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "valve_3d")
    ap.add_argument("--docs", type=Path, default=None)
    ap.add_argument("--rounded-meshes", action="store_true",
                    help="only the rounded duct's mesh series (its own docs block)")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT))
    from fsi.report.scripts import load_script, publish

    fsi_run = load_script(ROOT / "benchmarks" / "valve.py").fsi_run
    out, report = args.out, {}
    rounded_meshes(fsi_run, out, args.docs, args.smoke)
    if args.rounded_meshes:
        return 0
    base = SMOKE if args.smoke else {}

    s, wall = fsi_run(out / "demo", base, demo=DEMO)
    report["demo"] = {
        "converged": s["converged"], "closing_pressure_Pa": s.get("closing_pressure"),
        "dofs": s["dofs"], "solve_time_s": s["solve_time_s"], "wall_time_s": wall,
        "newton_iterations": s["newton_iterations"],
        "curve": [{"control_pressure_Pa": r["value"], "flow_rate_m3_s": r["flow_rate"],
                   "open_fraction": r["flow_rate"] / s["sweep"][0]["flow_rate"],
                   "min_gap_m": r["min_gap"], "contact_area_m2": r.get("contact_area"),
                   "contact_width": r.get("contact_width"),
                   "contact_force_N": r.get("contact_force")} for r in s["sweep"]]}
    print(f"demo: converged {s['converged']}, closing pressure {s.get('closing_pressure')}, "
          f"solve {s['solve_time_s']:.1f} s")
    from fsi.report.plots import plot_contact_patches

    pictures = {FIGURE: plot_contact_patches(out / "demo")}

    s, wall = fsi_run(out / "rounded", ROUNDED_SMOKE if args.smoke else {}, demo=ROUNDED)
    report["rounded"] = rounded_curve(s, wall, out / "rounded")
    pictures[ROUNDED_FIGURE] = plot_contact_patches(out / "rounded")
    print(f"rounded: converged {s['converged']}, closing pressure {s.get('closing_pressure')}, "
          f"solve {s['solve_time_s']:.1f} s")
    pictures = {name: path for name, path in pictures.items() if path is not None}

    report["meshes"] = mesh_series(fsi_run, out, DEMO, {**base, "sweep.values": [0.0]}
                                   if args.smoke else {"sweep.values": NEAR}, args.smoke)
    out.mkdir(parents=True, exist_ok=True)
    publish(report, block(report, set(pictures)), out / "valve_3d.json", args.docs, "valve3d")
    for name, picture in pictures.items() if args.docs else ():  # beside the docs: docs/valve/
        target = args.docs.parent / args.docs.stem / name
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(picture.read_bytes())
    return 0


def rounded_meshes(fsi_run, out: Path, docs: Path | None, smoke: bool) -> None:
    """The rounded duct's first contact on the three meshes (its own docs block and JSON)."""
    from fsi.report.scripts import publish

    sets = {**ROUNDED_SMOKE, "sweep.values": [0.0]} if smoke else {"sweep.values": ROUNDED_NEAR}
    rows = mesh_series(fsi_run, out / "rounded_meshes", ROUNDED, sets, smoke)
    out.mkdir(parents=True, exist_ok=True)
    publish({"meshes": rows}, rounded_mesh_block(rows), out / "valve_3d_rounded_meshes.json",
            docs, "valve3d-rounded-meshes")


def mesh_series(fsi_run, out: Path, demo: Path, sets: dict, smoke: bool) -> list[dict]:
    """The scene `demo` with `sets` on each of MESHES (the first only when smoke): per mesh
    the closing pressure and the last value's flow and contact, against the finest's."""
    conv = []
    for label, mesh in MESHES[:1] if smoke else MESHES:
        s, _ = fsi_run(out / label.split()[0], {**sets, **mesh}, demo=demo)
        last = s["sweep"][-1] if s["sweep"] else {}
        conv.append({"mesh": label, "dofs": s["dofs"], "converged": s["converged"],
                     "closing_pressure_Pa": s.get("closing_pressure"),
                     "last_value_Pa": last.get("value"), "flow_rate_m3_s": last.get("flow_rate"),
                     "contact_area_m2": last.get("contact_area"),
                     "contact_force_N": last.get("contact_force"),
                     "solve_time_s": s["solve_time_s"]})
        print(conv[-1])
    for key in ("closing_pressure_Pa", "flow_rate_m3_s"):
        finest = conv[-1][key]
        for row in conv:
            row[key + "_vs_finest_percent"] = (
                None if row[key] is None or not finest else 100.0 * (row[key] / finest - 1))
    return conv


def rounded_curve(s: dict, wall: float, folder: Path) -> dict:
    """The rounded duct's run: per control pressure the flow, whether it is closed, and the
    lubrication flow (fsi.report.contact.lubrication_leakage) through the gap field of its
    contact patch under the pressure left across the membrane (the inlet's less the ducts'
    drop at that flow, the ducts as lubrication channels of the rounded section)."""
    import numpy as np

    from fsi.report.contact import lubrication_leakage
    from fsi.scene import load
    from geometry import RoundedFloor

    scene = load(ROUNDED)
    g, eta = scene.geometry, scene.fluid.viscosity
    floor = RoundedFloor(H=g.H, W=g.W, edge=g.edge_depth * g.H)  # in metres
    y = np.linspace(-g.W / 2, g.W / 2, 2001)
    depth = g.H - floor.height(y)
    ducts = 12 * eta * (g.Lu + g.Ld) / np.trapezoid(depth**3, y)
    curve = []
    for k, r in enumerate(s["sweep"]):
        row = {"control_pressure_Pa": r["value"], "flow_rate_m3_s": r["flow_rate"],
               "open_fraction": r["flow_rate"] / s["sweep"][0]["flow_rate"],
               "min_gap_m": r["min_gap"], "contact_width": r.get("contact_width"),
               "contact_force_N": r.get("contact_force"), "closed": bool(r.get("closed")),
               "lubrication_m3_s": None, "leakage_vs_lubrication": None}
        patch = folder / f"contact_patch_{k:03d}.csv"
        if row["closed"] and patch.exists():
            data = np.loadtxt(patch, delimiter=",", skiprows=1)
            x, yy = np.unique(data[:, 0]), np.unique(data[:, 1])
            gap = data[:, 2].reshape(len(x), len(yy))
            across = scene.fluid.inlet_pressure - ducts * r["flow_rate"]
            q = lubrication_leakage(x, yy, gap, eta, across,
                                    mirror=2.0 if scene.mesh.half_width else 1.0)
            row["lubrication_m3_s"] = q
            row["leakage_vs_lubrication"] = r["flow_rate"] / q
        curve.append(row)
    return {"converged": s["converged"], "closing_pressure_Pa": s.get("closing_pressure"),
            "dofs": s["dofs"], "solve_time_s": s["solve_time_s"], "wall_time_s": wall,
            "newton_iterations": s["newton_iterations"], "curve": curve}


def rounded_mesh_block(rows: list[dict]) -> str:
    from fsi.report.scripts import markdown_table as table

    top = f"{ROUNDED_NEAR[-1] / 1e3:g} kPa"
    return "\n".join([
        "", f"The rounded duct against the mesh (each swept 0 ... {top}; its first contact, "
        "interpolated on the closure, and the last value's flow):", "",
        table(rows, [("mesh", "mesh"), ("dofs", "dofs"), ("converged", "converged"),
                     ("closing_pressure_Pa", "first contact (Pa)"),
                     ("closing_pressure_Pa_vs_finest_percent", "vs the finest (%)"),
                     ("flow_rate_m3_s", f"flow at {top} (m^3/s)"),
                     ("flow_rate_m3_s_vs_finest_percent", "vs the finest (%)"),
                     ("solve_time_s", "solve s")]),
        ""])


def block(report: dict, pictures: set = frozenset()) -> str:
    """The docs block: the demo's closing curve (and its contact patches' picture), the
    rounded duct's (and its picture), then the mesh rows."""
    from fsi.report.scripts import cell, markdown_table as table

    demo = report["demo"]
    shown = ["", "The demo's contact patches (`fsi plot`; red: where the wall touches):", "",
             f"![the 3D valve's contact patches](valve/{FIGURE})"] if FIGURE in pictures else []
    return "\n".join([
        "", f"Demo (`demos/valve_3d.toml`, {demo['dofs']} dofs): converged "
        f"{cell(demo['converged'])}, closing pressure {cell(demo['closing_pressure_Pa'])} Pa, "
        f"{demo['newton_iterations']} Newton iterations, solve {demo['solve_time_s']:.0f} s "
        f"(whole `fsi run` {demo['wall_time_s']:.0f} s). Closing curve (open fraction: the "
        "flow over the open valve's):", "",
        table(demo["curve"], [("control_pressure_Pa", "control pressure (Pa)"),
                              ("flow_rate_m3_s", "flow rate (m^3/s)"),
                              ("open_fraction", "open fraction"), ("min_gap_m", "min gap (m)"),
                              ("contact_area_m2", "contact area (m^2)"),
                              ("contact_width", "contact width"),
                              ("contact_force_N", "contact force (N)")]),
        *shown,
        *rounded_block(report["rounded"]),
        *(["", "The rounded duct's contact patches:", "",
            f"![the rounded valve's contact patches](valve/{ROUNDED_FIGURE})"]
          if ROUNDED_FIGURE in pictures else []),
        "", "Against the mesh (each swept 0 ... 30 kPa; the last value's flow and contact):", "",
        table(report["meshes"],
              [("mesh", "mesh"), ("dofs", "dofs"), ("converged", "converged"),
               ("closing_pressure_Pa", "closing pressure (Pa)"),
               ("closing_pressure_Pa_vs_finest_percent", "vs the finest (%)"),
               ("flow_rate_m3_s", "flow at the last value (m^3/s)"),
               ("flow_rate_m3_s_vs_finest_percent", "vs the finest (%)"),
               ("contact_area_m2", "contact area (m^2)"), ("solve_time_s", "solve s")]),
        ""])


def rounded_block(rounded: dict) -> list[str]:
    from fsi.report.scripts import cell, markdown_table as table

    return [
        "", f"Rounded duct (`demos/valve_3d_rounded.toml`, {rounded['dofs']} dofs): converged "
        f"{cell(rounded['converged'])}, first contact {cell(rounded['closing_pressure_Pa'])} "
        f"Pa, {rounded['newton_iterations']} Newton iterations, solve "
        f"{rounded['solve_time_s']:.0f} s (whole `fsi run` {rounded['wall_time_s']:.0f} s). "
        "Closed: a line across the width all touching or no deeper than the edge depth; "
        "lubrication: the flow the pressure left across the membrane drives through the "
        "contact patch's gap field:", "",
        table(rounded["curve"], [("control_pressure_Pa", "control pressure (Pa)"),
                                 ("flow_rate_m3_s", "flow rate (m^3/s)"),
                                 ("open_fraction", "open fraction"),
                                 ("min_gap_m", "min gap (m)"),
                                 ("contact_width", "contact width"),
                                 ("contact_force_N", "contact force (N)"),
                                 ("closed", "closed"),
                                 ("lubrication_m3_s", "lubrication flow (m^3/s)"),
                                 ("leakage_vs_lubrication", "leakage / lubrication")])]


if __name__ == "__main__":
    sys.exit(main())
