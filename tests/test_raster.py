"""The matplotlib-free pictures of a run: valid PNGs, lines where the data put them, round
ticks, and no matplotlib imported by drawing them."""

import subprocess
import sys

import numpy as np
import pytest
from mpi4py import MPI

from fsi.report import raster

from conftest import ROOT, env_for_subprocess


def read_png(path):
    """Decode the PNGs raster writes (8-bit RGB, filter 0) with matplotlib's reader."""
    from matplotlib.image import imread

    return (imread(path)[:, :, :3] * 255).round().astype(int)


def test_png_is_valid_and_a_line_lands_where_it_is_drawn(tmp_path):
    canvas = raster.Canvas(80, 40)
    canvas.polyline([10, 70], [20, 20], (255, 0, 0), width=2.0)
    canvas.save_png(tmp_path / "line.png")
    img = read_png(tmp_path / "line.png")
    assert img.shape == (40, 80, 3)
    assert tuple(img[20, 40]) == (255, 0, 0)  # on the line: its colour
    assert tuple(img[5, 40]) == (255, 255, 255)  # away from it: the background
    assert tuple(img[20, 5]) == (255, 255, 255)  # beyond its end
    # anti-aliased: the rows at the line's edges (1 px from its centre) are half covered
    assert 0 < 255 - img[21, 40][1] < 255 and 0 < 255 - img[19, 40][1] < 255
    assert tuple(img[22, 40]) == (255, 255, 255)


def test_text_is_lettered_inside_its_box(tmp_path):
    canvas = raster.Canvas(200, 40)
    canvas.text(100, 20, "max deflection 115.24 µm", anchor="centre")
    canvas.save_png(tmp_path / "text.png")
    ink = read_png(tmp_path / "text.png").sum(axis=2) < 3 * 200
    rows, cols = np.nonzero(ink)
    width = raster.text_width("max deflection 115.24 µm")
    assert cols.min() >= 100 - width / 2 - 2 and cols.max() <= 100 + width / 2 + 2
    assert rows.min() >= 20 - 12 and rows.max() <= 20 + 12


@pytest.mark.parametrize("lo, hi", [(0.0, 1.0), (-0.5, 0.5), (1e-6, 3e-6), (128.07, 115.24),
                                    (7.0, 7.0), (-3349.0, 12.0)])
def test_ticks_are_round_and_cover_the_range(lo, hi):
    ticks = raster.nice_ticks(min(lo, hi), max(lo, hi))
    step = np.diff(ticks)
    assert 2 <= len(ticks) <= 12
    assert np.allclose(step, step[0])
    mantissa = step[0] / 10 ** np.floor(np.log10(step[0]))
    assert any(np.isclose(mantissa, m) for m in (1, 2, 5, 10))
    assert ticks[0] <= min(lo, hi) + step[0] and ticks[-1] >= max(lo, hi) - step[0]


def test_tick_labels_have_no_negative_zero():
    assert raster.tick_label(-0.0, 0.1) == "0.0"
    assert raster.tick_label(-0.4, 0.2) == "−0.4"


@pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="launches its own process: a child "
                    "that initialises MPI inside an MPI rank breaks the rank's MPI")
def test_drawing_a_run_folder_imports_no_matplotlib(tmp_path):
    """`fsi plot` (and so every `fsi run`) draws without matplotlib."""
    folder = tmp_path / "run"
    folder.mkdir()
    X = np.linspace(-5e-4, 5e-4, 41)
    rows = ["x_m,deflection_m"] + [f"{x:.6e},{1e-4 * (1 - (x / 5e-4) ** 2) ** 2:.6e}" for x in X]
    (folder / "profile.csv").write_text("\n".join(rows) + "\n")
    code = ("import sys; from fsi.report.plots import plot_results; "
            f"print(plot_results({str(folder)!r})); print('matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=ROOT, env=env_for_subprocess()).stdout.split("\n")
    assert "profile.png" in out[0] and out[1] == "False"
    assert read_png(folder / "profile.png").shape == (540, 960, 3)
