"""The discretisation error estimate of a run: the same scene solved again on a mesh with every
cell twice as large, and Richardson's estimate of the fine mesh's error from the two,

    e_h = |Q_h - Q_2h| / (2^p - 1),

with p the order the device's family shows when its cells are halved (Device.order, measured
by benchmarks/error_estimate.py). Chosen over a dual-weighted residual estimate because it
covers every reported quantity at once (max deflection and min gap are maxima of a trace,
drag and lift boundary integrals, displacement_A a point value: each would need its own adjoint
solve), costs one solve with a quarter (2D) or an eighth (3D) of the unknowns, and is exactly
zero where both meshes represent the solution exactly (Poiseuille, Couette flow). Its weakness
is the assumed order: where a family is not yet in its asymptotic range the estimate is off by
the ratio of the true to the assumed factor (docs/error_estimate.md has the measured ratios).
"""

from __future__ import annotations

import logging
import math
import time

from mpi4py import MPI

from fsi.devices import Device, device_for
from fsi.devices.base import without_mesh_advice
from fsi.report.observables import observables
from fsi.scene import CONTINUABLE, Scene, SceneError, apply_overrides, at_sweep_value
from fsi.solve import build, solve_scene
from fsi.solve.continuation import ContinuationError
from fsi.solve.snes import PETScError

log = logging.getLogger(__name__)

# The quantities estimated, where the run reports them (and displacement_<probe>_x/_y).
QUANTITIES = ("max_deflection", "max_outward_deflection", "min_gap", "pressure_drop",
              "flow_rate", "drag", "lift")
# The bulge out of the channel is estimated where it is an answer (a roof the flow lifts), not
# where it is at most this fraction of a wall pushed in (the tails of its deflected shape);
# nor is the deflection into it where it is at most this fraction of the bulge (a shallow
# channel's roof: 1e-11 m of round-off beside a 5 um bulge, its "error" 30 %).
MINOR_BULGE = 0.1
# solver.error_estimate = "auto" estimates where the coarse solve is predicted to cost at
# most this fraction of the run's own build and solve, or at most AUTO_SECONDS: a short run
# (a 2D demo's coarse solve takes 0.1-0.6 s, 28-38 % of its run) gets its error bars at a
# cost nobody waits for, and whether it does no longer hangs on its timing's noise or on
# whether its forms were compiled in this run (the paper scene: 23 % predicted with them
# compiled, 30-35 % with them cached).
AUTO_LIMIT = 0.3
AUTO_SECONDS = 1.0
# The integer cell counts that set a device's cell sizes (every device reads membrane_cells).
CELL_COUNTS = ("membrane_cells", "fluid_cells", "plane_cells", "length_cells", "wake_cells")


def estimated_keys(row: dict) -> list[str]:
    return [k for k in row if k in QUANTITIES or (k.startswith("displacement_")
                                                  and k[-2:] in ("_x", "_y"))]


def coarser(scene: Scene, device: Device) -> tuple[Scene | None, str]:
    """The scene on a mesh with every cell twice as large, or None and why there is none:
    one refinement less, or (at mesh.refinement = 0) the cell counts halved. An odd count
    n > 1 becomes n // 2, cells 2n/(n - 1) times as large (3 layers: 1): Richardson's
    factor for 2 then over-states that direction's share of the error (by (9 - 1)/(4 - 1) at
    order 2 from 3 cells to 1, 1.75 from 5 to 2), where the error's parts share a sign,
    which makes the estimate conservative rather than impossible. A count of 1 (a single
    layer through a wall or a shallow channel's height) cannot be halved: it is kept, and the
    estimate is then of the other directions' error alone (unhalved() names them; the
    estimate says so). Where every count is 1 there is no coarser mesh."""
    m = scene.mesh
    if not device.coarsens:
        return None, f"the {device.name} device's mesh is fixed (no coarser mesh to compare)"
    if m.refinement > 0:
        return apply_overrides(scene, {"mesh.refinement": m.refinement - 1}), ""
    counts = _counts(scene, device)
    kept = unhalved(scene, device)
    if kept and len(kept) == len([k for k in counts if k != "wake_cells"]):
        return None, (f"{kept[0]} = 1 at mesh.refinement = 0: no mesh with any cell "
                      "twice as large (give it 2 or more cells, or refine once)")
    return apply_overrides(scene, {f"mesh.{k}": getattr(m, k) // 2 for k in counts
                                   if f"mesh.{k}" not in kept}), ""


