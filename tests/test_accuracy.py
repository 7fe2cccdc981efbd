"""Error estimates, refinement to a target error, exact sensitivities and fitting parameters to
data (fsi.accuracy): against exact solutions, finer meshes and finite differences."""

import json
import math

import numpy as np
import pytest

from conftest import ROOT, coarse, valve, write_data
from fsi import scene as scenes
from fsi.accuracy import data as measured
from fsi.accuracy.fit import fit
from fsi.accuracy.sensitivity import model_derivatives, model_values, tangent
from fsi.run import load_scene, run
from fsi.scene import SceneError
from fsi.solve import ParameterSystem, build, solve_scene


def demo(name: str, **overrides) -> scenes.Scene:
    return scenes.apply_overrides(scenes.load(ROOT / "demos" / name), overrides)


def solved(scene):
    solver = build(scene)
    solve_scene(solver)
    return solver


@pytest.mark.parametrize("name", ["rigid_channel.toml", "couette_layer.toml"])
def test_estimate_is_zero_where_both_meshes_are_exact(name, shared_tmp):
    """Plane Poiseuille flow and the Couette cell's simple shear lie in the P2 spaces: the two
    meshes agree, and the estimate says so."""
    summary = run(demo(name, **{"solver.error_estimate": "on"}), shared_tmp, write_fields=False)
    est = summary["error_estimate"]
    assert est["status"] == "done" and est["relative"]
    assert max(est["relative"].values()) <= 1e-8, est["relative"]


def test_paper_scene_estimate_brackets_the_error(shared_tmp):
    """The default mesh's estimate against its error measured on finer meshes of the family
    (every cell halved twice more, extrapolated at the order they show): within a factor 2."""
    scene = demo("microchannel_2d.toml", **{"solver.error_estimate": "on"})
    est = run(scene, shared_tmp, write_fields=False)["error_estimate"]
    fine = [solved(scenes.apply_overrides(scene, {"mesh.membrane_cells": m,
                                                  "mesh.fluid_cells": m}))
            for m in (2, 4, 8)]
    for q in ("max_deflection", "pressure_drop"):
        a, b, c = (observables_of(s)[q] for s in fine)
        p = math.log2(abs(a - b) / abs(b - c))
        reference = c + (c - b) / (2**p - 1)
        true = abs(a - reference) / abs(reference)
        assert 0.5 <= est["relative"][q] / true <= 2.0, (q, est["relative"][q], true, p)
    # A wall pushed in: its bulge out of the channel is no answer and has no estimate.
    assert "max_outward_deflection" not in est["relative"]


def observables_of(solver):
    from fsi.report.observables import observables

    return observables(solver.disc)


def test_sweep_values_each_get_an_estimate(shared_tmp):
    """Every value of a continuation sweep has its estimate, in the summary and sweep.csv; the
    last one is the summary's own."""
    from fsi.report.plots import read_rows

    scene = coarse(**{"solver.error_estimate": "on", "sweep.parameter":
                      "load.external_pressure", "sweep.values": [4e3, 8e3]})
    summary = run(scene, shared_tmp, write_fields=False)
    rows = read_rows(shared_tmp / "sweep.csv")
    assert [r["value"] for r in rows] == [4e3, 8e3]
    assert all(r["error_max_deflection"] > 0 for r in rows)
    assert rows[-1]["error_max_deflection"] == pytest.approx(
        summary["error_estimate"]["relative"]["max_deflection"], rel=1e-9)
    # The first value's estimate is that of a single solve at it.
    single = run(coarse(**{"solver.error_estimate": "on", "load.external_pressure": 4e3}),
                 shared_tmp / "single", write_fields=False)["error_estimate"]
    assert rows[0]["error_max_deflection"] == pytest.approx(
        single["relative"]["max_deflection"], rel=1e-4)


