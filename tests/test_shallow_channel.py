"""The shallow PDMS channel (geometry.device = 'shallow-channel') and its reduced model: the
model against the plate-lubrication closed form, the 2D strip against the plate, the coarse 3D
solve against the model, pressure and flow control on the same state, bad keys."""

import subprocess
import sys

import numpy as np
import pytest
from mpi4py import MPI

from conftest import ROOT, env_for_subprocess
from fsi import scene as scenes
from fsi.reduced import model
from fsi.reduced.lubrication import Segment, flow_controlled, pressure_controlled
from fsi.reduced.walls import plate_section, strip_section
from fsi.scene import SceneError
from fsi.theory import shallow_channel as theory

DEMO = ROOT / "demos" / "shallow_channel_3d.toml"
E, NU, T, W, H, L, ETA = 1.5e6, 0.5, 25e-6, 1e-3, 20e-6, 20e-3, 1e-3


def demo(**overrides) -> scenes.Scene:
    return scenes.apply_overrides(scenes.load(DEMO), {"sweep.parameter": "",
                                                      "sweep.values": [], **overrides})


@pytest.mark.parametrize("dp", [0.5, 3.0, 6.0, 12.0])
def test_reduced_model_is_the_closed_form(dp):
    """Plate sections, no side-wall drag: the quartic Q(dp) of Christov et al. to 1e-6, both
    ways round (up to a bulge of 0.6 H, where the cubic and quartic terms matter)."""
    beta = theory.compliance(E, NU, T, W, H)
    Q = theory.flow_rate(dp, W, H, ETA, L, beta)
    segs = [Segment(L, plate_section(E, NU, T, W, H))]
    assert flow_controlled(segs, Q, ETA, 0.0).pressure_drop == pytest.approx(dp, rel=1e-6)
    assert pressure_controlled(segs, dp, ETA, 0.0).flow_rate == pytest.approx(Q, rel=1e-6)
    assert theory.pressure_drop(Q, W, H, ETA, L, beta) == pytest.approx(dp, rel=1e-12)


def test_reduced_model_pressure_falls_along_the_channel():
    segs = [Segment(L, plate_section(E, NU, T, W, H))]
    sol = flow_controlled(segs, 2e-13, ETA, 0.0)
    assert sol.pressure[-1] == pytest.approx(0.0, abs=1e-12)
    assert np.all(np.diff(sol.pressure) < 0)
    # Where the roof bulges most, the gradient is least: the profile is concave down.
    gradient = np.diff(sol.pressure) / np.diff(sol.x)
    assert gradient[0] > gradient[-1]


@pytest.mark.parametrize("nu", [0.5, 0.3])
def test_strip_is_the_plate_for_a_thin_roof(nu):
    """The 2D plane-strain strip of a thin roof (t/W = 0.01) bends as the clamped Kirchhoff
    plate: its mean and peak bulge within 0.5 % (shear adds ~ 14 (t/W)^2 = 0.14 %)."""
    t = 10e-6
    plate = plate_section(E, nu, t, W, H)
    strip = strip_section(E, nu, t, W, H, 1e-3, False)
    mean = lambda s: (s.weights * s.bulge).sum() / s.weights.sum()  # noqa: E731
    assert mean(strip) == pytest.approx(mean(plate), rel=5e-3)
    assert strip.max_bulge == pytest.approx(plate.max_bulge, rel=5e-3)
    assert strip.weights.sum() == pytest.approx(W, rel=1e-12)


def test_block_walls_are_softer_than_a_clamped_roof():
    """Side walls that deform with the roof let it bulge more; their own spreading (the
    pressure pushes them out, the roof's bending pulls their tops in) conducts far less than
    the roof's bulge: under 1 % of it."""
    roof = strip_section(E, NU, T, W, H, 1e-3, False)
    block = strip_section(E, NU, T, W, H, 1e-3, True)
    assert block.max_bulge > 1.05 * roof.max_bulge
    g = block.conductance(ETA)
    assert abs(2 * block.widening * H**3) < 1e-2 * 3 * H**2 * (block.weights * block.bulge).sum()
    assert g[1] > 0


def test_reduced_model_summary_and_validity():
    r = model.solve(demo())
    assert r["status"] == "ok" and r["outside_validity"] == []
    # Past the regime of the theory the model says so.
    r = model.solve(demo(**{"geometry.L": 5e-3}))
    assert any(w.startswith("W/L") for w in r["outside_validity"])
    squeezed = model.solve(demo(**{"load.external_pressure": 1e3}))
    assert squeezed["status"] == "collapsed" and "gap closes" in squeezed["why"]