def _counts(scene: Scene, device: Device) -> list[str]:
    return [k for k in CELL_COUNTS if device.reads(f"mesh.{k}", scene)]


def unhalved(scene: Scene, device: Device) -> list[str]:
    """The cell-count keys coarser() keeps because they are 1 (at mesh.refinement = 0): the
    directions whose share of the error the estimate leaves out."""
    if scene.mesh.refinement > 0:
        return []
    # (A wake box of 1 cell is no box: it halves to none, as the far field's cells do.)
    return [f"mesh.{k}" for k in _counts(scene, device)
            if getattr(scene.mesh, k) == 1 and k != "wake_cells"]


def left_out(kept: list[str]) -> str:
    """The words for what an estimate with these counts kept (unhalved()) leaves out."""
    return f"{', '.join(kept)} = 1 not halved: that direction's share of the error is not in it"


def runnable_coarser(scene: Scene, device: Device) -> tuple[Scene | None, str]:
    """coarser(), and None with why when its device refuses the coarse scene."""
    coarse, why = coarser(scene, device)
    if coarse is None:
        return None, why
    try:
        device_for(coarse)
    except SceneError as err:
        return None, f"the coarse mesh is refused: {err}"
    return coarse, ""


def mesh_settings(scene: Scene, device: Device) -> dict:
    """The mesh keys that set the scene's cell sizes, with their values."""
    keys = ["mesh.refinement"] + [f"mesh.{c}" for c in CELL_COUNTS]
    return {k: scene.get(k) for k in keys if device.reads(k, scene)}


# A quantity below this fraction of its natural size (the length, stress, flux and force
# scales of the scene) is zero to the Newton tolerance on both meshes: it has no relative
# error to estimate (the Couette cell's deflection, 1e-14 m in a 1 m cell).
ZERO = 1e-9


def bulges(row: dict) -> bool:
    """The wall bulges out of the channel (its bulge an answer, estimated), not in."""
    return (row.get("max_outward_deflection") or 0.0) > MINOR_BULGE * abs(
        row.get("max_deflection") or 0.0)


def minor(row: dict) -> tuple[str, ...]:
    """The deflection the estimate leaves out: the bulge where the wall is pushed in, the
    push where the wall only bulges."""
    if not bulges(row):
        return ("max_outward_deflection",)
    inward = abs(row.get("max_deflection") or 0.0)
    return ("max_deflection",) if inward <= MINOR_BULGE * row["max_outward_deflection"] else ()


def natural_sizes(scene: Scene, device: Device, dim: int) -> dict:
    """Each quantity's natural size: what ZERO is relative to."""
    s = device.scales(scene, device.physics(scene))
    flux = s.velocity * s.length ** (dim - 1)
    return {"max_deflection": s.length, "max_outward_deflection": s.length,
            "min_gap": s.length, "pressure_drop": s.stress,
            "flow_rate": flux, "drag": s.stress * s.length, "lift": s.stress * s.length}


def richardson(fine: dict, coarse: dict, order: float, sizes: dict | None = None,
               skip: tuple[str, ...] = ()) -> dict:
    """{"relative": {q: e/|Q_h|}, "absolute": {q: e}, "coarse": {q: Q_2h}} for the
    quantities both rows have but `skip`; a quantity zero on both meshes (no flow, no body;
    below ZERO of its natural size in `sizes`, displacements of the length's) is left out."""
    factor = 2.0**order - 1.0
    absolute, relative, values = {}, {}, {}
    sizes = sizes or {}
    for q in estimated_keys(fine):
        a, b = fine.get(q), coarse.get(q)
        if a is None or b is None:
            continue
        tiny = ZERO * sizes.get(q, sizes.get("max_deflection", 0.0))
        if abs(a) <= tiny and abs(b) <= tiny:
            continue
        if q in skip:
            continue
        e = abs(a - b) / factor
        absolute[q], values[q] = e, b
        relative[q] = e / abs(a) if a != 0.0 else math.inf
    return {"relative": relative, "absolute": absolute, "coarse": values}


