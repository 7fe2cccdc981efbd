"""`fsi run` end to end on coarse meshes: the files a user reads are written and consistent."""

import csv
import json

import numpy as np

import pytest

from fsi import cli
from fsi import scene as scenes

from conftest import ROOT

COARSE = ["mesh.membrane_cells=2", "mesh.fluid_cells=2", "mesh.corner_factor=2.0"]


def run(scene, out, *extra):
    args = ["run", str(ROOT / "demos" / scene), "--out", str(out), "--quiet"]
    for o in COARSE + list(extra):
        args += ["--set", o]
    return cli.main(args)


def test_single_run_writes_summary_profile_and_fields(shared_tmp):
    out = shared_tmp / "single"
    assert run("microchannel_2d.toml", out) == 0
    summary = json.loads((out / "summary.json").read_text())
    for key in ("max_deflection", "min_gap", "pressure_drop", "flow_rate", "newton_iterations",
                "dofs", "wall_time_s", "converged", "physics"):
        assert key in summary
    assert summary["converged"] is True
    assert summary["max_deflection"] + summary["min_gap"] == pytest.approx(200e-6)
    rows = list(csv.reader((out / "profile.csv").open()))
    assert rows[0] == ["x_m", "deflection_m"]
    deflection = [float(r[1]) for r in rows[1:]]
    assert max(deflection) == pytest.approx(summary["max_deflection"], rel=1e-3)
    assert (out / "profile.png").stat().st_size > 0
    assert (out / "fields.bp").is_dir()
    # The resolved scene is written beside the results and re-runs as it is.
    rerun = scenes.load(out / "scene.toml")
    assert rerun == scenes.load(ROOT / "demos" / "microchannel_2d.toml", COARSE)


def test_sweep_writes_one_row_per_value(shared_tmp):
    out = shared_tmp / "sweep"
    assert run("fig9_profiles.toml", out) == 0
    rows = list(csv.DictReader((out / "sweep.csv").open()))
    assert [float(r["value"]) for r in rows] == [0.0, 2.2e-3, 4.4e-3, 6.6e-3]
    deflections = [float(r["max_deflection"]) for r in rows]
    assert deflections == sorted(deflections, reverse=True)  # flow pushes the membrane back
    assert (out / "profiles.png").exists() and (out / "profile_003.csv").exists()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["converged"] and len(summary["sweep"]) == 4


def test_failed_solve_reports_and_keeps_results(shared_tmp, capsys):
    out = shared_tmp / "fail"
    # One Newton iteration per step and no retries cannot reach the load: a clean failure.
    code = run("microchannel_2d.toml", out, "solver.max_iterations=1", "solver.max_retries=0")
    assert code == 1
    summary = json.loads((out / "summary.json").read_text())
    assert summary["converged"] is False
    assert "maximum Newton iterations" in summary["reason"]
    assert summary["last_converged"] == 0.0


def test_arclength_sweep_in_external_pressure(shared_tmp):
    out = shared_tmp / "arclength"
    assert run("microchannel_2d.toml", out, "sweep.parameter=load.external_pressure",
               "sweep.values=[0, 8000]", "sweep.method=arclength") == 0
    rows = list(csv.DictReader((out / "sweep.csv").open()))
    values = [float(r["value"]) for r in rows]
    deflections = [float(r["max_deflection"]) for r in rows]
    assert values[0] == 0.0 and values[-1] == 8000.0 and len(values) > 3
    assert values == sorted(values) and deflections == sorted(deflections)
    # The end point equals a direct solve at 8 kPa.
    direct = shared_tmp / "direct"
    assert run("microchannel_2d.toml", direct) == 0
    ref = json.loads((direct / "summary.json").read_text())["max_deflection"]
    assert deflections[-1] == pytest.approx(ref, rel=1e-7)


def test_sweep_of_a_geometry_key_rebuilds_per_value(shared_tmp):
    """A geometry key cannot be continued: each value gets its own mesh and a solve from
    rest. A thicker membrane deflects less."""
    out = shared_tmp / "thickness"
    assert run("microchannel_2d.toml", out, "fluid.inlet_velocity=0",
               "sweep.parameter=geometry.t", "sweep.values=[50e-6, 70e-6]") == 0
    rows = list(csv.DictReader((out / "sweep.csv").open()))
    assert [float(r["value"]) for r in rows] == [50e-6, 70e-6]
    thin, thick = (float(r["max_deflection"]) for r in rows)
    assert thick < thin
    # Each value equals a single solve of that scene.
    single = shared_tmp / "t70"
    assert run("microchannel_2d.toml", single, "fluid.inlet_velocity=0", "geometry.t=70e-6") == 0
    ref = json.loads((single / "summary.json").read_text())["max_deflection"]
    assert thick == pytest.approx(ref, rel=1e-12)


@pytest.mark.parametrize("scene, overrides, pictures", [
    ("microchannel_2d.toml", COARSE, ("pressure", "von_mises_stress")),
    # The wall alone lives on a submesh (its stress once failed to render there).
    ("microchannel_2d.toml", COARSE + ["fluid.inlet_velocity=0"], ("von_mises_stress",)),
    ("channel_3d.toml", ["mesh.plane_cells=1", "mesh.fluid_cells=1", "mesh.membrane_cells=1"],
     ("pressure", "von_mises_stress")),
])
def test_render_writes_coloured_pictures(shared_tmp, scene, overrides, pictures):
    out = shared_tmp / f"render-{scene}-{len(overrides)}"
    code = cli.main(["run", str(ROOT / "demos" / scene), "--out", str(out),
                     "--quiet", "--no-fields", "--render",
                     *[a for o in overrides for a in ("--set", o)]])
    assert code == 0
    import matplotlib.image

    for name in (f"render_{p}.png" for p in pictures):
        image = matplotlib.image.imread(out / name)[..., :3]
        # Not blank: a colour map spans many distinct colours.
        assert len(np.unique((image * 255).astype(int).reshape(-1, 3), axis=0)) > 50, name


def test_plot_redraws_from_files(shared_tmp, capsys):
    out = shared_tmp / "replot"
    assert run("fig9_profiles.toml", out, "sweep.values=[0, 6.6e-3]") == 0
    from mpi4py import MPI

    if MPI.COMM_WORLD.rank == 0:
        for name in ("profile.png", "profiles.png", "sweep.png"):
            (out / name).unlink()
    MPI.COMM_WORLD.barrier()
    assert cli.main(["plot", str(out)]) == 0
    if MPI.COMM_WORLD.rank == 0:
        for name in ("profile.png", "profiles.png", "sweep.png"):
            assert (out / name).stat().st_size > 0
    assert cli.main(["plot", str(shared_tmp / "nothing-here")]) == 2
