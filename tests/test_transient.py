"""Transient FSI: the loads' time histories, BDF2's order and energy behaviour, the periodic
state's mean/amplitude/frequency, restart, and the coupled system in time on 1 and 2 ranks."""

import json
import subprocess

import numpy as np
import pytest
from dolfinx import fem
from mpi4py import MPI

import fsi.transient
from conftest import ROOT, env_for_subprocess
from fsi.report.periodic import periodic
from fsi.report.response import response, switch_time
from fsi.run import RunFailed, load_scene, run
from fsi.scene import SceneError, apply_overrides, from_dict
from fsi.scene.histories import parse

CSM3 = ROOT / "demos" / "turek_csm3.toml"
FSI3 = ROOT / "demos" / "turek_fsi3.toml"
# The flag alone on a coarse mesh: fast, and its oscillation (period 0.91 s) is smooth.
COARSE_FLAG = {"mesh.membrane_cells": 4, "time.checkpoint_every": 0}


def flag(**overrides):
    return apply_overrides(load_scene(CSM3), {**COARSE_FLAG, **overrides})


def tip_at(scene, out) -> float:
    """uy(A) at time.end."""
    return run(scene, out, write_fields=False)["displacement_A_y"]


# -- histories -------------------------------------------------------------------------------

def test_histories_follow_time(tmp_path):
    assert parse("k", "constant").at(3.0, 5.0) == 5.0
    assert parse("k", "step 1").at(1.0, 5.0) == 0.0 and parse("k", "step 1").at(1.01, 5.0) == 5.0
    assert parse("k", "ramp 2").at(0.5, 8.0) == pytest.approx(2.0)
    assert parse("k", "ramp 2").at(3.0, 8.0) == 8.0
    assert parse("k", "smooth-ramp 2").at(1.0, 2.0) == pytest.approx(1.0)
    quintic = parse("k", "quintic-ramp 2")
    assert quintic.at(1.0, 2.0) == pytest.approx(1.0) and quintic.at(3.0, 2.0) == 2.0
    # Its rate and acceleration vanish at both ends (second differences of the ramp).
    h = 1e-4
    for t in (0.0, 2.0):
        rate = (quintic.at(t + h, 1.0) - quintic.at(t - h, 1.0)) / (2 * h)
        acceleration = (quintic.at(t + h, 1.0) - 2 * quintic.at(t, 1.0)
                        + quintic.at(t - h, 1.0)) / h**2
        assert abs(rate) < 1e-7 and abs(acceleration) < 1e-3
    assert parse("k", "sine 2 1").at(0.125, 3.0) == pytest.approx(4.0)
    table = tmp_path / "p.csv"
    table.write_text("time,pressure\n0,0\n1,100\n3,300\n")
    h = parse("k", f"table {table}")
    assert h.at(2.0, 0.0) == pytest.approx(200.0) and h.at(9.0, 0.0) == 300.0
    assert h.largest(0.0) == 300.0


@pytest.mark.parametrize("text, says", [
    ("wobble 2", "must be one of"),
    ("ramp", "takes 1 number"),
    ("ramp -1", "T must be > 0"),
    ("sine 1 x", "takes numbers"),
    ("table nowhere.csv", "cannot read"),
])
def test_malformed_history_refused(text, says):
    with pytest.raises(SceneError, match=says) as err:
        from_dict({"time": {"end": 1.0, "step": 0.1, "external_pressure": text}})
    assert "time.external_pressure" in str(err.value) and "\n" not in str(err.value)


def test_bad_table_rows_refused(tmp_path):
    table = tmp_path / "p.csv"
    table.write_text("0,0\n1,x\n")
    with pytest.raises(SceneError, match="row 2"):
        from_dict({"time": {"end": 1.0, "step": 0.1, "inlet_pressure": f"table {table}"}})
    table.write_text("0,0\n0,1\n")
    with pytest.raises(SceneError, match="times must increase"):
        from_dict({"time": {"end": 1.0, "step": 0.1, "inlet_pressure": f"table {table}"}})


@pytest.mark.parametrize("time, says", [
    ({"step": 0.1}, "given without time.end"),
    ({"end": 1.0}, "'time.step' = 0.0"),
    ({"end": 1.0, "step": 2.0}, "at most time.end"),
    ({"end": 1.0, "step": 0.1, "external_pressure": "sine 1 1e6"}, "< 0"),
    ({"end": 1.0, "step": 0.1, "jacobian_reuse": 0}, "'time.jacobian_reuse' = 0 must be > 0"),
    ({"end": 1.0, "step": 0.1, "scheme": "crank-nicolson", "theta": 0.4},
     "'time.theta' = 0.4 must be from 0.5 to 1"),
    ({"end": 1.0, "step": 0.1, "theta": 0.6}, "'time.theta' = 0.6 is the 'crank-nicolson'"),
    ({"end": 1.0, "step": 0.1, "scheme": "crank-nicolson", "adaptive": True},
     "'time.adaptive' = true: adaptive steps follow BDF2's"),
])
def test_bad_time_section_refused(time, says):
    with pytest.raises(SceneError, match=says):
        from_dict({"time": time})


