"""The Turek & Hron (2006) benchmarks at their demo meshes against the published values, and
drag, lift and the point-A displacement the same on 1 and 2 MPI ranks."""

import json
import subprocess

import pytest
from mpi4py import MPI

from fsi import scene as scenes
from fsi.report.observables import observables
from fsi.theory.references import TUREK_HRON
from fsi.solve import build, solve_scene

from conftest import ROOT, env_for_subprocess


def solved(case: str, **overrides):
    scene = scenes.apply_overrides(scenes.load(ROOT / "demos" / f"turek_{case}.toml"), overrides)
    solver = build(scene)
    solve_scene(solver)
    return observables(solver.disc)


@pytest.mark.parametrize("case", sorted(TUREK_HRON))
def test_benchmark_within_published_tolerance(case):
    from fsi.theory.references import TUREK_HRON_DEMO_MESH

    m = scenes.load(ROOT / "demos" / f"turek_{case}.toml").mesh
    assert (m.membrane_cells, m.fluid_cells, m.refinement) == TUREK_HRON_DEMO_MESH
    values = solved(case)
    for key, (reference, tolerance) in TUREK_HRON[case].items():
        assert values[key] == pytest.approx(reference, rel=tolerance), (key, values[key])


def test_saint_venant_kirchhoff_differs_from_neo_hookean():
    """The law is really switched: at CSM1's finite rotation a compressible neo-Hookean wall of
    the same G and nu bends differently (but by little: the strains are small)."""
    coarse = {"mesh.membrane_cells": 4}
    svk = solved("csm1", **coarse)["displacement_A_y"]
    nh = solved("csm1", **coarse, **{"wall.model": "neo-hookean"})["displacement_A_y"]
    assert 1e-4 < abs(nh - svk) / abs(svk) < 0.05


@pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="launches its own 2-rank run")
def test_drag_lift_one_and_two_ranks(shared_tmp):
    """The forces come from the residual, not from an interior-facet integral whose side a
    partition could pick: 1 and 2 ranks agree."""
    results = {}
    for n in (1, 2):
        out = shared_tmp / f"n{n}"
        cmd = ["mpirun", "-n", str(n), "fsi", "run", str(ROOT / "demos" / "turek_fsi1.toml"),
               "--set", "mesh.membrane_cells=4", "--out", str(out), "--quiet", "--no-fields"]
        subprocess.run(cmd, check=True, env=env_for_subprocess())
        results[n] = json.loads((out / "summary.json").read_text())
    for key in ("drag", "lift"):
        assert results[2][key] == pytest.approx(results[1][key], rel=1e-8), key
    assert results[2]["displacement_A"] == pytest.approx(results[1]["displacement_A"], rel=1e-7)
    assert results[1]["lift"] > 0.7  # not the solid-side traction a wrong restriction gives
