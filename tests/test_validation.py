"""The validation report's coarse versions (`benchmarks/validate.py --quick`, every case
module of benchmarks/validation/): every check passes, the report is written where it should
be, and the exit code follows the checks, never the comparisons."""

import json
import subprocess
import sys
from types import SimpleNamespace

import pytest
from mpi4py import MPI

from fsi.report.scripts import load_script

from conftest import ROOT, env_for_subprocess

serial = pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="the report runs its cases serially")


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    """One quick run of every case through the entry point: (exit code and output, the JSON,
    the docs file it rewrote, its folder)."""
    tmp = tmp_path_factory.mktemp("validation")
    docs = tmp / "validation.md"
    docs.write_text("head\n<!-- validation:begin -->\nold\n<!-- validation:end -->\ntail\n")
    proc = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "validate.py"), "--quick", "--out",
         str(tmp / "out"), "--docs", str(docs)],
        capture_output=True, text=True, env=env_for_subprocess(), cwd=ROOT)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return SimpleNamespace(json=json.loads((tmp / "out" / "validation.json").read_text()),
                           docs=docs.read_text(), folder=tmp)


@serial
def test_quick_validation_passes(quick_report):
    names = [c["name"] for c in quick_report.json["cases"]]
    assert len(names) == len(load_script(ROOT / "benchmarks" / "validate.py").CASES)
    assert any("Couette" in n for n in names) and any("FEM-C" in n for n in names)
    assert all(check["passed"] for case in quick_report.json["cases"]
               for check in case["checks"])
    text = quick_report.docs
    assert "old" not in text and "| quantity | reference |" in text and text.endswith("tail\n")
    assert (quick_report.folder / "validation" / "beam.png").stat().st_size > 0


@serial
def test_luo_pedley_1995_gap_is_compared_against_the_downstream_length(quick_report):
    """The paper gives no channel lengths: the membrane's gap (coarse mesh) stands beside the
    published 0.125 for Ld = 5-30 H, as a comparison; no check is made of it."""
    case = next(c for c in quick_report.json["cases"] if c["name"].startswith("Luo & Pedley 1995"))
    assert not any("gap" in check["quantity"] for check in case["checks"])
    (comparison,) = case["comparisons"]
    assert comparison["reference"] == 0.125
    lengths, gaps = zip(*comparison["rows"])
    assert lengths == (5, 10, 20, 30)
    # A longer outlet raises the pressure under the membrane, so the gap widens with Ld.
    assert all(a < b for a, b in zip(gaps, gaps[1:]))
    assert "the published value lies between Ld = 10 H and 20 H" in quick_report.docs
    assert "| Ld (H) | membrane h/H | published | difference |" in quick_report.docs
    assert f"| 30 | {gaps[-1]:.4g} | 0.125 | {gaps[-1] / 0.125 - 1:+.2%} |" in quick_report.docs


def test_exit_code_follows_the_checks_not_the_comparisons(tmp_path, monkeypatch):
    """A comparison far from its published value leaves the exit code 0; a failed check
    makes it 1."""
    validate = load_script(ROOT / "benchmarks" / "validate.py")
    from benchmarks.validation.report import CaseResult, Check, Comparison

    def case(computed):
        far = Comparison("h/H", 0.125, "Ld (H)", [(5, 0.2), (30, 0.3)], "far off")
        return SimpleNamespace(run=lambda out, quick: CaseResult(
            "made up", [Check("x", 1.0, computed, 0.1)], comparisons=[far]))

    out = tmp_path / f"rank{MPI.COMM_WORLD.rank}"
    monkeypatch.setitem(validate.CASES, "made_up", case(1.05))
    assert validate.main(["--cases", "made_up", "--out", str(out)]) == 0
    saved = json.loads((out / "validation.json").read_text())
    assert saved["cases"][0]["comparisons"][0]["rows"] == [[5, 0.2], [30, 0.3]]
    monkeypatch.setitem(validate.CASES, "made_up", case(1.2))
    assert validate.main(["--cases", "made_up", "--out", str(out)]) == 1
