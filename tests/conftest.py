import os
import shutil
import sys
import tempfile
from pathlib import Path

import pytest
from mpi4py import MPI

from fsi import scene as scenes

ROOT = Path(__file__).resolve().parents[1]


def pytest_runtest_logreport(report):
    """On several ranks, a test that fails on one rank only would leave the others waiting in
    its next collective call for ever (the run hangs until a time limit kills it, with no
    report): the first failure prints its report and stops every rank."""
    world = MPI.COMM_WORLD
    if world.size == 1 or not report.failed:
        return
    sys.stderr.write(f"\n==== rank {world.rank}: {report.nodeid} failed ({report.when}); "
                     f"stopping all {world.size} ranks ====\n{report.longreprtext}\n")
    sys.stderr.flush()
    world.Abort(1)


@pytest.fixture
def comm():
    return MPI.COMM_WORLD


@pytest.fixture
def shared_tmp(comm):
    """A temporary folder that every rank sees under the same name."""
    path = tempfile.mkdtemp(prefix="fsi-test-") if comm.rank == 0 else None
    path = comm.bcast(path, root=0)
    yield Path(path)
    comm.barrier()
    if comm.rank == 0:  # every rank is done with it
        shutil.rmtree(path, ignore_errors=True)


def write_data(path: Path, header: str, pairs) -> Path:
    """A two-column data file for `fsi fit` (rank 0 writes; every rank then sees it)."""
    comm = MPI.COMM_WORLD
    if comm.rank == 0:
        path.write_text(header + "\n" + "".join(f"{float(a)!r},{float(b)!r}\n"
                                                 for a, b in pairs))
    comm.barrier()
    return path


def coarse(**overrides) -> scenes.Scene:
    """The paper scene on a coarse mesh (tests), with overrides given as key=value."""
    base = {"mesh.membrane_cells": 2, "mesh.fluid_cells": 2, "mesh.corner_factor": 2.0}
    return scenes.apply_overrides(scenes.load(ROOT / "demos" / "microchannel_2d.toml"),
                                  {**base, **overrides})


def valve(**overrides) -> scenes.Scene:
    """demos/valve_2d.toml with 2 mm rigid leads, swept densely around its closure, without
    its error estimate (which solves it again on a coarser mesh)."""
    near = [0.0, 16e3, 20e3, 21e3, 22e3, 22.5e3, 23e3, 24e3, 26e3]
    return scenes.apply_overrides(scenes.load(ROOT / "demos" / "valve_2d.toml"), {
        "geometry.Lu": 2e-3, "geometry.Ld": 2e-3, "sweep.values": near,
        "solver.error_estimate": "off", **overrides})


@pytest.fixture
def coarse_scene():
    return coarse


def env_for_subprocess() -> dict:
    env = dict(os.environ)
    env.pop("OMPI_COMM_WORLD_RANK", None)
    return env