def test_transient_refuses_what_it_cannot_do():
    with pytest.raises(SceneError, match="cannot also sweep"):
        from_dict({"time": {"end": 1.0, "step": 0.1},
                   "sweep": {"parameter": "load.external_pressure", "values": [1.0, 2.0]}})
    with pytest.raises(SceneError, match="steady only"):
        from_dict({"time": {"end": 1.0, "step": 0.1},
                   "wall": {"model": "membrane", "tension": 1.0}})


def test_a_table_is_read_relative_to_the_scene(tmp_path):
    (tmp_path / "pe.csv").write_text("0,0\n1,1000\n")
    path = tmp_path / "s.toml"
    path.write_text('[time]\nend = 1.0\nstep = 0.5\nexternal_pressure = "table pe.csv"\n')
    scene = load_scene(path)
    assert scene.history("load.external_pressure").at(0.5, 0.0) == pytest.approx(500.0)


# -- periodic state --------------------------------------------------------------------------

def test_periodic_state_of_a_known_signal():
    t = np.arange(0.0, 6.0, 0.002)
    y = 2.0 + 3.0 * np.sin(2 * np.pi * 1.7 * t) + 0.01 * np.sin(2 * np.pi * 40 * t)
    p = periodic(t, y)
    # The wiggle moves each mid-range crossing by up to 0.01 / (3 * 2 pi * 1.7) = 3e-4 s; over
    # the three periods timed (1.76 s) that is up to 4e-4 of the frequency.
    assert p["frequency"] == pytest.approx(1.7, rel=1e-3)
    assert p["mean"] == pytest.approx(2.0, abs=0.02)
    assert p["amplitude"] == pytest.approx(3.0, rel=1e-2)
    assert periodic(t, 1.0 - np.exp(-t)) is None  # no period: nothing made up


def test_response_of_a_first_order_step():
    """1 - exp(-t/tau), stepped at T0: t63 = tau and t90 = tau ln 10 from the step, settled;
    cut at 1.5 tau it has not settled and its times are against its last value; a pulse
    (t exp(-t), back at 0) and a jump within the first step have none."""
    tau, T0 = 0.01, 0.004
    t = np.arange(0.0, T0 + 8 * tau, tau / 200)
    y = np.where(t > T0, 2.0 * (1.0 - np.exp(-(t - T0) / tau)), 0.0) + 3.0
    r = response(t, y, T0)
    reached = 1.0 - np.exp(-(t[-1] - T0) / tau)  # of the way to the asymptote at the end
    for key, f in (("t63_s", 1.0 - np.exp(-1.0)), ("t90_s", 0.9)):
        assert r[key] == pytest.approx(-tau * np.log(1.0 - f * reached), rel=1e-5)
    assert r["t63_s"] == pytest.approx(tau, rel=1e-3)
    assert r["settled"] and r["overshoot"] == 0.0 and (r["start"], r["end"]) == (3.0, y[-1])
    cut = t <= T0 + 1.5 * tau
    early = response(t[cut], y[cut], T0)
    assert not early["settled"] and early["last_change"] == pytest.approx(
        (np.exp(-1.35) - np.exp(-1.5)) / (1.0 - np.exp(-1.5)), rel=1e-2)
    assert early["t63_s"] < 0.75 * tau
    assert response(t, t * np.exp(-t / tau), 0.0) is None
    assert response(t, np.where(t > 0, 1.0, 0.0), 0.0) is None
    assert response(t, np.ones_like(t), 0.0) is None


@pytest.mark.parametrize("zeta", [0.2, 0.05])
def test_response_of_an_underdamped_step_keeps_its_overshoot(zeta):
    """A second-order step response overshoots its end by exp(-pi zeta / sqrt(1 - zeta^2))
    (53 % and 85 % here): still a step response (not a pulse), timed on its first rise, and
    settled once its ringing has died down."""
    w = 2 * np.pi * 100.0
    wd = w * np.sqrt(1 - zeta**2)
    t = np.arange(0.0, 12.0 / (zeta * w), 1e-5)
    y = 1 - np.exp(-zeta * w * t) * (np.cos(wd * t) + zeta * w / wd * np.sin(wd * t))
    r = response(t, y, 0.0)
    assert r["overshoot"] == pytest.approx(np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2)),
                                           rel=1e-3)
    assert 0.0 < r["t63_s"] < np.pi / wd and r["settled"]


def test_response_is_timed_from_one_step_of_the_loads():
    """A response is timed from the loads' one step (at its T0); a ramp or a sine has no
    single switch to time it from."""
    valve = ROOT / "demos" / "valve_step.toml"
    assert switch_time(load_scene(valve)) == 0.0
    assert switch_time(load_scene(valve, ['time.external_pressure="step 0.01"'])) == 0.01
    assert switch_time(load_scene(valve, ['time.external_pressure="ramp 0.01"'])) is None
    assert switch_time(load_scene(valve, ['time.inlet_velocity="sine 10 1e-3"'])) is None


