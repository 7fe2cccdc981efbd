"""The plane channel's reduced model (fsi.reduced.beam, fsi.reduced.plane): the clamped beam
against its closed forms, its convergence in the number of elements, pressure and flow control
on the same state, the coarse 2D solve against it at small deflection, and what it refuses."""

import subprocess
import sys

import numpy as np
import pytest
from mpi4py import MPI

from conftest import ROOT, coarse, env_for_subprocess
from fsi.reduced import model
from fsi.reduced.beam import Channel, Wall, solve, wall_of
from fsi.reduced.lubrication import Collapsed
from fsi.scene import SceneError

E, NU, T, L = 1.95e6, 0.5, 60e-6, 1e-3
CHANNEL = Channel(H=200e-6, Lu=14e-3, Ld=14e-3, eta=0.05)
WALL = wall_of(E, NU, T, L, "neo-hookean", 0.0)


@pytest.mark.parametrize("elements", [2, 8, 32])
def test_linear_timoshenko_beam_is_the_closed_form(elements):
    """No stretching, no flow: a clamped Timoshenko beam under uniform pressure P deflects
    P L^4 / (384 D) + P L^2 / (8 S) at its centre; P2 elements with the shear on two points
    are exact there (to round-off) on any number of elements."""
    linear = Wall(L, WALL.D, WALL.S, 0.0)
    P = 100.0
    sol = solve(linear, CHANNEL, P, flow_rate=0.0, stations=3, elements=elements)
    exact = P * L**4 / (384 * WALL.D) + P * L**2 / (8 * WALL.S)
    assert sol.deflection[1] == pytest.approx(exact, rel=1e-12)
    assert sol.extremes[1] == pytest.approx(exact, rel=1e-12)
    assert sol.deflection[0] == sol.deflection[-1] == 0.0


def _tensioned_centre(P, N, D):
    """Centre deflection of a clamped Euler-Bernoulli beam under tension N and pressure P:
    w(0) = P a^2 / (2 N) - P a tanh(k a / 2) / (N k), k^2 = N / D, a = L / 2."""
    k, a = np.sqrt(N / D), L / 2
    return P * a * a / (2 * N) - P * a * np.tanh(k * a / 2) / (N * k)


def test_stretching_beam_matches_the_tensioned_closed_form():
    """With mid-plane stretching at a large load (centre deflection ~ 2 t): the tension the
    model finds, N = EA / (2 L) int w'^2, put into the tensioned-beam closed form, gives its
    own centre deflection (shear made negligible: S large) to 1e-6."""
    stretching = Wall(L, WALL.D, 1e6 * WALL.S, WALL.EA)
    P = 8e3
    sol = solve(stretching, CHANNEL, P, flow_rate=0.0, stations=3, elements=64)
    assert sol.deflection[1] > 1.5 * T  # stretching carries much of the load
    assert sol.tension > 0.0
    assert sol.deflection[1] == pytest.approx(_tensioned_centre(P, sol.tension, WALL.D),
                                              rel=1e-6)


def test_converges_in_the_number_of_elements():
    """The paper scene's wall and flow: the centre deflection and the pressure drop converge
    at fourth order or better in the element size (P2 elements, smooth solution), and the
    default number is converged to 1e-5, far below the model's own error (docs/reduced_2d.md:
    0.2 % and more)."""
    q = 6.6e-3 * CHANNEL.H
    ref = solve(WALL, CHANNEL, 8e3, flow_rate=q, elements=128)
    errors = []
    for n in (4, 8, 16):
        s = solve(WALL, CHANNEL, 8e3, flow_rate=q, elements=n)
        errors.append(abs(s.extremes[1] / ref.extremes[1] - 1)
                      + abs(s.pressure_drop / ref.pressure_drop - 1))
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(rates > 3.5), rates
    default = solve(WALL, CHANNEL, 8e3, flow_rate=q)
    assert default.extremes[1] == pytest.approx(ref.extremes[1], rel=1e-5)
    assert default.pressure_drop == pytest.approx(ref.pressure_drop, rel=1e-5)


