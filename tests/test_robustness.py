"""Numerical safeguards: mesh-map monitoring, the fallback to a stiffer mesh-motion law, and
the compressible wall's approach to the incompressible one."""

import math

import pytest

from fsi.report.observables import observables
from fsi.run import run
from fsi.solve import build, solve_scene

from conftest import coarse


def solve(**overrides):
    solver = build(coarse(**overrides))
    solve_scene(solver)
    return solver


def test_mesh_map_is_monitored():
    obs = observables(solve().disc)
    assert 0.0 < obs["min_mesh_jacobian"] < 1.0  # the membrane squeezes the cells below it
    assert 0.0 < obs["min_mesh_quality"] < 1.0


def test_failing_mesh_law_falls_back_to_a_stiffer_one(shared_tmp):
    """Laplace inverts cells under the membrane before 40 kPa; the run switches law, says so,
    and ends at the answer a stiffer law gives from the start."""
    hard = {"load.external_pressure": 40e3}
    summary = run(coarse(**hard, **{"solver.mesh_motion": "laplace"}), shared_tmp,
                  write_fields=False)
    assert summary["converged"]
    assert summary["mesh_motion_fallbacks"][0]["from"] == "laplace"
    assert summary["mesh_motion"] != "laplace"
    direct = observables(solve(**hard, **{"solver.mesh_motion": summary["mesh_motion"]}).disc)
    # Same law, same mesh, same load: only the path to it differs.
    assert summary["max_deflection"] == pytest.approx(direct["max_deflection"], rel=1e-8)


def test_compressible_wall_tends_to_the_incompressible_one_linearly():
    """The deflection of the nu < 0.5 wall differs from nu = 0.5 by O(0.5 - nu)."""
    def dmax(nu):
        return observables(solve(**{"fluid.inlet_velocity": 0.0,
                                    "wall.poisson_ratio": nu}).disc)["max_deflection"]

    limit = dmax(0.5)
    e1, e2 = abs(dmax(0.49) - limit), abs(dmax(0.495) - limit)
    assert e2 > 0
    assert math.log2(e1 / e2) == pytest.approx(1.0, abs=0.15)


def test_underside_pressure_pushes_up():
    """Equal pressures on both faces of the membrane nearly cancel (a wrong sign would double
    the load)."""
    def dmax(top, under):
        return observables(solve(**{"fluid.inlet_velocity": 0.0, "load.external_pressure": top,
                                    "load.underside_pressure": under}).disc)["max_deflection"]

    alone = dmax(1e3, 0.0)
    assert abs(dmax(1e3, 1e3)) < 1e-2 * alone
    # The net load is what bends it: 1 kPa above and 0.5 below acts like 0.5 kPa above.
    assert dmax(1e3, 0.5e3) == pytest.approx(dmax(0.5e3, 0.0), rel=1e-2)


def test_mesh_weight_sets_the_interface_error():
    """The Couette layer is exact for P2 but for the mesh-motion rows' weight: the error in the
    middle of the layer scales with solver.mesh_weight. On 2 ranks too: the lid's non-zero
    velocity crosses the partition (its ghost values once made the residual wrong there)."""
    from fsi.report.scripts import load_script

    from conftest import ROOT

    couette = load_script(ROOT / "benchmarks" / "validate.py").CASES["couette"]
    errors = [couette.couette_errors(couette.load(couette.SCENE, {
        "geometry.L": 10.0, "solver.mesh_weight": w}))["displacement_error"]
        for w in (1e-9, 1e-11)]
    assert errors[0] < 1e-7  # exact but for the weight (a wrong state is off by 1e-2)
    assert errors[0] / errors[1] == pytest.approx(100, rel=0.1)


def _scalar_problem(residual, cells: int = 2, **kw):
    """(u, problem) of a tiny residual(u, v) on P1 functions over a 1D mesh of `cells` cells
    a rank."""
    import ufl
    from dolfinx import fem, mesh
    from mpi4py import MPI

    from fsi.solve.snes import NonlinearProblem

    comm = MPI.COMM_WORLD
    V = fem.functionspace(mesh.create_unit_interval(comm, cells * comm.size), ("Lagrange", 1))
    u, v = fem.Function(V), ufl.TestFunction(V)
    problem = NonlinearProblem(residual(u, v) * ufl.dx, u, [], f"tiny{id(u)}_", **kw)
    problem.set_tolerances(rtol=1e-10, atol=1e-12, max_it=50)
    return u, problem


def _max(u) -> float:
    import numpy as np
    from mpi4py import MPI

    return MPI.COMM_WORLD.allreduce(float(np.max(u.x.array, initial=-np.inf)), op=MPI.MAX)


@pytest.mark.parametrize("cells", [2, 4])
def test_newton_stalled_against_inverted_elements_stops_early(cells):
    """u - 2 = 0 with every u >= 1 'inverted': the step cuts hold the iterates below 1, where
    the residual flattens; Newton stops, saying why, long before its iteration limit, and
    keeps the last valid iterate — also where an iterate comes so close to the bound that no
    halving of its step is valid (4 cells a rank: within 4e-9 of it)."""
    from fsi.solve.snes import STALLED

    state = {}
    u, problem = _scalar_problem(lambda u, v: (u - 2.0) * v, cells=cells,
                                 min_jacobian=lambda: 1.0 - _max(state["u"]))
    state["u"] = u
    report = problem.solve()
    assert not report.converged and report.message == STALLED
    assert report.iterations < 15
    assert 0.9 < _max(u) < 1.0
    problem.destroy()