def test_a_scene_builds_the_same_forms_however_many_constants_exist_before_it(comm):
    """The coarse mesh of an error estimate (or any second build in a process) reuses the
    compiled forms of the first: its residual's signature is the first build's even where
    the Constants it creates straddle a power of ten in UFL's count (which, ordered by repr,
    put Constant 15 before Constant 2 and recompiled the paper scene's contact term)."""
    import itertools

    import ufl

    from fsi.accuracy.estimate import coarser
    from fsi.devices import device_for

    fine = coarse(**{"mesh.membrane_cells": 4, "mesh.fluid_cells": 4})

    def signature(scene):
        solver = build(scene, comm)
        solver.problem.destroy()
        return solver.disc.residual.signature()

    first = signature(fine)
    for offset in (1, 2, 3, 5, 8, 13):
        # (Every rank's counter moves alike: builds are collective.)
        start = 10 ** (len(str(next(ufl.Constant._counter))) + 1) - offset
        ufl.Constant._counter = itertools.count(start)
        for scene in (fine, coarser(fine, device_for(fine))[0]):
            assert signature(scene) == first, offset


def test_auto_estimate_follows_its_cost_rule():
    """auto: off where the coarse solve's predicted cost exceeds both 30 % of the run and 1 s
    (a long 2D valve sweep, whose fixed layer counts leave its coarse mesh 0.4 of its cells),
    on where it does not (a short 2D run, whatever its share; a long 3D run); decided from
    the times given, so the test does not depend on this machine's speed."""
    from fsi.accuracy.estimate import (AUTO_LIMIT, AUTO_SECONDS, coarser, decide,
                                       predicted_fraction)
    from fsi.devices import device_for

    scene = coarse()
    device = device_for(scene)
    assert predicted_fraction(device, scene, coarser(scene, device)[0], 0.2, 2) > AUTO_LIMIT
    assert decide("auto", device, scene, run_time=0.2, dim=2)[0] is not None
    assert decide("off", device, scene, run_time=0.2, dim=2)[0] is None
    long = valve()
    device = device_for(long)
    share = predicted_fraction(device, long, coarser(long, device)[0], 100.0, 2)
    assert share > AUTO_LIMIT and share * 100.0 > AUTO_SECONDS
    skipped, why = decide("auto", device, long, run_time=100.0, dim=2)
    assert skipped is None and f"{AUTO_LIMIT:.0%}" in why and "'on'" in why
    assert decide("on", device, long, run_time=100.0, dim=2)[0] is not None
    plate = demo("membrane_3d.toml", **{"mesh.plane_cells": 8})
    device = device_for(plate)
    chosen, _ = decide("auto", device, plate, run_time=10.0, dim=3)
    assert chosen is not None and chosen.mesh.plane_cells == 4
    assert predicted_fraction(device, plate, chosen, 10.0, 3) <= AUTO_LIMIT


def test_3d_estimate_is_solved_first_and_starts_the_fine_solve(shared_tmp):
    """A single 3D solve with an estimate solves the coarse mesh first and the fine mesh from
    its solution: fewer Newton iterations and Jacobians than from rest, the same answer, and
    the estimate that the two meshes' own solves give; with the estimate off the coarse solve
    still starts the fine one, and nothing is estimated; 1 and 2 ranks."""
    from fsi.accuracy.estimate import coarser
    from fsi.devices import device_for

    scene = demo("membrane_3d.toml", **{"mesh.plane_cells": 8, "solver.error_estimate": "on"})
    summary = run(scene, shared_tmp, write_fields=False)
    est = summary["error_estimate"]
    assert est["status"] == "done" and "made first" in est["coarse_from"]
    alone = scenes.apply_overrides(scene, {"solver.error_estimate": "off"})
    its = []
    fine = build(alone)
    solve_scene(fine, lambda v, r, k: its.append(k))
    assert summary["newton_iterations"] < its[0]
    # ... and from a carried state Newton keeps its Jacobian while it converges fast.
    assert summary["jacobians"] < min(summary["newton_iterations"], fine.problem.jacobians)
    q = observables_of(fine)["max_deflection"]
    assert summary["max_deflection"] == pytest.approx(q, rel=1e-8)
    q_2h = observables_of(solved(coarser(alone, device_for(alone))[0]))["max_deflection"]
    assert est["relative"]["max_deflection"] == pytest.approx(
        abs(q - q_2h) / (2.0 ** est["order"] - 1) / q, rel=1e-6)
    off = run(alone, shared_tmp / "off", write_fields=False)
    assert off["error_estimate"]["status"] == "off" and "relative" not in off["error_estimate"]
    assert "solved first" in off["error_estimate"]["why"]
    assert off["newton_iterations"] == summary["newton_iterations"] < its[0]
    assert off["max_deflection"] == pytest.approx(summary["max_deflection"], rel=1e-12)


