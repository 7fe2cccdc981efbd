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

    def append_row(self, name: str, row: dict) -> None:
        """One more row of a CSV file write_rows started (the same columns): a long series
        grows by a line a step instead of being rewritten."""
        if self.comm.rank == 0:
            with (self.dir / name).open("a") as f:
                f.write(",".join(_csv(v) for v in row.values()) + "\n")
        self.comm.barrier()

    def write_fields(self, name: str, disc: Discretisation) -> None:
        """Velocity, pressures and displacement (SI, units in the names) on the deformed mesh."""
        write_fields(self.dir / name, disc)


def _csv(v) -> str:
    return f"{v:.10e}" if isinstance(v, float) else str(v)


_UNITS = {"velocity": "m/s", "pressure": "Pa", "displacement": "m", "solid_pressure": "Pa",
          "wall_velocity": "m/s"}


class FieldSeries:
    """Velocity, pressures and displacement (SI, units in the names) on the deformed mesh,
    written to one VTX folder at every write(t) (a time series ParaView animates)."""

    def __init__(self, path: Path, disc: Discretisation):
        msh = disc.mesh.mesh
        s = disc.scales
        self.disc, self.path, self.msh = disc, Path(path), msh
        self.scale = {"velocity": s.velocity, "pressure": s.stress * disc.pressure_unit,
                      "displacement": s.length, "solid_pressure": s.stress,
                      "wall_velocity": s.velocity}
        V2 = fem.functionspace(msh, ("Lagrange", 2, (msh.geometry.dim,)))
        Q2 = fem.functionspace(msh, ("Lagrange", 2))
        self.out = {}
        for part in disc.parts:
            f = disc.part(part)
            self.out[part] = fem.Function(V2 if f.ufl_shape else Q2,
                                          name=f"{part} [{_UNITS[part]}]")
        self.u1 = None
        if disc.part("displacement") is not None:
            self.u1 = fem.Function(fem.functionspace(msh, ("Lagrange", 1,
                                                           (msh.geometry.dim,))))
        self.tmp = self.path.with_name(f".{self.path.name}.tmp")
        self.vtx = io.VTXWriter(msh.comm, str(self.tmp), list(self.out.values()),
                                engine="BP4")

    def write(self, t: float) -> None:
        msh, disc = self.msh, self.disc
        for part, g in self.out.items():
            g.interpolate(disc.part(part))
            g.x.array[:] *= self.scale[part]
        # Move the mesh to the deformed configuration for writing, then put it back.
        x0 = msh.geometry.x.copy()
        if self.u1 is not None:
            self.u1.interpolate(disc.part("displacement"))
            gdim = msh.geometry.dim
            nodes = msh.geometry.dofmap.reshape(-1)
            dofs = self.u1.function_space.dofmap.list.reshape(-1)
            values = self.u1.x.array.reshape(-1, gdim)
            msh.geometry.x[nodes, :gdim] += values[dofs]
        msh.geometry.x[:] *= disc.scales.length  # the mesh is in units of H; ParaView: m
        try:
            self.vtx.write(t)
        finally:
            msh.geometry.x[:] = x0

    def close(self) -> None:
        """Close the series and give it its final name (never a half-written folder)."""
        self.vtx.close()
        comm = self.msh.comm
        comm.barrier()
        if comm.rank == 0:
            if self.path.exists():
                shutil.rmtree(self.path)
            os.replace(self.tmp, self.path)
        comm.barrier()


def write_fields(path: Path, disc: Discretisation) -> None:
    series = FieldSeries(path, disc)
    series.write(0.0)
    series.close()
