"""Forces of the flow on immersed bodies, and displacements at probe points (SI units).

Drag and lift come from the fluid's momentum residual tested with a function that is the unit
vector e_k on the body's boundary and zero on the rest of the fluid's boundary: for the
discrete solution this is exactly the traction the weak form balances there (Babuska-Miller;
more accurate than a facet integral of the stress, and it needs no interior-facet restriction,
whose '+'/'-' side is whichever cell a partition lists first). Collective: call on every rank.
"""

from __future__ import annotations

import numpy as np
from dolfinx import fem
from mpi4py import MPI

from fsi.discretisation.system import Discretisation
from fsi.fem.conditions import on_facets
from geometry import Marker

# Where the flow meets a body: the rigid obstacle and the wetted side of the wall.
BODY = (Marker.OBSTACLE, Marker.INTERFACE)


def has_body(disc: Discretisation) -> bool:
    local = len(disc.mesh.facet_tags.find(Marker.OBSTACLE))
    return disc.mesh.mesh.comm.allreduce(local, op=MPI.SUM) > 0


def _unit_on_body(disc: Discretisation, k: int) -> fem.Function:
    """e_k at every velocity dof on the body's facets, zero elsewhere; the same on every rank."""
    V, _ = disc.state.function_space.sub(disc.parts["velocity"]).collapse()
    w = on_facets(V, disc.mesh, BODY)
    values = w.x.array.reshape(-1, V.dofmap.index_map_bs)
    values[:, [j for j in range(values.shape[1]) if j != k]] = 0.0
    return w


def drag_lift(disc: Discretisation) -> tuple[float, float]:
    """Force of the flow on obstacle and wall along x and y (N per unit depth in 2D)."""
    if "drag_lift" not in disc.compiled:
        disc.compiled["drag_lift"] = [fem.form(disc.momentum(_unit_on_body(disc, k)))
                                      for k in range(2)]
    comm = disc.mesh.mesh.comm
    s = disc.scales
    force = s.stress * s.length ** (disc.mesh.mesh.geometry.dim - 1)
    # The residual is the fluid's traction on its own boundary (normal out of the fluid); the
    # body feels the opposite.
    return tuple(-comm.allreduce(fem.assemble_scalar(f), op=MPI.SUM) * force
                 for f in disc.compiled["drag_lift"])


def displacement_at(disc: Discretisation, name: str, point) -> list[float]:
    """The displacement (m) at a reference point that is a mesh node, on every rank."""
    key = f"probe_{name}"
    comm = disc.mesh.mesh.comm
    if key not in disc.compiled:
        V, _ = disc.state.function_space.sub(disc.parts["displacement"]).collapse()
        X = V.tabulate_dof_coordinates()[: V.dofmap.index_map.size_local]
        gdim = disc.mesh.mesh.geometry.dim
        dist = np.linalg.norm(X[:, :gdim] - np.asarray(point)[:gdim], axis=1)
        local = int(np.argmin(dist)) if len(dist) else -1
        best, owner = comm.allreduce((dist[local] if len(dist) else np.inf, comm.rank),
                                     op=MPI.MINLOC)
        if best > 1e-9 * max(1.0, float(np.max(np.abs(point)))):
            raise ValueError(f"probe point {name} = {tuple(point)} is not a node of the mesh")
        disc.compiled[key] = local if owner == comm.rank else -1
    u = disc.part("displacement")
    bs = u.function_space.dofmap.index_map_bs
    local = disc.compiled[key]
    values = u.x.array.reshape(-1, bs)[local] if local >= 0 else np.zeros(bs)
    return [float(v) * disc.scales.length for v in comm.allreduce(values, op=MPI.SUM)]
