"""Paper Fig. 5(a): maximum deflection of the 3D membrane against its width W, at three
external pressures, beside the 2D plane-strain (infinitely wide) model, and the width above
which the two agree within 5 %.

No fluid; the compressible neo-Hookean wall of the paper's ANSYS model (nu = 0.495,
E = 2 MPa). Each width is one 3D run that continues in pe through the three pressures.

    scripts/fsi-env python demos/fig5a_width.py [--plane-cells N]     # results/fig5a/

The 3D mesh is demos/membrane_3d.toml's unless --plane-cells sets its in-plane count.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from mpi4py import MPI

from fsi import scene as scenes
from fsi.run import run

HERE = Path(__file__).resolve().parent
WIDTHS = (0.2e-3, 0.5e-3, 1e-3, 2e-3, 3e-3, 4e-3)
PRESSURES = (5e3, 10e3, 20e3)
AGREE = 0.05


def sweep_of(scene_file: Path, overrides: dict, out: Path) -> list[float]:
    scene = scenes.apply_overrides(scenes.load(scene_file), {
        **overrides, "sweep.parameter": "load.external_pressure",
        "sweep.values": list(PRESSURES)})
    summary = run(scene, out, write_fields=False)
    return [row["max_deflection"] for row in summary["sweep"]]


def threshold(widths, d3, d2) -> float | None:
    """The smallest width from which on every wider membrane is within AGREE of 2D."""
    ok = [abs(a - d2) <= AGREE * d2 for a in d3]
    for k in range(len(widths)):
        if all(ok[k:]):
            return widths[k]
    return None


def main(out: str = "results/fig5a", plane_cells: int | None = None, widths=WIDTHS) -> dict:
    out = Path(out)
    common = {"wall.youngs_modulus": 2e6, "wall.poisson_ratio": 0.495}
    two_d = sweep_of(HERE / "microchannel_2d.toml", {**common, "fluid.inlet_velocity": 0.0},
                     out / "2d")
    plane_cells = plane_cells or scenes.load(HERE / "membrane_3d.toml").mesh.plane_cells
    three_d = {W: sweep_of(HERE / "membrane_3d.toml", {
        **common, "geometry.W": W, "mesh.plane_cells": plane_cells}, out / f"W_{W * 1e3:g}mm")
        for W in widths}
    result = {"widths_m": list(widths), "pressures_Pa": list(PRESSURES),
              "plane_cells": plane_cells, "two_d_m": two_d,
              "three_d_m": {f"{W:g}": v for W, v in three_d.items()},
              "agree_within": AGREE,
              "threshold_width_m": {f"{pe:g}": threshold(
                  widths, [three_d[W][k] for W in widths], two_d[k])
                  for k, pe in enumerate(PRESSURES)}}
    if MPI.COMM_WORLD.rank == 0:
        (out / "fig5a.json").write_text(json.dumps(result, indent=1))
        _plot(result, out / "fig5a.png")
        print("W (mm) " + " ".join(f"{pe / 1e3:>9g} kPa" for pe in PRESSURES))
        for W in widths:
            print(f"{W * 1e3:6g} " + " ".join(f"{d * 1e6:10.2f} um" for d in three_d[W]))
        print("    2D " + " ".join(f"{d * 1e6:10.2f} um" for d in two_d))
        for pe, W in result["threshold_width_m"].items():
            print(f"pe = {float(pe) / 1e3:g} kPa: 3D within {AGREE:.0%} of 2D from W = "
                  f"{'-' if W is None else f'{W * 1e3:g} mm'}")
    return result


def _plot(result: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    widths = [W * 1e3 for W in result["widths_m"]]
    for k, pe in enumerate(result["pressures_Pa"]):
        line, = ax.plot(widths, [v[k] * 1e6 for v in result["three_d_m"].values()], "o-",
                        label=f"3D, pe = {pe / 1e3:g} kPa")
        ax.axhline(result["two_d_m"][k] * 1e6, ls="--", color=line.get_color(),
                   label=f"2D, pe = {pe / 1e3:g} kPa")
    ax.set_xlabel("membrane width W (mm)")
    ax.set_ylabel("max deflection Δz_max (µm)")
    ax.set_title("3D membrane against the 2D plane-strain model (L = 1 mm, t = 60 µm)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--out", default="results/fig5a")
    p.add_argument("--plane-cells", type=int, default=None,
                   help="in-plane cells across the shorter side (default: the demo's)")
    a = p.parse_args()
    main(a.out, a.plane_cells)
