"""Results on disk: summary.json, profile.csv/png, sweep.csv, the resolved scene, and fields on
the deformed mesh (VTX, for ParaView). Files are written by rank 0, atomically (write, rename);
field writers are collective."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np
from dolfinx import fem, io
from mpi4py import MPI

from fsi.discretisation.system import Discretisation


def atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def scene_toml(scene_dict: dict) -> str:
    lines = []
    for section, table in scene_dict.items():
        lines.append(f"[{section}]")
        lines += [f"{k} = {_toml_value(v)}" for k, v in table.items()]
        lines.append("")
    return "\n".join(lines)


class Results:
    """One run's output folder."""

    def __init__(self, out_dir: Path, comm: MPI.Comm):
        self.dir = Path(out_dir)
        self.comm = comm
        if comm.rank == 0:
            self.dir.mkdir(parents=True, exist_ok=True)
            # A run killed while writing leaves its temporary file (never a half-written
            # result under its final name); the next run in the folder removes it.
            for stale in self.dir.glob(".*.tmp*"):
                if stale.is_dir():
                    shutil.rmtree(stale)
                else:
                    stale.unlink()
        comm.barrier()

    def write_text(self, name: str, text: str) -> None:
        if self.comm.rank == 0:
            atomic_write(self.dir / name, text)
        self.comm.barrier()  # no rank returns before the file is there for everyone

    def write_json(self, name: str, data: dict) -> None:
        self.write_text(name, json.dumps(data, indent=2, sort_keys=False) + "\n")

    def write_profile(self, name: str, X: np.ndarray, deflection: np.ndarray) -> None:
        rows = ["x_m,deflection_m"] + [f"{x:.10e},{d:.10e}" for x, d in zip(X, deflection)]
        self.write_text(name, "\n".join(rows) + "\n")

    def write_rows(self, name: str, rows: list[dict]) -> None:
        if not rows:
            return
        keys = list(rows[0])
        lines = [",".join(keys)] + [",".join(_csv(r[k]) for k in keys) for r in rows]
        self.write_text(name, "\n".join(lines) + "\n")

    def write_fields(self, name: str, disc: Discretisation) -> None:
        """Velocity, pressures and displacement (SI, units in the names) on the deformed mesh."""
        write_fields(self.dir / name, disc)


def _csv(v) -> str:
    return f"{v:.10e}" if isinstance(v, float) else str(v)


_UNITS = {"velocity": "m/s", "pressure": "Pa", "displacement": "m", "solid_pressure": "Pa"}


def write_fields(path: Path, disc: Discretisation) -> None:
    msh = disc.mesh.mesh
    s = disc.scales
    scale = {"velocity": s.velocity, "pressure": s.stress * disc.pressure_unit,
             "displacement": s.length,
             "solid_pressure": s.stress}
    V2 = fem.functionspace(msh, ("Lagrange", 2, (msh.geometry.dim,)))
    Q2 = fem.functionspace(msh, ("Lagrange", 2))
    out = []
    for part in disc.parts:
        f = disc.part(part)
        g = fem.Function(V2 if f.ufl_shape else Q2, name=f"{part} [{_UNITS[part]}]")
        g.interpolate(f)
        g.x.array[:] *= scale[part]
        out.append(g)

    # Move the mesh to the deformed configuration for writing, then put it back.
    x0 = msh.geometry.x.copy()
    u = disc.part("displacement")
    if u is not None:
        V1 = fem.functionspace(msh, ("Lagrange", 1, (msh.geometry.dim,)))
        u1 = fem.Function(V1)
        u1.interpolate(u)
        gdim = msh.geometry.dim
        nodes = msh.geometry.dofmap.reshape(-1)
        dofs = V1.dofmap.list.reshape(-1)
        values = u1.x.array.reshape(-1, gdim)
        msh.geometry.x[nodes, :gdim] += values[dofs]
    msh.geometry.x[:] *= s.length  # the solver's mesh is in units of H; ParaView gets metres
    # Written beside its final name and renamed when complete: never a half-written folder.
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        with io.VTXWriter(msh.comm, str(tmp), out, engine="BP4") as vtx:
            vtx.write(0.0)
    finally:
        msh.geometry.x[:] = x0
    msh.comm.barrier()
    if msh.comm.rank == 0:
        if path.exists():
            shutil.rmtree(path)
        os.replace(tmp, path)
    msh.comm.barrier()
