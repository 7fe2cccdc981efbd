"""The time levels of a transient discretisation: the two previous states and the constants of
the BDF time derivative (in scaled time, t H / U), so that one set of compiled forms serves
every step size and both schemes."""

from __future__ import annotations

import ufl
from dolfinx import fem
from petsc4py import PETSc

from forms.time import bdf2_coefficients, bdf_rate


class TimeLevels:
    def __init__(self, state: fem.Function):
        msh = state.function_space.mesh
        self.coefficients = [fem.Constant(msh, PETSc.ScalarType(0.0)) for _ in range(3)]
        self.previous = fem.Function(state.function_space, name="previous")
        self.before = fem.Function(state.function_space, name="before")
        self._parts = (ufl.split(state), ufl.split(self.previous), ufl.split(self.before))

    def rate(self, index: int):
        """d/dt of the state's part `index` (a UFL expression)."""
        now, previous, before = (parts[index] for parts in self._parts)
        return bdf_rate(self.coefficients, now, previous, before)

    def set_step(self, step: float, previous_step: float | None) -> None:
        """The coefficients of a (scaled) step; previous_step None: backward Euler."""
        for constant, a in zip(self.coefficients, bdf2_coefficients(step, previous_step)):
            constant.value = a

    def start(self, state: fem.Function) -> None:
        """Both previous levels at `state` (the initial condition)."""
        for f in (self.previous, self.before):
            f.x.array[:] = state.x.array
            f.x.scatter_forward()

    def shift(self, state: fem.Function) -> None:
        """After a step: the levels move on by one, `state` the newest."""
        self.before.x.array[:] = self.previous.x.array
        self.previous.x.array[:] = state.x.array
        for f in (self.previous, self.before):
            f.x.scatter_forward()