def test_3d_sweep_starts_from_the_coarse_solution(shared_tmp, caplog):
    """A 3D continuation sweep's first value starts from the coarse mesh's solution there (a
    fine load ramp from rest costs more: docs/error_estimate.md), and the sweep's values are
    those of the same sweep solved from rest."""
    import logging

    scene = demo("membrane_3d.toml", **{
        "mesh.plane_cells": 6, "mesh.membrane_cells": 1, "solver.error_estimate": "off",
        "sweep.parameter": "load.external_pressure", "sweep.values": [5e3, 1e4]})
    with caplog.at_level(logging.INFO, logger="fsi"):
        summary = run(scene, shared_tmp, write_fields=False)
    said = [r.getMessage() for r in caplog.records if "starts from the coarse" in r.getMessage()]
    assert len(said) == 1 and said[0].startswith("load.external_pressure = 5000")
    rest = []
    alone = build(scene)
    solve_scene(alone, lambda v, r, k: rest.append(observables_of(alone)["max_deflection"]),
                [5e3, 1e4])
    assert [r["max_deflection"] for r in summary["sweep"]] == pytest.approx(rest, rel=1e-8)


def test_3d_geometry_sweep_starts_each_value_from_its_coarse_solution(shared_tmp):
    """A 3D sweep with a new mesh per value solves each value as a single 3D solve: its coarse
    mesh first, the fine from that; the coarse solves are the estimate's (made first), whose
    errors are those of the two meshes' own solves, and the values those from rest."""
    from fsi.accuracy.estimate import coarser
    from fsi.devices import device_for

    scene = demo("membrane_3d.toml", **{
        "mesh.plane_cells": 6, "mesh.membrane_cells": 1, "solver.error_estimate": "on",
        "sweep.parameter": "geometry.W", "sweep.values": [1e-3, 2e-3]})
    summary = run(scene, shared_tmp, write_fields=False)
    est = summary["error_estimate"]
    assert est["status"] == "done" and "made first" in est["coarse_from"]
    order = est["order"]
    for row, W in zip(summary["sweep"], (1e-3, 2e-3)):
        alone = scenes.at_sweep_value(scene, W)
        q = observables_of(solved(alone))["max_deflection"]
        assert row["max_deflection"] == pytest.approx(q, rel=1e-8)
        q_2h = observables_of(solved(coarser(alone, device_for(alone))[0]))["max_deflection"]
        assert row["error_max_deflection"] == pytest.approx(
            abs(q - q_2h) / (2.0 ** order - 1) / q, rel=1e-6)


