"""The quick stress matrix (coarse versions of `make stress`): every row meets its goal."""

import json
import subprocess
import sys

import pytest
from mpi4py import MPI

from conftest import ROOT, env_for_subprocess


@pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="the matrix runs its rows in processes "
                    "(one of them under mpirun -n 2)")
def test_quick_stress_matrix(tmp_path):
    docs = tmp_path / "robustness.md"
    docs.write_text("head\n<!-- stress:begin -->\nold\n<!-- stress:end -->\ntail\n")
    proc = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "stress.py"), "--quick", "--out",
         str(tmp_path), "--docs", str(docs)],
        capture_output=True, text=True, env=env_for_subprocess(), cwd=ROOT)
    result = json.loads((tmp_path / "stress.json").read_text())
    missed = [r["name"] + ": " + r["reason"] for r in result["rows"] if not r["met"]]
    assert not missed, proc.stdout + proc.stderr
    assert proc.returncode == 0
    names = {r["name"]: r for r in result["rows"]}
    laplace = names["collapse with flow, Laplace mesh law first"]
    assert [f["to"] for f in laplace["fallbacks"]][-1] == laplace["mesh_motion"]
    assert all(0 < r["min_mesh_jacobian"] <= 1 for r in result["rows"])
    text = docs.read_text()
    assert "old" not in text and "| 2 MPI ranks |" in text and text.endswith("tail\n")
