"""How much the 2D (plane-strain) model biases a Young's modulus fitted to a membrane's measured
profile: "measurements" made by the 3D model (a 1 mm × W × 60 µm PDMS plate clamped on its
four sides, E = 2 MPa, nu = 0.495, pe = 10 kPa; its centreline profile at 10 points, with 1 %
noise), fitted with the 2D model of the same wall. A narrow plate is stiffer than the infinitely
wide strip the 2D model is, so the 2D fit overestimates E; the bias falls as W grows.

    scripts/fsi-env python demos/fit_3d_profile.py [--plane-cells N]   # results/fit_3d_profile/
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from mpi4py import MPI

from fsi import scene as scenes
from fsi.accuracy import data as measured
from fsi.accuracy.fit import fit
from fsi.accuracy.sensitivity import model_values
from fsi.report.observables import membrane_profile
from fsi.solve import build, solve_scene

HERE = Path(__file__).resolve().parent
E_TRUE, NU, PE = 2e6, 0.495, 10e3
WIDTHS = (1e-3, 2e-3, 3e-3)
POINTS, NOISE, SEED = 10, 0.01, 0


def profile_3d(W: float, plane_cells: int, path: Path) -> Path:
    """The 3D plate's centreline deflection at POINTS points, with NOISE, written as data."""
    scene = scenes.apply_overrides(scenes.load(HERE / "membrane_3d.toml"), {
        "geometry.W": W, "wall.youngs_modulus": E_TRUE, "wall.poisson_ratio": NU,
        "load.external_pressure": PE, "mesh.plane_cells": plane_cells})
    solver = build(scene)
    solve_scene(solver)
    x = np.linspace(-0.45, 0.45, POINTS) * scene.geometry.L
    y = model_values(solver.disc, "profile", x)
    d_max = membrane_profile(solver.disc)[1].max()
    y = y + NOISE * d_max * np.random.default_rng(SEED).standard_normal(POINTS)
    comm = MPI.COMM_WORLD
    if comm.rank == 0:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("x_m,deflection_m\n" + "".join(
            f"{float(a)!r},{float(b)!r}\n" for a, b in zip(x, y)))
    comm.barrier()
    return path


def main(out: str = "results/fit_3d_profile", plane_cells: int | None = None,
         widths=WIDTHS) -> dict:
    out = Path(out)
    plane_cells = plane_cells or scenes.load(HERE / "membrane_3d.toml").mesh.plane_cells
    model_2d = scenes.apply_overrides(scenes.load(HERE / "microchannel_2d.toml"), {
        "fluid.inlet_velocity": 0.0, "wall.youngs_modulus": E_TRUE,
        "wall.poisson_ratio": NU, "load.external_pressure": PE})
    rows = []
    for W in widths:
        path = profile_3d(W, plane_cells, out / f"profile_W_{W * 1e3:g}mm.csv")
        result = fit(model_2d, measured.read(path, 1), ["wall.youngs_modulus"])
        E = result["parameters"]["wall.youngs_modulus"]
        rows.append({"W_m": W, "E_fitted_Pa": E["value"], "interval95_Pa": E["interval95"],
                     "bias": E["value"] / E_TRUE - 1,
                     "mesh_shift": result["discretisation"].get(
                         "relative_parameter_shift", {}).get("wall.youngs_modulus"),
                     "residual_rms_m": result["residual_rms"]})
    summary = {"E_true_Pa": E_TRUE, "poisson_ratio": NU, "external_pressure_Pa": PE,
               "points": POINTS, "noise": NOISE, "plane_cells": plane_cells, "rows": rows}
    if MPI.COMM_WORLD.rank == 0:
        (out / "fit_3d_profile.json").write_text(json.dumps(summary, indent=2) + "\n")
        print("| W | E fitted by the 2D model | 95 % interval | bias |")
        print("|---|---|---|---|")
        for r in rows:
            lo, hi = r["interval95_Pa"]
            print(f"| {r['W_m'] * 1e3:g} mm | {r['E_fitted_Pa'] / 1e6:.3f} MPa | "
                  f"{lo / 1e6:.3f}-{hi / 1e6:.3f} MPa | {r['bias']:+.1%} |")
    return summary


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--plane-cells", type=int, default=None,
                   help="in-plane cells across the shorter side (default: the demo's)")
    p.add_argument("--out", default="results/fit_3d_profile")
    a = p.parse_args()
    main(a.out, a.plane_cells)