def test_odd_cell_counts_coarsen_to_half_rounded_down():
    """Three layers through t coarsen to one (cells three times as thick: an estimate that
    over-states that share, docs/error_estimate.md); a count of one is kept (and named), and
    where every count is one there is no coarser mesh."""
    from fsi.accuracy.estimate import coarser, unhalved
    from fsi.devices import device_for

    plate = demo("membrane_3d.toml", **{"mesh.membrane_cells": 3, "mesh.plane_cells": 5})
    coarse, why = coarser(plate, device_for(plate))
    assert why == "" and (coarse.mesh.membrane_cells, coarse.mesh.plane_cells) == (1, 2)
    assert unhalved(plate, device_for(plate)) == []
    single = scenes.apply_overrides(plate, {"mesh.membrane_cells": 1})
    coarse, why = coarser(single, device_for(single))
    assert why == "" and (coarse.mesh.membrane_cells, coarse.mesh.plane_cells) == (1, 2)
    assert unhalved(single, device_for(single)) == ["mesh.membrane_cells"]
    assert unhalved(scenes.apply_overrides(single, {"mesh.refinement": 1}),
                    device_for(single)) == []
    ones = scenes.apply_overrides(single, {"mesh.plane_cells": 1})
    coarse, why = coarser(ones, device_for(ones))
    assert coarse is None and "mesh.membrane_cells = 1" in why


@pytest.mark.parametrize("velocity, came", [
    (6e-6, "a coarse solve"),  # the reduced model's first guess, the estimate after the run
    (3e-5, "a coarse solve, made first"),  # a bulge of 0.5 H: no model guess, coarse first
])
def test_a_single_layer_leaves_its_share_out_and_says_so(velocity, came, shared_tmp, caplog):
    """The shallow channel's one layer through H and through t cannot be halved: the estimate
    halves the in-plane cells alone (the error that dominates there, docs/shallow_channel.md),
    is Richardson's from that coarse mesh, and names the layers it left out, in summary.json
    and in the run's line, whether its coarse solve came before or after the run's. Its
    deflection into the channel (round-off) is not estimated."""
    import logging

    from fsi.accuracy.estimate import coarser
    from fsi.devices import device_for

    scene = demo("shallow_channel_3d.toml", **{
        "sweep.parameter": "", "sweep.values": [], "mesh.plane_cells": 8,
        "mesh.length_cells": 4, "fluid.inlet_velocity": velocity,
        "solver.error_estimate": "on"})
    with caplog.at_level(logging.INFO, logger="fsi"):
        summary = run(scene, shared_tmp / f"v{velocity}", write_fields=False)
    est = summary["error_estimate"]
    assert est["status"] == "done" and est["coarse_from"].split(" (")[0] == came
    assert est["unhalved"] == ["mesh.membrane_cells", "mesh.fluid_cells"]
    # The roof only bulges: its deflection into the channel is round-off, not estimated.
    assert summary["max_deflection"] < 1e-6 * summary["max_outward_deflection"]
    assert "max_deflection" not in est["relative"] and "max_outward_deflection" in est["relative"]
    assert (est["coarse_mesh"]["mesh.plane_cells"], est["coarse_mesh"]["mesh.length_cells"],
            est["coarse_mesh"]["mesh.membrane_cells"]) == (4, 2, 1)
    q = summary["pressure_drop"]
    q_2h = observables_of(solved(coarser(scene, device_for(scene))[0]))["pressure_drop"]
    assert est["relative"]["pressure_drop"] == pytest.approx(
        abs(q - q_2h) / (2.0 ** est["order"] - 1) / q, rel=1e-6)
    said = [r.getMessage() for r in caplog.records if "estimated relative" in r.getMessage()]
    assert len(said) == 1 and "mesh.membrane_cells, mesh.fluid_cells = 1 not halved" in said[0]
    # Past a bulge of 0.3 H the reduced model in the summary is outside its validity: said.
    outside = [r.getMessage() for r in caplog.records if "outside its validity" in r.getMessage()]
    broken = summary["reduced_model"]["outside_validity"]
    assert [w.split(" = ")[0] for w in broken] == (["bulge/H"] if velocity > 1e-5 else [])
    assert len(outside) == (velocity > 1e-5)


def test_a_partial_estimate_never_meets_a_target(shared_tmp):
    """A first level whose estimate kept a count of 1 is refined whatever it says: its
    estimate lacks that direction, the next level's (against it) has every direction."""
    scene = coarse(**{"mesh.membrane_cells": 1, "solver.target_error": 0.5})
    summary = run(scene, shared_tmp, write_fields=False)
    target = summary["target_error"]
    assert target["met"] and [lv["refinement"] for lv in target["levels"]] == [0, 1]
    assert target["levels"][0]["max_relative_error"] <= 0.5
    assert summary["error_estimate"]["unhalved"] == []


