"""Paper Fig. 7: pressure drop against flow rate for the deformable channel (2D-FEM-FSI)
beside the rigid rectangular channel (Mortensen) and its 2D limit.

The 2D model is per unit width; Q = U0 H W with the paper's W = 3 mm. Water (eta = 1e-3 Pa s)
up to U0 = 5 cm/s (Q = 108 ml/h), at the external pressures given.

    scripts/fsi-env python demos/fig7_pressure_flow.py [--coarse]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from mpi4py import MPI

from fsi.theory import rigid_channel
from fsi import scene as scenes
from fsi.run import run

HERE = Path(__file__).resolve().parent
ML_PER_HOUR = 1e-6 / 3600.0
COARSE = {"mesh.membrane_cells": 2, "mesh.fluid_cells": 2, "mesh.corner_factor": 2.0}


def main(out: str = "results/fig7", width: float = 3e-3, viscosity: float = 1e-3,
         velocities=(0.0, 1e-2, 2e-2, 3e-2, 4e-2, 5e-2), pressures=(0.0, 8e3),
         coarse: bool = False) -> dict:
    out = Path(out)
    base = scenes.load(HERE / "microchannel_2d.toml")
    g = base.geometry
    length = g.Lu + g.L + g.Ld
    series = {}
    for pe in pressures:
        overrides = {"fluid.viscosity": viscosity, "load.external_pressure": pe,
                     "fluid.inlet_velocity": max(velocities),
                     "sweep.parameter": "fluid.inlet_velocity",
                     "sweep.values": list(velocities), **(COARSE if coarse else {})}
        summary = run(scenes.apply_overrides(base, overrides), out / f"pe_{pe:g}",
                      write_fields=False)
        series[pe] = [(r["value"] * g.H * width, r["pressure_drop"]) for r in summary["sweep"]]
    rigid = {
        "mortensen": [(q, rigid_channel.pressure_drop(q, width, g.H, viscosity, length))
                      for q, _ in series[pressures[0]]],
        "plane_poiseuille": [(q, rigid_channel.pressure_drop(q, width, g.H, viscosity, length,
                                                             two_dimensional=True))
                             for q, _ in series[pressures[0]]],
    }
    result = {"width_m": width, "viscosity_Pa_s": viscosity, "length_m": length,
              "fsi": {f"{pe:g}": pts for pe, pts in series.items()}, "rigid": rigid}
    if MPI.COMM_WORLD.rank == 0:
        (out / "fig7.json").write_text(json.dumps(result, indent=2) + "\n")
        _plot(result, out / "fig7.png")
    return result


def _plot(result: dict, path: Path) -> None:
    from fsi.report.plots import finish, pyplot

    fig, ax = pyplot().subplots(figsize=(5.6, 4.0))
    for pe, pts in result["fsi"].items():
        ax.plot([q / ML_PER_HOUR for q, _ in pts], [dp for _, dp in pts], "o--",
                label=f"2D-FEM-FSI, pe = {float(pe) / 1e3:g} kPa")
    for name, style in (("mortensen", "k-"), ("plane_poiseuille", "k:")):
        pts = result["rigid"][name]
        label = ("rigid channel (Mortensen, W = 3 mm)" if name == "mortensen"
                 else "rigid, 2D limit (c = 1)")
        ax.plot([q / ML_PER_HOUR for q, _ in pts], [dp for _, dp in pts], style, label=label)
    ax.set_ylabel("pressure drop [Pa]")
    finish(fig, [ax], path, "flow rate Q [ml/h]")


if __name__ == "__main__":
    import logging

    logging.basicConfig(level=logging.INFO, format="fsi: %(message)s")
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--out", default="results/fig7")
    p.add_argument("--coarse", action="store_true", help="coarse meshes (a quick look)")
    a = p.parse_args()
    main(out=a.out, coarse=a.coarse)
