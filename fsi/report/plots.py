"""Pictures drawn from a results folder's files alone, so `fsi plot DIR` redraws them without
solving again: profile.png (the last profile), profiles.png (a sweep's overlay), sweep.png
(max deflection and pressure drop against the swept value) and timeseries.png (a transient
run's). Serial: call on one rank."""

from __future__ import annotations

import csv
import os
import tomllib
from pathlib import Path

import numpy as np

from fsi.report import raster


def pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> None:
    tmp = path.with_name(f".{path.stem}.tmp.png")
    fig.savefig(tmp, dpi=150)
    os.replace(tmp, path)


def finish(fig, axes, path: Path, xlabel: str, legend_size: int = 8) -> None:
    """x label, grid and legend on each of axes, then the figure saved (150 dpi) and closed."""
    for ax in axes:
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=legend_size)
    fig.tight_layout()
    _save(fig, Path(path))
    pyplot().close(fig)


def read_profile(path: Path) -> tuple[np.ndarray, np.ndarray]:
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return data[:, 0], data[:, 1]


def read_rows(path: Path) -> list[dict]:
    with path.open() as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def profile_axes(ax, curves) -> None:
    plt = pyplot()
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, max(len(curves), 1)))
    many = len(curves) > 8  # label the ends only, so the legend stays readable
    for k, ((label, X, d), colour) in enumerate(zip(curves, colours)):
        shown = label if not many or k in (0, len(curves) - 1) else None
        ax.plot(X * 1e3, d * 1e6, label=shown, color=colour)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("deflection into the channel [µm]")
    ax.invert_yaxis()
    ax.grid(alpha=0.3)
    if len(curves) > 1:
        ax.legend(fontsize=8)


def plot_results(folder: Path) -> list[Path]:
    """Draw every picture the folder's files allow (without matplotlib: fsi.report.raster);
    returns the files written."""
    folder = Path(folder)
    written = []
    scene = tomllib.loads((folder / "scene.toml").read_text()) if (
        folder / "scene.toml").exists() else {}
    key = scene.get("sweep", {}).get("parameter", "")
    rows = read_rows(folder / "sweep.csv") if (folder / "sweep.csv").exists() else []
    names = sorted(folder.glob("profile_[0-9]*.csv")) or sorted(folder.glob("profile.csv"))
    curves = []
    for k, path in enumerate(names):
        X, d = read_profile(path)
        label = f"{key} = {rows[k]['value']:g}" if key and k < len(rows) else ""
        curves.append((label, X, d))
    if curves and len(curves[-1][1]):
        written += _profiles(folder, curves, key)
    if len(rows) > 1:
        written.append(_sweep(folder, rows, key, _reduced_sweep(folder)))
    if (folder / "profile_spanwise.csv").exists():
        written.append(_spanwise(folder))
    if (folder / "pressure_along.csv").exists():
        written.append(_along(folder))
    if (folder / "fit.json").exists():
        written.append(plot_fit(folder))
    if (folder / "timeseries.csv").exists():
        written.append(_timeseries(folder))
    return written


# What a time series shows, first found first: (column, axis label, scale).
TIME_PANELS = [("displacement_A_y", "uy(A) [mm]", 1e3), ("max_deflection", "max deflection [µm]",
                                                       1e6),
               ("lift", "lift [N/m]", 1.0), ("drag", "drag [N/m]", 1.0),
               ("flow_rate", "flow rate [m²/s]", 1.0), ("displacement_A_x", "ux(A) [mm]", 1e3)]


def _timeseries(folder: Path) -> Path:
    """timeseries.png: two of the series (the flag's tip or the membrane, and the flow's
    force or flow rate) against time."""
    rows = read_rows(folder / "timeseries.csv")
    t = np.array([r["time"] for r in rows])
    colour = raster.viridis(1)[0]
    panels = [raster.Panel("time [s]", text, [raster.Series(t, np.array([r[c] * scale
                                                                         for r in rows]),
                                                            colour, "")])
              for c, text, scale in TIME_PANELS if rows and c in rows[0]][:2]
    return raster.draw(panels, folder / "timeseries.png", width=1200, height=510)


