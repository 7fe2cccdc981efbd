"""Scene files: defaults, overrides, and one-line errors naming the key and value."""

import math

import pytest

from fsi import cli
from fsi import scene as scenes

from conftest import ROOT


def test_demo_scene_is_the_paper_fig9d_case():
    s = scenes.load(ROOT / "demos" / "microchannel_2d.toml")
    assert s.fluid.inlet_velocity == 6.6e-3
    assert s.fluid.viscosity == 0.05
    assert s.load.external_pressure == 8e3
    assert s.wall.youngs_modulus == 1.95e6
    assert (s.geometry.H, s.geometry.L, s.geometry.t) == (200e-6, 1e-3, 60e-6)


def test_override_parses_toml_values_and_bare_words():
    s = scenes.load(ROOT / "demos" / "microchannel_2d.toml",
                    ["load.external_pressure=4000", "wall.model=rigid",
                     "sweep.parameter=fluid.inlet_velocity", "sweep.values=[0, 1e-3]"])
    assert s.load.external_pressure == 4000.0
    assert s.wall.model == "rigid"
    assert s.sweep.values == [0.0, 1e-3]


def checked(data):
    """A scene read from tables and checked against its device, as `fsi run` does."""
    from fsi.devices import device_for

    scene = scenes.from_dict(data)
    device_for(scene)
    return scene


@pytest.mark.parametrize(
    "data, fragment",
    [
        ({"fluid": {"viscosty": 1.0}}, "'fluid.viscosty'"),
        ({"fluids": {}}, "'fluids'"),
        ({"fluid": {"viscosity": "thick"}}, "'fluid.viscosity' = 'thick'"),
        ({"fluid": {"viscosity": -1.0}}, "'fluid.viscosity' = -1.0"),
        ({"fluid": {"viscosity": 0}}, "'fluid.viscosity' = 0"),
        ({"geometry": {"t": math.nan}}, "'geometry.t' = nan"),
        ({"geometry": {"H": math.inf}}, "'geometry.H' = inf"),
        ({"wall": {"model": "steel"}}, "'wall.model' = 'steel'"),
        ({"mesh": {"membrane_cells": 2.5}}, "'mesh.membrane_cells' = 2.5"),
        ({"mesh": {"truncate": "yes"}}, "'mesh.truncate' = 'yes'"),
        ({"sweep": {"parameter": "wall.model", "values": [1.0]}}, "'sweep.parameter'"),
        ({"sweep": {"parameter": "geometry.t", "values": [1e-5, 2e-5], "method": "arclength"}},
         "'sweep.method'"),
        ({"sweep": {"parameter": "geometry.t", "values": [1e-5, 0.0]}}, "'geometry.t' = 0.0"),
        ({"sweep": {"parameter": "mesh.refinement", "values": [0, 1.5]}},
         "'mesh.refinement' = 1.5"),
        ({"sweep": {"parameter": "load.external_pressure"}}, "'sweep.values' = []"),
        ({"sweep": {"parameter": "load.external_pressure", "values": [1.0, -2.0]}},
         "'load.external_pressure' = -2.0"),
        ({"sweep": {"values": [1.0]}}, "'sweep.values'"),
        ({"wall": {"model": "saint-venant-kirchhoff"}}, "'wall.poisson_ratio' = 0.5"),
        ({"wall": {"model": "membrane"}}, "'wall.tension' = 0.0"),
        ({"solver": {"mesh_poisson_ratio": 0.5}}, "'solver.mesh_poisson_ratio' = 0.5"),
        ({"solver": {"mesh_poisson_ratio": -0.1}}, "'solver.mesh_poisson_ratio' = -0.1"),
        ({"mesh": {"cell_type": "prism"}}, "'mesh.cell_type' = 'prism'"),
        ({"mesh": {"edge_grading": "exponential"}}, "'mesh.edge_grading' = 'exponential'"),
        ({"mesh": {"grading_exponent": 0.5}}, "'mesh.grading_exponent' = 0.5"),
        ({"wall": {"model": "beam"}, "geometry": {"device": "membrane-3d"},
          "fluid": {"inlet_velocity": 0.0}}, "'wall.model' = 'beam'"),
        ({"geometry": {"device": "turek-hron", "H": 0.41}}, "'geometry.H' = 0.41"),
        ({"geometry": {"device": "mesh-file"}}, "'geometry.mesh_file' = ''"),
        ({"geometry": {"mesh_file": "x.msh"}}, "'geometry.mesh_file' = 'x.msh'"),
        ({"geometry": {"device": "flume"}}, "'geometry.device' = 'flume'"),
        ({"geometry": {"W": 1e-3}}, "'geometry.W' = 0.001"),
        ({"geometry": {"device": "membrane-3d"}}, "'fluid.inlet_velocity' = 0.0066"),
    ],
)
def test_bad_scene_names_key_and_value(data, fragment):
    with pytest.raises(scenes.SceneError) as err:
        checked(data)
    assert fragment in str(err.value)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize(
    "override",
    ["fluid.viscosity=-3", "nosuch.key=1", "fluid.viscosity", "geometry.L=nan"],
)
def test_cli_bad_input_exits_2_with_one_line(override, capsys, shared_tmp):
    code = cli.main(["run", str(ROOT / "demos" / "microchannel_2d.toml"), "--set", override,
                     "--out", str(shared_tmp / "never")])
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    from mpi4py import MPI

    if MPI.COMM_WORLD.rank == 0:
        assert len(err) == 1 and err[0].startswith("fsi: error:")
    assert not (shared_tmp / "never").exists()


def test_scene_keys_lists_every_fixed_key(capsys):
    assert cli.main(["scene-keys"]) == 0
    out = capsys.readouterr().out
    for key in ["geometry.H", "geometry.L", "geometry.t", "geometry.Lu", "geometry.Ld",
                "fluid.viscosity", "fluid.density", "fluid.inlet_velocity",
                "wall.youngs_modulus", "wall.model", "load.external_pressure",
                "sweep.parameter", "sweep.values"]:
        assert key in out


def test_shear_modulus_sets_youngs_modulus_and_a_file_gives_one(tmp_path):
    wall = scenes.from_dict({"wall": {"shear_modulus": 0.5e6, "poisson_ratio": 0.4}}).wall
    assert wall.youngs_modulus == pytest.approx(1.4e6) and wall.shear_modulus == 0.0
    path = tmp_path / "both.toml"
    path.write_text("[wall]\nshear_modulus = 1e5\nyoungs_modulus = 3e5\n")
    with pytest.raises(scenes.SceneError, match="'wall.shear_modulus' = 100000.0"):
        scenes.load(path)
