"""A scene run, from file to results: build what the scene needs, load it from rest, sweep,
and write the results.

Every converged sweep value is written as soon as it is reached (its row in sweep.csv, its
profile, summary.json), so a failure later in the sweep keeps what was computed.
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path

import numpy as np
from mpi4py import MPI

from fsi.accuracy import target
from fsi.accuracy.estimate import coarse_first, describe, estimate
from fsi.devices import device_for
from fsi.reduced.model import summary_block as reduced_model
from fsi.report import lines
from fsi.report.contact import UNCHECKED_LEAKAGE, UNCHECKED_LEAKAGE_QUADS, closing_pressure, \
    lubrication_flow, patch_csv, unresolved_leakage
from fsi.report.contact import summary_block as contact_summary
from fsi.report.observables import headline, max_deflection, membrane_profile, observables
from fsi.report.output import Results, scene_toml
from fsi.report.plots import plot_results
from fsi.scene import CONTINUABLE, Scene, SceneError, at_sweep_value, check_resumable
from fsi.scene import load as load_file
from fsi.solve import build, solve_scene
from fsi.solve.continuation import ContinuationError
from fsi.solve.options import refusal
from fsi.solve.snes import PETScError
from fsi.transient import TransientFailed, run_transient

log = logging.getLogger(__name__)


class RunFailed(RuntimeError):
    """The run stopped before the end; the summary on disk says how far it got."""


def load_scene(path: str | Path, overrides: list[str] = ()) -> Scene:
    """The scene file with its overrides, checked against its device: everything a run needs
    to refuse bad input (SceneError, one line) before it builds or writes anything."""
    scene = load_file(path, overrides)
    device_for(scene)
    return scene


def run(scene: Scene, out_dir: Path, comm: MPI.Comm = MPI.COMM_WORLD,
        write_fields: bool = True, render: bool = False, resume: bool = False) -> dict:
    """Solve the scene and write its results to out_dir; returns the summary.

    A sweep of a continuable key (`fsi.scene.CONTINUABLE`) is one continuation; a sweep of any
    other numeric key (a length, a mesh setting) rebuilds mesh and forms for every value and
    solves each from rest. The summary carries the discretisation error estimate
    (fsi.accuracy.estimate); with solver.target_error the mesh is refined until it is met.
    """
    t_start = time.perf_counter()
    device_for(scene)  # a scene its device cannot run is refused before anything is written
    if scene.transient:
        if render:
            log.warning("--render draws a steady state; a transient run's fields are in "
                        "its fields.bp series")
        try:
            return run_transient(scene, Path(out_dir), comm, write_fields, resume)
        except TransientFailed as err:
            raise RunFailed(str(err)) from None
    target.check(scene)
    rows = completed_rows(scene, Path(out_dir)) if resume else []
    if resume and _finished(Path(out_dir)):
        log.info("nothing to resume: the run in %s is complete", out_dir)
        return json.loads((Path(out_dir) / "summary.json").read_text())
    if not scene.solver.target_error:
        final, solver, _ = _run_level(scene, Path(out_dir), comm, write_fields, rows, t_start)
    else:
        final, solver = target.refine(
            scene, lambda s, previous, initial: _run_level(
                s, Path(out_dir), comm, write_fields, rows if s is scene else [], t_start,
                previous, initial),
            t_start)
        Results(out_dir, comm).write_json("summary.json", final)
    if render:
        from fsi.report.render import render as render_pictures  # pyvista only when asked for

        render_pictures(solver.disc, Path(out_dir))
        comm.barrier()
    return final


def floorless_gap(disc, obs: dict) -> str:
    """Why a negative min_gap of a device without a floor is not a contact ('' if none): its
    min_gap is geometry.H minus the deflection, the depth of a channel the wall is not over."""
    if disc.domain.device.fluid or obs.get("min_gap", 0.0) >= 0.0:
        return ""
    H = disc.domain.dims.H * disc.scales.length
    return (f"max deflection {obs['max_deflection']:.4g} m is past geometry.H = {H:.4g} m, so "
            f"min_gap is negative ({obs['min_gap']:.4g} m): the {disc.domain.device.name} "
            "device has no floor, nothing stops the wall there; a wall over a channel of that "
            "depth would touch its floor (channel-3d models the contact)")


def _run_level(scene: Scene, out_dir: Path, comm: MPI.Comm, write_fields: bool, rows: list,
               t_start: float, previous: list | None = None, initial=None):
    """run() on one mesh: (the summary, the last solver, the rows). `rows` are the values a
    resumed sweep finished; `previous` the rows of the same scene on a mesh with every cell
    twice as large (target_error's last level), which the error estimate then uses, and
    `initial` that level's solution (a single solve's first guess)."""
    sw = scene.sweep
    results = Results(out_dir, comm)
    results.write_text("scene.toml", scene_toml(scene.to_dict()))
    values = list(sw.values[len(rows):])
    if rows and sw.method == "arclength":
        values = [rows[-1]["value"], sw.values[-1]]
    elif rows:
        values = [rows[-1]["value"]] + values  # start again from the last converged value
    rebuild = bool(sw.parameter) and sw.parameter not in CONTINUABLE
    if rebuild and rows:
        values = values[1:]  # a rebuilt value is solved anew: no restart point needed
    solvers = [build(at_sweep_value(scene, values[0]) if rebuild and values else scene, comm)]
    reduced = reduced_model(scene)
    said = {"leakage": False, "floorless": False}  # warnings given once a run
    totals = {"iterations": 0, "build": solvers[0].build_time, "assembly": 0.0, "solve": 0.0,
              "output": 0.0}

    def summary(converged: bool, **extra) -> dict:
        last = rows[-1] if rows else {}
        solver = solvers[-1]
        return {
            **{k: last.get(k) for k in ("max_deflection", "max_outward_deflection", "min_gap",
                                        "pressure_drop", "flow_rate", "min_mesh_jacobian",
                                        "min_mesh_quality")},
            **{k: last[k] for k in ("drag", "lift", "mean_tension") if k in last},
            **contact_summary(last),
            **{f"displacement_{name}": [last[f"displacement_{name}_x"],
                                        last[f"displacement_{name}_y"]]
               for name in solver.disc.domain.probes if f"displacement_{name}_x" in last},
            "newton_iterations": totals["iterations"],
            # Jacobians assembled (with a direct solver, a factorisation each): what Newton's
            # kept Jacobians save shows here, not in its iterations.
            "jacobians": sum(sv.problem.jacobians for sv in solvers),
            "dofs": solver.dofs,
            "dimension": solver.disc.mesh.mesh.geometry.dim,
            "wall_time_s": time.perf_counter() - t_start,
            "build_time_s": totals["build"],
            # Continuation and Newton alone; writing results and pictures (not --render) apart.
            "solve_time_s": totals["solve"],
            "output_time_s": totals["output"],
            "assembly_time_s": totals["assembly"] + solver.problem.assembly_time,
            "converged": converged,
            "physics": solver.disc.physics.label,
            "mesh_motion": solver.scene.solver.mesh_motion,
            "mesh_motion_fallbacks": [f for sv in solvers for f in sv.fallbacks],
            "mpi_ranks": comm.size,
            "sweep_parameter": sw.parameter or None,
            **closing(solver.disc),
            "sweep": rows if sw.parameter else None,
            **({"reduced_model": reduced} if reduced is not None else {}),
            **extra,
        }

    def closing(disc) -> dict:
        """A valve's sweep in the control pressure: where it closed."""
        if disc.contact is None or not sw.parameter:
            return {}
        if disc.domain.floor is not None:
            return {"closing_pressure": closing_pressure(rows, sw.parameter, 0.0, "closure")}
        touch = disc.contact.touching * disc.scales.length
        return {"closing_pressure": closing_pressure(rows, sw.parameter, touch)}

    def at_value(value) -> str:
        return f"{sw.parameter} = {value:g}" if sw.parameter else "the solution"

    def on_value(value, report, iterations):
        t0 = time.perf_counter()
        disc = solvers[-1].disc
        totals["iterations"] += iterations
        obs = observables(disc)
        if "contact_length" in obs:  # a 2D wall that may touch the floor
            at = at_sweep_value(scene, value) if sw.parameter else scene
            lubrication = lubrication_flow(obs, at.fluid.viscosity)
            if lubrication is not None:
                obs["lubrication_flow"] = lubrication
                why = unresolved_leakage(obs)
                if why and not said["leakage"]:  # once a run; every closed row has the bound
                    said["leakage"] = True
                    log.warning("%s: %s", at_value(value), why)
        why = floorless_gap(disc, obs)
        if why and not said["floorless"]:
            said["floorless"] = True
            log.warning("%s: %s", at_value(value), why)
        X, d = membrane_profile(disc)
        k = len(rows)
        rows.append({"value": value, **obs, "newton_iterations": iterations})
        suffix = f"_{k:03d}" if sw.parameter else ""
        if len(X):
            results.write_profile(f"profile{suffix}.csv", X, d)
        if disc.contact is not None and disc.mesh.mesh.geometry.dim == 3:
            results.write_text(f"contact_patch{suffix}.csv", patch_csv(disc))
        if lines.applies(disc):  # 3D channels: the latest value's lines
            write_lines(results, disc, reduced_model(at_sweep_value(scene, value))
                        if sw.parameter else reduced)
        if write_fields:
            results.write_fields(f"fields{suffix}.bp", disc)
        if sw.parameter:
            results.write_rows("sweep.csv", rows)
        # Until the run ends, the summary says how far it got.
        results.write_json("summary.json", summary(converged=False, in_progress=True))
        totals["output"] += time.perf_counter() - t0
        residual = report.final_residual if report is not None else float("nan")
        where = (f"[{k + 1}/{len(sw.values) if sw.method == 'natural' else '~'}] "
                 f"{sw.parameter} = {value:g}: " if sw.parameter else "")
        log.info("%s%s; %d Newton its, residual %.1e, %.1f s", where, headline(obs),
                 iterations, residual, time.perf_counter() - t_start)

    def timed(solver, *args, **kw):
        """solve_scene, its time less what on_value spent writing counted as solve time."""
        t0, written = time.perf_counter(), totals["output"]
        try:
            solve_scene(solver, *args, **kw)
        finally:
            totals["solve"] += time.perf_counter() - t0 - (totals["output"] - written)

    if initial is None and not rebuild and not rows and (values or not sw.parameter):
        initial = first_guess(at_sweep_value(scene, values[0]) if sw.parameter else scene,
                              None if sw.parameter else reduced)
    dim = solvers[0].disc.mesh.mesh.geometry.dim
    first = coarse_first(scene, comm, dim) if initial is None and previous is None else None
    if first is not None:
        initial = first["state"]
    elif initial is None and previous is None and sw.parameter and values and not rebuild:
        # A 3D sweep's first value from the coarse mesh's solution there too (its estimate, if
        # any, solves the coarse sweep after the run, as a sweep's does).
        start = coarse_first(at_sweep_value(scene, values[0]), comm, dim)
        if start is not None:
            initial = start["state"]
            log.info("%s = %g starts from the coarse mesh's solution there (%.3g s)",
                     sw.parameter, values[0], start["time_s"])
    try:
        if not sw.parameter:
            timed(solvers[0], on_value, initial=initial)
        elif rebuild:
            made = []  # each value's coarse solve where it starts the value's own (3D)
            for k, value in enumerate(values):
                at = at_sweep_value(scene, value)
                if k > 0:
                    totals["assembly"] += solvers[-1].problem.assembly_time
                    solvers[-1].problem.destroy()
                    solvers.append(build(at, comm))
                    totals["build"] += solvers[-1].build_time
                # A new mesh per value, each solved as a single solve is: from the reduced
                # model's state, or in 3D from the coarse mesh's solution.
                start = first_guess(at, None)
                if start is None and previous is None:
                    made.append(coarse_first(at, comm, dim))
                    start = made[-1]["state"] if made[-1] is not None else None
                timed(solvers[-1], lambda _v, r, its, value=value: on_value(value, r, its),
                      initial=start)
            if made and len(made) == len(rows) and all(m is not None for m in made):
                # every value's coarse solve made: the estimate's coarse sweep, as a single
                # solve's (a resumed sweep's estimate solves its own, for every row)
                first = {"rows": [r for m in made for r in m["rows"]],
                         "dofs": made[-1]["dofs"], "time_s": sum(m["time_s"] for m in made)}
        elif values:
            timed(solvers[0], on_value, values, report_first=not rows, initial=initial,
                  predictor=sweep_predictor(scene) if reduced is not None else None)
    except ContinuationError as err:
        message = str(err) + contact_hint(solvers[-1].disc, solvers[-1].scene)
        results.write_json("summary.json", summary(
            converged=False, reason=err.report.message, last_converged=err.last_value,
            message=message))
        raise RunFailed(message) from err
    except PETScError as err:
        results.write_json("summary.json", summary(converged=False, reason=str(err),
                                                   message=str(err)))
        if scene.solver.petsc:  # most likely the user's options
            raise refusal(scene.solver.petsc, err, "the linear solver failed") from None
        raise RunFailed(f"the linear solver failed ({err})") from None
    finally:
        t0 = time.perf_counter()
        if comm.rank == 0:
            plot_results(results.dir)
        totals["output"] += time.perf_counter() - t0
    run_time = totals["build"] + totals["solve"]
    t0 = time.perf_counter()
    est = estimate(scene, rows, comm, run_time, dim, solvers[-1].dofs, previous,
                   state=solvers[-1].disc.state, first=first)
    log.info("%s", describe(est))
    if reduced is not None and reduced.get("status") == "ok" and reduced["outside_validity"] \
            and rows:
        log.info("the reduced model (summary.json's reduced_model) is outside its validity "
                 "here (%s): its pressure drop %.4g Pa is %+.1f %% from the solve's",
                 "; ".join(reduced["outside_validity"]), reduced["pressure_drop"],
                 100 * (reduced["pressure_drop"] / rows[-1]["pressure_drop"] - 1)
                 if rows[-1].get("pressure_drop") else float("nan"))
    closed = any(r.get("lubrication_flow") for r in rows)  # a 2D valve that closed
    if est["status"] != "done" and closed and not said["leakage"]:
        log.warning("%s", UNCHECKED_LEAKAGE_QUADS if scene.mesh.cell_type == "quadrilateral"
                    else UNCHECKED_LEAKAGE)
    if sw.parameter and est["status"] == "done":
        results.write_rows("sweep.csv", rows)  # now with the error_<quantity> columns
    final = summary(converged=True, error_estimate=est,
                    estimate_time_s=time.perf_counter() - t0)
    results.write_json("summary.json", final)
    return final, solvers[-1], rows