def test_newton_lost_above_its_start_stops_early():
    """The 3D plate at 8 times the demo's load, from rest in one load step: the first step
    (the linear solution) raises the residual sixfold, and every later step must be cut to
    keep the elements valid while the residual creeps down by under 1 % a step, never back
    to where it started. Newton stops after three such steps (4 iterations; waiting for the
    residual to flatten took 5 here, and the demo's mesh at W = 6 mm solves from rest in 15
    iterations with this rule, 19 without), saying why, with a valid iterate; the halved load
    steps then converge."""
    from conftest import ROOT
    from fsi import scene as scenes
    from fsi.solve.snes import LOST

    scene = scenes.load(ROOT / "demos" / "membrane_3d.toml", [
        "geometry.W=1e-3", "mesh.plane_cells=2", "load.external_pressure=80e3",
        "mesh.edge_grading=geometric", "mesh.edge_factor=16"])
    solver = build(scene)
    solver.disc.coefficients.set("ramp", 1.0)
    solver.disc.set_rest()
    report = solver.problem.solve()
    assert not report.converged and report.message == LOST
    assert report.iterations <= 4
    assert min(report.residual_norms[1:]) > report.residual_norms[0]
    assert solver.problem.min_jacobian() > 0.0
    its = []
    solve_scene(solver, lambda v, r, k: its.append(k))
    assert its and solver.problem.snes.getConvergedReason() > 0


def test_a_solve_reports_its_own_residuals():
    """Each solve's report holds its own residual norms only (the start's and one per
    iteration), not the earlier solves' too."""
    from dolfinx import fem

    c = {}

    def residual(u, v):
        c["c"] = fem.Constant(u.function_space.mesh, 2.0)
        return (u**3 - c["c"]) * v

    u, problem = _scalar_problem(residual)
    u.x.array[:] = 1.0
    for value in (2.0, 3.0, 4.0):
        c["c"].value = value
        report = problem.solve()
        assert report.converged and len(report.residual_norms) == report.iterations + 1
    problem.destroy()


def test_a_jacobian_is_kept_only_after_a_tenfold_step():
    """With jacobian_lag > 1 a Jacobian is kept for the next iteration only where its last
    step cut the residual tenfold, a fresh one's own first step included: on u^3 = 8 from
    u = 6, whose Newton steps cut the residual 3-5 times each until u = 2.03, the iterates are
    Newton's own until there and the kept one's after (fewer Jacobians, the same root). Kept
    after a fresh one's first step, the second was a chord step (u^3 - 8 = 35.7, not 15.8)."""
    import numpy as np

    def residual(u, v):
        return (u**3 - 8.0) * v

    runs = []
    for lag in (1, 10):
        u, problem = _scalar_problem(residual)
        u.x.array[:] = 6.0
        problem.jacobian_lag = lag
        report = problem.solve()
        assert report.converged
        runs.append((np.array(report.residual_norms), problem.jacobians, u.x.array.copy()))
        problem.destroy()
    (fresh, fresh_jacobians, root), (kept, kept_jacobians, kept_root) = runs
    quadratic = int(np.argmax(fresh[1:] < 0.1 * fresh[:-1])) + 1  # the first tenfold step
    assert quadratic == 4
    assert np.allclose(kept[:quadratic + 1], fresh[:quadratic + 1], rtol=1e-12, atol=0.0)
    assert kept_jacobians < fresh_jacobians
    assert np.allclose(kept_root, 2.0, rtol=1e-10) and np.allclose(root, 2.0, rtol=1e-10)


def test_a_failed_solve_leaves_no_jacobian_to_keep():
    """A Jacobian kept across solves (a sweep's, a transient run's steps) outlives a
    converged solve only: after one stopped at its iteration limit the next solve's first
    step is Newton's own from where it starts (u^3 - 8 = 15.8 after it, from u = 4.07), not
    a chord step with the failed solve's Jacobian (35.7)."""
    def residual(u, v):
        return (u**3 - 8.0) * v

    u, problem = _scalar_problem(residual)
    problem.jacobian_lag, problem.keep_across_solves = 10, True
    u.x.array[:] = 6.0
    problem.set_tolerances(rtol=1e-10, atol=1e-12, max_it=1)
    assert not problem.solve().converged
    start = u.x.array.copy()
    problem.set_tolerances(rtol=1e-10, atol=1e-12, max_it=50)
    after = problem.solve()
    problem.destroy()
    v, fresh = _scalar_problem(residual)
    v.x.array[:] = start
    newton = fresh.solve()
    fresh.destroy()
    assert after.converged and newton.converged
    assert after.residual_norms[1] == pytest.approx(newton.residual_norms[1], rel=1e-12)