def test_brent_finds_bracketed_roots_as_scipy_does():
    """The reduced model's root finder (the reduced model does not import scipy.optimize, whose
    import took longer than the paper scene's solve): the same roots as scipy's brentq to the
    last digit on smooth, steep and flat functions; a root at an end; no sign change refused."""
    from scipy.optimize import brentq

    from fsi.reduced.roots import NoRoot, brent

    cases = [(lambda x: x**3 - 2.0, 0.0, 2.0), (lambda x: np.cos(x) - x, 0.0, 1.0),
             (lambda x: np.exp(50 * x) - 1e10, 0.0, 1.0), (lambda x: (x - 0.3) ** 9, 0.0, 1.0),
             (lambda x: np.tanh(1e4 * (x - 1e-3)), -1.0, 1.0)]
    for f, a, b in cases:
        for xtol, rtol in ((2e-12, 8.9e-16), (1e-15, 1e-13)):
            got = brent(f, a, b, xtol=xtol, rtol=rtol, maxiter=200)
            assert got == brentq(f, a, b, xtol=xtol, rtol=rtol, maxiter=200)
    assert brent(lambda x: x**3 - 2.0, 0.0, 2.0) == pytest.approx(2 ** (1 / 3), rel=1e-14)
    assert brent(lambda x: x - 1.0, 1.0, 3.0) == 1.0
    with pytest.raises(NoRoot, match="same sign"):
        brent(lambda x: x * x + 1.0, -1.0, 1.0)
    with pytest.raises(NoRoot, match="iterations"):
        brent(lambda x: (x - 0.3) ** 9, 0.0, 1.0, xtol=1e-300, rtol=0.0, maxiter=3)


def test_reduced_sweep_is_fast():
    """The demo's whole sweep: each value a few milliseconds (the benchmark times it)."""
    r = model.estimate(scenes.load(DEMO))
    assert len(r["sweep"]) == 8 and all(row["status"] == "ok" for row in r["sweep"])
    dps = [row["pressure_drop"] for row in r["sweep"]]
    assert np.all(np.diff(dps) > 0)
    # The bulge makes the channel conduct more: dp grows less than linearly with Q.
    assert dps[-1] / dps[0] < 8.0 * 0.95


# A coarse 3D mesh: 8 cells across, 8 along the middle; small bulge (about 0.05 H).
COARSE = {"mesh.plane_cells": 8, "mesh.length_cells": 8, "fluid.inlet_velocity": 2e-6,
          "solver.error_estimate": "off"}


@pytest.fixture(scope="module")
def coarse_run(tmp_path_factory):
    from fsi.run import run

    out = tmp_path_factory.mktemp("shallow") if MPI.COMM_WORLD.rank == 0 else None
    out = MPI.COMM_WORLD.bcast(out)
    return run(demo(**COARSE), out, write_fields=False), out


def test_coarse_3d_solve_against_the_reduced_model(coarse_run):
    """At small bulge the 3D solve and the model (with the side walls' drag) describe the
    same channel but for the clamped ends, which the model leaves out: the pressure drop
    within 1 %, the bulge at mid-length (far from the ends) within 2 %. (The largest bulge is
    not compared: the model's is at the inlet, where the 3D roof is clamped.)"""
    from fsi.report.plots import read_rows

    summary, out = coarse_run
    reduced = summary["reduced_model"]
    assert summary["pressure_drop"] == pytest.approx(reduced["pressure_drop"], rel=1e-2)
    assert summary["flow_rate"] == pytest.approx(reduced["flow_rate"], rel=1e-6)
    middle = [r for r in read_rows(out / "profile_spanwise.csv") if r["x_m"] == 0.0]
    along = reduced["along"]
    assert -middle[0]["deflection_m"] == pytest.approx(
        np.interp(0.0, along["x"], along["bulge"]), rel=2e-2)


def test_lines_are_written(coarse_run):
    """profile_spanwise.csv and pressure_along.csv: sampled on every rank's cells, no gaps."""
    from fsi.report.plots import read_rows

    summary, out = coarse_run
    span = read_rows(out / "profile_spanwise.csv")
    along = read_rows(out / "pressure_along.csv")
    assert len(span) == 5 * 41 and len(along) == 101
    assert all(np.isfinite(r["deflection_m"]) for r in span)
    # The clamped side wall holds the roof; its bulge (negative: out of the channel) peaks
    # on the centre line, most at the upstream station.
    first = [r for r in span if r["x_m"] == span[0]["x_m"]]
    assert abs(first[-1]["deflection_m"]) < 1e-3 * abs(first[0]["deflection_m"])
    assert -first[0]["deflection_m"] == pytest.approx(
        max(-r["deflection_m"] for r in span), rel=1e-12)
    p = np.array([r["pressure_Pa"] for r in along])
    assert p[0] == pytest.approx(summary["pressure_drop"], rel=2e-2)
    assert abs(p[-1]) < 1e-3 * p[0]
    q = np.array([r["reduced_pressure_Pa"] for r in along])
    assert np.max(np.abs(p - q)) < 2e-2 * p[0]


