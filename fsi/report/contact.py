"""What a valve's contact with the floor reports (SI units): where and how hard the wall
touches, whether that closes the channel, what still leaks; a sweep's closing pressure.
Collective: call on every rank."""

from __future__ import annotations

import numpy as np
import ufl

from fsi.discretisation import walls
from fsi.discretisation.system import Discretisation
from fsi.fem.conditions import facet_extent
from fsi.report import lines
from geometry import Marker

# What a row (and a run's summary) reports of the contact, when the scene has one.
CONTACT_KEYS = ("contact_length", "contact_area", "contact_width", "contact_force")


# A closed 2D valve whose leakage is above this multiple of its lubrication flow is not
# showing the gap's flow: the mesh does not resolve it. Measured at 24-26 kPa with the
# default 0.5 % gap: the default triangles 27-29 times it, structured columns of 40 cells
# along the membrane 2-3 times, of 80 cells 0.5-0.8 times; the demo's 3 % gap 0.16-1.12.
UNRESOLVED_LEAKAGE = 2.0


def summary_block(last: dict) -> dict:
    """A run's contact in its summary, from its last row: closed as a truth value, and the
    leakage, the flow rate through the closed valve (None while it is open), with its
    lubrication flow in 2D."""
    if "closed" not in last:
        return {}
    closed = bool(last["closed"])
    return {**{k: last[k] for k in CONTACT_KEYS if k in last}, "closed": closed,
            "leakage": last.get("flow_rate") if closed else None,
            **({"lubrication_flow": last["lubrication_flow"]}
               if closed and "lubrication_flow" in last else {})}


def lubrication_flow(row: dict, viscosity: float) -> float | None:
    """2D, a valve with flow: the flow (m^2/s) its contact lets through as lubrication flow,
    g^3 dp / (12 eta l), with the row's smallest gap g over its contact length l and its
    whole pressure drop dp across it; 0 while open. The rest of the channel only adds
    resistance and in contact the gap is below the touching distance (1.05 times the contact
    gap), so a closed valve leaks less than about 1.05^3 times this. None in 3D and without
    flow."""
    if "contact_length" not in row or not row.get("pressure_drop"):
        return None
    if not row.get("closed"):
        return 0.0
    return (row["min_gap"] ** 3 * abs(row["pressure_drop"])
            / (12.0 * viscosity * row["contact_length"]))


def unresolved_leakage(row: dict) -> str | None:
    """Why a closed 2D valve's leakage in `row` (with lubrication_flow) is not the gap's
    flow, or None where it may be."""
    bound = row.get("lubrication_flow")
    if not bound or abs(row["flow_rate"]) <= UNRESOLVED_LEAKAGE * bound:
        return None
    return (f"the leakage {abs(row['flow_rate']):.3g} m^2/s is "
            f"{abs(row['flow_rate']) / bound:.0f} times the lubrication flow through the "
            f"contact ({bound:.3g} m^2/s; it can be at most about that): the mesh does not "
            "resolve the flow in the contact gap (a larger wall.contact_gap or finer cells "
            "under the wall; docs/valve.md)")


# Said after a 2D valve's run on triangles that closed without an error estimate (measured on
# the valve demo's sweep on triangles, whose coarse mesh stops before closure).
UNCHECKED_LEAKAGE = (
    "the leakage through the closed valve has no error estimate, and it is the least resolved "
    "number of a valve: on demos/valve_2d.toml's sweep on triangles it is 1.5-2 times that of "
    "a mesh with every cell halved (docs/valve.md); compare with mesh.refinement = 1, or the "
    "demo's mesh.cell_type = 'quadrilateral' (within about 2 % of its halved mesh)")