def contact_hint(disc, scene: Scene) -> str:
    """What to try when a solve stopped with the wall at (or next to) the floor: the fluid
    cells squeezed into the contact gap, and the wall's at its clamped corners, are what stop
    a valve (docs/valve.md); '' otherwise. `disc` holds the last converged state."""
    if disc.contact is None or not disc.domain.profile:
        return ""
    gap = disc.domain.dims.H - max_deflection(*membrane_profile(disc)) / disc.scales.length
    if gap > 3.0 * disc.contact.touching:
        return ""
    return " The wall was at the floor: " + gap_advice(disc.contact.gap / disc.domain.dims.H,
                                                        scene)


# From this contact gap (a fraction of H) on, a larger one no longer carries the 2D valve demo
# further with the neo-Hookean mesh motion: 3 % and 5 % stop at 82.2 and 83.1 kPa, and with a
# 3.9 times softer wall at 20.9 and 21.1 kPa (docs/valve.md). With the spine mesh motion no
# gap from the default 0.5 % on does (81.2 kPa at 0.5 %).
GAP_THAT_HELPS = 0.03


def gap_advice(fraction: float, scene: Scene) -> str:
    """contact_hint's advice at a contact gap of `fraction` of H."""
    if scene.solver.mesh_motion != "spine":
        device, remedies = device_for(scene), []
        kinds = device.column_cell_types(scene)
        if kinds:
            cells = "" if device.has_columns(scene) else f"mesh.cell_type = {kinds[0]!r} with "
            remedies.append(f"{cells}solver.mesh_motion = 'spine' squeezes them evenly "
                            "(demos/valve_2d.toml: to 3.5 times its closing pressure with the "
                            "default gap)")
        if fraction < GAP_THAT_HELPS:
            remedies.append(f"a larger wall.contact_gap carries it further (now {fraction:g})")
        if remedies:
            return ("the fluid cells squeezed into the contact gap limit how far a valve goes; "
                    + "; ".join(remedies) + "; docs/valve.md.")
    # What was measured on the demo, not a diagnosis of this run (a 3D valve may stop
    # otherwise: the rounded duct's with the default gap diverges at 25.9 kPa).
    return ("with the spine mesh motion the 2D valve demo stops where the wall's cells at its "
            "clamped corners fold, at a control pressure of about 0.042 times the wall's "
            "Young's modulus (3.5 times its closing pressure, 2.8 times with a 3.9 times softer "
            "wall), sooner on a finer mesh, whose corner cells are smaller; a larger contact gap "
            f"did not carry it further there (now {fraction:g} of H; docs/valve.md).")


