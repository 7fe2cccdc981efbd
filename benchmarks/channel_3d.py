"""3D channel FSI: pressure drop against flow rate for a narrow and a wide channel, beside
the rigid-duct prediction (Mortensen et al. 2005) - the paper's Fig. 7 finding - and the same
mesh with a rigid wall, which separates the membrane's effect from the discretisation's.

    scripts/fsi-env python benchmarks/channel_3d.py [--coarse] [--out results/channel_3d]
                            [--docs docs/channel_3d.md] [--linear-solver direct|iterative]
    make channel-3d

Water, the paper's 29 mm channel, flow rates up to 100 ml/h in both widths, without a chamber
pressure (the flow's own pressure pushes the membrane out) and with 8 kPa (it is pushed in).
Prints a table, writes channel_3d.json and channel_3d.png; with --docs the table replaces the
generated part of that file. --coarse runs a smoke version (what the tests run). The
deformable channels are solved with MUMPS unless --linear-solver iterative
(fsi/solve/coupled_split.py: on these hexahedra 3.8 times slower, docs/channel_3d.md).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

ML_PER_HOUR = 1e-6 / 3600.0
WIDTHS = {"narrow": 0.5e-3, "wide": 3e-3}
FLOWS_ML_H = (20.0, 40.0, 60.0, 80.0, 100.0)
PRESSURES = (0.0, 8e3)  # chamber pressure on the membrane (Pa), as in the 2D Fig. 7 demo
# Cells, their number along the membrane's shorter side in its plane (an int) or their size
# there (a float, m), layers across H and through t. "tetrahedra" (0.1 mm P2/P1 cells) shows
# what the hexahedra gain at a like cost.
MESH = {"full": ("hexahedron", 3, 2, 1), "fine": ("hexahedron", 6, 4, 2),
        "coarse": ("hexahedron", 1, 1, 1), "tetrahedra": ("tetrahedron", 0.1e-3, 2, 1)}


def _scene(width: float, flows, mesh: str, rigid: bool, pe: float, linear_solver: str):
    from fsi import scene as scenes

    cells, plane, layers, wall_layers = MESH[mesh]
    base = scenes.load(ROOT / "demos" / "channel_3d.toml")
    g = base.geometry
    velocities = [q * ML_PER_HOUR / (g.H * width) for q in flows]
    if isinstance(plane, float):
        plane = max(1, round(min(g.L, width) / plane))
    overrides = {"geometry.W": width, "mesh.plane_cells": plane, "mesh.cell_type": cells,
                 "mesh.fluid_cells": layers, "mesh.membrane_cells": wall_layers,
                 "fluid.inlet_velocity": velocities[-1], "load.external_pressure": pe}
    if len(velocities) > 1:
        overrides.update({"sweep.parameter": "fluid.inlet_velocity",
                          "sweep.values": velocities})
    if rigid:  # a rigid channel is the fluid alone: MUMPS
        overrides["wall.model"] = "rigid"
    else:
        overrides["solver.linear_solver"] = linear_solver
    return scenes.apply_overrides(base, overrides)


def series(width: float, flows, mesh: str, out: Path, pe: float = 0.0,
           linear_solver: str = "direct") -> dict:
    """Delta p against Q of the deformable and the rigid channel on the same mesh, chamber
    pressure pe on the membrane; the deformable one solved with linear_solver."""
    from fsi.theory import rigid_channel
    from fsi.run import run

    rows = {}
    for rigid in (False, True):
        scene = _scene(width, flows, mesh, rigid, pe, linear_solver)
        folder = out / f"{mesh}_{width * 1e3:g}mm_{pe:g}Pa_{'rigid' if rigid else 'fsi'}"
        t0 = time.perf_counter()
        summary = run(scene, folder, write_fields=False)
        seconds = time.perf_counter() - t0
        swept = summary["sweep"] is not None
        values = summary["sweep"] if swept else [summary]
        rows["rigid" if rigid else "fsi"] = {
            "pressure_drop": [r["pressure_drop"] for r in values],
            "flow_rate": [r["flow_rate"] for r in values],
            "outward_deflection": [r["max_outward_deflection"] for r in values],
            "max_deflection": [r["max_deflection"] for r in values],
            "dofs": summary["dofs"], "seconds": seconds,
            "newton_iterations": summary["newton_iterations"],
        }
    g = scene.geometry
    length = g.Lu + g.L + g.Ld
    rows["mortensen"] = [rigid_channel.pressure_drop(q * ML_PER_HOUR, width, g.H,
                                                     scene.fluid.viscosity, length)
                         for q in flows]
    rows["flows_ml_h"] = list(flows)
    rows["width_m"] = width
    rows["external_pressure_Pa"] = pe
    rows["linear_solver"] = linear_solver
    return rows


def table(results: dict) -> str:
    lines = ["| channel | mesh | FSI solver | pe (kPa) | dofs | FSI solve (s) | Q (ml/h) | "
             "Δp FSI (Pa) | Δp rigid, same mesh (Pa) | Δp Mortensen (Pa) | FSI vs Mortensen | "
             "rigid vs Mortensen | FSI vs rigid | deflection out / in (µm) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for key, s in results["series"].items():
        name, mesh, _ = key.split("/")
        for k, q in enumerate(s["flows_ml_h"]):
            fsi, rig, mort = (s["fsi"]["pressure_drop"][k], s["rigid"]["pressure_drop"][k],
                              s["mortensen"][k])
            lines.append(
                f"| {name} ({s['width_m'] * 1e3:g} mm) | {mesh} | {s['linear_solver']} | "
                f"{s['external_pressure_Pa'] / 1e3:g} | {s['fsi']['dofs']} | "
                f"{s['fsi']['seconds']:.0f} | {q:g} | "
                f"{fsi:.2f} | {rig:.2f} | {mort:.2f} | {fsi / mort - 1:+.3%} | "
                f"{rig / mort - 1:+.3%} | {fsi / rig - 1:+.3%} | "
                f"{s['fsi']['outward_deflection'][k] * 1e6:.2f} / "
                f"{s['fsi']['max_deflection'][k] * 1e6:.2f} |")
    return "\n".join(lines)


def plot(results: dict, path: Path) -> None:
    """Delta p against Q (left), and against Mortensen's prediction per chamber pressure."""
    from fsi.report.plots import finish, pyplot

    plt = pyplot()
    pressures = sorted({s["external_pressure_Pa"] for s in results["series"].values()})
    fig, axes = plt.subplots(1, 1 + len(pressures), figsize=(5 * (1 + len(pressures)), 4))
    colors = {}
    for key, s in results["series"].items():
        name, mesh, _ = key.split("/")
        color = colors.setdefault(f"{name}/{mesh}", f"C{len(colors)}")
        q, pe = s["flows_ml_h"], s["external_pressure_Pa"]
        label = f"{name} {s['width_m'] * 1e3:g} mm ({mesh} mesh)"
        axes[0].plot(q, s["fsi"]["pressure_drop"], "o--" if pe else "o-", color=color,
                     label=f"FSI, pe = {pe / 1e3:g} kPa, {label}")
        ax = axes[1 + pressures.index(pe)]
        ax.set_title(f"pe = {pe / 1e3:g} kPa", fontsize=9)
        for run, style, what in (("fsi", "o--", "FSI"), ("rigid", "x:", "rigid wall")):
            ax.plot(q, [100 * (f / m - 1) for f, m in zip(s[run]["pressure_drop"],
                                                           s["mortensen"])],
                    style, color=color, label=f"{what}, {label}")
    for name, s in {k.split("/")[0]: s for k, s in results["series"].items()}.items():
        axes[0].plot(s["flows_ml_h"], s["mortensen"], "k-", lw=0.8)
    axes[0].set_ylabel("pressure drop Δp [Pa] (black: rigid duct, Mortensen)")
    for ax in axes[1:]:
        ax.set_ylabel("Δp / Δp Mortensen − 1 [%]")
    finish(fig, axes, path, "flow rate Q [ml/h]", legend_size=6)


