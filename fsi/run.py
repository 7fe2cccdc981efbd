"""A scene run: build what the scene needs, load it from rest, sweep, and write the results.

Every converged sweep value is written as soon as it is reached (its row in sweep.csv, its
profile, summary.json), so a failure later in the sweep keeps what was computed.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import time
from dataclasses import dataclass, field
from pathlib import Path

from mpi4py import MPI

from fsi import discretisation
from fsi.channel import build_domain
from fsi.continuation import (
    ArclengthControl,
    ContinuationError,
    StepControl,
    arclength,
    natural,
)
from fsi.observables import headline, membrane_profile, observables
from fsi.output import Results, scene_toml
from fsi.plots import plot_results
from fsi.parameters import Coefficients
from fsi.physics import choose_physics, choose_scales
from fsi.scene import CONTINUABLE, Scene, SceneError, apply_overrides, sweep_value
from fsi.snes import NonlinearProblem, PETScError, SolveReport

log = logging.getLogger(__name__)

_prefix_counter = iter(range(1_000_000))


class RunFailed(RuntimeError):
    """The run stopped before the end; the summary on disk says how far it got."""


class ParameterSystem:
    """A NonlinearProblem seen by continuation as a function of one coefficient."""

    def __init__(self, problem: NonlinearProblem, coefficients: Coefficients, key: str):
        self.problem, self.coefficients, self.key = problem, coefficients, key
        self.iterations = 0

    def set_parameter(self, value: float) -> None:
        self.coefficients.set(self.key, value)

    def solve(self) -> SolveReport:
        report = self.problem.solve()
        self.iterations += report.iterations
        return report

    def get_state(self):
        return self.problem.get_state()

    def set_state(self, x) -> None:
        self.problem.set_state(x)

    def state_is_valid(self) -> bool:
        """No inverted element in the current state (always true for a mesh that is fixed)."""
        min_det = self.problem.min_jacobian
        return min_det is None or min_det() > 0.0


class ScaledParameterSystem(ParameterSystem):
    """The sweep seen by arclength continuation: parameter s in [0, 1] maps to
    start + s (end - start), so that the parameter and the (scaled) state weigh alike."""

    def __init__(self, problem, coefficients, key, start: float, end: float):
        super().__init__(problem, coefficients, key)
        self.start, self.span = start, end - start
        self.current_parameter = 0.0
        self._r = problem.b.duplicate()
        self._ksp = problem.snes.getKSP()

    def value(self, s: float) -> float:
        return self.start + s * self.span

    def set_parameter(self, s: float) -> None:
        self.current_parameter = s
        super().set_parameter(self.value(s))

    def residual(self):
        return self.problem.assemble_residual(self._r)

    def factor_jacobian(self) -> None:
        A = self.problem.assemble_jacobian()
        self._ksp.setOperators(A)

    def jacobian_solve(self, rhs):
        out = rhs.duplicate()
        self._ksp.solve(rhs, out)
        return out


@dataclass
class Solver:
    """Everything built for a scene, ready to solve."""

    scene: Scene
    disc: discretisation.Discretisation
    problem: NonlinearProblem
    build_time: float
    fallbacks: list = field(default_factory=list)  # mesh-motion laws switched during the run

    @property
    def dofs(self) -> int:
        im = self.disc.state.function_space.dofmap.index_map
        return im.size_global * self.disc.state.function_space.dofmap.index_map_bs


def build(scene: Scene, comm: MPI.Comm = MPI.COMM_WORLD, physics=None) -> Solver:
    """Build the discretisation and solver; `physics` overrides the scene's own choice (so
    tests can compare a skipped path with the full one)."""
    t0 = time.perf_counter()
    physics = physics or choose_physics(scene)
    scales = choose_scales(scene, physics)
    domain = build_domain(scene, scales, comm)
    coefficients = Coefficients(domain.mesh.mesh, scene, scales)
    disc = discretisation.build(domain, coefficients, physics, scales, scene)
    return Solver(scene, disc, _problem(disc, scene), time.perf_counter() - t0)


def _problem(disc: discretisation.Discretisation, scene: Scene) -> NonlinearProblem:
    s = scene.solver
    if s.linear_solver == "iterative" and disc.iterative is None:
        raise SceneError(f"scene key 'solver.linear_solver' = {s.linear_solver!r} is for "
                         "deformable solid walls (alone, or coupled to a flow); this scene "
                         "has none")
    problem = NonlinearProblem(
        disc.residual, disc.state, disc.bcs,
        petsc_options_prefix=f"fsi{next(_prefix_counter)}_",
        petsc_options=s.petsc,
        min_jacobian=disc.min_jacobian_fn(),
    )
    if s.linear_solver == "iterative":
        disc.iterative(problem, disc, s.petsc)
    problem.set_tolerances(rtol=s.rtol, atol=s.atol, max_it=s.max_iterations)
    return problem


# When continuation fails with one mesh-motion law, the next one in this order is tried from
# the last converged state (stiffer against the cell inversion that stops the softer ones).
STIFFER_MESH_LAW = {"laplace": "elastic", "elastic": "hyperelastic"}
# Step halvings a law gets before the stiffer one takes over (the stiffest gets max_retries):
# a law that needs more is spending Newton iterations on a mesh it can barely keep valid.
RETRIES_BEFORE_FALLBACK = 3
HEALTHY_JACOBIAN = 0.25


def switch_mesh_law(solver: Solver, law: str) -> None:
    """Rebuild the forms with another mesh-motion law on the same mesh, keeping the state."""
    t0 = time.perf_counter()
    old = solver.disc
    scene = apply_overrides(solver.scene, {"solver.mesh_motion": law})
    disc = discretisation.build(old.domain, old.coefficients, old.physics, old.scales, scene)
    disc.state.x.array[:] = old.state.x.array  # same mesh and spaces: the same dof layout
    problem = _problem(disc, scene)
    problem.assembly_time = solver.problem.assembly_time
    solver.problem.destroy()
    solver.scene, solver.disc, solver.problem = scene, disc, problem
    solver.build_time += time.perf_counter() - t0


def _continue(solver: Solver, system: "ParameterSystem", start: float, targets: list[float],
              control: StepControl, on_step=None) -> list[SolveReport]:
    """Natural continuation of `system` through `targets`; if it fails in a moving mesh and
    a stiffer mesh-motion law exists, go on with that law.

    The stiffer law starts from the last converged state whose mesh was still healthy (min
    det F >= HEALTHY_JACOBIAN): a mesh the failing law has nearly folded is a poor start.
    """
    reached: list[SolveReport] = []
    healthy = (start, system.get_state())

    def step(value, report, is_target):
        nonlocal healthy
        if is_target:
            reached.append(report)
        min_det = solver.problem.min_jacobian
        if min_det is not None and min_det() >= HEALTHY_JACOBIAN:
            healthy[1].destroy()
            healthy = (value, system.get_state())
        if on_step is not None:
            on_step(value, report, is_target)

    name = "load factor" if system.key == "ramp" else system.key
    moving = solver.disc.physics.fluid and solver.disc.physics.solid
    while True:
        law = STIFFER_MESH_LAW.get(solver.scene.solver.mesh_motion) if moving else None
        attempt = control if law is None else dataclasses.replace(
            control, max_retries=min(control.max_retries, RETRIES_BEFORE_FALLBACK))
        try:
            natural(system, start, targets[len(reached):], attempt, step, name=name)
            return reached
        except ContinuationError as err:
            if law is None:
                raise
            start = healthy[0]
            log.warning("mesh motion '%s' failed (%s) at %s = %.6g; continuing with '%s' from "
                        "%.6g", solver.scene.solver.mesh_motion, err.report.message, name,
                        err.last_value, law, start)
            solver.fallbacks.append({"parameter": name, "value": err.last_value,
                                     "restart": start, "from": solver.scene.solver.mesh_motion,
                                     "to": law, "reason": err.report.message})
            system.set_state(healthy[1])
            system.set_parameter(start)
            switch_mesh_law(solver, law)
            system.problem = solver.problem


def solve_scene(solver: Solver, on_value=None, values: list[float] | None = None,
                report_first: bool = True) -> None:
    """Load from rest to the scene (or to the first of `values`, default the sweep's), then
    sweep through the rest of them.

    on_value(value, report, newton_iterations) is called at the scene and at every sweep
    value (at every step for arclength); value is None for a single solve. With
    report_first=False the first value is solved but not reported (a resumed sweep).
    """
    scene, c = solver.scene, solver.disc.coefficients
    sw = scene.sweep
    values = list(sw.values) if values is None else list(values)
    control = StepControl(initial_fraction=1.0 / scene.solver.load_steps,
                          max_retries=scene.solver.max_retries)
    if sw.parameter:
        c.set(sw.parameter, values[0])
    c.set("ramp", 0.0)
    solver.disc.set_rest()  # no load, no flow, no deformation, pi = 0
    ramp = ParameterSystem(solver.problem, c, "ramp")
    reports = _continue(solver, ramp, 0.0, [1.0], control)
    if on_value and report_first:
        on_value(values[0] if sw.parameter else None, reports[-1], ramp.iterations)
    if sw.parameter and len(values) > 1:
        if sw.method == "arclength":
            _arclength_sweep(solver, on_value, values[0], values[-1])
            return
        system = ParameterSystem(solver.problem, c, sw.parameter)

        def at_target(value, report, is_target):
            if is_target and on_value:
                on_value(value, report, system.iterations)
                system.iterations = 0

        sweep_control = StepControl(initial_fraction=1.0, max_retries=scene.solver.max_retries)
        _continue(solver, system, values[0], values[1:], sweep_control, at_target)


def _arclength_sweep(solver: Solver, on_value, start: float, end: float) -> None:
    """From start to end along the solution branch, through folds; every step is recorded,
    and the end value is solved exactly."""
    sw = solver.scene.sweep
    system = ScaledParameterSystem(solver.problem, solver.disc.coefficients, sw.parameter,
                                   start, end)
    control = ArclengthControl(step=0.1, max_step=0.25, min_step=1e-4,
                               tol=solver.scene.solver.atol * 10)

    def step(s, its):
        if s < 1.0 and on_value:
            on_value(system.value(s), None, its)

    arclength(system, 0.0, stop=lambda s, k: s >= 1.0, control=control, on_step=step,
              name=sw.parameter)
    natural(ParameterSystem(solver.problem, solver.disc.coefficients, sw.parameter),
            system.value(system.current_parameter), [end],
            StepControl(initial_fraction=1.0),
            on_step=lambda v, r, t: on_value and t and on_value(v, r, r.iterations))


def run(scene: Scene, out_dir: Path, comm: MPI.Comm = MPI.COMM_WORLD,
        write_fields: bool = True, render: bool = False, resume: bool = False) -> dict:
    """Solve the scene and write its results to out_dir; returns the summary.

    A sweep of a continuable key (`fsi.scene.CONTINUABLE`) is one continuation; a sweep of any
    other numeric key (a length, a mesh setting) rebuilds mesh and forms for every value and
    solves each from rest.
    """
    t_start = time.perf_counter()
    sw = scene.sweep
    rows = completed_rows(scene, Path(out_dir)) if resume else []
    if resume and _finished(Path(out_dir)):
        log.info("nothing to resume: the run in %s is complete", out_dir)
        return json.loads((Path(out_dir) / "summary.json").read_text())
    results = Results(out_dir, comm)
    results.write_text("scene.toml", scene_toml(scene.to_dict()))
    values = list(sw.values[len(rows):])
    if rows and sw.method == "arclength":
        values = [rows[-1]["value"], sw.values[-1]]
    elif rows:
        values = [rows[-1]["value"]] + values  # start again from the last converged value
    rebuild = bool(sw.parameter) and sw.parameter not in CONTINUABLE
    if rebuild and rows:
        values = values[1:]  # a rebuilt value is solved from rest: no restart point needed
    solvers = [build(_one_value(scene, values[0]) if rebuild and values else scene, comm)]
    totals = {"iterations": 0, "build": solvers[0].build_time, "assembly": 0.0}

    def summary(converged: bool, **extra) -> dict:
        last = rows[-1] if rows else {}
        solver = solvers[-1]
        return {
            **{k: last.get(k) for k in ("max_deflection", "max_outward_deflection", "min_gap",
                                        "pressure_drop", "flow_rate", "min_mesh_jacobian",
                                        "min_mesh_quality")},
            **{k: last[k] for k in ("drag", "lift", "mean_tension") if k in last},
            **{f"displacement_{name}": [last[f"displacement_{name}_x"],
                                        last[f"displacement_{name}_y"]]
               for name in solver.disc.domain.probes if f"displacement_{name}_x" in last},
            "newton_iterations": totals["iterations"],
            "dofs": solver.dofs,
            "dimension": solver.disc.mesh.mesh.geometry.dim,
            "wall_time_s": time.perf_counter() - t_start,
            "build_time_s": totals["build"],
            "assembly_time_s": totals["assembly"] + solver.problem.assembly_time,
            "converged": converged,
            "physics": solver.disc.physics.label,
            "mesh_motion": solver.scene.solver.mesh_motion,
            "mesh_motion_fallbacks": [f for sv in solvers for f in sv.fallbacks],
            "mpi_ranks": comm.size,
            "sweep_parameter": sw.parameter or None,
            "sweep": rows if sw.parameter else None,
            **extra,
        }

    def on_value(value, report, iterations):
        disc = solvers[-1].disc
        totals["iterations"] += iterations
        obs = observables(disc)
        X, d = membrane_profile(disc)
        k = len(rows)
        rows.append({"value": value, **obs, "newton_iterations": iterations})
        suffix = f"_{k:03d}" if sw.parameter else ""
        if len(X):
            results.write_profile(f"profile{suffix}.csv", X, d)
        if write_fields:
            results.write_fields(f"fields{suffix}.bp", disc)
        if sw.parameter:
            results.write_rows("sweep.csv", rows)
        # Until the run ends, the summary says how far it got.
        results.write_json("summary.json", summary(converged=False, in_progress=True))
        residual = report.final_residual if report is not None else float("nan")
        where = (f"[{k + 1}/{len(sw.values) if sw.method == 'natural' else '~'}] "
                 f"{sw.parameter} = {value:g}: " if sw.parameter else "")
        log.info("%s%s; %d Newton its, residual %.1e, %.1f s", where, headline(obs),
                 iterations, residual, time.perf_counter() - t_start)

    try:
        if not sw.parameter:
            solve_scene(solvers[0], on_value)
        elif rebuild:
            for k, value in enumerate(values):
                if k > 0:
                    totals["assembly"] += solvers[-1].problem.assembly_time
                    solvers[-1].problem.destroy()
                    solvers.append(build(_one_value(scene, value), comm))
                    totals["build"] += solvers[-1].build_time
                solve_scene(solvers[-1], lambda _v, r, its, value=value: on_value(value, r, its))
        elif values:
            solve_scene(solvers[0], on_value, values, report_first=not rows)
    except ContinuationError as err:
        results.write_json("summary.json", summary(
            converged=False, reason=err.report.message, last_converged=err.last_value,
            message=str(err)))
        raise RunFailed(str(err)) from err
    except PETScError as err:
        results.write_json("summary.json", summary(converged=False, reason=str(err),
                                                   message=str(err)))
        if scene.solver.petsc:  # most likely the user's options
            raise SceneError(f"scene key 'solver.petsc' = {scene.solver.petsc!r}: the linear "
                             f"solver failed ({err})") from None
        raise RunFailed(f"the linear solver failed ({err})") from None
    finally:
        if comm.rank == 0:
            plot_results(results.dir)
    final = summary(converged=True)
    results.write_json("summary.json", final)
    if render:
        from fsi.render import render as render_pictures  # pyvista only when asked for

        render_pictures(solvers[-1].disc, results.dir)
        comm.barrier()
    return final


def completed_rows(scene: Scene, out_dir: Path) -> list[dict]:
    """The sweep values an interrupted run of this scene finished (read from sweep.csv)."""
    from fsi.plots import read_rows
    from fsi.scene import SceneError, load

    if not (out_dir / "scene.toml").exists():
        raise SceneError(f"--resume '{out_dir}': no run to resume there (no scene.toml)")
    if load(out_dir / "scene.toml") != scene:
        raise SceneError(f"--resume '{out_dir}': the scene differs from the one run there")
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


def _one_value(scene: Scene, value: float) -> Scene:
    """The scene at one value of its (non-continuable) sweep key, as a single solve."""
    key = scene.sweep.parameter
    return apply_overrides(scene, {key: sweep_value(key, value), "sweep.parameter": "",
                                   "sweep.values": [], "sweep.method": "natural"})