def test_a_bulging_roof_gets_its_estimate(shared_tmp):
    """The channel-3d roof lifted by the flow: its bulge is the answer, and it is estimated
    (the demo, 3 plane cells and 3 layers coarsening to 1: 2.0e-2 against a true error of
    about 0.5 %, conservative, docs/channel_3d.md)."""
    from fsi.accuracy.estimate import coarser
    from fsi.devices import device_for

    scene = demo("channel_3d.toml", **{"mesh.plane_cells": 2, "mesh.fluid_cells": 2,
                                       "mesh.membrane_cells": 2, "solver.error_estimate": "on"})
    summary = run(scene, shared_tmp, write_fields=False)
    est = summary["error_estimate"]
    assert est["status"] == "done" and summary["max_outward_deflection"] > 0
    q = summary["max_outward_deflection"]
    q_2h = observables_of(solved(coarser(scene, device_for(scene))[0]))["max_outward_deflection"]
    assert est["relative"]["max_outward_deflection"] == pytest.approx(
        abs(q - q_2h) / (2.0 ** est["order"] - 1) / q, rel=1e-6)


def test_a_valve_sweep_s_rows_share_their_error_columns(shared_tmp):
    """The valve's roof bulges out under the inlet pressure before the control pressure closes
    it: whether the bulge is estimated is decided once a run (by the last, closed value), so
    every row of sweep.csv has the same columns (a row-by-row choice made the first row's
    bulge column missing from the last row, and writing sweep.csv failed); the deflection,
    zero on both meshes at no control pressure, has a zero error there (its column was
    missing from sweep.csv, which takes the first row's)."""
    from conftest import valve

    scene = valve(**{"sweep.values": [0.0, 26e3], "solver.error_estimate": "on"})
    summary = run(scene, shared_tmp, write_fields=False)
    assert summary["error_estimate"]["status"] == "done"
    first, last = summary["sweep"][0], summary["sweep"][-1]
    assert first["max_outward_deflection"] > first["max_deflection"]  # bulged out at first
    assert summary["closed"] is True
    assert {k for k in first if k.startswith("error_")} == {
        k for k in last if k.startswith("error_")}
    assert "error_max_outward_deflection" not in last
    header = (shared_tmp / "sweep.csv").read_text().splitlines()[0].split(",")
    assert "error_max_deflection" in header


def test_target_error_refines_until_met(shared_tmp):
    """A target between the default mesh's estimate and the next one's: one refinement, and
    the result is that mesh's own solve (from the coarser level's state; both solved to a
    tight Newton tolerance, so that they agree beyond the default tolerance's 1e-8)."""
    tight = {"solver.rtol": 1e-12, "solver.atol": 1e-13}
    scene = coarse(**{"solver.target_error": 1e-3, **tight})
    summary = run(scene, shared_tmp, write_fields=False)
    target = summary["target_error"]
    assert target["met"] and [lv["refinement"] for lv in target["levels"]] == [0, 1]
    assert target["levels"][0]["max_relative_error"] > 1e-3
    assert max(summary["error_estimate"]["relative"].values()) <= 1e-3
    direct = observables_of(solved(coarse(**{"mesh.refinement": 1, **tight})))
    assert summary["max_deflection"] == pytest.approx(direct["max_deflection"], rel=1e-10)
    assert summary["pressure_drop"] == pytest.approx(direct["pressure_drop"], rel=1e-10)


@pytest.mark.parametrize("overrides, words", [
    ({"solver.error_estimate": "maybe"}, "solver.error_estimate"),
    ({"solver.target_error": -1e-3}, "solver.target_error"),
])
def test_bad_accuracy_keys_are_refused(overrides, words):
    with pytest.raises(SceneError, match=words):
        coarse(**overrides)


