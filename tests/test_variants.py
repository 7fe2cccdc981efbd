"""Selectable variants and safeguards: mesh-motion laws, the FEM-C pairing, low viscosity,
and the step cut that keeps elements from inverting."""

import pytest

from fsi.report.observables import observables
from fsi.solve import build, solve_scene

from conftest import coarse


def deflection(**overrides):
    solver = build(coarse(**overrides))
    solve_scene(solver)
    return observables(solver.disc)["max_deflection"]


def test_mesh_motion_law_does_not_change_the_answer():
    """The fluid mesh extension is arbitrary: the laws agree to discretisation noise."""
    a = deflection(**{"solver.mesh_motion": "laplace"})
    b = deflection(**{"solver.mesh_motion": "elastic", "solver.stiffening": 0.0})
    assert b == pytest.approx(a, rel=1e-5)


def test_fem_c_agrees_at_small_load_and_departs_at_large():
    """Carvalho's transposed pairing is right only for small rotations (paper, Appendix A)."""
    no_flow = {"fluid.inlet_velocity": 0.0}
    small = {**no_flow, "load.external_pressure": 10.0}
    n, c = deflection(**small), deflection(**small, **{"wall.formulation": "FEM-C"})
    assert c == pytest.approx(n, rel=2e-3)
    large = {**no_flow, "load.external_pressure": 2e3}
    n, c = deflection(**large), deflection(**large, **{"wall.formulation": "FEM-C"})
    assert abs(c - n) > 0.1 * n


def test_low_viscosity_converges_with_default_solver_options():
    """eta = 1e-3 Pa s makes the scaled viscous stress ~1e-8 of G; the pressure unknown's
    own unit keeps the Jacobian balanced (it used to exhaust MUMPS's workspace)."""
    water = deflection(**{"fluid.viscosity": 1e-3, "fluid.inlet_velocity": 5e-3})
    at_rest = deflection(**{"fluid.inlet_velocity": 0.0})
    assert water < at_rest and water == pytest.approx(at_rest, rel=5e-3)


def test_step_that_would_invert_an_element_is_cut():
    solver = build(coarse())
    solve_scene(solver)
    problem = solver.problem
    min_det = solver.disc.min_jacobian_fn()
    solution = problem.get_state()
    x = solution.copy()
    x.zeroEntries()
    y = solution.copy()
    y.scale(-20.0)  # x - y = 20 x the converged deformation: far past inversion
    problem.set_state(y * -1.0)
    assert min_det() <= 0.0
    problem.set_state(x)
    y_cut, changed = problem._keep_elements_valid(x, y)
    assert changed and problem.step_cuts > 0
    trial = x.copy()
    trial.axpy(-1.0, y_cut)
    problem.set_state(trial)
    assert min_det() > 0.0