def plot_fit(folder: Path) -> Path:
    """fit.png: the measured points and the fitted model, the fitted values with their 95 %
    intervals and the discretisation's share in the title."""
    import json

    fit = json.loads((Path(folder) / "fit.json").read_text())
    x, measured, model = (np.array(fit[k]) for k in ("x", "measured", "model"))
    order = np.argsort(x)
    profile = fit["kind"] == "profile"
    xscale, xlabel = (1e3, "x [mm]") if profile else (1.0, fit["columns"][0])
    # Every quantity a fit models is a length (deflection, gap, displacement) but one.
    yscale, unit = (1.0, "Pa") if fit["quantity"] == "pressure_drop" else (1e6, "µm")
    ylabel = PROFILE_Y if profile else f"{fit['quantity'].replace('_', ' ')} [{unit}]"
    shift = (fit.get("discretisation") or {}).get("relative_parameter_shift", {})
    parts = []
    for key, p in fit["parameters"].items():
        lo, hi = p["interval95"]
        text = f"{key.split('.')[-1]} {p['value']:.4g} +/- {(hi - lo) / 2:.2g}"
        if key in shift:
            text += f" (mesh {shift[key]:+.0e})"
        parts.append(text)
    colours = raster.viridis(2)
    curve = fit.get("model_profile")
    mx, my = ((np.array(curve["x"]), np.array(curve["deflection"])) if curve
              else (x[order], model[order]))
    panel = raster.Panel(xlabel, ylabel, [
        raster.Series(mx * xscale, my * yscale, colours[1], "fitted model"),
        raster.Series(x[order] * xscale, measured[order] * yscale, colours[0], "measured",
                      markers=True, line=False)],
        title="95 %: " + "; ".join(parts), invert_y=profile)
    return raster.draw([panel], Path(folder) / "fit.png", width=1100)


PROFILE_Y = "deflection into the channel [µm]"


def _profile_series(curves) -> list:
    colours = raster.viridis(len(curves))
    many = len(curves) > 8  # label the ends only, so the legend stays readable
    return [raster.Series(X * 1e3, d * 1e6, colour,
                          label if len(curves) > 1 and (not many or k in (0, len(curves) - 1))
                          else "")
            for k, ((label, X, d), colour) in enumerate(zip(curves, colours))]


def _profiles(folder: Path, curves, key: str) -> list[Path]:
    from fsi.report.observables import max_deflection

    label, X, d = curves[-1]
    title = f"membrane profile {label} (max deflection {max_deflection(X, d) * 1e6:.2f} µm)"
    written = [raster.draw([raster.Panel("x [mm]", PROFILE_Y, _profile_series([curves[-1]]),
                                         title=title, invert_y=True)],
                           folder / "profile.png")]
    if len(curves) > 1:
        written.append(raster.draw([raster.Panel("x [mm]", PROFILE_Y, _profile_series(curves),
                                                 title=f"membrane profiles, {key} sweep",
                                                 invert_y=True)],
                                   folder / "profiles.png", height=600))
    return written


def _reduced_sweep(folder: Path) -> list[dict]:
    """The reduced model's rows of a sweep (summary.json), if it has them."""
    import json

    path = folder / "summary.json"
    if not path.exists():
        return []
    block = json.loads(path.read_text()).get("reduced_model") or {}
    return [r for r in block.get("sweep") or [] if r.get("status") == "ok"]


def _sweep(folder: Path, rows: list[dict], key: str, reduced: list[dict] = ()) -> Path:
    """Two quantities against the swept value: the deflection (a roof the flow bulges out:
    that bulge) and the pressure drop, or for a body in the flow (no membrane), its drag and
    lift; the reduced model's beside them where summary.json has it."""
    # Into the channel by less than a thousandth of the bulge out (round-off: 1e-12 m against
    # microns): the bulge is what the sweep changes.
    bulged = (rows[0].get("max_outward_deflection") is not None
              and all(r.get("max_deflection", 0.0) <= 1e-3 * r["max_outward_deflection"]
                      for r in rows)
              and any(r["max_outward_deflection"] > 0.0 for r in rows))
    shown = ([("max_outward_deflection", "roof bulge out of the channel [µm]", 1e6)] if bulged
             else [("max_deflection", "max deflection [µm]", 1e6)] if "max_deflection" in rows[0]
             else [("drag", "drag [N/m]", 1.0), ("lift", "lift [N/m]", 1.0)])
    shown = (shown + [("pressure_drop", "pressure drop [Pa]", 1.0)])[:2]
    v = np.array([r["value"] for r in rows])
    colours = raster.viridis(2)
    panels = []
    for c, text, scale in shown:
        series = [raster.Series(v, np.array([r[c] * scale for r in rows]), colours[0],
                                "FSI solve" if reduced else "", markers=True)]
        if reduced and all(c in r for r in reduced):
            series.append(raster.Series(np.array([r["value"] for r in reduced]),
                                        np.array([r[c] * scale for r in reduced]), colours[1],
                                        "reduced model"))
        panels.append(raster.Panel(key, text, series))
    return raster.draw(panels, folder / "sweep.png", width=1200, height=510)