def test_periodic_state_after_larger_swings_in_the_second_half():
    """A start whose swings are larger than the settled ones, past the series' middle (as
    FSI3's drag on a fine mesh): the last period is the settled one, not one of the start's
    (whose range's middle the settled state never crosses)."""
    t = np.arange(0.0, 8.0, 0.002)
    swing = np.where(t < 5.0, 60.0, 27.0)
    y = 460.0 + swing * np.sin(2 * np.pi * 10.9 * t)
    p = periodic(t, y)
    assert p["amplitude"] == pytest.approx(27.0, rel=1e-3)
    assert p["mean"] == pytest.approx(460.0, abs=0.03)
    assert p["frequency"] == pytest.approx(10.9, rel=1e-3)


def test_periodic_state_of_a_series_with_two_unequal_humps_a_period():
    """A flag's ux(A) or drag: twice the flag's frequency, its two humps a swing unequal. Its
    period is two rises: mean and amplitude from the extremes over both (the dense signal's
    own), the frequency that of the rises; an even series, or a growing one, is read over
    one."""
    t = np.arange(0.0, 6.0, 0.002)
    f = 5.46
    y = -2.9 + 2.6 * np.cos(2 * np.pi * 2 * f * t) + 0.25 * np.cos(2 * np.pi * f * t + 0.4)
    p = periodic(t, y)
    dense = np.linspace(0.0, 1.0 / f, 200001)
    exact = -2.9 + 2.6 * np.cos(2 * np.pi * 2 * f * dense) + 0.25 * np.cos(
        2 * np.pi * f * dense + 0.4)
    assert p["rises_a_period"] == 2
    assert p["mean"] == pytest.approx(0.5 * (exact.max() + exact.min()), abs=1e-4)
    assert p["amplitude"] == pytest.approx(0.5 * (exact.max() - exact.min()), rel=1e-4)
    assert p["frequency"] == pytest.approx(2 * f, rel=1e-3)
    assert abs(p["amplitude_change"]) < 1e-3
    even = periodic(t, -2.9 + 2.6 * np.cos(2 * np.pi * 2 * f * t))
    assert even["rises_a_period"] == 1 and even["amplitude"] == pytest.approx(2.6, rel=1e-4)
    growing = periodic(t, (1.0 + 0.05 * t) * np.sin(2 * np.pi * f * t))
    assert growing["rises_a_period"] == 1 and growing["amplitude_change"] > 0
    assert p["settled"] and growing["settled"]  # 0.7 % a period
    assert not periodic(t, (1.0 + 0.5 * t) * np.sin(2 * np.pi * f * t))["settled"]  # 2.3 %


# -- the scheme ------------------------------------------------------------------------------

def test_bdf2_and_crank_nicolson_converge_at_second_order_in_time(shared_tmp):
    """uy(A) of the flag at t = 0.1 s, its weight switched on smoothly over that time:
    Richardson's order from three steps is 2 for BDF2 and Crank-Nicolson, 1 for backward
    Euler and the theta scheme at 0.6; Crank-Nicolson's error is the smaller (its error
    constant 1/12 against BDF2's 2/9: 0.23 times BDF2's change, measured). (Switched on at
    once, the weight excites the discrete flag's fastest modes, which the steps here do not
    resolve, and the order comes out irregular, 0.9-1.8: measured.)"""
    smooth = {"time.end": 0.1, "time.gravity": "smooth-ramp 0.1"}

    def order(scheme, theta=0.5):
        u = [tip_at(flag(**smooth, **{"time.step": dt, "time.scheme": scheme,
                                      "time.theta": theta}),
                    shared_tmp / f"{scheme}{theta}{dt}") for dt in (0.01, 0.005, 0.0025)]
        return np.log2((u[0] - u[1]) / (u[1] - u[2])), abs(u[1] - u[2])

    bdf2, bdf2_change = order("bdf2")
    euler, euler_change = order("backward-euler")
    cn, cn_change = order("crank-nicolson")
    shifted, _ = order("crank-nicolson", 0.6)
    assert 1.9 < bdf2 < 2.2
    assert 1.9 < cn < 2.2
    assert 0.7 < euler < 1.3
    assert 0.7 < shifted < 1.3
    assert bdf2_change < 0.25 * euler_change  # measured 0.12 at these steps
    assert cn_change < 0.5 * bdf2_change


