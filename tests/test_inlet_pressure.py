"""A pressure-controlled inlet (fluid.inlet_pressure): the flow rate is an output, exact in a
rigid channel, and the same state as the flow-controlled run that has that pressure drop."""

import pytest

from conftest import ROOT, coarse, write_data
from fsi import scene as scenes
from fsi.run import run
from fsi.scene import SceneError


def test_rigid_channel_carries_the_poiseuille_flow_rate(shared_tmp):
    """Plane Poiseuille flow: Q = p H^3 / (12 eta L) over the whole channel, which P2 holds."""
    scene = scenes.apply_overrides(scenes.load(ROOT / "demos" / "rigid_channel.toml"),
                                   {"fluid.inlet_pressure": 100.0})
    summary = run(scene, shared_tmp, write_fields=False)
    g = scene.geometry
    exact = 100.0 * g.H**3 / (12 * scene.fluid.viscosity * (g.Lu + g.L + g.Ld))
    assert summary["flow_rate"] == pytest.approx(exact, rel=1e-10)
    assert summary["pressure_drop"] == pytest.approx(100.0, rel=1e-10)


def test_pressure_and_flow_control_agree(shared_tmp):
    """The paper scene (coarse mesh, rigid channel meshed whole in both) driven by its own
    pressure drop: the same flow rate and deflection."""
    flow = run(coarse(**{"mesh.truncate": False}), shared_tmp / "flow", write_fields=False)
    pressure = run(coarse(**{"fluid.inlet_pressure": flow["pressure_drop"]}),
                   shared_tmp / "pressure", write_fields=False)
    assert pressure["flow_rate"] == pytest.approx(flow["flow_rate"], rel=1e-7)
    assert pressure["max_deflection"] == pytest.approx(flow["max_deflection"], rel=1e-7)
    assert pressure["dofs"] == flow["dofs"]  # meshed whole: truncation is not used


def test_inlet_pressure_sweep_by_continuation(shared_tmp):
    scene = coarse(**{"fluid.inlet_pressure": 1e3, "sweep.parameter": "fluid.inlet_pressure",
                      "sweep.values": [1e3, 3e3]})
    rows = run(scene, shared_tmp, write_fields=False)["sweep"]
    assert [r["pressure_drop"] for r in rows] == pytest.approx([1e3, 3e3], rel=1e-8)
    # More pressure, more flow, and the flow's pressure pushes the membrane back.
    assert rows[1]["flow_rate"] > 2.5 * rows[0]["flow_rate"]
    assert rows[1]["max_deflection"] < rows[0]["max_deflection"]


@pytest.mark.parametrize("overrides, words", [
    ({"fluid.inlet_pressure": -1.0}, "must be >= 0"),
    ({"fluid.inlet_pressure": 10.0, "geometry.device": "turek-hron"}, "not for the turek-hron"),
    ({"fluid.inlet_pressure": 10.0, "wall.model": "membrane", "wall.tension": 1.0},
     "not available with wall.model = 'membrane'"),
])
def test_bad_inlet_pressure_is_refused(overrides, words, shared_tmp):
    from fsi.devices import device_for

    with pytest.raises(SceneError, match=words):
        scene = scenes.apply_overrides(scenes.load(ROOT / "demos" / "microchannel_2d.toml"),
                                       overrides)
        device_for(scene)


def test_inlet_pressure_sensitivity_and_fit(shared_tmp):
    """The flow rate's exact sensitivity to the inlet pressure against central differences,
    and E fitted to a pressure controller's curve (inlet pressure, flow rate)."""
    import numpy as np

    from fsi.accuracy import data as measured
    from fsi.accuracy.fit import fit
    from fsi.accuracy.sensitivity import model_derivatives, model_values, tangent
    from fsi.solve import ParameterSystem, build, solve_scene

    scene = coarse(**{"fluid.inlet_pressure": 2e3})
    solver = build(scene)
    solve_scene(solver)
    key, p0 = "fluid.inlet_pressure", 2e3
    du = tangent(solver, key, p0)
    exact = model_derivatives(solver.disc, "flow_rate", du, key=key, value=p0)
    system = ParameterSystem(solver.problem, solver.disc.coefficients, key)
    solver.problem.set_tolerances(rtol=1e-14, atol=1e-13, max_it=10)
    q = []
    for h in (1e-4, -1e-4):
        system.set_parameter(p0 * (1 + h))
        assert system.solve().converged
        q.append(model_values(solver.disc, "flow_rate"))
    fd = (q[0] - q[1]) / (2e-4 * p0)
    assert np.abs(fd - exact).max() <= 1e-6 * np.abs(fd).max()

    truth = coarse(**{"fluid.inlet_pressure": 1e3, "wall.youngs_modulus": 1.7e6,
                      "sweep.parameter": "fluid.inlet_pressure", "sweep.values": [1e3, 3e3]})
    rows = run(truth, shared_tmp / "truth", write_fields=False)["sweep"]
    path = write_data(shared_tmp / "pq.csv", "inlet_pressure_Pa,flow_rate_m^2/s",
                      [(r["value"], r["flow_rate"]) for r in rows])
    result = fit(coarse(), measured.read(path, 1), ["wall.youngs_modulus"])
    assert result["parameters"]["wall.youngs_modulus"]["value"] == pytest.approx(1.7e6,
                                                                                 rel=1e-6)
