"""Time integration of a transient scene: one Newton solve of the monolithic system per step
(BDF2, backward Euler or Crank-Nicolson: fsi.discretisation.history), the loads following
their time histories (a theta scheme's old terms reading them at the last time), the step
halved when Newton fails and, with time.adaptive, chosen from BDF2's local error estimate.
Newton keeps a factorised Jacobian for time.jacobian_reuse iterations, from step to step
while the step stays the same and up to the next checkpoint (measured: FSI3's start-up 5
times faster, its periodic state and the valve step 2 times, docs/transient.md).

The state is predicted by extrapolating the previous levels (Newton's start). With
time.adaptive the predictor is quadratic, so that its distance to the solution is of the
scheme's own order: BDF2's local error is then about 2/11 of it (Milne's device; the error
constants are -2/9 for BDF2 and 1 for the quadratic extrapolation at a constant step).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from mpi4py import MPI

from fsi.scene import TIME_DEPENDENT
from fsi.solve.options import jacobian_reuse
from fsi.solve.snes import SolveReport

log = logging.getLogger(__name__)

# Milne's factor of BDF2 with a quadratic predictor (see the module's text).
MILNE = 2.0 / 11.0
# Steps change by at most these factors (adaptive: with a safety margin on the estimate).
GROW, SHRINK, SAFETY = 2.0, 0.25, 0.9
# Below this min det F of the mesh map, a failed step is put down to the mesh folding.
FOLDING = 0.01
# A last step shorter than this fraction of the step is merged into the one before it.
SLIVER = 1e-3
# A last step within this fraction of the step is the step (the round-off of a sum of steps).
ROUNDOFF = 1e-9


class TransientError(RuntimeError):
    """The integration stopped at `time` (s); the state holds the last step reached."""

    def __init__(self, message: str, time: float, report: SolveReport | None):
        super().__init__(message)
        self.time = time
        self.report = report


@dataclass
class Clock:
    """Where the integration is: time (scaled), the last step taken (scaled, None before the
    first) and the number of steps; and the accepted states before the newest two, which
    the quadratic predictor uses."""

    time: float = 0.0
    last_step: float | None = None
    steps: int = 0
    older: np.ndarray | None = None  # the state two levels before the newest
    older_step: float | None = None  # the step from `older` to the previous level
    next_step: float | None = None  # the step the next one starts from (scaled)


def histories(scene) -> dict:
    """key -> history of the loads that follow time (parsed once: a table is a file)."""
    out = {key: scene.history(key) for key in TIME_DEPENDENT}
    return {key: h for key, h in out.items() if h.shape != "constant"}


def set_loads(solver, t: float, following: dict | None = None) -> None:
    """The loads with a time history (`following`, default the scene's) at time t (s)."""
    scene, c = solver.scene, solver.disc.coefficients
    for key, history in (histories(scene) if following is None else following).items():
        c.set(key, history.at(t, scene.get(key)))


def initial_state(solver, solve_steady) -> None:
    """The state at t = 0: rest, or the steady solution at the loads' t = 0 values (which
    `solve_steady()` computes with the time derivatives switched off)."""
    disc = solver.disc
    c = disc.coefficients
    disc.time.steady()  # no time derivative: the forms are the steady ones
    set_loads(solver, 0.0)
    if solver.scene.time.initial == "steady":
        solve_steady()
    else:
        c.set("ramp", 1.0)
        disc.set_rest()
    disc.time.start(disc.state)


def integrate(solver, clock: Clock, on_step=None) -> Clock:
    """From clock.time to time.end; on_step(clock, report) after every step. Raises
    TransientError (the state at the last step reached) when a step fails after
    solver.max_retries halvings."""
    try:
        return _steps(solver, clock, on_step)
    finally:  # a steady solve after it assembles at every iteration again
        solver.problem.jacobian_lag = 1
        solver.problem.keep_across_solves = False
        solver.problem.fresh_jacobian()


def _steps(solver, clock: Clock, on_step) -> Clock:
    scene, disc, problem = solver.scene, solver.disc, solver.problem
    tc, scales = scene.time, disc.scales
    end = tc.end / scales.time
    # A resumed run goes on with the step the uninterrupted one would have taken.
    step = clock.next_step or tc.step / scales.time
    x = disc.state.x.array
    previous, before = disc.time.previous.x.array, disc.time.before.x.array
    watched = _watched_dofs(disc) if tc.adaptive else None
    following = histories(scene)
    # The user's own PETSc lag, if given, stays theirs (it counts from each solve's start too
    # unless they make it persist across solves).
    reuse = jacobian_reuse(scene.solver.petsc, tc.jacobian_reuse)
    problem.keep_across_solves = reuse > 1
    every = tc.checkpoint_every
    kept_for = None  # the BDF coefficients the kept Jacobian was assembled with
    while clock.time < end * (1 - 1e-12):
        dt = min(step, end - clock.time)
        if end - clock.time - dt < SLIVER * dt:
            dt = end - clock.time
        if abs(end - clock.time - step) <= ROUNDOFF * step:
            # The last step, short of the others only by the round-off of their sum: the
            # step itself, so that a run to this end and one past it take the same steps.
            dt = step
        retries, report, extrapolate = 0, None, True
        while True:
            disc.time.set_step(dt, clock.last_step if clock.steps else None)
            coefficients = tuple(float(c.value) for c in disc.time.coefficients)
            # A Jacobian is kept from step to step only while the step's coefficients stay
            # the same, and never past a checkpoint: a resumed run starts with a fresh one,
            # and so does the uninterrupted run there, so the two stay alike.
            if (coefficients != kept_for or retries or not extrapolate
                    or (every and clock.steps % every == 0)):
                problem.fresh_jacobian()
            kept_for = coefficients
            set_loads(solver, (clock.time + dt) * scales.time, following)
            for key, history in following.items():  # what a theta scheme's old terms read
                disc.coefficients.set_earlier(key, history.at(clock.time * scales.time,
                                                              scene.get(key)))
            predicted = (_predict(clock, previous, before, dt, quadratic=tc.adaptive)
                         if extrapolate else previous.copy())
            x[:] = predicted
            for bc in disc.bcs:  # the boundary values of the new time, exactly
                bc.set(x)
            disc.state.x.scatter_forward()
            # A retry: a fresh Jacobian at every iteration, Newton as sure as it can be.
            problem.jacobian_lag = reuse if retries == 0 and extrapolate else 1
            report = problem.solve()
            valid = report.converged and _valid(problem)
            error = (_local_error(x, predicted, watched, disc.state.function_space.mesh.comm)
                     if valid and tc.adaptive and clock.older is not None else None)
            if valid and (error is None or error <= tc.tolerance or retries >=
                          scene.solver.max_retries):
                break
            if not valid and extrapolate and clock.steps > 0:
                # An extrapolation through a jump (a load switched on, a start from rest)
                # can be a worse start than the last state: that first, then shorter steps.
                extrapolate = False
                log.debug("t = %.6g s: %s; again from the last state",
                          clock.time * scales.time, report.message)
                continue
            why = (report.message if not report.converged else
                   "inverted element" if not valid else
                   f"local error {error:.2e} > time.tolerance {tc.tolerance:g}")
            if retries >= scene.solver.max_retries:
                x[:] = previous
                disc.state.x.scatter_forward()
                raise TransientError(
                    f"time step failed at t = {clock.time * scales.time:.6g} s ({why}) after "
                    f"{retries} step halvings (dt = {dt * scales.time:.3g} s){_folding(problem)}",
                    clock.time * scales.time, report)
            retries += 1
            dt *= 0.5 if error is None else max(SHRINK,
                                                SAFETY * (tc.tolerance / error) ** (1 / 3))
            log.debug("t = %.6g s: %s; step cut to %.3g s", clock.time * scales.time, why,
                      dt * scales.time)
        clock.older, clock.older_step = before.copy(), clock.last_step
        disc.time.shift(disc.state)
        clock.time += dt
        clock.last_step = dt
        clock.steps += 1
        if tc.adaptive and error is not None:
            step = dt * min(GROW, max(SHRINK, SAFETY * (tc.tolerance / max(error, 1e-300))
                                      ** (1 / 3)))
        elif not tc.adaptive:
            # A halved step grows back to the scene's, doubling at most: BDF2 is zero-stable
            # only while a step is less than 1 + sqrt(2) times the one before.
            step = min(tc.step / scales.time, GROW * dt)
        clock.next_step = step
        if on_step is not None:
            on_step(clock, report)
    return clock


def _predict(clock: Clock, previous, before, dt: float, quadratic: bool) -> np.ndarray:
    """Extrapolation of the last levels to the new time: linear through the last two, or
    quadratic through the last three (adaptive steps); the last state before two levels
    exist."""
    if clock.steps == 0 or clock.last_step is None:
        return previous.copy()
    h1 = clock.last_step
    if not quadratic or clock.older is None or clock.older_step is None:
        return previous + dt / h1 * (previous - before)
    # Lagrange through (t-h1-h2, older), (t-h1, before), (t, previous) at t + dt.
    h2 = clock.older_step
    t0, t1, t2, s = -h1 - h2, -h1, 0.0, dt
    l0 = (s - t1) * (s - t2) / ((t0 - t1) * (t0 - t2))
    l1 = (s - t0) * (s - t2) / ((t1 - t0) * (t1 - t2))
    l2 = (s - t0) * (s - t1) / ((t2 - t0) * (t2 - t1))
    return l0 * clock.older + l1 * before + l2 * previous


def _watched_dofs(disc) -> np.ndarray:
    """The dofs of the displacement and the velocities (the pressures are set by them)."""
    parts = [disc.dofs_of(name) for name in ("displacement", "velocity", "wall_velocity")]
    return np.concatenate([dofs for dofs in parts if dofs is not None])


def _local_error(x, predicted, watched, comm) -> float:
    """BDF2's local error, relative to the largest watched value."""
    diff = np.max(np.abs(x[watched] - predicted[watched]), initial=0.0)
    size = np.max(np.abs(x[watched]), initial=0.0)
    diff, size = (comm.allreduce(v, op=MPI.MAX) for v in (diff, size))
    return MILNE * diff / size if size > 0 else 0.0


def _folding(problem) -> str:
    """Why Newton could not go on, where the mesh motion is the cause: the last state's fluid
    cells nearly inverted (Newton's steps are then cut to keep them valid)."""
    min_det = problem.min_jacobian
    worst = min_det() if min_det is not None else 1.0
    if worst >= FOLDING:
        return ""
    return (f"; the fluid mesh is nearly folded (min det F = {worst:.2g}): a stiffer mesh "
            "motion near the wall (solver.stiffening = 1) or finer cells there")


def _valid(problem) -> bool:
    min_det = problem.min_jacobian
    return min_det is None or min_det() > 0.0