def test_error_estimate_of_a_transient_run_in_time_and_mesh(shared_tmp):
    """solver.error_estimate = 'on': the time step's part (the run again at twice the step)
    estimates the step's true error of uy(A) (against a run at an eighth of the step,
    extrapolated) to within 25 % (measured 1.06 times it); the mesh's part is the coarser
    mesh's run; the estimate is their sum. 'auto' makes none, saying how to have it, and
    with adaptive steps only the mesh's part is made."""
    smooth = {"time.end": 0.1, "time.gravity": "smooth-ramp 0.1"}
    est_run = run(flag(**smooth, **{"time.step": 0.005, "solver.error_estimate": "on"}),
                  shared_tmp / "on", write_fields=False)
    fine = [tip_at(flag(**smooth, **{"time.step": dt}), shared_tmp / f"ref{dt}")
            for dt in (0.00125, 0.000625)]
    reference = fine[1] + (fine[1] - fine[0]) / 3
    uy = est_run["displacement_A_y"]
    est = est_run["error_estimate"]
    assert est["status"] == "done" and est["time"]["step_s"] == 0.01
    true = abs(uy - reference) / abs(uy)
    assert 0.8 < est["time"]["relative"]["displacement_A_y"] / true < 1.25
    assert est["space"]["coarse_mesh"]["mesh.membrane_cells"] == 2
    assert est["space"]["dofs"] < est_run["dofs"] and est["space"]["steps"] == 20
    assert est["relative"]["displacement_A_y"] == pytest.approx(
        est["time"]["relative"]["displacement_A_y"] + est["space"]["relative"][
            "displacement_A_y"], rel=1e-12)
    assert (shared_tmp / "on" / "error_estimate" / "step" / "timeseries.csv").exists()
    auto = run(flag(**smooth, **{"time.step": 0.01}), shared_tmp / "auto", write_fields=False)
    assert auto["error_estimate"]["status"] == "off"
    assert "set it to 'on'" in auto["error_estimate"]["why"]
    adaptive = run(flag(**smooth, **{"time.step": 0.01, "time.adaptive": True,
                                     "solver.error_estimate": "on"}),
                   shared_tmp / "adaptive", write_fields=False)["error_estimate"]
    assert adaptive["status"] == "partial" and adaptive["time"]["status"] == "off"
    assert "time.adaptive" in adaptive["time"]["why"] and adaptive["space"]["status"] == "done"


def test_periodic_quantities_are_estimated_and_a_mean_on_its_amplitude():
    """A periodic state's mean, amplitude and frequency are estimated; a mean near zero (a
    lift's) relative to its amplitude, not to itself; a step's response times too."""
    from fsi.accuracy.transient import compare, quantities

    def summary(mean, amplitude, frequency, uy):
        return {"displacement_A_y": uy, "steps": 10, "periodic": {"lift": {
            "mean": mean, "amplitude": amplitude, "frequency": frequency}}}

    fine, coarse = (quantities(summary(0.01, 100.0, 5.0, -1e-3)),
                    quantities(summary(0.04, 97.0, 5.3, -1.1e-3)))
    assert set(fine) == {"displacement_A_y", "lift_mean", "lift_amplitude", "lift_frequency"}
    got = compare(fine, coarse, 2.0, {"max_deflection": 1.0})["relative"]
    assert got["lift_mean"] == pytest.approx(0.03 / 3 / 100.0)
    assert got["lift_amplitude"] == pytest.approx(3.0 / 3 / 100.0)
    assert got["lift_frequency"] == pytest.approx(0.3 / 3 / 5.0)
    assert got["displacement_A_y"] == pytest.approx(1e-4 / 3 / 1e-3)
    stepped = {"response": {"step_at_s": 0.0, "displaced_volume": {"t63_s": 0.01,
                                                                   "t90_s": 0.02}}}
    assert quantities(stepped) == {"displaced_volume_t63": 0.01, "displaced_volume_t90": 0.02}


def test_a_transient_estimate_names_the_counts_it_kept():
    """The mesh part of a transient estimate made with a count of 1 kept says so in the run's
    line, as a steady run's does."""
    from fsi.accuracy.transient import describe

    est = {"status": "done", "relative": {"displacement_A_y": 1e-3}, "time_s": 2.0,
           "cost_fraction": 1.5, "time": {"status": "done"},
           "space": {"status": "done", "unhalved": ["mesh.membrane_cells"]}}
    line = describe(est)
    assert "space done (mesh.membrane_cells = 1 not halved" in line and "time done;" in line
    est["space"]["unhalved"] = []
    assert "not halved" not in describe(est)


def test_bdf2_keeps_an_undamped_oscillation(shared_tmp, caplog):
    """The free oscillation of the flag (no damping in the model): at 90 steps a period BDF2
    keeps its amplitude from one period to the next within 1 % (the period-to-period change
    also holds the beat of the faster modes the sudden weight excites: +0.25 % measured),
    where backward Euler's numerical damping takes off more than 5 % a period — a state that
    has not settled, which the run says in a warning and summary.json in `settled`."""
    import logging

    changes, settled, warned = {}, {}, {}
    for scheme in ("bdf2", "backward-euler"):
        s = flag(**{"time.end": 2.8, "time.step": 0.01, "time.scheme": scheme})
        out = shared_tmp / scheme
        caplog.clear()
        with caplog.at_level(logging.WARNING):
            run(s, out, write_fields=False)
        p = json.loads((out / "summary.json").read_text())["periodic"]["displacement_A_y"]
        changes[scheme], settled[scheme] = p["amplitude_change"], p["settled"]
        warned[scheme] = [r.getMessage() for r in caplog.records
                          if r.getMessage().startswith("displacement_A_y has not settled")]
    assert abs(changes["bdf2"]) < 0.01
    assert changes["backward-euler"] < -0.05
    assert settled == {"bdf2": True, "backward-euler": False}
    assert warned["bdf2"] == [] and len(warned["backward-euler"]) == 1


