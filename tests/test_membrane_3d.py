"""The 3D membrane (clamped plate under pressure): the small-deflection plate solution, the
approach to the 2D plane-strain model for a wide membrane, and 1 against 2 ranks."""

import json
import math
import subprocess

import pytest
from mpi4py import MPI

from fsi import scene as scenes
from fsi.report.observables import observables
from fsi.run import load_scene
from fsi.solve import build, solve_scene

from conftest import ROOT, env_for_subprocess

DEMO = ROOT / "demos" / "membrane_3d.toml"
# The earlier default's grading, layers and edge factor, on which the numbers quoted below were
# measured.
TWO_LAYERS = {"mesh.edge_grading": "geometric", "mesh.membrane_cells": 2,
              "mesh.edge_factor": 8.0}


def deflection(path=DEMO, **overrides):
    solver = build(scenes.apply_overrides(scenes.load(path), overrides))
    solve_scene(solver)
    return observables(solver.disc)["max_deflection"]


def plate_coefficient(nu, **mesh):
    """alpha = w_max D / (q a^4) of a thin clamped square plate (t/a = 0.02) at small
    deflection (w = t/20), which Kirchhoff theory gives as 0.00126532."""
    E, t, a, alpha = 2e6, 20e-6, 1e-3, 0.00126532
    D = E * t**3 / (12 * (1 - nu**2))
    q = 0.05 * t * D / (alpha * a**4)
    w = deflection(**{"geometry.t": t, "geometry.W": a, "wall.poisson_ratio": nu,
                      "wall.youngs_modulus": E, "load.external_pressure": q, **mesh})
    return w * D / (q * a**4)


def test_thin_clamped_square_plate_matches_plate_theory():
    """w_max = alpha q a^4 / D, alpha = 0.00126532 (b/a = 1), small deflection (w = t/20)."""
    assert plate_coefficient(0.3, **{"mesh.plane_cells": 12}) == pytest.approx(0.00126532,
                                                                               rel=0.01)


@pytest.mark.parametrize("nu, rate", [(0.495, 1.7), (0.5, 1.4)])
def test_graded_hexahedra_converge_near_incompressibility(nu, rate):
    """Nested refinement of the graded hexahedral plate (2 plane cells, edge factor 8):
    measured errors against plate theory -4.50, -1.28, -0.31 % at nu = 0.495 and -5.89,
    -2.08, -0.71 % at nu = 0.5 (Richardson orders 1.73 and 1.46, the 3D limits +0.11 % and
    +0.07 % above plate theory); P2 tetrahedra converge at order 1.2-1.3. On these coarse
    meshes the error against plate theory is 40x the model's own offset."""
    errors = [abs(plate_coefficient(nu, **{"mesh.plane_cells": 2, "mesh.refinement": r,
                                           **TWO_LAYERS}) / 0.00126532 - 1) for r in (0, 1)]
    assert math.log2(errors[0] / errors[1]) > rate
    assert errors[1] < 0.025


@pytest.mark.parametrize("nu", [0.495, 0.5])
def test_power_graded_hexahedra_converge_at_third_order(nu):
    """The demo's power grading (x = s^2 over each half side) refined from 4 plane cells and
    one layer: every count doubles, the end cells shrink 4 times. Measured against plate
    theory -25.16, -2.65, -0.26 % at nu = 0.495 and -27.87, -3.85, -0.49 % at nu = 0.5;
    order of the differences 3.24 and 2.84 (the geometric grading's nested family 1.73 and
    1.46, above). Differences, not the errors against the plate, give the order: the 3D plate
    has its own limit (shear, stretching) a little off Kirchhoff's."""
    alphas = [plate_coefficient(nu, **{"mesh.plane_cells": 4, "mesh.membrane_cells": 1,
                                       "mesh.refinement": r}) for r in (0, 1, 2)]
    order = math.log2(abs(alphas[1] - alphas[0]) / abs(alphas[2] - alphas[1]))
    assert order > 2.5
    assert abs(alphas[2] / 0.00126532 - 1) < 0.006


def test_wide_membrane_matches_the_plane_strain_model():
    """At W = 6L the 3D centre deflection is the 2D (infinitely wide) one; measured -0.26 %
    on this coarse mesh (8 plane cells), -0.067 % at the demo's 20 (docs/performance.md;
    against the 2D model refined twice). A narrow membrane is held by its short side
    instead."""
    common = {"wall.youngs_modulus": 2e6, "wall.poisson_ratio": 0.495,
              "load.external_pressure": 10e3}
    d3 = deflection(**common, **{"geometry.W": 6e-3, "mesh.plane_cells": 8})
    d2 = deflection(ROOT / "demos" / "microchannel_2d.toml", **common,
                    **{"fluid.inlet_velocity": 0.0, "mesh.refinement": 1})
    assert d3 == pytest.approx(d2, rel=0.005)
    narrow = deflection(**common, **{"geometry.W": 0.5e-3, "mesh.plane_cells": 8})
    assert narrow < 0.5 * d2  # the short side takes over


def test_max_deflection_does_not_depend_on_which_side_is_along_x():
    """The plate L x W and its copy W x L are one mesh turned a quarter: the same largest
    deflection, its peak between nodes searched along both centrelines (along y = 0 only, the
    two differed by 0.25 % on this coarse mesh)."""
    coarse = {"mesh.plane_cells": 8, "mesh.membrane_cells": 1, "solver.error_estimate": "off"}
    long_x = deflection(**coarse, **{"geometry.L": 3e-3, "geometry.W": 1e-3})
    long_y = deflection(**coarse, **{"geometry.L": 1e-3, "geometry.W": 3e-3})
    assert long_x == pytest.approx(long_y, rel=1e-9)