def _spanwise(folder: Path) -> Path:
    """profile_spanwise.png: the roof's deflection across the width at each station."""
    rows = read_rows(folder / "profile_spanwise.csv")
    x = np.array([r["x_m"] for r in rows])
    stations = sorted(set(x.tolist()))
    colours = raster.viridis(len(stations))
    series = []
    for xs, colour in zip(stations, colours):
        at = [r for r in rows if r["x_m"] == xs]
        series.append(raster.Series(np.array([r["y_m"] for r in at]) * 1e3,
                                    np.array([r["deflection_m"] for r in at]) * 1e6, colour,
                                    f"x = {xs * 1e3:.3g} mm"))
    return raster.draw([raster.Panel("y [mm]", PROFILE_Y, series, invert_y=True,
                                     title="roof across the width")],
                       folder / "profile_spanwise.png")


def _along(folder: Path) -> Path:
    """pressure_along.png: the centre-line pressure against x (and the reduced model's)."""
    rows = read_rows(folder / "pressure_along.csv")
    x = np.array([r["x_m"] for r in rows]) * 1e3
    colours = raster.viridis(2)
    series = [raster.Series(x, np.array([r["pressure_Pa"] for r in rows]), colours[0],
                            "3D solve")]
    if "reduced_pressure_Pa" in rows[0]:
        series.append(raster.Series(x, np.array([r["reduced_pressure_Pa"] for r in rows]),
                                    colours[1], "reduced model"))
    return raster.draw([raster.Panel("x [mm]", "pressure on the centre line [Pa]", series,
                                     title="pressure along the channel")],
                       folder / "pressure_along.png")


def plot_contact_patches(folder: Path, panels: int = 4) -> Path | None:
    """contact_patches.png: a 3D valve sweep's gap under the wall (colour) and the patch
    where it touches the floor (outlined), at up to `panels` control pressures from the
    first that touches to the last (the last value alone if none does); from the
    contact_patch_NNN.csv files. None without them. Drawn with matplotlib (`fsi plot`, the
    reports), not by the run itself."""
    folder = Path(folder)
    names = sorted(folder.glob("contact_patch_[0-9]*.csv"))
    rows = read_rows(folder / "sweep.csv") if (folder / "sweep.csv").exists() else []
    if not names or len(rows) < len(names):
        return None
    touching = [k for k in range(len(names)) if rows[k].get("contact_force", 0.0) > 0.0]
    picks = touching or [len(names) - 1]
    picks = sorted({picks[round(i)] for i in np.linspace(0, len(picks) - 1,
                                                         min(panels, len(picks)))})
    plt = pyplot()
    from matplotlib.colors import LogNorm

    fig, axes = plt.subplots(1, len(picks), figsize=(2.2 * len(picks) + 1.6, 4.2),
                             squeeze=False, sharey=True, layout="constrained")
    # Log colours from half the touching distance to the open gap: the near-contact region,
    # microns against the duct's hundreds, stays visible.
    grids = {k: np.loadtxt(names[k], delimiter=",", skiprows=1, ndmin=2)
             for k in {*picks, len(names) - 1}}
    limit = float(grids[len(names) - 1][:, 2].max())
    first = grids[picks[0]]
    floor = float(first[:, 2][first[:, 3] > 0].max()) / 2 if first[:, 3].any() else (
        float(first[:, 2].min()) / 2)
    norm = LogNorm(vmin=max(floor, 1e-3 * limit) * 1e6, vmax=limit * 1e6)
    for ax, k in zip(axes[0], picks):
        data = grids[k]
        x, y = np.unique(data[:, 0]), np.unique(data[:, 1])
        gap = data[:, 2].reshape(len(x), len(y))
        shut = data[:, 3].reshape(len(x), len(y))
        if y.min() >= -1e-9 * y.max():  # half the width meshed: mirrored about y = 0
            y = np.concatenate([-y[:0:-1], y])
            gap = np.hstack([gap[:, :0:-1], gap])
            shut = np.hstack([shut[:, :0:-1], shut])
        image = ax.pcolormesh(x * 1e3, y * 1e3, np.maximum(gap.T * 1e6, norm.vmin),
                              shading="gouraud", cmap="viridis", norm=norm)
        if shut.any():
            ax.contour(x * 1e3, y * 1e3, shut.T, levels=[0.5], colors="red", linewidths=1.2)
        width = rows[k].get("contact_width")
        state = (f"{width:.2f} of the width" if width else
                 "touching, narrower than the grid" if rows[k].get("contact_force") else "open")
        ax.set_title(f"{rows[k]['value'] / 1e3:g} kPa: {state}", fontsize=9)
        ax.set_xlabel("x [mm]")
        ax.set_aspect("equal")
    axes[0][0].set_ylabel("y across the duct [mm]")
    fig.colorbar(image, ax=axes[0].tolist(), label="gap to the floor [µm] (red: touching)")
    path = folder / "contact_patches.png"
    _save(fig, path)
    plt.close(fig)
    return path