def test_crank_nicolson_keeps_the_amplitude_where_bdf2_damps_it(shared_tmp):
    """The flag's free oscillation at 45 steps a period: BDF2's numerical damping has taken
    2.0 % off the amplitude it has at 90 (measured), Crank-Nicolson's amplitude is within
    0.8 % of its own at 90 (it damps nothing; what differs is the faster modes the sudden
    weight excites, which it keeps ringing)."""
    change = {}
    for scheme in ("bdf2", "crank-nicolson"):
        amplitude = []
        for dt in (0.01, 0.02):
            s = flag(**{"time.end": 2.8, "time.step": dt, "time.scheme": scheme})
            amplitude.append(run(s, shared_tmp / f"{scheme}{dt}", write_fields=False)[
                "periodic"]["displacement_A_y"]["amplitude"])
        change[scheme] = amplitude[1] / amplitude[0] - 1
    assert change["bdf2"] < -0.015
    assert abs(change["crank-nicolson"]) < 0.5 * abs(change["bdf2"])


def test_adaptive_steps_meet_the_tolerance(shared_tmp):
    """Steps chosen from the local error estimate: the answer as close as a fine fixed step's,
    in fewer steps. (The first two steps, before the estimate has three levels, are taken at
    time.step: a load switched on at once needs a small one.)"""
    smooth = {"time.end": 0.3, "time.gravity": "smooth-ramp 0.2"}
    s = flag(**smooth, **{"time.step": 0.01, "time.adaptive": True, "time.tolerance": 1e-4})
    summary = run(s, shared_tmp / "adaptive", write_fields=False)
    fine = run(flag(**smooth, **{"time.step": 0.00125}), shared_tmp / "fine", write_fields=False)
    assert summary["status"] == "done"
    assert summary["displacement_A_y"] == pytest.approx(fine["displacement_A_y"], rel=1e-3)
    assert summary["steps"] < fine["steps"]


# -- outputs and restart ---------------------------------------------------------------------

def test_timeseries_and_summary(shared_tmp):
    s = flag(**{"time.end": 0.05, "time.step": 0.01, "time.output_every": 2})
    out = shared_tmp / "series"
    summary = run(s, out)
    lines = (out / "timeseries.csv").read_text().splitlines()
    assert lines[0].split(",")[:5] == ["time", "step", "newton_iterations",
                                       "displacement_A_x", "displacement_A_y"]
    assert "pressure_drop" not in lines[0]  # no fluid in this scene
    assert len(lines) == 1 + 6  # t = 0 and five steps
    assert float(lines[-1].split(",")[0]) == pytest.approx(0.05)
    assert summary["steps"] == 5 and summary["status"] == "done"
    assert (out / "fields.bp").is_dir()
    assert (out / "timeseries.png").exists()


def killed_run(scene, out, monkeypatch, rows: int) -> None:
    """The scene run into `out` and killed as it writes its (rows + 1)-th timeseries row
    (t = 0 counts as one)."""
    real, calls = fsi.transient.row_of, {"n": 0}

    def dies(*args):
        calls["n"] += 1
        if calls["n"] > rows:
            raise KeyboardInterrupt
        return real(*args)

    monkeypatch.setattr(fsi.transient, "row_of", dies)
    with pytest.raises(KeyboardInterrupt):
        run(scene, out, write_fields=False)
    monkeypatch.setattr(fsi.transient, "row_of", real)


def test_resume_reproduces_an_uninterrupted_run(shared_tmp, monkeypatch):
    s = flag(**{"time.end": 0.1, "time.step": 0.01, "time.checkpoint_every": 3})
    whole = run(s, shared_tmp / "whole", write_fields=False)
    out = shared_tmp / "killed"
    killed_run(s, out, monkeypatch, 8)  # t = 0 and seven steps: the last checkpoint at step 6
    with pytest.raises(SceneError, match="'time.end' = 0.05: not after the checkpoint"):
        run(s.with_value("time.end", 0.05), out, write_fields=False, resume=True)
    at_checkpoint = json.loads((out / "checkpoint" / "clock.json").read_text())["totals"]
    resumed = run(s, out, write_fields=False, resume=True)
    assert resumed["steps"] == whole["steps"] == 10
    for key in ("displacement_A_x", "displacement_A_y"):
        assert resumed[key] == pytest.approx(whole[key], rel=1e-10, abs=1e-16)
    # The summary's cost is the whole run's: its Newton iterations are the uninterrupted
    # run's, its Jacobians at least theirs (a resumed Newton starts with a fresh one), its
    # solve time more than what the checkpoint had counted.
    assert resumed["newton_iterations"] == whole["newton_iterations"]
    assert resumed["jacobians"] >= whole["jacobians"] > at_checkpoint["jacobians"] > 0
    assert resumed["solve_time_s"] > at_checkpoint["solve"] > 0
    a = (shared_tmp / "whole" / "timeseries.csv").read_text().splitlines()
    b = (out / "timeseries.csv").read_text().splitlines()
    assert len(a) == len(b)
    with pytest.raises(SceneError, match="complete"):
        run(s, out, write_fields=False, resume=True)


@pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="two runs on several ranks differ by the "
                    "parallel solve's round-off, which adaptive steps carry into their sizes")