def predicted_fraction(device: Device, scene: Scene, coarse: Scene, run_time: float,
                       dim: int) -> float:
    """The coarse solve's cost over the run's own build and solve, predicted from the two
    meshes' cell counts (cost grows as cells^1.1, measured: docs/performance.md) plus the
    fixed cost of a build (gmsh, forms) of about 0.05 s."""
    if device.cells is not None:
        fine_cells = device.cells(scene)
        coarse_cells = device.cells(coarse)
        ratio = ((coarse_cells.fluid + coarse_cells.solid)
                 / max(fine_cells.fluid + fine_cells.solid, 1.0))
    else:
        ratio = 0.5**dim
    return (run_time * ratio**1.1 + 0.05) / max(run_time, 1e-9)


def decide(mode: str, device: Device, scene: Scene, run_time: float, dim: int
           ) -> tuple[Scene | None, str]:
    """The coarse scene to solve, or None and why no estimate is made."""
    if mode == "off":
        return None, "solver.error_estimate = 'off'"
    coarse, why = runnable_coarser(scene, device)
    if coarse is None:
        return None, why
    if mode == "auto":
        share = predicted_fraction(device, scene, coarse, run_time, dim)
        if share > AUTO_LIMIT and share * run_time > AUTO_SECONDS:
            return None, (f"the coarse solve would cost about {share:.0%} of this run's "
                          f"(solver.error_estimate = 'auto' spends at most {AUTO_LIMIT:.0%}, "
                          f"or {AUTO_SECONDS:g} s); set solver.error_estimate = 'on' to have it")
    return coarse, ""


def coarse_rows(coarse: Scene, values: list, comm: MPI.Comm, initial=None, solved=None
                ) -> tuple[list[dict], int]:
    """The observables of the coarse scene at the run's sweep values (one row for a single
    solve), solved as the run solved them (a single solve from `initial`, the fine mesh's
    solution, where given), and the coarse mesh's unknowns. solved(solver): called with
    the coarse solver of a single solve or a continuation once it has solved. The coarse
    mesh is built without the device's advice on it (that is for the run's own mesh)."""
    with without_mesh_advice():
        return _coarse_rows(coarse, values, comm, initial, solved)


def _coarse_rows(coarse: Scene, values: list, comm: MPI.Comm, initial, solved
                 ) -> tuple[list[dict], int]:
    sw = coarse.sweep
    rows: list[dict] = []

    def keep(value, report, iterations, solver):
        rows.append({"value": value, "dofs": solver.dofs, **observables(solver.disc)})

    if sw.parameter and sw.parameter not in CONTINUABLE:  # a new mesh per value
        for value in values:
            solver = build(at_sweep_value(coarse, value), comm)
            try:
                solve_scene(solver, lambda v, r, i, s=solver, value=value: keep(value, r, i, s))
            finally:
                solver.problem.destroy()
        return rows, rows[-1]["dofs"]
    solver = build(coarse, comm)
    try:
        solve_scene(solver, lambda v, r, i: keep(v, r, i, solver),
                    values if sw.parameter else None,
                    initial=None if sw.parameter else initial)
        if solved is not None:
            solved(solver)
    finally:
        solver.problem.destroy()
    return rows, solver.dofs


def coarse_first(scene: Scene, comm: MPI.Comm, dim: int) -> dict | None:
    """A single 3D solve's error estimate solved first: {"rows", "dofs", "time_s"} of the
    coarse mesh (the estimate's `previous`) and "state", its solution, which is the fine
    solve's first guess (Newton on the wide membrane's demo mesh then takes 4 iterations
    where it takes 8 from rest, docs/error_estimate.md). It pays for itself there: the whole
    command took less CPU with the estimate than without it (31.2 against 43.3 s), so 'auto'
    makes it in 3D whatever its share, and 'off' too, as the fine solve's first guess alone
    (the demo 11.9 against 22.9 s, a 20-um plate 28 against 190 s: docs/error_estimate.md).
    None where none is to be made (a sweep, 2D, a target error, no coarser mesh) or the
    coarse solve fails (the estimate then tries it again after the run, from the fine
    solution)."""
    if scene.sweep.parameter or dim != 3 or scene.solver.target_error:
        return None
    coarse, _ = runnable_coarser(scene, device_for(scene))
    if coarse is None:
        return None
    t0, kept = time.perf_counter(), {}
    try:
        rows, dofs = coarse_rows(coarse, [None], comm,
                                 solved=lambda solver: kept.update(state=solver.disc.state))
    except (ContinuationError, PETScError, RuntimeError) as err:
        log.info("the coarse mesh's solve failed (%s); the fine mesh solves from rest", err)
        return None
    return {"rows": [{**row, "dofs": dofs} for row in rows], "dofs": dofs,
            "state": kept["state"], "time_s": time.perf_counter() - t0}


