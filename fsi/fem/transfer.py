"""A state carried from one mesh of a domain to another (a finer or coarser mesh of the same
reference geometry): each part of the mixed space interpolated at the target's nodes. The
target's nodes a curved boundary puts just outside the source mesh get 0; Newton's first step
restores the boundary values there."""

from __future__ import annotations

import numpy as np
from dolfinx import fem
from mpi4py import MPI


def interpolate_state(target: fem.Function, source: fem.Function) -> None:
    """target = source, interpolated part by part (collective)."""
    W_t, W_s = target.function_space, source.function_space
    msh = W_t.mesh
    cell_map = msh.topology.index_map(msh.topology.dim)
    cells = np.arange(cell_map.size_local + cell_map.num_ghosts, dtype=np.int32)
    # Points found within this distance of a source cell count as inside it (rounding on
    # shared boundaries); relative to the domain's size.
    x = msh.geometry.x
    padding = 1e-8 * float(np.ptp(x, axis=0).max()) if len(x) else 1e-8
    padding = msh.comm.allreduce(padding, op=MPI.MAX)
    parts = range(W_t.num_sub_spaces) if W_t.num_sub_spaces else [None]
    for i in parts:
        if i is None:
            V_t, V_s, to, f_s = W_t, W_s, slice(None), source
        else:
            V_t, to = W_t.sub(i).collapse()
            V_s, _ = W_s.sub(i).collapse()
            f_s = source.sub(i).collapse()
        f_t = fem.Function(V_t)
        data = fem.create_interpolation_data(V_t, V_s, cells, padding=padding)
        f_t.interpolate_nonmatching(f_s, cells, data)
        target.x.array[to] = f_t.x.array
    target.x.scatter_forward()