def test_resume_of_adaptive_steps_takes_the_step_chosen_next(shared_tmp, monkeypatch):
    """Adaptive steps, killed and resumed: the resumed run starts with the step the error
    estimate chose after the checkpoint's (kept in it), so it repeats the uninterrupted one."""
    s = flag(**{"time.end": 0.2, "time.step": 0.01, "time.adaptive": True,
                "time.tolerance": 1e-4, "time.gravity": "smooth-ramp 0.2",
                "time.checkpoint_every": 3})
    whole = run(s, shared_tmp / "whole", write_fields=False)
    out = shared_tmp / "killed"
    killed_run(s, out, monkeypatch, 5)  # t = 0 and four steps: the last checkpoint at step 3
    resumed = run(s, out, write_fields=False, resume=True)
    assert resumed["steps"] == whole["steps"]
    a = [r.split(",")[:2] for r in (shared_tmp / "whole" / "timeseries.csv").read_text()
         .splitlines()]
    assert a == [r.split(",")[:2] for r in (out / "timeseries.csv").read_text().splitlines()]
    for key in ("displacement_A_x", "displacement_A_y"):
        assert resumed[key] == pytest.approx(whole[key], rel=1e-10, abs=1e-16)


def test_resume_extends_a_finished_run_and_refuses_other_changes(shared_tmp):
    """A finished run resumed with a later time.end goes on as one run to that end would;
    any key but time.end and time.output_every is refused, naming it (the checkpoints'
    cadence too: a Jacobian is kept across steps up to each), and so is an end it has
    already reached."""
    s = flag(**{"time.end": 0.04, "time.step": 0.01, "time.checkpoint_every": 2})
    whole = run(s.with_value("time.end", 0.08), shared_tmp / "whole", write_fields=False)
    out = shared_tmp / "short"
    run(s, out, write_fields=False)
    longer = s.with_value("time.end", 0.08).with_value("time.output_every", 3)
    with pytest.raises(SceneError, match="'time.step' = 0.005 differs from the run there"):
        run(longer.with_value("time.step", 0.005), out, write_fields=False, resume=True)
    with pytest.raises(SceneError, match="'time.checkpoint_every' = 3 differs"):
        run(longer.with_value("time.checkpoint_every", 3), out, write_fields=False,
            resume=True)
    with pytest.raises(SceneError, match="complete"):  # an end it has passed
        run(s.with_value("time.end", 0.03), out, write_fields=False, resume=True)
    extended = run(longer, out, write_fields=False, resume=True)
    assert extended["steps"] == whole["steps"] == 8 and extended["time_reached_s"] == 0.08
    for key in ("displacement_A_x", "displacement_A_y"):
        assert extended[key] == pytest.approx(whole[key], rel=1e-10, abs=1e-16)
    assert len((out / "timeseries.csv").read_text().splitlines()) == 10  # header, t = 0, 8


@pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="launches its own 2-rank run")
def test_resume_on_another_number_of_ranks(shared_tmp, monkeypatch):
    """The checkpoint is keyed by node, not by partition: killed on one rank, resumed on two."""
    s = flag(**{"time.end": 0.06, "time.step": 0.01, "time.checkpoint_every": 2})
    whole = run(s, shared_tmp / "whole", write_fields=False)
    out = shared_tmp / "killed"
    killed_run(s, out, monkeypatch, 4)
    scene_file = out / "scene.toml"
    subprocess.run(["mpirun", "-n", "2", "fsi", "run", str(scene_file), "--resume", str(out),
                    "--quiet", "--no-fields"], check=True, env=env_for_subprocess())
    resumed = json.loads((out / "summary.json").read_text())
    assert resumed["steps"] == 6 and resumed["mpi_ranks"] == 2
    for key in ("displacement_A_x", "displacement_A_y"):
        assert resumed[key] == pytest.approx(whole[key], rel=1e-9)


@pytest.fixture
def assemblies(monkeypatch):
    """{"n": the Jacobian assemblies made so far} (the test may reset it)."""
    import fsi.solve.snes

    real, count = fsi.solve.snes.fem_petsc.assemble_matrix, {"n": 0}

    def counted(*args, **kw):
        count["n"] += 1
        return real(*args, **kw)

    monkeypatch.setattr(fsi.solve.snes.fem_petsc, "assemble_matrix", counted)
    return count


def test_jacobian_reuse_saves_assemblies_not_accuracy(shared_tmp, assemblies):
    """time.jacobian_reuse = 3 assembles fewer Jacobians than a fresh one every iteration (1),
    and lands on the same answer to the Newton tolerance."""
    count = assemblies
    out = {}
    for reuse in (1, 3):
        count["n"] = 0
        s = flag(**{"time.end": 0.1, "time.step": 0.01, "time.jacobian_reuse": reuse})
        out[reuse] = (run(s, shared_tmp / f"reuse_{reuse}", write_fields=False), count["n"])
    (fresh, n_fresh), (reused, n_reused) = out[1], out[3]
    assert n_reused < n_fresh and reused["newton_iterations"] >= fresh["newton_iterations"]
    assert (fresh["jacobians"], reused["jacobians"]) == (n_fresh, n_reused)  # as summarised
    for key in ("displacement_A_x", "displacement_A_y"):
        assert reused[key] == pytest.approx(fresh[key], rel=1e-6)
    # The user's own PETSc lag replaces it: PETSc's lag of 1 assembles as often as reuse 1.
    count["n"] = 0
    s = flag(**{"time.end": 0.1, "time.step": 0.01, "time.jacobian_reuse": 3,
                "solver.petsc": {"snes_lag_jacobian": 1}})
    theirs = run(s, shared_tmp / "theirs", write_fields=False)
    assert count["n"] == n_fresh and theirs["newton_iterations"] == fresh["newton_iterations"]


