"""Continuation drivers on small algebraic systems with known branches."""

import math

import numpy as np
import pytest
from petsc4py import PETSc

from fsi.solve.continuation import (
    ArclengthControl,
    ContinuationError,
    StepControl,
    arclength,
    natural,
)
from fsi.solve.snes import SolveReport


class Fold:
    """R(x, l) = x^3 - x - l = 0 (one unknown, on rank-local PETSc vectors): the branch
    through (x, l) = (-1.2, ...) turns back at l = +-2/(3 sqrt 3), x = -+1/sqrt 3."""

    def __init__(self, x):
        self.x = PETSc.Vec().createSeq(1, comm=PETSc.COMM_SELF)
        self.x.set(x)
        self.current_parameter = 0.0
        self.solves = 0

    def set_parameter(self, value):
        self.current_parameter = value

    def get_state(self):
        return self.x.copy()

    def set_state(self, x):
        x.copy(self.x)

    def residual(self):
        x = self.x.getValue(0)
        r = self.x.duplicate()
        r.set(x**3 - x - self.current_parameter)
        return r

    def factor_jacobian(self):
        self._j = 3 * self.x.getValue(0) ** 2 - 1

    def jacobian_solve(self, rhs):
        out = rhs.copy()
        out.scale(1.0 / self._j)
        return out

    def solve(self):
        """Newton in x at fixed l; fails (as a report) beyond the fold."""
        self.solves += 1
        for k in range(30):
            x = self.x.getValue(0)
            r = x**3 - x - self.current_parameter
            if abs(r) < 1e-12:
                return SolveReport(True, "FNORM_ABS", "converged", k, (abs(r),))
            j = 3 * x**2 - 1
            if abs(j) < 1e-14:
                break
            self.x.set(x - r / j)
        return SolveReport(False, "DIVERGED_MAX_IT", "maximum Newton iterations reached", 30, ())


def test_natural_reaches_targets_on_the_branch():
    s = Fold(-1.3247179572447460)  # x^3 - x = -1: on the branch at l = -1
    s.set_parameter(-1.0)
    values = []
    natural(s, -1.0, [-0.6, 0.0], StepControl(initial_fraction=0.5),
            on_step=lambda v, r, t: values.append(v))
    x = s.x.getValue(0)
    assert x**3 - x == pytest.approx(0.0, abs=1e-10) and x < -0.9
    assert values[-1] == 0.0


class Refusing(Fold):
    """Fails every solve above l = 0.3 (as a solver that cannot go on would)."""

    def solve(self):
        if self.current_parameter > 0.3:
            self.solves += 1
            return SolveReport(False, "DIVERGED_MAX_IT", "maximum Newton iterations reached",
                               30, ())
        return super().solve()


def test_natural_halves_the_step_then_stops_with_the_last_state_kept():
    s = Refusing(-1.3247179572447460)
    s.set_parameter(-1.0)
    with pytest.raises(ContinuationError) as err:
        natural(s, -1.0, [1.0], StepControl(initial_fraction=0.25, max_retries=6))
    last = err.value.last_value
    assert 0.25 < last <= 0.3  # halving crept up to the limit
    assert "maximum Newton iterations" in str(err.value) and "last converged" in str(err.value)
    x = s.x.getValue(0)
    assert x**3 - x - last == pytest.approx(0.0, abs=1e-9)  # the converged state is restored
    assert s.current_parameter == last


def test_arclength_passes_the_fold():
    s = Fold(-1.3247179572447460)
    s.set_parameter(-1.0)
    points = []
    values = arclength(
        s, -1.0, stop=lambda v, k: s.x.getValue(0) > 1.2,
        control=ArclengthControl(step=0.05, max_step=0.05, min_step=1e-6),
        on_step=lambda v, its: points.append((v, s.x.getValue(0))),
    )
    lam = np.array(values)
    x = np.array([p[1] for p in points])
    # The parameter rises to the fold at l = 2/(3 sqrt 3), falls along the middle branch to
    # the other fold at -that, then rises again: both turning points are passed.
    fold = 2 / (3 * math.sqrt(3))
    knee = 1 / math.sqrt(3)
    lower, middle = lam[x < -knee], lam[np.abs(x) < knee]
    assert fold - 0.05 < lower.max() <= fold + 1e-9
    assert len(middle) >= 2 and np.all(np.diff(middle) < 0)  # the branch turned back
    assert lam.min() < -fold + 0.05
    assert len(lam) < 200
    for v, x in points:
        assert x**3 - x - v == pytest.approx(0.0, abs=1e-8)