def main(out: str = "results/channel_3d", docs: str | None = None,
         coarse: bool = False, linear_solver: str = "direct") -> dict:
    from mpi4py import MPI

    out = Path(out)
    top = FLOWS_ML_H[-1:]
    runs = ([("narrow", "coarse", top, 0.0), ("wide", "coarse", top, 0.0)] if coarse else
            [(name, "full", FLOWS_ML_H, pe) for pe in PRESSURES for name in WIDTHS]
            + [(name, mesh, top, 0.0) for mesh in ("fine", "tetrahedra") for name in WIDTHS])
    results = {"series": {f"{name}/{mesh}/{pe:g}": series(WIDTHS[name], flows, mesh, out, pe,
                                                          linear_solver)
                          for name, mesh, flows, pe in runs}}
    text = table(results)
    if MPI.COMM_WORLD.rank == 0:
        print(text)
        out.mkdir(parents=True, exist_ok=True)
        (out / "channel_3d.json").write_text(json.dumps(results, indent=2) + "\n")
        plot(results, out / "channel_3d.png")
        if docs:
            _update_docs(Path(docs), text, out / "channel_3d.png")
    return results


def _update_docs(path: Path, text: str, figure: Path) -> None:
    from fsi.report.scripts import replace_generated

    replace_generated(path, "channel-3d", text)
    target = path.parent / path.stem / figure.name
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_bytes(figure.read_bytes())


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/channel_3d")
    parser.add_argument("--docs", default=None)
    parser.add_argument("--coarse", action="store_true")
    parser.add_argument("--linear-solver", default="direct", choices=("iterative", "direct"),
                        help="for the deformable channels (the rigid ones use MUMPS)")
    args = parser.parse_args()
    main(args.out, args.docs, args.coarse, args.linear_solver)
