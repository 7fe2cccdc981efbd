"""Solve: the SNES adapter, the linear solvers, continuation, and a scene's solver built from
its device and discretisation."""

from fsi.solve.solver import ParameterSystem, Solver, build, solve_scene

__all__ = ["ParameterSystem", "Solver", "build", "solve_scene"]
