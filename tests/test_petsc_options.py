"""A problem's PETSc options leave PETSc's global database with the problem, or once its first
solve has read them, without changing what later solves do; a key PETSc never read is named
in one warning line; nothing is dumped at exit."""

import gc
import logging
import subprocess

import numpy as np
import pytest
from mpi4py import MPI
from petsc4py import PETSc

from fsi.solve import build, solve_scene
from fsi.solve import options as problem_options

from conftest import ROOT, coarse, env_for_subprocess

DEMO = ROOT / "demos" / "microchannel_2d.toml"


def held(prefix: str) -> set[str]:
    return {name for name in PETSc.Options().getAll() if name.startswith(prefix)}


def test_options_go_with_a_problem_collected_without_destroy():
    solver = build(coarse())
    prefix = solver.problem.snes.getOptionsPrefix()
    assert held(prefix)  # set, waiting for the first solve
    del solver
    gc.collect()
    assert not held(prefix)


def test_options_go_after_the_first_solve_and_an_unused_key_is_named(caplog, monkeypatch):
    """Once a run: a sweep that rebuilds its problem per value does not say it again."""
    monkeypatch.setattr(problem_options, "_SAID", set())
    scene = coarse(**{"solver.petsc": {"ksp_rtoll": 1e-3, "snes_max_funcs": 10**6}})
    with caplog.at_level(logging.WARNING, logger="fsi.solve.options"):
        for _ in range(2):
            solver = build(scene)
            prefix = solver.problem.snes.getOptionsPrefix()
            solve_scene(solver)
            assert not held(prefix)
    said = [r.getMessage() for r in caplog.records if r.name == "fsi.solve.options"]
    if MPI.COMM_WORLD.rank == 0:  # the warning is rank 0's
        assert len(said) == 1 and "solver.petsc" in said[0] and "'ksp_rtoll'" in said[0]
        assert "snes_max_funcs" not in said[0]  # read by SNES: no warning
    else:
        assert said == []


def test_destroy_removes_the_options():
    solver = build(coarse())
    prefix = solver.problem.snes.getOptionsPrefix()
    solver.problem.destroy()
    assert not held(prefix)


def _tree(ksp) -> list:
    """The linear solver as set up: its KSP and PC types, and those of a field split's
    blocks, nested."""
    pc = ksp.getPC()
    out = [ksp.getType(), pc.getType()]
    if pc.getType() == "fieldsplit":
        out.append([_tree(sub) for sub in pc.getFieldSplitSubKSP()])
    return out


def _sweep(scene, keep: bool, monkeypatch):
    """Newton and Krylov iterations of every Newton solve of the scene's load steps, the
    linear solver each used (as set up), and the state."""
    if keep:  # the options stay in the database through every solve
        monkeypatch.setattr(problem_options.ProblemOptions, "remove", lambda self: None)
    solver = build(scene)
    counts, trees = [], []
    solve = solver.problem.solve

    def counted():
        report = solve()
        ksp = solver.problem.snes.getKSP()
        counts.append((report.iterations, solver.problem.snes.getLinearSolveIterations()))
        trees.append(_tree(ksp))
        return report

    solver.problem.solve = counted
    solve_scene(solver)
    monkeypatch.undo()
    return counts, trees, solver.disc.state.x.array.copy(), solver.disc.state.x.petsc_vec.norm()


@pytest.mark.parametrize("linear_solver", ["iterative", "direct"])
def test_later_solves_do_the_same_without_the_options(linear_solver, monkeypatch):
    """The PC re-setups after the first solve (new Jacobian, same pattern) read nothing from
    the database: the same Newton and Krylov iterations and the same state, with the options
    removed after the first solve as with them kept throughout. Iterative: the coupled split
    (MUMPS on the wall, BoomerAMG on the mesh, GAMG with ILU smoothing and BoomerAMG on the
    fluid); the plate's Schur split (GAMG, Chebyshev) was checked the same way by hand."""
    s = coarse(**{"solver.linear_solver": linear_solver, "solver.load_steps": 3})
    kept, kept_trees, x_kept, norm_kept = _sweep(s, True, monkeypatch)
    removed, removed_trees, x_removed, norm_removed = _sweep(s, False, monkeypatch)
    assert len(kept) > 1  # later solves happened
    # Every later solve set up the same solvers, block by block, as with the options kept.
    assert removed_trees == kept_trees
    assert [n for n, _ in removed] == [n for n, _ in kept]
    if MPI.COMM_WORLD.size > 1:
        # On 2 ranks two builds of the same scene may partition the mesh differently (seen:
        # 2590 and 2572 dofs on a rank), so their round-off differs, and with it the Krylov
        # counts (seen: 144 against 154): the set-ups, the Newton counts and the state's
        # norm to the solver's tolerance are what this checks there.
        assert norm_removed == pytest.approx(norm_kept, rel=1e-9)
        return
    assert removed == kept
    # Two runs of the same scene with the same options differ by up to 7e-16 of the largest
    # value (measured: the AMG set-ups are not bitwise reproducible); that is all.
    np.testing.assert_allclose(x_removed, x_kept, rtol=0, atol=1e-14 * np.abs(x_kept).max())


@pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="launches its own runs")
@pytest.mark.parametrize("ranks", [1, 2])
def test_a_run_ends_without_petsc_dumps_and_names_a_misspelt_key_once(ranks, shared_tmp):
    cmd = ["mpirun", "-n", str(ranks), "fsi", "run", str(DEMO), "--quiet", "--no-fields",
           "--out", str(shared_tmp / f"typo{ranks}"), "--set", "mesh.corner_factor=2",
           "--set", "solver.petsc={ksp_rtoll = 1e-3}"]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env_for_subprocess())
    assert proc.returncode == 0, proc.stderr
    assert "Option left" not in proc.stdout + proc.stderr
    assert "WARNING!" not in proc.stdout + proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "solver.petsc" in lines[0] and "'ksp_rtoll'" in lines[0]