def test_tetrahedra_remain_available():
    """mesh.cell_type = 'tetrahedron' is the earlier discretisation (same plate, within 5 %)."""
    tets = plate_coefficient(0.495, **{"mesh.plane_cells": 16, "mesh.cell_type": "tetrahedron",
                                       "mesh.membrane_cells": 2})
    assert tets == pytest.approx(0.00126532, rel=0.05)
    assert abs(tets / 0.00126532 - 1) > abs(
        plate_coefficient(0.495, **{"mesh.plane_cells": 12}) / 0.00126532 - 1)


@pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="launches its own 2-rank run")
def test_3d_one_and_two_ranks_agree(shared_tmp):
    sets = ["--set", "mesh.plane_cells=3", "--set", "geometry.W=1e-3"]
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
    """FGMRES + Schur field split with AMG (rigid-body near-nullspace) on the u-pi system.
    On tetrahedra: on the graded hexahedra it needs about twice the Krylov iterations (1279
    against 662 at 3 plane cells, measured), which this split is not built for."""
    coarse = {"geometry.W": 1e-3, "mesh.plane_cells": 6, "mesh.cell_type": "tetrahedron",
              "mesh.membrane_cells": 2}
    direct = deflection(**coarse)
    iterative = deflection(**coarse, **{"solver.linear_solver": "iterative"})
    assert iterative == pytest.approx(direct, rel=1e-6)


def test_low_rank_factorisation_as_preconditioner_matches_the_exact_one():
    """The README's recipe for large 3D walls: MUMPS's block low-rank factors (to 1e-4) as
    GMRES's preconditioner gives the exact factorisation's deflection. (On a mesh this small
    MUMPS compresses nothing and GMRES takes one iteration; at 400k dofs it takes 9-15,
    docs/performance.md.)"""
    coarse = {"geometry.W": 1e-3, "mesh.plane_cells": 4}
    direct = deflection(**coarse)
    blr = {"solver.petsc": {"ksp_type": "gmres", "ksp_rtol": 1e-10, "ksp_max_it": 200,
                            "mat_mumps_icntl_35": 2, "mat_mumps_cntl_7": 1e-4}}
    solver = build(scenes.apply_overrides(scenes.load(DEMO), {**coarse, **blr}))
    solve_scene(solver)
    assert observables(solver.disc)["max_deflection"] == pytest.approx(direct, rel=1e-8)
    ksp = solver.problem.snes.getKSP()
    assert ksp.getType() == "gmres"
    assert ksp.getPC().getFactorMatrix().getMumpsIcntl(35) == 2


def test_iterative_solver_on_hexahedra_says_it_is_not_built_for_them(caplog):
    """On the demo's power-graded hexahedra the field split does not converge (measured:
    docs/performance.md): asking for it there is answered with a warning naming the key."""
    import logging

    with caplog.at_level(logging.WARNING):
        build(scenes.apply_overrides(scenes.load(DEMO), {
            "mesh.plane_cells": 3, "solver.linear_solver": "iterative"}))
    said = [r.getMessage() for r in caplog.records if "hexahedra" in r.getMessage()]
    assert len(said) == 1 and said[0].startswith("solver.linear_solver = 'iterative'")
    caplog.clear()
    with caplog.at_level(logging.WARNING):
        build(scenes.apply_overrides(scenes.load(DEMO), {
            "mesh.plane_cells": 3, "mesh.cell_type": "tetrahedron",
            "solver.linear_solver": "iterative"}))
    assert not [r for r in caplog.records if "hexahedra" in r.getMessage()]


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
    coarse = {"geometry.W": 1e-3, "mesh.plane_cells": 3, "wall.density": 1000.0}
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
    common = {"mesh.plane_cells": 3, "mesh.membrane_cells": 1, "mesh.cell_type": "tetrahedron"}
    assert deflection(**common, **{"solver.petsc": krylov}) == pytest.approx(
        deflection(**common), rel=1e-6)


def test_a_wall_past_H_is_told_it_has_no_floor(shared_tmp, caplog):
    """The membrane has no channel under it: its min_gap is geometry.H minus the deflection,
    and where the wall passes H (here H = 50 um under a 140-um deflection) the run says that
    nothing stops it there, once; a wall short of H is not told."""
    import logging

    from fsi.run import run

    coarse = {"mesh.plane_cells": 6, "mesh.membrane_cells": 1, "solver.error_estimate": "off"}
    said = {}
    for H in (50e-6, 200e-6):
        caplog.clear()
        scene = scenes.apply_overrides(scenes.load(DEMO), {**coarse, "geometry.H": H})
        with caplog.at_level(logging.WARNING, logger="fsi"):
            summary = run(scene, shared_tmp / f"H{H:g}", write_fields=False)
        said[H] = [r.getMessage() for r in caplog.records if "no floor" in r.getMessage()]
        assert summary["min_gap"] == pytest.approx(H - summary["max_deflection"], rel=1e-12)
    assert summary["min_gap"] > 0 and not said[200e-6]
    assert len(said[50e-6]) == 1 and "past geometry.H = 5e-05 m" in said[50e-6][0]
