"""The discretisation error estimate of a transient run (solver.error_estimate = 'on'), in two
parts, each Richardson's from one more run of the scene:

- the time step's: the run again at twice time.step, e = |Q_dt - Q_2dt| / (2^q - 1), q the
  scheme's order (2 for BDF2, 1 for backward Euler);
- the mesh's: the run again at the same step on the mesh with every cell twice as large, with
  the device's measured order, as a steady run's estimate (fsi.accuracy.estimate).

A quantity's estimate is the sum of the two. Estimated: the summary's last values, for a
periodic state each periodic quantity's mean, amplitude and frequency (a mean relative to the
larger of itself and the amplitude: a lift's mean is near zero), and after a step the response
times t63 and t90. The reruns cost about as much as the run (1.3 times it on CSM3: twice the
step takes more Newton iterations a step, and a coarser mesh's fixed costs are the same), more
than 'auto' spends, so only 'on' makes them.
With time.adaptive the step follows time.tolerance and has no "twice the step": only the
mesh's part is made.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path

from fsi.accuracy.estimate import (ZERO, estimated_keys, left_out, mesh_settings,
                                   natural_sizes, runnable_coarser, unhalved)
from fsi.devices import device_for
from fsi.scene import Scene, apply_overrides

log = logging.getLogger(__name__)

# What the reruns need not do: write fields or checkpoints, or estimate again.
QUIET = {"time.output_every": 0, "time.checkpoint_every": 0, "solver.error_estimate": "off"}
# Richardson's order of each scheme in time (the theta scheme's at theta = 1/2; order() ).
ORDER = {"bdf2": 2.0, "backward-euler": 1.0, "crank-nicolson": 2.0}


def order(time) -> float:
    """The scheme's order in time: a theta scheme above 1/2 is first order."""
    return 1.0 if time.scheme == "crank-nicolson" and time.theta != 0.5 else ORDER[time.scheme]


def quantities(summary: dict) -> dict:
    """The estimated values of a transient summary: its last values (a steady run's, and the
    displaced volume), `<q>_mean`, `<q>_amplitude`, `<q>_frequency` of each periodic
    quantity and `<q>_t63`, `<q>_t90` of each one's response to a step."""
    last = estimated_keys(summary) + ["displaced_volume"]
    out = {k: summary[k] for k in last if isinstance(summary.get(k), float)}
    for q, p in summary.get("periodic", {}).items():
        for part in ("mean", "amplitude", "frequency"):
            out[f"{q}_{part}"] = p[part]
    for q, r in summary.get("response", {}).items():
        if isinstance(r, dict):  # (beside step_at_s)
            out[f"{q}_t63"], out[f"{q}_t90"] = r["t63_s"], r["t90_s"]
    return out


def compare(fine: dict, coarse: dict, order: float, sizes: dict) -> dict:
    """Richardson's relative and absolute estimates of the fine run's quantities; one zero on
    both runs (below ZERO of its natural size in `sizes`) is left out."""
    factor = 2.0**order - 1.0
    relative, absolute = {}, {}
    for key, a in fine.items():
        b = coarse.get(key)
        if b is None:
            continue
        base = key.rsplit("_", 1)[0] if key.endswith(("_mean", "_amplitude")) else key
        tiny = ZERO * sizes.get(base, sizes["max_deflection"] if "displacement" in base else 0)
        if abs(a) <= tiny and abs(b) <= tiny:
            continue
        scale = abs(a)
        if key.endswith("_mean"):  # on the scale of the oscillation about it
            scale = max(scale, abs(fine.get(base + "_amplitude", 0.0)))
        absolute[key] = abs(a - b) / factor
        relative[key] = absolute[key] / scale if scale > 0 else float("inf")
    return {"relative": relative, "absolute": absolute}


