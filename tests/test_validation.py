"""The validation report's coarse versions (`benchmarks/validate.py --quick`): every check
passes, and the report is written where it should be."""

import json
import subprocess
import sys

import pytest
from mpi4py import MPI

from conftest import ROOT, env_for_subprocess


@pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="the report runs its cases serially")
def test_quick_validation_passes(tmp_path):
    docs = tmp_path / "validation.md"
    docs.write_text("head\n<!-- validation:begin -->\nold\n<!-- validation:end -->\ntail\n")
    proc = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "validate.py"), "--quick", "--out",
         str(tmp_path / "out"), "--docs", str(docs)],
        capture_output=True, text=True, env=env_for_subprocess(), cwd=ROOT)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    result = json.loads((tmp_path / "out" / "validation.json").read_text())
    names = [c["name"] for c in result["cases"]]
    assert any("Couette" in n for n in names) and any("FEM-C" in n for n in names)
    assert all(check["passed"] for case in result["cases"] for check in case["checks"])
    text = docs.read_text()
    assert "old" not in text and "| quantity | reference |" in text and text.endswith("tail\n")
    assert (tmp_path / "validation" / "beam.png").stat().st_size > 0