def test_target_error_needs_an_estimate_and_a_refinable_mesh(shared_tmp):
    with pytest.raises(SceneError, match="solver.target_error.*'off'"):
        run(coarse(**{"solver.target_error": 1e-3, "solver.error_estimate": "off"}),
            shared_tmp)
    with pytest.raises(SceneError, match="solver.target_error.*mesh.refinement"):
        run(coarse(**{"solver.target_error": 1e-3, "sweep.parameter": "mesh.refinement",
                      "sweep.values": [0, 1]}), shared_tmp)


@pytest.mark.parametrize("key", ["wall.youngs_modulus", "load.external_pressure",
                                 "fluid.viscosity"])
def test_sensitivities_match_finite_differences(key):
    """The exact tangent's profile, max deflection and pressure drop against central
    differences (the viscosity also acts on the unmeshed channel's drop directly)."""
    solver = solved(coarse())
    disc = solver.disc
    x = np.linspace(-4e-4, 4e-4, 5)
    p0 = solver.scene.get(key)
    du = tangent(solver, key, p0)
    quantities = [("profile", x), ("max_deflection", None), ("pressure_drop", None)]
    exact = [model_derivatives(disc, q, du, xs, key, p0) for q, xs in quantities]
    system = ParameterSystem(solver.problem, disc.coefficients, key)
    solver.problem.set_tolerances(rtol=1e-14, atol=1e-13, max_it=10)
    values = []
    for h in (1e-4, -1e-4):
        system.set_parameter(p0 * (1 + h))
        assert system.solve().converged
        values.append([model_values(disc, q, xs) for q, xs in quantities])
    for k, (q, _) in enumerate(quantities):
        fd = (values[0][k] - values[1][k]) / (2e-4 * p0)
        if q == "profile" and key == "fluid.viscosity":
            continue  # the deflection hardly moves with the viscosity: differences are noise
        assert np.max(np.abs(fd - exact[k])) <= 1e-6 * np.max(np.abs(fd)), q


def synthetic_profile(path, scene, noise=0.0, seed=0, points=10):
    """A profile of the scene itself at 10 points, with relative noise of the max deflection."""
    from fsi.report.observables import membrane_profile

    solver = solved(scene)
    x = np.linspace(-0.45, 0.45, points) * scene.geometry.L
    X, d = membrane_profile(solver.disc)
    y = model_values(solver.disc, "profile", x)
    y = y + noise * d.max() * np.random.default_rng(seed).standard_normal(points)
    return write_data(path, "x_m,deflection_m", zip(x, y))


def test_fit_recovers_the_modulus(shared_tmp):
    """Noise-free data of the model itself at E = 1.95 MPa, fitted from 1.5 MPa."""
    scene = coarse(**{"fluid.inlet_velocity": 0.0})
    path = synthetic_profile(shared_tmp / "profile.csv", scene)
    data = measured.read(path, 1)
    result = fit(scenes.apply_overrides(scene, {"wall.youngs_modulus": 1.5e6}), data,
                 ["wall.youngs_modulus"])
    E = result["parameters"]["wall.youngs_modulus"]
    assert E["value"] == pytest.approx(1.95e6, rel=1e-6)
    assert E["interval95"][0] <= 1.95e6 <= E["interval95"][1]
    assert result["discretisation"]["status"] == "done"


def test_fit_interval_with_noise(shared_tmp):
    """1 % noise: the fitted modulus is off by about the noise, and its 95 % interval is of
    that size and holds the true value (seed 0)."""
    scene = coarse(**{"fluid.inlet_velocity": 0.0})
    path = synthetic_profile(shared_tmp / "profile.csv", scene, noise=0.01, seed=0)
    result = fit(scene, measured.read(path, 1), ["wall.youngs_modulus"])
    E = result["parameters"]["wall.youngs_modulus"]
    lo, hi = E["interval95"]
    assert lo <= 1.95e6 <= hi
    assert 1e-3 < (hi - lo) / 2 / E["value"] < 0.05


