"""A transient scene's run: from its initial state through time to time.end, writing a row of
timeseries.csv after every step (so a failure keeps what was computed), the fields every
time.output_every steps, checkpoints every time.checkpoint_every steps, and summary.json with
the last values and, where the series has become periodic, mean, amplitude and frequency;
where a load steps, the response times of what it moves."""

from __future__ import annotations

import json
import logging
import resource
import time
from pathlib import Path

from mpi4py import MPI

from fsi import checkpoint
from fsi.accuracy.transient import describe, estimate
from fsi.report.contact import summary_block as contact_summary
from fsi.report.observables import displaced_volume, membrane_profile, observables
from fsi.report.output import FieldSeries, Results, scene_toml
from fsi.report.periodic import periodic
from fsi.report.response import responses
from fsi.report.plots import plot_results
from fsi.scene import Scene, SceneError, check_resumable
from fsi.solve import build, solve_scene
from fsi.solve.continuation import ContinuationError
from fsi.solve.transient import Clock, TransientError, initial_state, integrate

log = logging.getLogger(__name__)

# The columns of timeseries.csv (after time, step and Newton iterations), as the scene has them.
QUANTITIES = ("max_deflection", "min_gap", "displaced_volume", "pressure_drop", "flow_rate",
              "drag", "lift", "displacement_A_x", "displacement_A_y", "min_mesh_jacobian",
              "contact_length", "contact_area", "contact_width", "contact_force", "closed")
# Quantities whose periodic state summary.json reports.
PERIODIC = ("max_deflection", "displaced_volume", "pressure_drop", "flow_rate", "drag", "lift",
            "displacement_A_x", "displacement_A_y")
# Log a line every this fraction of the run's time.
LOG_EVERY = 0.05


class TransientFailed(RuntimeError):
    """The run stopped before time.end; timeseries.csv and summary.json say how far it got."""


def row_of(disc, t: float, dt: float, iterations: int) -> dict:
    obs = observables(disc)
    pushed = displaced_volume(disc)  # what the moving wall has pushed out of the fluid
    if pushed is not None:
        obs["displaced_volume"] = pushed
    keep = [k for k in QUANTITIES if k in obs]
    if not disc.physics.fluid:  # the fluid at rest: no drop, no flow
        keep = [k for k in keep if k not in ("pressure_drop", "flow_rate")]
    return {"time": t, "step": dt, "newton_iterations": iterations,
            **{k: obs[k] for k in keep}}


def closing_time(rows: list[dict]) -> dict:
    """A valve's closing in time: the first time the wall touches the floor (the step's end;
    None if it never does); {} without contact."""
    if "contact_force" not in rows[-1]:
        return {}
    touching = [r["time"] for r in rows if r.get("contact_force")]
    return {"closing_time_s": touching[0] if touching else None}