def estimate(scene: Scene, summary: dict, out_dir: Path, rerun) -> dict:
    """summary.json's error_estimate of a finished transient run; rerun(scene, folder) runs a
    transient scene and returns its summary (raising RuntimeError when it fails)."""
    mode = scene.solver.error_estimate
    if mode != "on":
        return {"status": "off", "why": (
            f"solver.error_estimate = '{mode}': a transient run's estimate runs it again at "
            "twice the step and on a coarser mesh (about as long as the run); set it to 'on'")}
    t0 = time.perf_counter()
    fine = quantities(summary)
    device = device_for(scene)
    dim = summary["dimension"]
    sizes = natural_sizes(scene, device, dim)
    parts = {}
    step = 2.0 * scene.time.step
    if scene.time.adaptive:
        parts["time"] = {"status": "off", "why": "time.adaptive: the step follows "
                         "time.tolerance (the local error per step), not a step to double"}
    elif step > scene.time.end:
        parts["time"] = {"status": "off", "why": f"twice time.step ({step:g} s) is past "
                         f"time.end ({scene.time.end:g} s)"}
    else:
        parts["time"] = _part(apply_overrides(scene, {**QUIET, "time.step": step}),
                              Path(out_dir) / "error_estimate" / "step", rerun, fine,
                              order(scene.time),
                              sizes, {"step_s": step})
    coarse, why = runnable_coarser(scene, device)
    if coarse is None:
        parts["space"] = {"status": "off", "why": why}
    else:
        parts["space"] = _part(apply_overrides(coarse, QUIET), Path(out_dir) / "error_estimate"
                               / "mesh", rerun, fine, device.convergence_order(scene), sizes,
                               {"coarse_mesh": mesh_settings(coarse, device),
                                "unhalved": unhalved(scene, device)})
    done = [p for p in parts.values() if p["status"] == "done"]
    relative: dict = {}
    for p in done:
        for q, e in p["relative"].items():
            relative[q] = relative.get(q, 0.0) + e
    elapsed = time.perf_counter() - t0
    return {"status": "done" if len(done) == len(parts) else "partial" if done else "failed",
            "method": "richardson", **parts, "relative": relative, "time_s": elapsed,
            "cost_fraction": elapsed / max(summary["wall_time_s"], 1e-9)}


def _part(scene: Scene, folder: Path, rerun, fine: dict, order: float, sizes: dict,
          about: dict) -> dict:
    t0 = time.perf_counter()
    what = (f"time.step = {about['step_s']:g} s" if "step_s" in about else
            ", ".join(f"{k} = {v}" for k, v in about["coarse_mesh"].items()))
    log.info("the error estimate's run in %s (%s); its lines follow",
             folder.relative_to(folder.parents[1]), what)
    try:
        other = rerun(scene, folder)
    except RuntimeError as err:
        return {"status": "failed", "why": f"the run of {folder.name} failed: {err}", **about}
    coarse = quantities(other)
    return {"status": "done", "order": order, **about, "dofs": other["dofs"],
            "steps": other["steps"], "time_s": time.perf_counter() - t0,
            **compare(fine, coarse, order, sizes), "values": coarse}


def describe(est: dict) -> str:
    """One line for the log."""
    if est.get("status") in ("off", "failed"):
        whys = [est.get("why")] if "why" in est else [
            f"{k}: {p.get('why')}" for k, p in est.items() if isinstance(p, dict) and "why" in p]
        return "no error estimate: " + "; ".join(str(w) for w in whys)
    shown = ", ".join(f"{q.replace('_', ' ')} {e:.1e}" for q, e in est["relative"].items())
    parts = "; ".join(f"{k} {p['status']}" + (f" ({p['why']})" if "why" in p else "")
                      + (f" ({left_out(p['unhalved'])})" if p.get("unhalved") else "")
                      for k, p in est.items() if k in ("time", "space"))
    return (f"estimated relative discretisation error (Richardson in time and mesh, "
            f"{est['time_s']:.1f} s = {est['cost_fraction']:.0%} of the run; {parts}): {shown}")