def test_curve_fit_recovers_the_modulus(shared_tmp):
    """Max deflection against the external pressure, three points of the model at 1.8 MPa."""
    scene = coarse(**{"fluid.inlet_velocity": 0.0, "wall.youngs_modulus": 1.8e6,
                      "sweep.parameter": "load.external_pressure",
                      "sweep.values": [2e3, 5e3, 8e3]})
    rows = run(scene, shared_tmp / "sweep", write_fields=False)["sweep"]
    path = write_data(shared_tmp / "curve.csv", "external_pressure_Pa,max_deflection_m",
                      [(r["value"], r["max_deflection"]) for r in rows])
    start = scenes.apply_overrides(scene, {"sweep.parameter": "", "sweep.values": [],
                                           "wall.youngs_modulus": 2.2e6})
    assert fitted_modulus(start, path) == pytest.approx(1.8e6, rel=1e-6)


def fitted_modulus(start, path) -> float:
    result = fit(start, measured.read(path, 1), ["wall.youngs_modulus"])
    return result["parameters"]["wall.youngs_modulus"]["value"]


def test_pressure_flow_fit_recovers_the_modulus(shared_tmp):
    """A Δp-Q curve (flow rate, pressure drop) of the model at 1.7 MPa, fitted from 1.95."""
    scene = coarse(**{"wall.youngs_modulus": 1.7e6, "sweep.parameter": "fluid.inlet_velocity",
                      "sweep.values": [2e-3, 6e-3, 10e-3]})
    rows = run(scene, shared_tmp / "sweep", write_fields=False)["sweep"]
    path = write_data(shared_tmp / "dpq.csv", "flow_rate_m^2/s,pressure_drop_Pa",
                      [(r["value"] * 200e-6, r["pressure_drop"]) for r in rows])
    assert fitted_modulus(coarse(), path) == pytest.approx(1.7e6, rel=1e-6)


@pytest.mark.parametrize("text, words", [
    ("x_m,deflection_m,extra\n0,1\n", "two columns"),
    ("x_um,deflection_m\n0,1e-6\n1,2e-6\n", "in um"),
    ("x_m,deflection_m\n0,nan\n1e-4,1e-6\n", "not finite"),
    ("x_m,deflection_m\n0,1e-6\n", "at least 2"),
    ("x_m,deflection_m\n0,1e-6\n2e-3,1e-6\n", "outside the membrane"),
    ("time,max_deflection\n0,1e-6\n1,2e-6\n", "continuable scene key"),
    ("external_pressure,drag\n0,1e-6\n1,2e-6\n", "second column"),
    ("flow_rate,max_deflection\n0,1e-6\n1,2e-6\n", "pressure drop"),
    ("flow_rate_m^2/s,pressure_drop_kPa\n0,1\n1,2\n", "in kPa"),
    ("x_m,deflection_m\n0,1e-6\n1e-4,abc\n", "not two numbers"),
])
def test_bad_data_is_refused_in_one_line(text, words, shared_tmp, comm):
    path = shared_tmp / "bad.csv"
    if comm.rank == 0:
        path.write_text(text)
    comm.barrier()
    with pytest.raises(measured.DataError, match=words) as err:
        data = measured.read(path, 1)
        measured.check_against(data, 1e-3)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("key, words", [
    ("fluid.inlet_velocity", "cannot be fitted"),
    ("geometry.t", "cannot be fitted"),
])
def test_parameters_without_exact_sensitivities_are_refused(key, words, shared_tmp, comm):
    from fsi.cli import main

    path = shared_tmp / "profile.csv"
    if comm.rank == 0:
        path.write_text("x_m,deflection_m\n0,1e-6\n1e-4,1e-6\n")
    comm.barrier()
    assert main(["fit", str(ROOT / "demos" / "microchannel_2d.toml"), "--data", str(path),
                 "--parameter", key, "--out", str(shared_tmp / "fit")]) == 2


