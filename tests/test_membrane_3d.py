"""The 3D membrane (clamped plate under pressure): the small-deflection plate solution, the
approach to the 2D plane-strain model for a wide membrane, and 1 against 2 ranks."""

import json
import subprocess

import pytest
from mpi4py import MPI

from fsi import scene as scenes
from fsi.report.observables import observables
from fsi.run import load_scene
from fsi.solve import build, solve_scene

from conftest import ROOT, env_for_subprocess

DEMO = ROOT / "demos" / "membrane_3d.toml"


def deflection(path=DEMO, **overrides):
    solver = build(scenes.apply_overrides(scenes.load(path), overrides))
    solve_scene(solver)
    return observables(solver.disc)["max_deflection"]


def test_thin_clamped_square_plate_matches_plate_theory():
    """w_max = alpha q a^4 / D, alpha = 0.00126532 (b/a = 1), small deflection (w = t/20)."""
    E, nu, t, a = 2e6, 0.3, 20e-6, 1e-3
    D = E * t**3 / (12 * (1 - nu**2))
    alpha = 0.00126532
    q = 0.05 * t * D / (alpha * a**4)
    w = deflection(**{"geometry.t": t, "geometry.W": a, "wall.poisson_ratio": nu,
                      "load.external_pressure": q, "mesh.plane_cells": 16})
    assert w == pytest.approx(alpha * q * a**4 / D, rel=0.02)


def test_wide_membrane_approaches_the_plane_strain_model():
    """At W = 4L the 3D centre deflection is within 5 % of the 2D (infinitely wide) one."""
    common = {"wall.youngs_modulus": 2e6, "wall.poisson_ratio": 0.495,
              "load.external_pressure": 10e3}
    d3 = deflection(**common, **{"geometry.W": 4e-3, "mesh.plane_cells": 8})
    d2 = deflection(ROOT / "demos" / "microchannel_2d.toml", **common,
                    **{"fluid.inlet_velocity": 0.0})
    assert d3 == pytest.approx(d2, rel=0.05)
    narrow = deflection(**common, **{"geometry.W": 0.5e-3, "mesh.plane_cells": 8})
    assert narrow < 0.5 * d2  # the short side takes over


@pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="launches its own 2-rank run")
def test_3d_one_and_two_ranks_agree(shared_tmp):
    sets = ["--set", "mesh.plane_cells=6", "--set", "geometry.W=1e-3"]
    results = {}
    for n in (1, 2):
        out = shared_tmp / f"n{n}"
        subprocess.run(["mpirun", "-n", str(n), "fsi", "run", str(DEMO), *sets, "--out",
                        str(out), "--quiet", "--no-fields"], check=True,
                       env=env_for_subprocess())
        results[n] = json.loads((out / "summary.json").read_text())
    assert results[2]["max_deflection"] == pytest.approx(results[1]["max_deflection"],
                                                         rel=1e-6)


def test_3d_device_refuses_flow():
    with pytest.raises(scenes.SceneError, match="fluid.inlet_velocity"):
        load_scene(DEMO, ["fluid.inlet_velocity=1e-3"])


def test_iterative_solver_matches_the_direct_one():
    """FGMRES + Schur field split with AMG (rigid-body near-nullspace) on the u-pi system."""
    coarse = {"geometry.W": 1e-3, "mesh.plane_cells": 6}
    direct = deflection(**coarse)
    iterative = deflection(**coarse, **{"solver.linear_solver": "iterative"})
    assert iterative == pytest.approx(direct, rel=1e-6)


def test_iterative_solver_needs_a_deformable_solid_wall():
    scene = scenes.load(ROOT / "demos" / "microchannel_2d.toml",
                        ["solver.linear_solver=iterative", "wall.model=rigid"])
    with pytest.raises(scenes.SceneError, match="solver.linear_solver"):
        build(scene)


def test_scene_petsc_options_tune_the_iterative_solver():
    """solver.petsc keeps its values over the iterative defaults (so a user can tune it)."""
    scene = scenes.apply_overrides(scenes.load(DEMO), {
        "mesh.plane_cells": 3, "solver.linear_solver": "iterative",
        "solver.petsc": {"ksp_rtol": 1e-3}})
    ksp = build(scene).problem.snes.getKSP()
    assert ksp.getTolerances()[0] == pytest.approx(1e-3)
    default = build(scenes.apply_overrides(scene, {"solver.petsc": {}})).problem.snes.getKSP()
    assert default.getTolerances()[0] == pytest.approx(1e-10)


def test_weight_bends_the_plate_like_the_same_pressure():
    """load.gravity acts along -z on the wall's mass: a thin plate under its weight rho g t
    deflects as under an external pressure of that size (surface against body load)."""
    coarse = {"geometry.W": 1e-3, "mesh.plane_cells": 6, "wall.density": 1000.0}
    q = 100.0
    g = q / (1000.0 * scenes.load(DEMO).geometry.t)
    weight = deflection(**coarse, **{"load.external_pressure": 0.0, "load.gravity": g})
    pressure = deflection(**coarse, **{"load.external_pressure": q})
    assert weight > 0 and weight == pytest.approx(pressure, rel=1e-3)  # measured 7e-5


def test_own_preconditioner_does_not_inherit_the_direct_defaults():
    """solver.petsc = {pc_type = 'ilu', ...} runs a Krylov solve to the direct answer; it used
    to keep the default's MUMPS solver type and fail (MUMPS has no ILU). PETSc's ILU is
    serial: on several ranks it is block Jacobi with ILU blocks."""
    ilu = ({"pc_type": "ilu", "pc_factor_levels": 2} if MPI.COMM_WORLD.size == 1 else
           {"pc_type": "bjacobi", "sub_pc_type": "ilu", "sub_pc_factor_levels": 2})
    krylov = {"ksp_type": "gmres", "ksp_rtol": 1e-12, "ksp_max_it": 2000,
              "ksp_gmres_restart": 200, **ilu}
    common = {"mesh.plane_cells": 3, "mesh.membrane_cells": 1}
    assert deflection(**common, **{"solver.petsc": krylov}) == pytest.approx(
        deflection(**common), rel=1e-6)
