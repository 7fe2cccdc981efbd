"""Continuation in one scalar parameter through a solve callable.

The drivers see only a `System`: set the parameter, solve, get and set the state. They never
reach into scene internals. A failed Newton restores the last converged state and retries
with half the step; success with few iterations lets the step grow.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Callable, Protocol

from petsc4py import PETSc

from fsi.snes import SolveError, SolveReport

log = logging.getLogger(__name__)


class System(Protocol):
    def set_parameter(self, value: float) -> None: ...
    def solve(self) -> SolveReport: ...
    def get_state(self) -> PETSc.Vec: ...
    def set_state(self, x: PETSc.Vec) -> None: ...


class ContinuationError(RuntimeError):
    """Continuation stopped; the system holds the last converged state at `last_value`."""

    def __init__(self, message: str, last_value: float, report: SolveReport):
        super().__init__(message)
        self.last_value = last_value
        self.report = report


@dataclass(frozen=True)
class StepControl:
    initial_fraction: float = 0.5  # first step as a fraction of the distance to the target
    easy_iterations: int = 4  # converging in at most this many iterations grows the step
    grow: float = 2.0
    shrink: float = 0.5
    max_retries: int = 8


Callback = Callable[[float, SolveReport, bool], None]


def natural(
    system: System,
    start: float,
    targets: list[float],
    control: StepControl = StepControl(),
    on_step: Callback | None = None,
    name: str = "parameter",
) -> list[SolveReport]:
    """Step the parameter from `start` (a converged state) through every target in turn.

    Each step is predicted by the secant through the last two converged states. `on_step`
    gets (value, report, is_target) after every converged step. Returns the reports at the
    targets.
    """
    value = start
    history: list[tuple[float, PETSc.Vec]] = [(start, system.get_state())]
    reports = []
    for target in targets:
        step = (target - value) * control.initial_fraction if target != value else 0.0
        while True:
            next_value = target if abs(target - value) <= abs(step) * (1 + 1e-12) else value + step
            converged_state = history[-1][1]
            retries = 0
            while True:
                _predict(system, history, next_value)
                system.set_parameter(next_value)
                report = system.solve()
                if report.converged:
                    break
                retries += 1
                log.info("%s = %.6g: %s; halving the step", name, next_value, report.message)
                system.set_state(converged_state)
                system.set_parameter(value)
                if retries > control.max_retries:
                    raise ContinuationError(
                        f"continuation in {name} stopped at {name} = {next_value:.6g} "
                        f"({report.message}); last converged {name} = {value:.6g}. Try more "
                        "load steps (solver.load_steps), a finer mesh or smaller sweep steps.",
                        value, report,
                    )
                step *= control.shrink
                next_value = value + step
            is_target = next_value == target
            value = next_value
            history = (history + [(value, system.get_state())])[-2:]
            if on_step is not None:
                on_step(value, report, is_target)
            if report.iterations <= control.easy_iterations:
                step *= control.grow
            if is_target:
                reports.append(report)
                break
            if (target - value) * step < 0:  # never step past the target
                step = target - value
    return reports


def _predict(system: System, history, value: float) -> None:
    """Secant predictor through the last two converged states; the last state if only one."""
    if len(history) < 2:
        system.set_state(history[-1][1])
        return
    (v0, x0), (v1, x1) = history
    if v1 == v0 or not math.isfinite(v1 - v0):
        system.set_state(x1)
        return
    f = (value - v1) / (v1 - v0)
    x = x1.copy()
    x.axpy(f, x1)
    x.axpy(-f, x0)
    system.set_state(x)
    x.destroy()


def solve_or_raise(system: System, where: str) -> SolveReport:
    report = system.solve()
    if not report.converged:
        raise SolveError(report, where)
    return report