def test_pressure_and_flow_control_agree():
    """Held at the inlet pressure the flow-controlled model found: the same flow rate and
    wall to Newton's tolerance."""
    flow = solve(WALL, CHANNEL, 8e3, flow_rate=1.32e-6)
    pressure = solve(WALL, CHANNEL, 8e3, inlet_pressure=flow.pressure_drop)
    assert pressure.flow_rate == pytest.approx(flow.flow_rate, rel=1e-9)
    assert pressure.extremes[1] == pytest.approx(flow.extremes[1], rel=1e-9)


def test_pressure_falls_along_the_wall_and_is_rigid_upstream():
    sol = solve(WALL, CHANNEL, 8e3, flow_rate=1.32e-6)
    assert np.all(np.diff(sol.pressure) < 0)
    rigid = 12 * CHANNEL.eta * sol.flow_rate / CHANNEL.H**3
    assert sol.pressure[-1] == pytest.approx(rigid * CHANNEL.Ld, rel=1e-12)
    assert sol.pressure_drop == pytest.approx(sol.pressure[0] + rigid * CHANNEL.Lu, rel=1e-12)
    # Where the gap narrows the gradient steepens: steepest near the largest deflection.
    gradient = -np.diff(sol.pressure) / np.diff(sol.x)
    middle = len(sol.x) // 2
    assert gradient[middle] > gradient[0] and gradient[middle] > gradient[-1]


def test_rigid_wall_is_plane_poiseuille():
    scene = coarse(**{"wall.model": "rigid"})
    block = model.summary_block(scene)
    g = scene.geometry
    q = scene.fluid.inlet_velocity * g.H
    exact = 12 * scene.fluid.viscosity * q * (g.Lu + g.L + g.Ld) / g.H**3
    assert block["pressure_drop"] == pytest.approx(exact, rel=1e-12)
    assert block["max_deflection"] == 0.0


def test_gap_closing_is_reported_not_raised():
    """A valve (inlet pressure held) pressed far beyond closing: the model has no contact, so
    status 'collapsed', with why. A held flow rate instead keeps the gap open: its pressure
    rises until it carries the wall."""
    with pytest.raises(Collapsed):
        solve(WALL, CHANNEL, 100e3, inlet_pressure=3e3)
    held = solve(WALL, CHANNEL, 100e3, flow_rate=1.32e-6)
    assert 0.0 < CHANNEL.H - held.extremes[1] < 0.2 * CHANNEL.H
    assert held.pressure.max() > 90e3
    block = model.summary_block(coarse(**{"load.external_pressure": 100e3,
                                          "fluid.inlet_pressure": 3e3}))
    assert block["status"] == "collapsed" and "100000" in block["why"]


def test_membrane_is_a_string_under_its_tension():
    """A tension membrane without flow: the parabola P L^2 / (8 N0) at its centre."""
    P, N0 = 100.0, 2.0
    sol = solve(wall_of(E, NU, T, L, "membrane", N0), CHANNEL, P, flow_rate=0.0, stations=3)
    assert sol.deflection[1] == pytest.approx(P * L**2 / (8 * N0), rel=1e-12)
    block = model.summary_block(coarse(**{"wall.model": "membrane", "wall.tension": N0}))
    assert block["status"] == "ok" and block["wall"] == "membrane"


def test_sweep_rows_carry_their_deflection():
    """Every row of a swept scene has its own largest deflection (not the two end stations')."""
    scene = coarse(**{"sweep.parameter": "load.external_pressure",
                      "sweep.values": [2e3, 4e3, 8e3]})
    rows = model.summary_block(scene)["sweep"]
    d = [r["max_deflection"] for r in rows]
    assert 0.0 < d[0] < d[1] < d[2]


def test_validity_is_checked():
    thick = model.summary_block(coarse(**{"geometry.t": 150e-6}))
    assert any(line.startswith("t/L = 0.15 > 0.1") for line in thick["outside_validity"])
    thin = model.summary_block(coarse(**{"geometry.t": 20e-6, "load.external_pressure": 100.0,
                                         "fluid.inlet_velocity": 2e-4}))
    assert thin["outside_validity"] == []


