"""The rigid rectangular channel formula against its published factors, and the 2D solver in
its c = 1 limit."""

import pytest

from fsi.theory import rigid_channel
from fsi.report.observables import observables
from fsi.solve import build, solve_scene

from conftest import coarse

# c(W/H) from PHYSICS.md (Mortensen et al. 2005), 8 significant digits.
TABLE = {1: 0.42173104, 2: 0.68604503, 5: 0.87395026, 10: 0.93697511, 15: 0.95798341,
         20: 0.96848756}


@pytest.mark.parametrize("aspect, c", TABLE.items())
def test_mortensen_factor(aspect, c):
    assert rigid_channel.mortensen_factor(aspect) == pytest.approx(c, abs=6e-9)


def test_wide_channel_tends_to_plane_poiseuille():
    assert rigid_channel.mortensen_factor(1e4) == pytest.approx(1.0, abs=1e-4)


def test_flow_rate_and_pressure_drop_are_inverse():
    dp = rigid_channel.pressure_drop(1e-9, W=3e-3, H=2e-4, eta=1e-3, L=0.029)
    assert rigid_channel.flow_rate(dp, W=3e-3, H=2e-4, eta=1e-3, L=0.029) == pytest.approx(1e-9)


def test_2d_solver_matches_the_c_equals_1_limit():
    scene = coarse(**{"wall.model": "rigid", "mesh.fluid_cells": 1})
    solver = build(scene)
    solve_scene(solver)
    g, f = scene.geometry, scene.fluid
    W = 3e-3  # any width: the 2D model is per unit width
    Q = f.inlet_velocity * g.H * W
    expected = rigid_channel.pressure_drop(Q, W, g.H, f.viscosity, g.Lu + g.L + g.Ld,
                                           two_dimensional=True)
    assert observables(solver.disc)["pressure_drop"] == pytest.approx(expected, rel=1e-10)