def test_a_stale_kept_jacobian_is_replaced(shared_tmp, assemblies, monkeypatch):
    """A kept Jacobian whose step reduced the residual by less than snes.STALE is assembled
    afresh at the next iteration: with every kept step counted stale (STALE = 0) a run
    assembles more often than with none (STALE = inf), to the same answer."""
    count = assemblies
    out = {}
    for stale in (0.0, float("inf")):
        monkeypatch.setattr(fsi.solve.snes, "STALE", stale)
        count["n"] = 0
        s = flag(**{"time.end": 0.1, "time.step": 0.01, "time.jacobian_reuse": 5})
        out[stale] = (run(s, shared_tmp / f"stale_{stale}", write_fields=False), count["n"])
    (eager, n_eager), (never, n_never) = out[0.0], out[float("inf")]
    assert n_eager > n_never
    for key in ("displacement_A_x", "displacement_A_y"):
        assert eager[key] == pytest.approx(never[key], rel=1e-6)


def test_a_failed_step_says_why_and_keeps_the_series(shared_tmp):
    s = flag(**{"time.end": 0.05, "time.step": 0.01, "solver.max_iterations": 1,
                "solver.max_retries": 1})
    out = shared_tmp / "fails"
    with pytest.raises(RunFailed, match="maximum Newton iterations"):
        run(s, out, write_fields=False)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed" and "t = " in summary["reason"]
    assert (out / "timeseries.csv").exists()


# -- the coupled system in time --------------------------------------------------------------

def unit_at(disc, point, k: int):
    """e_k at the velocity node nearest `point` (its copies on every rank), zero elsewhere."""
    V, _ = disc.state.function_space.sub(disc.parts["velocity"]).collapse()
    d = np.linalg.norm(V.tabulate_dof_coordinates()[:, :2] - np.asarray(point), axis=1)
    nearest = disc.mesh.mesh.comm.allreduce(d.min(initial=np.inf), op=MPI.MIN)
    w = fem.Function(V)
    w.x.array.reshape(-1, V.dofmap.index_map_bs)[d <= nearest * (1 + 1e-9), k] = 1.0
    return w


@pytest.mark.parametrize("scheme", ["bdf2", "backward-euler"])
def test_forces_read_the_equations_the_step_solved(shared_tmp, monkeypatch, scheme):
    """Forces are the momentum residual tested with a function on the body, read after the
    step: with the rate the step solved with (its levels have moved on by then), the same
    residual tested at a node in the open flow is zero to round-off, next to an acceleration
    term of its size (FSI3, the inflow ramped over 0.05 s: measured 1e-15 against 1e-4; the
    step's constants on the moved-on levels gave -1.45 times the acceleration term)."""
    real, seen = fsi.transient.row_of, []

    def checked(disc, t, dt, iterations):
        if t > 0:
            form = fem.form(disc.momentum(unit_at(disc, (1.5, 0.2), 0)))

            def value():
                return disc.mesh.mesh.comm.allreduce(fem.assemble_scalar(form), op=MPI.SUM)

            kept = [float(c.value) for c in disc.time.newest]
            full = value()
            for c in disc.time.newest:  # without the rate: the acceleration term's size
                c.value = 0.0
            seen.append((full, full - value()))
            for c, a in zip(disc.time.newest, kept):
                c.value = a
        return real(disc, t, dt, iterations)

    monkeypatch.setattr(fsi.transient, "row_of", checked)
    scene = load_scene(FSI3, ["mesh.membrane_cells=2", "mesh.fluid_cells=5", "time.end=0.015",
                              "time.step=0.005", 'time.inlet_velocity="smooth-ramp 0.05"',
                              "time.checkpoint_every=0", f'time.scheme="{scheme}"'])
    run(scene, shared_tmp / scheme, write_fields=False)
    assert len(seen) == 3
    for residual, acceleration in seen:
        assert abs(acceleration) > 1e-5
        assert abs(residual) < 1e-8 * abs(acceleration)


@pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="launches its own 2-rank run")
@pytest.mark.parametrize("scheme", ["bdf2", "crank-nicolson"])
def test_fsi3_steps_agree_on_one_and_two_ranks(shared_tmp, scheme):
    """A few steps of FSI3 (coarse) with the inflow ramped over 0.05 s: the flag moves, and
    1 and 2 ranks agree."""
    results = {}
    for n in (1, 2):
        out = shared_tmp / f"n{n}"
        cmd = ["mpirun", "-n", str(n), "fsi", "run", str(FSI3), "--set",
               "mesh.membrane_cells=2", "--set", "mesh.fluid_cells=5", "--set",
               "time.end=0.02", "--set", "time.step=0.005", "--set",
               'time.inlet_velocity="smooth-ramp 0.05"', "--set", "time.checkpoint_every=0",
               "--set", f'time.scheme="{scheme}"',
               "--out", str(out), "--quiet", "--no-fields"]
        subprocess.run(cmd, check=True, env=env_for_subprocess())
        results[n] = json.loads((out / "summary.json").read_text())
    assert results[1]["steps"] == 4 and results[1]["status"] == "done"
    assert abs(results[1]["displacement_A_y"]) > 0 and results[1]["drag"] > 0
    for key in ("drag", "lift", "displacement_A_x", "displacement_A_y", "flow_rate"):
        assert results[2][key] == pytest.approx(results[1][key], rel=1e-8), key