def test_parameter_the_data_do_not_depend_on_is_refused(shared_tmp):
    """No flow: the fluid's density does not act on the wall."""
    from fsi.accuracy.fit import FitFailed

    scene = coarse(**{"fluid.inlet_velocity": 0.0})
    path = synthetic_profile(shared_tmp / "profile.csv", scene)
    with pytest.raises(FitFailed, match="do not depend on --parameter 'fluid.density'"):
        fit(scene, measured.read(path, 1), ["fluid.density"])


def test_fit_command_writes_its_results(shared_tmp, comm):
    scene_file = ROOT / "demos" / "microchannel_2d.toml"
    scene = load_scene(scene_file, ["fluid.inlet_velocity=0.0", "mesh.corner_factor=2.0"])
    path = synthetic_profile(shared_tmp / "profile.csv", scene, noise=0.01, seed=3)
    from fsi.cli import main

    out = shared_tmp / "fit"
    assert main(["fit", str(scene_file), "--data", str(path), "--parameter",
                 "wall.youngs_modulus", "--set", "fluid.inlet_velocity=0.0", "--set",
                 "mesh.corner_factor=2.0", "--out", str(out)]) == 0
    comm.barrier()
    result = json.loads((out / "fit.json").read_text())
    lo, hi = result["parameters"]["wall.youngs_modulus"]["interval95"]
    assert lo < result["parameters"]["wall.youngs_modulus"]["value"] < hi
    assert (out / "fit.png").stat().st_size > 1000


def test_a_fit_on_a_single_layer_names_what_its_mesh_shift_leaves_out(shared_tmp, comm,
                                                                     capsys):
    """One layer through the wall: the fit's mesh-error shift halves the fluid's cells alone,
    and the command's line and fit.json say which count was kept."""
    scene_file = ROOT / "demos" / "microchannel_2d.toml"
    sets = ["fluid.inlet_velocity=0.0", "mesh.corner_factor=2.0", "mesh.membrane_cells=1"]
    scene = load_scene(scene_file, sets)
    path = synthetic_profile(shared_tmp / "profile1.csv", scene, noise=0.01, seed=3)
    from fsi.cli import main

    out = shared_tmp / "fit1"
    args = ["fit", str(scene_file), "--data", str(path), "--parameter", "wall.youngs_modulus",
            "--out", str(out)]
    assert main(args + [a for s in sets for a in ("--set", s)]) == 0
    comm.barrier()
    result = json.loads((out / "fit.json").read_text())
    assert result["discretisation"]["unhalved"] == ["mesh.membrane_cells"]
    if comm.rank == 0:
        line = next(x for x in capsys.readouterr().out.splitlines()
                    if x.startswith("wall.youngs_modulus"))
        assert "mesh.membrane_cells = 1 not halved" in line


def test_mesh_advice_is_about_the_runs_own_mesh(shared_tmp, caplog):
    """The estimate's coarser mesh (every count halved) is built without the device's advice:
    a thin plate at 16 plane cells (end cells 0.39 t) is not told its cells are coarse because
    the coarse copy's are (1.56 t); at 12 (0.69 t) it is told once, with its own count."""
    import logging

    plate = {"geometry.t": 20e-6, "geometry.W": 1e-3, "load.external_pressure": 100.0,
             "solver.error_estimate": "on"}
    said = {}
    for cells in (16, 12):
        caplog.clear()
        with caplog.at_level(logging.WARNING):
            summary = run(demo("membrane_3d.toml", **plate, **{"mesh.plane_cells": cells}),
                          shared_tmp / f"advice{cells}", write_fields=False)
        assert summary["error_estimate"]["status"] == "done"
        said[cells] = [r.getMessage() for r in caplog.records
                       if "clamped edges" in r.getMessage()]
    assert said[16] == []
    assert len(said[12]) == 1 and said[12][0].startswith("mesh.plane_cells = 12:")
