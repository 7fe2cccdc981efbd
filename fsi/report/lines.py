"""Values along lines through a 3D channel: the roof's deflection across the width at a few
stations along the flow (profile_spanwise.csv) and the centre-line pressure along it
(pressure_along.csv). Collective: call on every rank."""

from __future__ import annotations

import numpy as np
from dolfinx import geometry

from fsi.discretisation.system import Discretisation
from fsi.fem.conditions import facet_extent
from geometry import Marker

# Stations along the roof (fractions of L from its upstream end) and points per line.
STATIONS = (0.125, 0.25, 0.5, 0.75, 0.875)
POINTS = 41
ALONG_POINTS = 101


def applies(disc: Discretisation) -> bool:
    """A 3D channel with a flow (its roof's profiles need a deformable wall too)."""
    return (disc.mesh.mesh.geometry.dim == 3 and disc.parts.get("velocity") is not None
            and disc.domain.device.fluid and disc.domain.profile)


def has_wall(disc: Discretisation) -> bool:
    return disc.parts.get("displacement") is not None


def sample(disc: Discretisation, part: str, points: np.ndarray) -> np.ndarray:
    """The state's `part` at `points` (scaled reference coordinates, every rank the same),
    one row per point; each point evaluated on the rank owning a cell that holds it."""
    msh = disc.mesh.mesh
    f = disc.state.sub(disc.parts[part]).collapse()
    if "line_tree" not in disc.compiled:
        disc.compiled["line_tree"] = geometry.bb_tree(msh, msh.topology.dim)
    candidates = geometry.compute_collisions_points(disc.compiled["line_tree"], points)
    colliding = geometry.compute_colliding_cells(msh, candidates, points)
    size = int(np.prod(f.ufl_shape)) if f.ufl_shape else 1
    values = np.full((len(points), size), np.nan)
    owned = msh.topology.index_map(msh.topology.dim).size_local
    # A point on a partition boundary is in cells of several ranks: any owned one will do.
    cell_of = {i: next((c for c in colliding.links(i) if c < owned), None)
               for i in range(len(points))}
    found = [i for i, c in cell_of.items() if c is not None]
    if found:
        cells = np.array([cell_of[i] for i in found], dtype=np.int32)
        values[found] = f.eval(points[found], cells).reshape(len(found), -1)
    every = msh.comm.allgather(values)
    out = every[0].copy()
    for other in every[1:]:
        missing = np.isnan(out[:, 0])
        out[missing] = other[missing]
    return out


def spanwise_profiles(disc: Discretisation) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """[(x (m), y (m), deflection into the channel (m))] across the roof's underside at each
    station."""
    d, s = disc.domain.dims, disc.scales.length
    y = np.linspace(*facet_extent(disc.mesh, Marker.INLET, axis=1), POINTS)  # the width
    xs = [-d.L / 2 + f * d.L for f in STATIONS]
    pts = np.vstack([np.column_stack([np.full(POINTS, x), y, np.full(POINTS, d.H)])
                     for x in xs])
    u = sample(disc, "displacement", pts).reshape(len(xs), POINTS, -1)  # one pass, all lines
    return [(x * s, y * s, -u[k, :, 2] * s) for k, x in enumerate(xs)]


def pressure_along(disc: Discretisation) -> tuple[np.ndarray, np.ndarray]:
    """(x (m), pressure (Pa)) on the centre line, mid-height, from the inlet to the outlet."""
    d, s = disc.domain.dims, disc.scales.length
    x = np.linspace(-(d.Lu + d.L / 2), d.L / 2 + d.Ld, ALONG_POINTS)
    pts = np.column_stack([x, np.zeros_like(x), np.full_like(x, d.H / 2)])
    p = sample(disc, "pressure", pts)[:, 0] * disc.pressure_unit * disc.scales.stress
    removed = disc.coefficients.poiseuille_drop_value(disc.domain.removed_downstream)
    return x * s, p + removed * disc.scales.stress
