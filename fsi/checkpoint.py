"""Restart checkpoints of a transient run: the state, its two previous time levels (and the one
before them that the adaptive predictor uses), the clock and the time series so far.

Each rank saves its own part of the arrays (the mesh is rebuilt from the scene on resume, as
deterministic as the first build), with a fingerprint of its mesh nodes: a resume on
another number of ranks, or a mesh that came out differently, is refused instead of read
wrongly. Written atomically: into `checkpoint.new`, which then replaces `checkpoint`.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import numpy as np
from mpi4py import MPI

from fsi.scene import SceneError
from fsi.solve.transient import Clock

NAME = "checkpoint"


def _fingerprint(disc) -> str:
    """This rank's mesh nodes and its number of unknowns (ghosts included)."""
    X = np.round(disc.mesh.mesh.geometry.x, 12)
    return hashlib.sha256(X.tobytes() + str(len(disc.state.x.array)).encode()).hexdigest()


def save(out_dir: Path, disc, clock: Clock, rows: list[dict]) -> None:
    comm = disc.mesh.mesh.comm
    new, final, old = (Path(out_dir) / f"{NAME}{s}" for s in (".new", "", ".old"))
    if comm.rank == 0:
        shutil.rmtree(new, ignore_errors=True)
        new.mkdir(parents=True)
    comm.barrier()
    older = clock.older if clock.older is not None else np.zeros(0)
    np.savez(new / f"rank{comm.rank}.npz", state=disc.state.x.array,
             previous=disc.time.previous.x.array, before=disc.time.before.x.array,
             older=older, fingerprint=np.array(_fingerprint(disc)))
    comm.barrier()
    if comm.rank == 0:
        (new / "clock.json").write_text(json.dumps({
            "ranks": comm.size, "time": clock.time, "last_step": clock.last_step,
            "steps": clock.steps, "older_step": clock.older_step, "rows": rows}))
        if final.exists():
            shutil.rmtree(old, ignore_errors=True)
            final.rename(old)
        new.rename(final)
        shutil.rmtree(old, ignore_errors=True)
    comm.barrier()


def where(out_dir: Path) -> Path | None:
    """The newest complete checkpoint in out_dir (a run killed while replacing one leaves
    the previous one as checkpoint.old)."""
    for name in (NAME, f"{NAME}.old"):
        path = Path(out_dir) / name
        if (path / "clock.json").exists():
            return path
    return None


def load(out_dir: Path, disc) -> tuple[Clock, list[dict]]:
    """The clock and rows of the checkpoint in out_dir, its arrays put into disc."""
    comm = disc.mesh.mesh.comm
    path = where(out_dir)
    if path is None:
        raise SceneError(f"--resume '{out_dir}': no checkpoint there (time.checkpoint_every "
                         "= 0, or the run stopped before its first)")
    info = json.loads((path / "clock.json").read_text())
    if info["ranks"] != comm.size:
        raise SceneError(f"--resume '{out_dir}': the checkpoint was written on "
                         f"{info['ranks']} MPI ranks; resume it on as many (now {comm.size})")
    data = np.load(path / f"rank{comm.rank}.npz")
    ok = str(data["fingerprint"]) == _fingerprint(disc)
    if not comm.allreduce(ok, op=MPI.LAND):
        raise SceneError(f"--resume '{out_dir}': the mesh differs from the checkpoint's")
    disc.state.x.array[:] = data["state"]
    disc.time.previous.x.array[:] = data["previous"]
    disc.time.before.x.array[:] = data["before"]
    older = data["older"] if len(data["older"]) else None
    clock = Clock(time=info["time"], last_step=info["last_step"], steps=info["steps"],
                  older=older, older_step=info["older_step"])
    return clock, info["rows"]