def run_transient(scene: Scene, out_dir: Path, comm: MPI.Comm = MPI.COMM_WORLD,
                  write_fields: bool = True, resume: bool = False) -> dict:
    t_start = time.perf_counter()
    out_dir = Path(out_dir)
    if resume:
        _check_resume(scene, out_dir)
    results = Results(out_dir, comm)
    results.write_text("scene.toml", scene_toml(scene.to_dict()))
    solver = build(scene, comm)
    disc = solver.disc
    totals = {"solve": 0.0, "output": 0.0, "iterations": 0, "jacobians": 0}  # this process's
    before = dict.fromkeys(totals, 0)  # the run's before the checkpoint it resumed from
    T = disc.scales.time
    if resume:
        clock, rows, before = checkpoint.load(out_dir, disc)
        log.info("resuming at t = %.6g s (step %d)", clock.time * T, clock.steps)
    else:
        t0 = time.perf_counter()
        initial_state(solver, lambda: solve_scene(solver))
        totals["solve"] += time.perf_counter() - t0
        clock, rows = Clock(), [row_of(disc, 0.0, 0.0, 0)]
    results.write_rows("timeseries.csv", rows)
    every = scene.time.output_every
    name = "fields.bp" if clock.steps == 0 else f"fields_{clock.steps:06d}.bp"
    series = FieldSeries(out_dir / name, disc) if write_fields else None
    if series is not None and (every or clock.steps == 0):
        series.write(clock.time * T)
    next_log = [clock.time * T + LOG_EVERY * scene.time.end]

    def run_totals(**now) -> dict:
        return {k: before.get(k, 0) + now.get(k, v) for k, v in totals.items()}

    def summary(status: str, **extra) -> dict:
        last, run = rows[-1], run_totals(jacobians=solver.problem.jacobians)
        periodic_state = {k: p for k in PERIODIC if k in last
                          for p in [periodic([r["time"] for r in rows], [r[k] for r in rows])]
                          if p is not None}
        return {
            "status": status,
            "converged": status == "done",
            "time_reached_s": last["time"],
            "time_end_s": scene.time.end,
            "steps": clock.steps,
            "scheme": scene.time.scheme,
            "adaptive": scene.time.adaptive,
            **{k: last[k] for k in QUANTITIES if k in last},
            **contact_summary(last),
            **closing_time(rows),
            "periodic": periodic_state,
            # (an oscillation has no end to time a response to)
            **responses(scene, rows, [k for k in PERIODIC if k not in periodic_state]),
            "newton_iterations": run["iterations"],
            "mean_newton_iterations": run["iterations"] / max(1, len(rows) - 1),
            "jacobians": run["jacobians"],  # assembled (a factorisation each, direct solver)
            "dofs": solver.dofs,
            "dimension": disc.mesh.mesh.geometry.dim,
            "physics": disc.physics.label,
            "mpi_ranks": comm.size,
            "wall_time_s": time.perf_counter() - t_start,
            "build_time_s": solver.build_time,
            # Solve and output times of the whole run, resumed or not; wall time: this process.
            "solve_time_s": run["solve"],
            "output_time_s": run["output"],
            # Solve time per second of simulated time (the cost of a longer run).
            "solve_time_per_simulated_s": run["solve"] / max(last["time"], 1e-300),
            # The largest resident memory of a rank (Linux reports kB).
            "peak_memory_mb": comm.allreduce(
                resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, op=MPI.MAX) / 1024.0,
            **extra,
        }

    def on_step(clock: Clock, report) -> None:
        t0 = time.perf_counter()
        totals["iterations"] += report.iterations
        t = clock.time * T
        rows.append(row_of(disc, t, clock.last_step * T, report.iterations))
        results.append_row("timeseries.csv", rows[-1])
        if series is not None and every and clock.steps % every == 0:
            series.write(t)
        if scene.time.checkpoint_every and clock.steps % scene.time.checkpoint_every == 0:
            solved = totals["solve"] + time.perf_counter() - integrating[0] - totals["output"]
            now = run_totals(solve=solved, jacobians=solver.problem.jacobians)
            checkpoint.save(out_dir, disc, clock, rows, now)
        if t >= next_log[0] - 1e-12 * scene.time.end:
            next_log[0] += LOG_EVERY * scene.time.end
            shown = {k: rows[-1][k] for k in ("displacement_A_y", "lift", "max_deflection",
                                              "flow_rate") if k in rows[-1]}
            log.info("t = %.4g s (step %d): %s; %d Newton its, %.1f s", t, clock.steps,
                     ", ".join(f"{k} = {v:.5g}" for k, v in shown.items()),
                     report.iterations, time.perf_counter() - t_start)
        totals["output"] += time.perf_counter() - t0

    t0 = time.perf_counter()
    integrating = [t0]
    try:
        integrate(solver, clock, on_step)
    except (TransientError, ContinuationError) as err:
        totals["solve"] += time.perf_counter() - t0 - totals["output"]
        results.write_json("summary.json", summary("failed", reason=str(err)))
        _finish(series, results, comm, disc)
        raise TransientFailed(str(err)) from None
    totals["solve"] += time.perf_counter() - t0 - totals["output"]
    if series is not None and not (every and clock.steps % every == 0):
        series.write(clock.time * T)  # the end state is always written
    final = summary("done")
    for name, p in final["periodic"].items():
        if p["settled"] is False:
            log.warning("%s has not settled: its amplitude changed by %+.1f %% over its last "
                        "period, so its mean, amplitude and frequency are a transient's "
                        "(a later time.end settles them)", name, 100 * p["amplitude_change"])
    _say_response(final.get("response"))
    results.write_json("summary.json", final)  # kept, should the estimate's runs fail
    final["error_estimate"] = estimate(
        scene, final, out_dir,
        lambda s, folder: run_transient(s, folder, comm, write_fields=False))
    if scene.solver.error_estimate != "off":  # (the estimate's own runs are 'off')
        log.info("%s", describe(final["error_estimate"]))
    results.write_json("summary.json", final)
    _finish(series, results, comm, disc)
    return final


def _say_response(block: dict | None) -> None:
    if not block:
        return
    times = {k: r for k, r in block.items() if isinstance(r, dict)}
    log.info("response to the step at t = %g s: %s", block["step_at_s"], "; ".join(
        f"{k.replace('_', ' ')} t63 {r['t63_s']:.4g} s, t90 {r['t90_s']:.4g} s"
        for k, r in times.items()))
    for name, r in times.items():
        if not r["settled"]:
            log.warning("%s has not settled by time.end: over the last tenth of the time since "
                        "the step it was up to %.1f %% of its change from its last value, so "
                        "its response times are against a value still moving (a later "
                        "time.end settles them)", name, 100 * r["last_change"])


def _finish(series, results: Results, comm, disc) -> None:
    """Close the field series, write the membrane's last profile and draw the pictures."""
    if series is not None:
        series.close()
    X, d = membrane_profile(disc)
    if len(X):
        results.write_profile("profile.csv", X, d)
    if comm.rank == 0:
        plot_results(results.dir)
    comm.barrier()


def _check_resume(scene: Scene, out_dir: Path) -> None:
    check_resumable(scene, out_dir)
    found = checkpoint.where(out_dir)
    if found is None:
        raise SceneError(f"--resume '{out_dir}': no checkpoint there (time.checkpoint_every "
                         "= 0, or the run stopped before its first)")
    summary = out_dir / "summary.json"
    if summary.exists():
        last = json.loads(summary.read_text())
        if last.get("status") == "done" and scene.time.end <= last["time_reached_s"] * (
                1 + 1e-12):
            raise SceneError(f"--resume '{out_dir}': the run there is complete (to extend it, "
                             "give a later time.end)")
    saved = json.loads((found / "clock.json").read_text())["rows"][-1]["time"]
    if scene.time.end < saved * (1 + 1e-12):
        raise SceneError(f"scene key 'time.end' = {scene.time.end!r}: not after the "
                         f"checkpoint in '{out_dir}' (t = {saved:.6g} s)")