def test_crank_nicolson_pressure_is_the_new_times(shared_tmp):
    """The valve switched on (coarse), its pressure drop 1 ms later: Crank-Nicolson's at a 1 ms
    step is within 3 % of BDF2's at 0.1 ms (measured 2.1 %); with the pressures kept at the
    new time in the old half too, the new pressure was the step's middle's (35 % low)."""
    valve = ROOT / "demos" / "valve_step.toml"
    coarse = ["mesh.membrane_cells=1", "mesh.fluid_cells=1", "time.end=0.001"]
    drop = {}
    for scheme, dt in (("crank-nicolson", 1e-3), ("bdf2", 1e-4)):
        scene = load_scene(valve, coarse + [f"time.step={dt}", f'time.scheme="{scheme}"'])
        drop[scheme] = run(scene, shared_tmp / scheme, write_fields=False)["pressure_drop"]
    assert drop["crank-nicolson"] == pytest.approx(drop["bdf2"], rel=0.03)


def test_valve_step_reports_its_response_and_whether_it_settled(shared_tmp, caplog):
    """The valve switched on (coarse, 4 ms of its ~10-ms response): summary.json's response
    times are the time series' own, measured from the step; not settled, and the run says so;
    the outflow (a pulse back to the held inflow) and the pressure drop (a leap at the step)
    have none, nor has the deflection into the channel (0 while the flow bulges the wall out
    at the step: the displaced volume times the wall)."""
    import logging

    valve = ROOT / "demos" / "valve_step.toml"
    scene = load_scene(valve, ["mesh.membrane_cells=1", "mesh.fluid_cells=1",
                               "time.end=0.004", "time.step=2e-4"])
    with caplog.at_level(logging.INFO, logger="fsi"):
        summary = run(scene, shared_tmp / "valve", write_fields=False)
    block = summary["response"]
    assert block["step_at_s"] == 0.0
    assert "displaced_volume" in block
    assert not {"flow_rate", "pressure_drop", "max_deflection"} & set(block)
    d = np.genfromtxt(shared_tmp / "valve" / "timeseries.csv", delimiter=",", names=True)
    assert d["displaced_volume"][0] < 0.0 and d["max_deflection"][0] == 0.0
    again = response(d["time"], d["displaced_volume"], 0.0)
    assert block["displaced_volume"] == pytest.approx(again, rel=1e-9)
    assert 0.0 < again["t63_s"] < again["t90_s"] < 0.004 and not again["settled"]
    said = [r.getMessage() for r in caplog.records if "has not settled" in r.getMessage()]
    assert any(m.startswith("displaced_volume has not settled by time.end") for m in said)


@pytest.mark.parametrize("scheme", ["bdf2", "crank-nicolson"])
def test_valve_step_conserves_the_displaced_volume(shared_tmp, scheme):
    """The valve switched on (coarse): the liquid that leaves beyond the held inflow is the
    volume the membrane pushed out of the fluid's domain, to second order in the step (the
    moving mesh keeps the fluid's volume). The outflow is integrated as the scheme does:
    BDF2's first step is backward Euler's rectangle (the load switched on makes the flow jump
    there), the trapezoid after it (measured: 7.9e-4 and 1.8e-4); Crank-Nicolson's wall moves
    by the trapezoid of its velocities from the first step (measured: 3.3e-6 and 7.3e-7)."""
    valve = ROOT / "demos" / "valve_step.toml"
    coarse = ["mesh.membrane_cells=1", "mesh.fluid_cells=1", "time.end=0.02",
              f'time.scheme="{scheme}"']
    mismatch = {}
    for dt in (1e-3, 5e-4):
        scene = load_scene(valve, coarse + [f"time.step={dt}"])
        out = shared_tmp / f"valve{dt}"
        run(scene, out, write_fields=False)
        d = np.genfromtxt(out / "timeseries.csv", delimiter=",", names=True)
        t, q = d["time"], d["flow_rate"] - scene.fluid.inlet_velocity * scene.geometry.H
        outflow = (np.trapezoid(q, t) if scheme == "crank-nicolson" else
                   q[1] * (t[1] - t[0]) + np.trapezoid(q[1:], t[1:]))
        moved = d["displaced_volume"][-1] - d["displaced_volume"][0]
        assert moved > 0
        mismatch[dt] = abs(outflow / moved - 1)
    if scheme == "crank-nicolson":
        assert max(mismatch.values()) < 1e-5
    else:
        assert mismatch[5e-4] < 1e-3
        assert mismatch[5e-4] < 0.35 * mismatch[1e-3]  # order > 1.5