def first_guess(scene: Scene, block: dict | None = None):
    """The reduced model's state where it describes the scene (it applies, solves, and the
    scene breaks none of its assumptions): Newton's start instead of rest, which saves about
    one iteration of four on the shallow channel. None elsewhere. `block`: the model's answer
    at this scene if already computed."""
    block = block if block is not None else reduced_model(scene)
    if block is None or block.get("status") != "ok" or block["outside_validity"]:
        return None
    if block.get("channel") == "plane":  # not built: a plane channel solves from rest in ~5
        return None
    from fsi.reduced.guess import filler

    return filler(scene, block)


def sweep_predictor(scene: Scene):
    """The reduced model's prediction of a sweep's first step (fsi.reduced.guess.Increment),
    at the values where it describes the scene."""
    from fsi.reduced.guess import Increment

    return Increment(lambda value: first_guess(at_sweep_value(scene, value)))


def write_lines(results: Results, disc, reduced: dict | None) -> None:
    """profile_spanwise.csv (a deformable wall's) and pressure_along.csv (with the pressure of
    `reduced`, the reduced model's answer at the same value, beside the solve's)."""
    if lines.has_wall(disc):
        rows = ["x_m,y_m,deflection_m"]
        for x, y, d in lines.spanwise_profiles(disc):
            rows += [f"{x:.10e},{a:.10e},{b:.10e}" for a, b in zip(y, d)]
        results.write_text("profile_spanwise.csv", "\n".join(rows) + "\n")
    x, p = lines.pressure_along(disc)
    if reduced is not None and reduced.get("status") == "ok":
        along = reduced["along"]
        q = np.interp(x, along["x"], along["pressure"])
        rows = ["x_m,pressure_Pa,reduced_pressure_Pa"] + [
            f"{a:.10e},{b:.10e},{c:.10e}" for a, b, c in zip(x, p, q)]
    else:
        rows = ["x_m,pressure_Pa"] + [f"{a:.10e},{b:.10e}" for a, b in zip(x, p)]
    results.write_text("pressure_along.csv", "\n".join(rows) + "\n")


def completed_rows(scene: Scene, out_dir: Path) -> list[dict]:
    """The sweep values an interrupted run of this scene finished (read from sweep.csv)."""
    from fsi.report.plots import read_rows

    check_resumable(scene, out_dir)
    if not scene.sweep.parameter or not (out_dir / "sweep.csv").exists():
        return []
    rows = read_rows(out_dir / "sweep.csv")
    for row in rows:
        row["newton_iterations"] = int(row["newton_iterations"])
    if scene.sweep.method == "natural":
        done = [r["value"] for r in rows]
        if done != list(scene.sweep.values[: len(done)]):
            raise SceneError(f"--resume '{out_dir}': sweep.csv does not match sweep.values")
    return rows


def _finished(out_dir: Path) -> bool:
    path = out_dir / "summary.json"
    return path.exists() and json.loads(path.read_text()).get("converged") is True
