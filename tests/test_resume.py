"""Nothing lost: a sweep killed with SIGKILL resumes with --resume and ends with the same
results as an uninterrupted run."""

import csv
import os
import signal
import subprocess
import time

import pytest
from mpi4py import MPI

from fsi import cli

from conftest import ROOT, env_for_subprocess

ARGS = ["--set", "mesh.membrane_cells=2", "--set", "mesh.fluid_cells=2",
        "--set", "mesh.corner_factor=2.0", "--set", "fluid.inlet_velocity=0",
        "--set", "sweep.parameter=load.external_pressure",
        "--set", "sweep.values=[1000, 2000, 3000, 4000, 5000, 6000, 7000, 8000, 9000, 10000]",
        "--quiet"]
SCENE = str(ROOT / "demos" / "microchannel_2d.toml")


def rows(folder):
    with (folder / "sweep.csv").open() as f:
        return list(csv.DictReader(f))


@pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="launches its own runs")
def test_killed_sweep_resumes_to_the_same_results(shared_tmp):
    whole = shared_tmp / "whole"
    assert cli.main(["run", SCENE, "--out", str(whole), *ARGS]) == 0

    cut = shared_tmp / "cut"
    proc = subprocess.Popen(["fsi", "run", SCENE, "--out", str(cut), *ARGS],
                            env=env_for_subprocess(), start_new_session=True)
    deadline = time.time() + 300
    while time.time() < deadline:  # kill it once a few values are written, before the end
        if (cut / "sweep.csv").exists() and len(rows(cut)) >= 3:
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    done = len(rows(cut))
    assert 3 <= done < 10, "the run was not interrupted mid-sweep"
    # Results are complete under their final names (a temporary one may be left over).
    assert all(row["max_deflection"] for row in rows(cut))

    assert cli.main(["run", SCENE, "--resume", str(cut), *ARGS]) == 0
    assert not list(cut.glob(".*.tmp*")), "a killed run's temporary file was not cleaned up"
    a, b = rows(whole), rows(cut)
    assert [r["value"] for r in a] == [r["value"] for r in b]
    for ra, rb in zip(a, b):
        assert float(rb["max_deflection"]) == pytest.approx(float(ra["max_deflection"]),
                                                            rel=1e-8)
    # Resuming a complete run does nothing and keeps the summary.
    assert cli.main(["run", SCENE, "--resume", str(cut), *ARGS]) == 0


def test_resume_refuses_another_scene(shared_tmp, capsys):
    out = shared_tmp / "one"
    assert cli.main(["run", SCENE, "--out", str(out), "--no-fields", *ARGS[:6], "--quiet"]) == 0
    capsys.readouterr()
    code = cli.main(["run", SCENE, "--resume", str(out), "--set", "load.external_pressure=1",
                     *ARGS[:6], "--quiet"])
    assert code == 2
    if MPI.COMM_WORLD.rank == 0:  # the error is printed once
        assert "scene key 'load.external_pressure' = 1.0 differs" in capsys.readouterr().err
