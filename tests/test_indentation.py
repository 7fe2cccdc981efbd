"""Oliver-Pharr nanoindentation: the modulus of synthetic curves made from known moduli, the
`fsi indent` command, and a scene taking its modulus from the result."""

import json

import pytest

from fsi import cli
from fsi import scene as scenes
from fsi.analysis.indentation import (
    CurveError,
    oliver_pharr,
    read_curve,
    synthetic_curve,
    write_curve,
)

from conftest import ROOT


@pytest.mark.parametrize("E, nu, h_max, m", [(1.95e6, 0.5, 2e-6, 1.5), (0.5e6, 0.5, 5e-6, 1.3),
                                             (70e9, 0.17, 200e-9, 1.8)])
def test_exact_curves_give_their_modulus(E, nu, h_max, m):
    h, P = synthetic_curve(E, nu, h_max=h_max, exponent=m)
    result = oliver_pharr(h, P, poisson_ratio=nu)
    assert result.youngs_modulus_Pa == pytest.approx(E, rel=1e-6)
    assert result.fit_exponent == pytest.approx(m, rel=1e-6)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_noisy_curves_give_their_modulus_within_one_percent(seed, tmp_path):
    h, P = synthetic_curve(1.95e6, noise=2e-3, seed=seed)
    write_curve(tmp_path / "c.csv", h, P)  # through the file: units nm and uN
    result = oliver_pharr(*read_curve(tmp_path / "c.csv"))
    assert result.youngs_modulus_Pa == pytest.approx(1.95e6, rel=0.01)


def test_curve_without_unloading_is_refused():
    h, P = synthetic_curve(1.95e6)
    loading = P.argmax() + 1
    with pytest.raises(CurveError, match="unloading"):
        oliver_pharr(h[:loading], P[:loading])


def test_indent_command_and_a_scene_that_uses_it(shared_tmp, comm, capsys):
    h, P = synthetic_curve(1.2e6)
    curve = shared_tmp / "pdms.csv"
    if comm.rank == 0:
        write_curve(curve, h, P)
    comm.barrier()
    assert cli.main(["indent", str(curve)]) == 0
    comm.barrier()  # rank 0 writes the result
    if comm.rank == 0:
        assert "E = 1.2 MPa" in capsys.readouterr().out
    result = json.loads(curve.with_suffix(".json").read_text())
    assert result["youngs_modulus_Pa"] == pytest.approx(1.2e6, rel=1e-6)
    scene_file = shared_tmp / "device.toml"
    if comm.rank == 0:
        scene_file.write_text((ROOT / "demos" / "microchannel_2d.toml").read_text()
                              .replace('model = "neo-hookean"',
                                       'model = "neo-hookean"\nyoungs_modulus_from = "pdms.json"'))
    comm.barrier()
    scene = scenes.load(scene_file)
    assert scene.wall.youngs_modulus == pytest.approx(1.2e6, rel=1e-6)
    assert scene.wall.youngs_modulus_from == ""


def test_bad_curves_end_with_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("depth,load\n1,2\n")
    assert cli.main(["indent", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unit" in err
    with pytest.raises(scenes.SceneError, match="youngs_modulus_from"):
        scenes.load(ROOT / "demos" / "microchannel_2d.toml",
                    ["wall.youngs_modulus_from=missing.json"])
