"""Rigid channel: P2/P1 reproduces plane Poiseuille flow to round-off, with and without the
truncated (exact-offset) rigid sections."""

import numpy as np
import pytest

from fsi.report.observables import observables
from fsi.solve import build, solve_scene

from conftest import coarse


@pytest.mark.parametrize("truncate", [True, False])
@pytest.mark.parametrize("convection", ["off", "on"])
def test_poiseuille_exact(truncate, convection):
    scene = coarse(**{"wall.model": "rigid", "mesh.truncate": truncate,
                      "fluid.convection": convection, "mesh.fluid_cells": 1})
    solver = build(scene)
    solve_scene(solver)
    disc = solver.disc
    assert "fluid only" in disc.physics.label
    assert disc.physics.convection == (convection == "on")

    v = disc.part("velocity")
    xy = v.function_space.tabulate_dof_coordinates()
    vx = v.x.array.reshape(-1, 2)
    exact = 6.0 * xy[:, 1] * (1.0 - xy[:, 1])  # scaled: U0 = 1, H = 1
    assert np.abs(vx[:, 0] - exact).max() < 1e-10
    assert np.abs(vx[:, 1]).max() < 1e-10

    g, f = scene.geometry, scene.fluid
    length = g.Lu + g.L + g.Ld
    dp_exact = 12 * f.viscosity * length * f.inlet_velocity / g.H**2
    obs = observables(disc)
    assert obs["pressure_drop"] == pytest.approx(dp_exact, rel=1e-10)
    assert obs["flow_rate"] == pytest.approx(f.inlet_velocity * g.H, rel=1e-10)