# The same on quadrilaterals (measured on the demo's sweep from 24 to 45 kPa against every cell
# halved: 2.3-10 % with the spine mesh motion and the default 0.5 % gap, the demo's; 1.2-2.3 %
# with a 3 % gap and the neo-Hookean motion at Poisson ratio 0, 4.5-7.1 % at its default 0.2).
UNCHECKED_LEAKAGE_QUADS = (
    "the leakage through the closed valve has no error estimate: on demos/valve_2d.toml's "
    "quadrilaterals (the default 0.5 % gap) it is 2.3-10 % above that of a mesh with every cell "
    "halved (1.2-2.3 % with a 3 % gap; docs/valve.md); compare with mesh.refinement = 1")


def contact_length(disc: Discretisation, X, d) -> float:
    """2D: the reference length (m) of the underside closer to the floor than the contact's
    `touching` distance, from the profile (X, deflection; m, sorted P2 nodes): each triple
    of nodes is one straight edge, whose quadratic gap is solved for where it crosses."""
    s = disc.scales.length
    excess = disc.contact.touching * s - (disc.domain.dims.H * s - d)  # > 0 in contact
    length = 0.0
    for k in range(0, len(X) - 2, 2):
        x, e = X[k:k + 3], excess[k:k + 3]
        if e.max() <= -abs(e[0] - 2 * e[1] + e[2]):  # (no quadratic through them reaches 0)
            continue
        h = x[2] - x[0]
        a = np.polyfit((x - x[0]) / h, e / np.abs(e).max(), 2)  # on [0, 1], well scaled
        ends = [0.0, *sorted(r.real for r in np.roots(a) if r.imag == 0 and 0 < r.real < 1),
                1.0]
        for lo, hi in zip(ends[:-1], ends[1:]):
            if np.polyval(a, 0.5 * (lo + hi)) > 0:
                length += (hi - lo) * h
    return float(length)


def contact_observables(disc: Discretisation, X, d) -> dict:
    """From the membrane profile (X, d): contact_length (2D) or contact_area (3D, both
    halves of a half-width mesh) and contact_width (3D: the largest fraction of a line
    across the width that touches, on contact_patch's grid, so resolved to
    1/(lines.POINTS - 1)), the floor's total force on the wall contact_force (N/m in 2D, N in
    3D) and closed (1 or 0: a row of numbers; 3D: a line across the width all `shut`); {}
    without contact."""
    contact = disc.contact
    if contact is None:
        return {}
    msh = disc.mesh.mesh
    dim = msh.geometry.dim
    u = ufl.split(disc.state)[disc.parts["displacement"]]
    u_s, dA, _ = walls.underside(disc.mesh, u, contact)
    pressure, _ = walls.contact_terms(u_s, disc.coefficients, contact, msh)
    s = disc.scales
    mirror = 2.0 if dim == 3 and disc.domain.half_width else 1.0
    force = disc.integral("contact_force", lambda: pressure * dA)
    out = {"contact_force": force * s.stress * s.length ** (dim - 1) * mirror}
    if dim == 2:
        out["contact_length"] = contact_length(disc, X, d)
        # A plane device is infinitely wide: touching anywhere closes it.
        out["closed"] = float(out["contact_length"] > 0.0)
    else:
        pushed = ufl.conditional(ufl.gt(pressure, 0.0), 1.0, 0.0)
        area = disc.integral("contact_area", lambda: pushed * dA)
        out["contact_area"] = area * s.length**2 * mirror
        # Closing a duct takes a patch across its whole width: a rectangular duct's membrane,
        # held at the side walls, never seals the corners beside them.
        _, _, gap, touching = contact_patch(disc)
        out["contact_width"] = float(touching.mean(axis=1).max())
        out["closed"] = float(shut(disc, gap, touching).all(axis=1).any())
    return out


def shut(disc: Discretisation, gap: np.ndarray, touching: np.ndarray) -> np.ndarray:
    """Where contact_patch's points count as shut: touching; over a rounded floor also no
    deeper than the depth left at the side walls (gap in m), which the clamped edge keeps
    whatever the pressure — that duct is as closed as it can be where the rest touches."""
    floor = disc.domain.floor
    if floor is None:
        return touching
    return touching | (gap <= floor.edge * disc.scales.length * (1.0 + 1e-9))


