"""Walls of no meshed thickness: the tension membrane (wall.model = 'membrane', Luo & Pedley
1995) and the extensible beam (wall.model = 'beam', Luo & Pedley 2007)."""

import math

import numpy as np
import pytest

from fsi import scene as scenes
from fsi.report.observables import membrane_profile, observables
from fsi.solve import build, solve_scene

from conftest import ROOT

COARSE = {"mesh.fluid_cells": 2, "mesh.membrane_cells": 1, "geometry.t": 4e-4,
          "geometry.Ld": 0.05}


def solved(**overrides):
    scene = scenes.apply_overrides(scenes.load(ROOT / "demos" / "luo_pedley_1995.toml"),
                                   {**COARSE, **overrides})
    solver = build(scene)
    solve_scene(solver)
    return solver


def test_no_flow_gives_the_circular_arc_of_radius_tension_over_pressure():
    """Uniform pressure, constant tension (no shear): an arc of radius R = T/pe through the
    clamped ends; its sagitta and every point of the profile are exact."""
    pe, T, L = 1e4, 675.0, 0.05
    solver = solved(**{"fluid.inlet_velocity": 0.0, "load.external_pressure": pe})
    R = T / pe
    X, d = membrane_profile(solver.disc)
    # The arc's centre is at height H + sqrt(R^2 - L^2/4): the point above X is deflected by
    # sqrt(R^2 - X^2) - sqrt(R^2 - L^2/4) (the membrane's points move vertically).
    exact = np.sqrt(R**2 - X**2) - math.sqrt(R**2 - L**2 / 4)
    assert np.max(np.abs(d - exact)) < 1e-4 * (R - math.sqrt(R**2 - L**2 / 4))
    values = observables(solver.disc)
    assert values["mean_tension"] == pytest.approx(T, rel=1e-8)


def test_wall_shear_lowers_the_tension_downstream():
    """With flow, dT/ds = -f . tau: the shear dragging the membrane downstream lowers the
    tension from its upstream value, by little at Re = 1 (the shear is ~1e-4 of T/H)."""
    values = observables(solved().disc)
    assert 675.0 * (1 - 1e-2) < values["mean_tension"] < 675.0
    assert 0.05 < values["min_gap"] / 0.01 < 0.3  # collapsed towards the published 0.125


def test_beam_small_deflection_is_timoshenkos_clamped_beam():
    """No flow and a tiny uniform load (deflection 1 % of t): the centre deflection of a
    clamped plane-strain Timoshenko beam, the report's check (here on 1 and 2 ranks)."""
    from fsi.report.scripts import load_script

    check = load_script(ROOT / "benchmarks" / "validate.py").CASES["lp2007"].timoshenko_check()
    assert check.passed, check.row()


def test_membrane_needs_a_tension():
    with pytest.raises(scenes.SceneError, match="wall.tension"):
        scenes.from_dict({"wall": {"model": "membrane"}})


def test_beam_and_finite_wall_agree_for_a_thick_wall_at_re_300():
    """Luo & Pedley 2007 at Re = 300 (continuation in the inlet velocity), t = 0.1 H on a
    coarse mesh: the beam on the fluid's boundary and the meshed wall give nearly the same
    gap (thin-wall theory's error is of order (t/L)^2 = 4e-4; measured 3e-4 in the report)."""
    coarse = {"geometry.t": 1e-3, "mesh.fluid_cells": 4, "mesh.membrane_cells": 2}
    gaps = {}
    for model in ("neo-hookean", "beam"):
        scene = scenes.apply_overrides(scenes.load(ROOT / "demos" / "luo_pedley_2007.toml"),
                                       {**coarse, "wall.model": model})
        solver = build(scene)
        solve_scene(solver)
        gaps[model] = observables(solver.disc)["min_gap"]
    assert 0.8 * 0.01 < gaps["beam"] < 0.95 * 0.01  # collapsed by 5-20 %
    assert gaps["beam"] == pytest.approx(gaps["neo-hookean"], rel=2e-3)
