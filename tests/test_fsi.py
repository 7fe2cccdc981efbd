"""The coupled 2D solver on coarse meshes: skipped paths agree with the full one, mass is
conserved, the membrane does not slip, the mesh converges at an observed rate, and 1 and 2
MPI ranks agree."""

import json
import subprocess

import numpy as np
import pytest
from mpi4py import MPI

from fsi.scene.physics import Physics
from fsi.report.observables import observables
from fsi.solve import build, solve_scene

from conftest import ROOT, coarse, env_for_subprocess


def solve(scene, physics=None):
    solver = build(scene, physics=physics)
    solve_scene(solver)
    return solver


def test_solid_only_equals_coupled_without_flow():
    scene = coarse(**{"fluid.inlet_velocity": 0.0})
    skipped = solve(scene)
    assert skipped.disc.physics == Physics(fluid=False, solid=True, convection=False)
    full = solve(scene, physics=Physics(fluid=True, solid=True, convection=False))
    a = observables(skipped.disc)["max_deflection"]
    b = observables(full.disc)["max_deflection"]
    assert a > 0.3 * scene.geometry.H  # a real, large deflection
    assert a == pytest.approx(b, rel=1e-6)


def test_coupled_conserves_mass_and_holds_the_wall():
    scene = coarse()
    solver = solve(scene)
    disc = solver.disc
    assert disc.physics.fluid and disc.physics.solid and disc.physics.convection
    obs = observables(disc)
    assert obs["flow_rate"] == pytest.approx(scene.fluid.inlet_velocity * scene.geometry.H,
                                             rel=1e-6)
    # No slip on the membrane: the kinematic rows dominate the shared interface rows.
    v = disc.part("velocity")
    from dolfinx import fem
    from fsi.fem.conditions import facets
    from geometry import Marker

    dofs = fem.locate_dofs_topological(v.function_space, 1,
                                       facets(disc.mesh, Marker.INTERFACE))
    vmax = np.abs(v.x.array.reshape(-1, 2)[dofs]).max() if len(dofs) else 0.0
    assert MPI.COMM_WORLD.allreduce(vmax, op=MPI.MAX) < 1e-6  # scaled by U0


def test_iterative_solver_matches_mumps_on_the_paper_scene():
    """The coupled field split (fsi/solve/coupled_split.py) in 2D: MUMPS's state to Newton's
    tolerance, with the wall pressed more than 0.3 H into the channel."""
    direct = observables(solve(coarse()).disc)
    iterative = observables(solve(coarse(**{"solver.linear_solver": "iterative"})).disc)
    assert direct["max_deflection"] > 0.3 * coarse().geometry.H
    for key in ("max_deflection", "pressure_drop", "flow_rate"):
        assert iterative[key] == pytest.approx(direct[key], rel=1e-6), key


def test_flow_pushes_membrane_back():
    """Paper Fig. 9: the deflection decreases as U0 grows (fluid pressure under the membrane)."""
    d = [observables(solve(coarse(**{"fluid.inlet_velocity": u})).disc)["max_deflection"]
         for u in (0.0, 6.6e-3)]
    assert d[1] < d[0]


def test_truncated_channel_matches_full_length():
    short = {"geometry.Lu": 3e-3, "geometry.Ld": 3e-3}  # 15 H each side, meshed in full
    full = observables(solve(coarse(**short, **{"mesh.truncate": False})).disc)
    cut = observables(solve(coarse(**short)).disc)
    assert cut["max_deflection"] == pytest.approx(full["max_deflection"], rel=1e-4)
    assert cut["pressure_drop"] == pytest.approx(full["pressure_drop"], rel=1e-4)


def test_mesh_convergence_rate():
    """max_deflection converges; the observed order (three nested refinements) is asserted."""
    values = []
    for level in range(3):
        s = coarse(**{"mesh.membrane_cells": 1, "mesh.fluid_cells": 1,
                      "mesh.refinement": level})
        values.append(observables(solve(s).disc)["max_deflection"])
    d1, d2 = abs(values[1] - values[0]), abs(values[2] - values[1])
    order = np.log2(d1 / d2)
    assert order > 1.5, (values, order)


@pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="launches its own 2-rank run")
@pytest.mark.parametrize("cells", ["triangle", "quadrilateral"])
def test_one_and_two_ranks_agree(shared_tmp, cells):
    overrides = ["mesh.membrane_cells=2", "mesh.fluid_cells=2", "mesh.corner_factor=2.0",
                 f"mesh.cell_type={cells}"]
    sets = [a for o in overrides for a in ("--set", o)]
    results = {}
    for n in (1, 2):
        out = shared_tmp / f"n{n}"
        cmd = ["mpirun", "-n", str(n), "fsi", "run", str(ROOT / "demos" / "microchannel_2d.toml"),
               *sets, "--out", str(out), "--quiet", "--no-fields"]
        subprocess.run(cmd, check=True, env=env_for_subprocess())
        results[n] = json.loads((out / "summary.json").read_text())
    for key in ("max_deflection", "pressure_drop", "flow_rate"):
        assert results[2][key] == pytest.approx(results[1][key], rel=1e-8), key


def test_default_demo_mesh_is_within_0_2_percent():
    """The demo mesh against one uniform refinement. With an observed order p >= 1 (the rate
    test measures about 1.6), the error of the coarser mesh is at most
    |d1 - d0| 2^p / (2^p - 1) <= 2 |d1 - d0|. (Three levels, with Richardson extrapolation,
    are in the README: 0.020 %.)"""
    from fsi import scene as scenes

    demo = scenes.load(ROOT / "demos" / "microchannel_2d.toml")
    d0, d1 = (observables(solve(demo.with_value("mesh.refinement", k)).disc)["max_deflection"]
              for k in (0, 1))
    assert 2 * abs(d1 - d0) / d1 < 2e-3


def test_mesh_poisson_ratio_moves_the_mesh_not_the_answer():
    """solver.mesh_poisson_ratio reaches the pseudo-solid: the fluid mesh moves differently
    (least det F 0.439 at 0 against 0.459 at 0.2, measured), while the deflection and pressure
    drop agree to the discretisation's noise (measured 2.6e-6 and 2.1e-5)."""
    a, b = (observables(solve(coarse(**{"solver.mesh_poisson_ratio": nu})).disc)
            for nu in (0.0, 0.2))
    assert abs(a["min_mesh_jacobian"] - b["min_mesh_jacobian"]) > 0.01 * b["min_mesh_jacobian"]
    for key in ("max_deflection", "pressure_drop"):
        assert a[key] == pytest.approx(b[key], rel=1e-4), key