# Lines across the width along the membrane, on which contact_patch samples the gap.
STATIONS = 41


def contact_patch(disc: Discretisation) -> tuple[np.ndarray, ...]:
    """3D: the distance of the wall's underside to the floor (m) on a grid over the membrane,
    STATIONS lines along the flow by lines.POINTS points across the meshed width: (x (m),
    y (m), gap (m, STATIONS by POINTS), touching (gap within the contact's `touching`
    distance)), x and y the reference positions."""
    d, s = disc.domain.dims, disc.scales.length
    # The underside's own extent: a scene without flow meshes the wall alone (no inlet).
    y = np.linspace(*facet_extent(disc.mesh, Marker.INTERFACE, axis=1), lines.POINTS)
    xs = np.linspace(-d.L / 2, d.L / 2, STATIONS)
    pts = np.vstack([np.column_stack([np.full(len(y), x), y, np.full(len(y), d.H)])
                     for x in xs])
    u = lines.sample(disc, "displacement", pts).reshape(STATIONS, len(y), -1)
    gap = d.H + u[:, :, 2]  # scaled
    if disc.domain.floor is not None:  # below the deformed point
        gap = gap - disc.domain.floor.height(y[None, :] + u[:, :, 1])
    return xs * s, y * s, gap * s, gap <= disc.contact.touching


def patch_csv(disc: Discretisation) -> str:
    """contact_patch as CSV text, with whether each point touches (1) or not (0)."""
    x, y, gap, touching = contact_patch(disc)
    rows = ["x_m,y_m,gap_m,touching"] + [
        f"{x[i]:.10e},{y[j]:.10e},{gap[i, j]:.10e},{int(touching[i, j])}"
        for i in range(len(x)) for j in range(len(y))]
    return "\n".join(rows) + "\n"


def lubrication_leakage(x, y, gap, viscosity: float, pressure_drop: float,
                        mirror: float = 1.0) -> float:
    """The flow (m^3/s) that `pressure_drop` (Pa) drives through the gap field gap[i, j] (m)
    at x[i] along the flow and y[j] across it, as lubrication flow: every line along the flow
    a channel of conductance 1 / int 12 eta / gap^3 dx, the lines side by side (trapezoids
    both ways; mirror 2 for a half width). The closed valve's leakage where the gap is thin."""
    resistance = np.trapezoid(12.0 * viscosity / np.asarray(gap) ** 3, x, axis=0)
    return float(mirror * pressure_drop * np.trapezoid(1.0 / resistance, y))


def closing_pressure(rows: list[dict], parameter: str, touching: float,
                     key: str = "min_gap") -> float | None:
    """The external pressure at which the wall first touches in a sweep of it: where the
    rows' `key` (min_gap, m) reaches `touching`, by inverse interpolation of the rows before
    contact (quadratic through the last three, linear through the last two and the first row
    with contact when fewer), kept between the last row without contact and the first with.
    None if no row touches, or the first already does. (A rounded duct passes its `closure`
    and 0: its min_gap is the clamped edge's until just before the wall touches.)"""
    if parameter != "load.external_pressure":
        return None
    first = next((k for k, row in enumerate(rows) if row.get("contact_force")), None)
    if not first:
        return None
    lo, hi = rows[first - 1]["value"], rows[first]["value"]
    free = rows[max(first - 3, 0):first]
    if len(free) < 3:
        free = rows[first - 1:first + 1]
    gaps = np.array([r[key] for r in free])
    values = np.array([r["value"] for r in free])
    if len(set(gaps)) < len(gaps):
        return float(hi)
    at = np.polyval(np.polyfit(gaps, values, len(free) - 1), touching)
    return float(min(max(at, lo), hi))