def estimate(scene: Scene, rows: list[dict], comm: MPI.Comm, run_time: float, dim: int,
             dofs: int, previous: list[dict] | None = None, state=None,
             first: dict | None = None) -> dict:
    """The run's error estimate: {"status": "done", "method", "order", "coarse_dofs",
    "time_s", "cost_fraction", "relative", "absolute"} for its last row, and `rows` given
    error_<quantity> (relative) each; or {"status": "off"|"failed", "why"}. `previous`: the
    rows of the coarse scene already solved (refinement to a target), used as they are;
    `state`: the run's solution, the coarse solve's first guess; `first`: the coarse solve
    made before the run (coarse_first)."""
    mode = scene.solver.error_estimate
    if mode == "off":
        made = (f" (its coarse mesh was solved first, {first['time_s']:.3g} s, as the fine "
                "solve's first guess alone)" if first is not None else "")
        return {"status": "off", "why": f"solver.error_estimate = 'off'{made}"}
    if first is not None:
        previous = first["rows"]
    device = device_for(scene)
    if mode == "auto" and scene.solver.target_error:
        mode = "on"  # a target needs the estimate whatever it costs
    # Every rank must decide alike (the coarse solve is collective): the slowest rank's time.
    run_time = comm.allreduce(run_time, op=MPI.MAX)
    if previous:
        coarse, why = coarser(scene, device)
    else:
        coarse, why = decide(mode, device, scene, run_time, dim)
    if coarse is None:
        return {"status": "off", "why": why}
    t0 = time.perf_counter()
    sw = scene.sweep
    values = [r["value"] for r in rows] if sw.method == "natural" else [rows[-1]["value"]]
    try:
        if previous:
            got = previous if sw.method == "natural" else previous[-1:]
            coarse_dofs = previous[-1].get("dofs")
        elif sw.parameter and sw.method == "arclength":
            coarse = apply_overrides(coarse, {"sweep.method": "natural",
                                              "sweep.values": [sw.values[0], sw.values[-1]]})
            got, coarse_dofs = coarse_rows(coarse, [sw.values[0], sw.values[-1]], comm)
            got = got[-1:]
        else:
            got, coarse_dofs = coarse_rows(coarse, values, comm, state)
    except (ContinuationError, PETScError, RuntimeError) as err:
        return {"status": "failed", "why": f"the coarse mesh's solve failed: {err}"}
    order = device.convergence_order(scene)
    sizes = natural_sizes(scene, device, dim)
    # Decided once for the run (by the summary's row), so that a sweep's rows have the same
    # error columns.
    skip = minor(rows[-1])
    pairs = [(fine, richardson(fine, c, order, sizes, skip))
             for fine, c in zip(rows[-len(got):], got)]
    last = pairs[-1][1]  # the last row's is the summary's
    # A quantity zero on both meshes at some values (the deflection before the load): its
    # error there is zero, so that every row has every column of sweep.csv.
    estimated = list(dict.fromkeys(q for _, est in pairs for q in est["relative"]))
    for fine, est in pairs:
        fine.update({f"error_{q}": est["relative"].get(q, 0.0) for q in estimated})
    elapsed = time.perf_counter() - t0 + (first["time_s"] if first is not None else 0.0)
    came = ("a coarse solve, made first (the fine solve's first guess)" if first is not None
            else "the previous refinement level" if previous else "a coarse solve")
    return {"status": "done", "method": "richardson", "order": order, "coarse_from": came,
            "coarse_mesh": mesh_settings(coarse, device),
            "unhalved": unhalved(scene, device),
            "coarse_dofs": coarse_dofs, "dofs": dofs, "time_s": elapsed,
            "cost_fraction": elapsed / max(run_time, 1e-9), **last}


def describe(est: dict) -> str:
    """One line for the log."""
    if est.get("status") != "done":
        return f"no error estimate: {est.get('why')}"
    parts = [f"{q.replace('_', ' ')} {e:.1e}" for q, e in est["relative"].items()]
    against = ("against the previous level" if est["coarse_from"].startswith("the previous")
               else f"coarse solve {est['time_s']:.2f} s = {est['cost_fraction']:.0%} of the run")
    partial = f"; {left_out(est['unhalved'])}" if est.get("unhalved") else ""
    return (f"estimated relative discretisation error (Richardson, order {est['order']:g}, "
            f"{against}{partial}): " + ", ".join(parts))