def test_wall_option_is_refused_for_a_plane_channel():
    with pytest.raises(SceneError, match="--wall plate: a plane channel"):
        model.estimate(coarse(), "plate")


@pytest.fixture(scope="module")
def thin_run(tmp_path_factory):
    """A thin wall (t/L = 0.02) at a small deflection (0.23 H) on a coarse 2D mesh."""
    from fsi.run import run

    out = tmp_path_factory.mktemp("reduced_2d") if MPI.COMM_WORLD.rank == 0 else None
    out = MPI.COMM_WORLD.bcast(out)
    scene = coarse(**{"geometry.t": 20e-6, "geometry.Lu": 2e-3, "geometry.Ld": 2e-3,
                      "load.external_pressure": 150.0, "fluid.inlet_velocity": 2e-4,
                      "mesh.membrane_cells": 1, "mesh.corner_factor": 2.0,
                      "solver.error_estimate": "off"})
    return run(scene, out, write_fields=False)


def test_coarse_2d_solve_against_the_reduced_model(thin_run):
    """Where the model holds, the 2D FSI solve and the model agree: the largest deflection
    within 2 % and the pressure drop within 0.5 % on a coarse mesh (measured on the default
    mesh: 0.9 % and 0.12 %, docs/reduced_2d.md); the same flow rate (held)."""
    reduced = thin_run["reduced_model"]
    assert reduced["status"] == "ok" and reduced["outside_validity"] == []
    assert thin_run["max_deflection"] == pytest.approx(reduced["max_deflection"], rel=2e-2)
    assert thin_run["pressure_drop"] == pytest.approx(reduced["pressure_drop"], rel=5e-3)
    assert thin_run["flow_rate"] == pytest.approx(reduced["flow_rate"], rel=1e-6)


@pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="spawns its own process")
def test_estimate_command_on_a_plane_channel():
    cmd = [sys.executable, "-m", "fsi.cli", "estimate",
           str(ROOT / "demos" / "microchannel_2d.toml")]
    done = subprocess.run(cmd, capture_output=True, text=True, env=env_for_subprocess(),
                          cwd=ROOT)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].startswith("reduced model (a clamped beam along the flow")
    assert "q (m^2/s)" in lines[1]
    dp, q, bulge = (float(v) for v in lines[2].split()[:3])
    assert q == pytest.approx(1.32e-6) and 3000 < dp < 3500 and -120e-6 < bulge < -100e-6
    bad = subprocess.run(cmd + ["--wall", "strip"], capture_output=True, text=True,
                         env=env_for_subprocess(), cwd=ROOT)
    assert bad.returncode == 2
    assert bad.stderr.strip().count("\n") == 0 and "--wall strip" in bad.stderr


def test_extremes_are_the_p2_fields_own():
    """The largest deflection between nodes: P2 holds a parabola exactly, so its vertex off
    every node is found to round-off."""
    from fsi.reduced.beam import _extremes

    x = np.linspace(0.0, 1.0, 2 * 5 + 1)
    least, largest = _extremes(3.0 - (x - 0.37) ** 2)
    assert largest == pytest.approx(3.0, abs=1e-14)
    assert least == pytest.approx(3.0 - 0.63**2, abs=1e-14)


def test_wall_stiffnesses_are_the_plane_strain_beam_of_the_scene():
    """D = E' t^3 / 12, S = 5/6 G t, EA = E' t with E' = E / (1 - nu^2), G = E / (2 (1 + nu)):
    written out here, so a wrong factor in wall_of fails (the closed-form tests use its own)."""
    nu = 0.45
    w = wall_of(E, nu, T, L, "neo-hookean", 0.0)
    E_plane, G = E / (1 - nu**2), E / (2 * (1 + nu))
    assert w.D == pytest.approx(E_plane * T**3 / 12, rel=1e-14)
    assert w.S == pytest.approx(5 / 6 * G * T, rel=1e-14)
    assert w.EA == pytest.approx(E_plane * T, rel=1e-14)