def test_pressure_and_flow_control_agree(coarse_run, tmp_path_factory):
    """Driven by the pressure drop the flow-controlled run found, the same flow rate. The
    inlet differs (a prescribed duct profile, or the pressure as a traction with the flow
    left to develop) and the roof starts at the inlet, so the states differ locally there:
    the bulge agrees to 1e-5 (measured 5.5e-6), not to the solver's tolerance."""
    from fsi.run import run

    flow, _ = coarse_run
    out = tmp_path_factory.mktemp("shallow_p") if MPI.COMM_WORLD.rank == 0 else None
    out = MPI.COMM_WORLD.bcast(out)
    pressure = run(demo(**COARSE, **{"fluid.inlet_pressure": flow["pressure_drop"]}), out,
                   write_fields=False)
    assert pressure["flow_rate"] == pytest.approx(flow["flow_rate"], rel=1e-6)
    assert pressure["max_outward_deflection"] == pytest.approx(
        flow["max_outward_deflection"], rel=1e-5)
    assert pressure["reduced_model"]["flow_rate"] == pytest.approx(
        flow["reduced_model"]["flow_rate"], rel=1e-6)


@pytest.mark.parametrize("overrides, words", [
    ({"geometry.walls": "lid"}, "'geometry.walls' = 'lid' must be one of"),
    ({"geometry.side": 2e-3}, "'geometry.side' = 0.002 is only read with"),
    ({"geometry.Lu": 1e-3}, "'geometry.Lu' = 0.001 is not used by the shallow-channel"),
    ({"wall.model": "beam"}, "'wall.model' = 'beam' is not for"),
    ({"mesh.length_cells": 0}, "'mesh.length_cells' = 0 must be"),
])
def test_bad_keys_are_refused(overrides, words):
    from fsi.devices import device_for

    with pytest.raises(SceneError, match=words):
        device_for(demo(**overrides))


@pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="spawns its own process")
def test_estimate_command():
    cmd = [sys.executable, "-m", "fsi.cli", "estimate", str(DEMO)]
    done = subprocess.run(cmd, capture_output=True, text=True, env=env_for_subprocess(),
                          cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert "reduced model (plate cross-sections" in done.stdout
    assert len(done.stdout.splitlines()) == 2 + 8
    bad = subprocess.run(cmd[:-1] + [str(ROOT / "demos" / "turek_fsi1.toml")],
                         capture_output=True, text=True, env=env_for_subprocess(), cwd=ROOT)
    assert bad.returncode == 2
    assert bad.stderr.strip().count("\n") == 0 and "reduced model is for" in bad.stderr


def _iterations_at(sc, k: int, **options):
    """(Newton iterations of value k, Jacobians assembled up to it, observables at the end) of
    a solve of scene `sc`."""
    from fsi.report.observables import observables
    from fsi.solve.solver import build, solve_scene

    solver = build(sc)
    its, jacobians = [], []

    def kept(v, r, n):
        its.append(n)
        jacobians.append(solver.problem.jacobians)

    solve_scene(solver, kept, **options)
    return its[k], jacobians[k], observables(solver.disc)


def _same_state(a: dict, b: dict) -> None:
    for q in ("pressure_drop", "flow_rate", "max_outward_deflection"):
        assert a[q] == pytest.approx(b[q], rel=1e-8)


def test_reduced_model_first_guess_saves_factorisations():
    """Newton from the reduced model's state reaches the state Newton from rest reaches (to
    the solver's tolerance) with fewer Jacobians assembled and factorised, by the same
    convergence test (a carried state's Newton keeps its Jacobian while it converges fast, so
    its iterations are not the cost). With a fresh Jacobian at every iteration from rest
    (solver.jacobian_reuse = 1): with the demo's 10 both take 2 (measured), the guess then
    saving iterations only (4 against 8)."""
    from fsi.reduced.guess import filler

    sc = demo(**{**COARSE, "fluid.inlet_velocity": 1.2e-5, "solver.jacobian_reuse": 1})
    _, rest_jacobians, rest = _iterations_at(sc, 0)
    guess_its, guess_jacobians, guess = _iterations_at(sc, 0,
                                                       initial=filler(sc, model.solve(sc)))
    assert guess_jacobians < rest_jacobians
    assert guess_jacobians < guess_its  # the kept Jacobian's iterations
    _same_state(guess, rest)


def test_reduced_model_predicts_a_sweeps_first_step():
    """The sweep's first step (no secant yet) from the converged state plus the reduced
    model's change takes fewer Newton iterations than from the converged state alone, to
    the same state; 1 and 2 ranks."""
    from fsi.run import sweep_predictor

    sc = demo(**{**COARSE, "mesh.length_cells": 4, "sweep.parameter": "fluid.inlet_velocity",
                 "sweep.values": [3e-6, 1.2e-5]})
    last_its, _, last = _iterations_at(sc, 1)
    reduced_its, _, reduced = _iterations_at(sc, 1, predictor=sweep_predictor(sc))
    assert reduced_its < last_its
    _same_state(reduced, last)


def test_jacobian_reuse_in_a_sweep_saves_factorisations_not_accuracy():
    """solver.jacobian_reuse = 10 on a sweep (Stokes flow, small bulge: nearly linear in the
    flow rate): fewer Jacobians assembled and factorised than a fresh one at every iteration
    (1; measured 2 against 9), the same states to the solver's tolerance; 1 and 2 ranks."""
    runs = []
    for reuse, petsc in ((1, {}), (10, {}), (10, {"snes_lag_jacobian": 1})):
        sc = demo(**{**COARSE, "mesh.plane_cells": 4, "mesh.length_cells": 4,
                     "sweep.parameter": "fluid.inlet_velocity",
                     "sweep.values": [2e-6, 4e-6, 6e-6], "solver.jacobian_reuse": reuse,
                     "solver.petsc": petsc})
        runs.append(_iterations_at(sc, 2))
    (_, fresh_jacobians, fresh), (_, kept_jacobians, kept), (_, theirs, _) = runs
    assert kept_jacobians < fresh_jacobians
    _same_state(kept, fresh)
    # The user's own PETSc lag replaces it: a lag of 1 assembles as often as reuse 1.
    assert theirs == fresh_jacobians


def test_side_wall_drag_is_the_rigid_ducts_deficit():
    """With the side walls' drag a rigid channel is Mortensen et al.'s duct exactly, and a
    bulging roof loses the same conductance whatever its bulge (only g0 changes)."""
    from fsi.theory import rigid_channel

    sc = demo(**{"wall.model": "rigid"})
    r = model.solve(sc)
    Q = sc.fluid.inlet_velocity * W * H
    assert r["pressure_drop"] == pytest.approx(
        rigid_channel.pressure_drop(Q, W, H, ETA, L), rel=1e-12)
    with_drag = plate_section(E, NU, T, W, H, drag=True).conductance(ETA)
    without = plate_section(E, NU, T, W, H).conductance(ETA)
    deficit = (1 - rigid_channel.mortensen_factor(W / H)) * W * H**3 / (12 * ETA)
    assert without[0] - with_drag[0] == pytest.approx(deficit, rel=1e-12)
    assert np.array_equal(with_drag[1:], without[1:])


def test_lifting_is_skipped_only_when_the_boundary_values_hold():
    """The residual's lifting of the Dirichlet values runs while the state misses one (at
    rest the inflow is not yet there) and not once a solve has put them in."""
    from conftest import coarse
    from fsi.solve.solver import build, solve_scene

    solver = build(coarse())
    problem = solver.problem
    solver.disc.set_rest()
    x = solver.disc.state.x.petsc_vec
    assert problem._lifting_needed(x)
    solve_scene(solver)
    assert not problem._lifting_needed(solver.disc.state.x.petsc_vec)


def test_reduced_model_of_a_closed_pressure_driven_valve_says_collapsed():
    """A pressure-driven duct whose roof the control pressure has pressed onto the floor: no
    flow rate carries the inlet pressure, and the model says so instead of failing."""
    scene = scenes.apply_overrides(scenes.load(ROOT / "demos" / "channel_3d.toml"), {
        "geometry.W": 1e-3, "fluid.viscosity": 0.05, "fluid.inlet_velocity": 0.0,
        "fluid.inlet_pressure": 1e3, "load.external_pressure": 100e3})
    r = model.solve(scene)
    assert r["status"] == "collapsed" and "closed" in r["why"]
