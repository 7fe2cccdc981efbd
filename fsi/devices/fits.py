"""Whether a scene's mesh and solve fit this machine, judged before gmsh runs: refused (one
line naming the keys and the estimate) where they would not, or where the cells are finer than
gmsh meshes. Without it a mesh.refinement of 12 meshes for hours, then runs out of memory.

The device counts its cells (Device.cells, fsi.devices.sizes); the unknowns per cell follow
from the spaces the physics solves (Taylor-Hood: P2 vectors v and u, P1 pressures p and pi),
and memory from the least bytes per unknown measured. Estimated against built meshes
(estimate / actual; tests/test_sizes.py keeps them within a factor 2):
                                          cells                  unknowns
  2D channel, default                  463 / 657 (0.71)      4,170 / 6,464 (0.65)
  2D channel, refinement 1           1,853 / 2,160 (0.86)   16,680 / 20,456 (0.82)
  2D channel, refinement 2           7,413 / 8,085 (0.92)   66,721 / 74,786 (0.89)
  2D channel, refinement 3          29,654 / 31,704 (0.94) 266,885 / 289,342 (0.92)
  2D channel, no flow (the wall)       463 / 657 (0.71)        793 / 1,373 (0.58)
  3D channel demo                      727 / 1,008 (0.72)    6,062 / 11,982 (0.51)
  3D channel demo, refinement 1      5,820 / 6,504 (0.89)   48,497 / 65,890 (0.74)
  3D channel demo, 20 plane cells   11,639 / 12,372 (0.94)  96,995 / 130,204 (0.74)
  3D membrane demo (hexahedra)       2,035 / 2,128 (0.96)   50,878 / 69,228 (0.73)
  3D membrane demo (tetrahedra)     10,642 / 10,920 (0.97)  44,341 / 59,460 (0.75)
  Turek & Hron FSI1 demo             8,585 / 10,523 (0.82)  72,974 / 91,133 (0.80)
  Couette demo, refinement 2        35,472 / 35,678 (0.99) 319,252 / 326,228 (0.98)
Both are under: the boundary cells of coarse meshes, and the nodes of 3D meshes with few
layers through t and H, are more than a large mesh's per cell; they close in as meshes grow.
With the least bytes per unknown measured, a scene refused does not fit.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import os
from dataclasses import dataclass

from mpi4py import MPI

from fsi.scene import (
    CONTINUABLE,
    Geometry,
    Mesh,
    Scene,
    SceneError,
    apply_overrides,
    at_sweep_value,
    from_dict,
)
from fsi.scene.physics import wall_has_pressure

log = logging.getLogger(__name__)


# Nodes per cell of the P1 and P2 elements in a large mesh, from Euler's relation: a
# triangulation has about C/2 vertices and 3C/2 edges; quadrilaterals C vertices, 2C edges
# and an interior node each; an extruded one of tetrahedra (three per prism) C/6 vertices and
# 7C/6 edges; hexahedra C vertices, 3C edges, 3C faces, and one interior node each.
NODES = {"triangle": (0.5, 2.0), "quadrilateral": (1.0, 4.0), "tetrahedron": (1 / 6, 4 / 3),
         "hexahedron": (1.0, 8.0)}
DIMENSION = {"triangle": 2, "quadrilateral": 2, "tetrahedron": 3, "hexahedron": 3}


def unknowns(scene: Scene, physics, cells) -> float:
    """Unknowns of the scene's solve on those cells, as fsi.discretisation lays them out."""
    p1, p2 = NODES[cells.kind]
    vector = DIMENSION[cells.kind] * p2
    pi = p1 if wall_has_pressure(scene.wall.model) else 0.0
    if physics.wall in ("membrane", "beam"):  # on the fluid: v, p, u and one P2 scalar
        return cells.fluid * (2 * vector + p1 + p2)
    if physics.fluid and physics.solid:  # every field on every cell (pinned where unused)
        return (cells.fluid + cells.solid) * (2 * vector + p1 + pi)
    if physics.solid:
        return cells.solid * (vector + pi)
    return cells.fluid * (vector + p1)


# Peak memory per unknown beyond the process's own (peak RSS less PROCESS, one rank), the
# least measured of each kind, so that a refusal is certain (docs/performance.md):
#   2D MUMPS: 5.3 kB (258k unknowns, 1.55 GB; 289k, 1.77 GB);
#   2D iterative: at least 6.3 kB (2.0 GB at 289k, refinement 3, still solving after 38 min);
#   3D MUMPS: the plate 14.2 kB (516k, 7.5 GB), the coupled channel 30 kB (206k, 6.5 GB);
#   3D iterative: the plate 4.4 kB (59k, 0.44 GB), the coupled channel 15.7 kB (206k, 3.4 GB).
BYTES_PER_UNKNOWN = {(2, "direct"): 5.3e3, (2, "iterative"): 6.3e3, (3, "direct"): 14e3,
                     (3, "iterative"): 4.4e3}
PROCESS = 170e6  # per rank: Python, dolfinx, PETSc and the compiled forms of a tiny run
# The mesh alone (gmsh on rank 0, then dolfinx): 0.83 kB per cell, measured by `fsi mesh` of
# the 2D channel at mesh.refinement = 5 (504k cells, 589 MB peak).
BYTES_PER_CELL = 0.8e3
# gmsh cannot place nodes much closer than double precision allows: the 2D channel with
# mesh.corner_factor = 1e11 (corner cells 1.4e-13 of its length) meshes in 3 s, 3e11 (4.5e-14)
# in 10 s, 1e12 (1.4e-14) did not finish in 60 s. Finer cells than this are refused.
SMALLEST = 1e-13


@dataclass(frozen=True)
class Estimate:
    cells: float
    unknowns: float
    need: float  # peak bytes of the whole job (all ranks; rank 0 alone for meshing)
    smallest: float  # smallest cell size over the model's extent


def estimate(device, scene: Scene, solving: bool = True, ranks: int = 1) -> Estimate:
    cells = device.cells(scene)
    n = unknowns(scene, device.physics(scene), cells)
    dim = DIMENSION[cells.kind]
    total = cells.fluid + cells.solid
    need = (ranks * PROCESS + n * BYTES_PER_UNKNOWN[dim, scene.solver.linear_solver]
            if solving else PROCESS + total * BYTES_PER_CELL)
    return Estimate(total, n, need, cells.smallest)


def machine_memory() -> tuple[float, float]:
    """(total, available) bytes of this machine: /proc/meminfo's MemTotal and MemAvailable,
    within a cgroup's memory.max; infinite where neither can be read."""
    info = {}
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                name, _, value = line.partition(":")
                info[name] = float(value.split()[0]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    total = info.get("MemTotal", math.inf)
    available = info.get("MemAvailable", total)
    try:
        with open("/sys/fs/cgroup/memory.max") as f:
            limit = f.read().strip()
        if limit != "max":
            total, available = min(total, float(limit)), min(available, float(limit))
    except (OSError, ValueError):
        pass
    return total, available


def ranks_here(comm: MPI.Comm) -> int:
    """Ranks sharing this machine: what Open MPI or MPICH say, else all of them."""
    for name in ("OMPI_COMM_WORLD_LOCAL_SIZE", "MPI_LOCALNRANKS"):
        if os.environ.get(name, "").isdigit():
            return int(os.environ[name])
    return comm.size


def _bytes(n: float) -> str:
    return f"{n / 1e12:.3g} TB" if n >= 1e12 else f"{n / 1e9:.3g} GB"


def run_scenes(scene: Scene) -> list[Scene]:
    """The scenes a run meshes: one per value of a sweep that needs a new mesh per value."""
    sw = scene.sweep
    if sw.parameter and sw.parameter not in CONTINUABLE:
        return [at_sweep_value(scene, value) for value in sw.values]
    return [scene]


def _culprits(device, scene: Scene, score) -> list[str]:
    """The size keys the device reads, set away from their defaults, without which `score`
    (larger: worse) would fall by more than half."""
    default = from_dict({})
    keys = [f"{section}.{f.name}" for section, cls in (("mesh", Mesh), ("geometry", Geometry))
            for f in dataclasses.fields(cls) if f.type in ("int", "float")]
    given = score(scene)
    out = []
    for key in keys:
        if not device.reads(key) or scene.get(key) == default.get(key):
            continue
        try:
            if score(apply_overrides(scene, {key: default.get(key)})) < given / 2:
                out.append(key)
        except SceneError:
            continue  # the default is not valid with the rest of this scene
    return out


def check(device, scene: Scene, comm: MPI.Comm = MPI.COMM_WORLD, solving: bool = True) -> None:
    """Refuse (SceneError, one line naming the keys and the estimate) a scene whose mesh is
    finer than gmsh resolves, or whose solve (`solving`; else the mesh alone) would need more
    memory than this machine has; warn (rank 0) where it needs more than is free now."""
    if device.cells is None:
        return
    ranks = comm.size if solving else 1

    def need(s: Scene) -> float:
        return estimate(device, s, solving, ranks).need

    def fineness(s: Scene) -> float:
        return 1.0 / estimate(device, s).smallest

    runs = run_scenes(scene)
    finest = max(runs, key=fineness)
    if fineness(finest) > 1.0 / SMALLEST:
        raise SceneError(f"{_named(device, scene, finest, fineness)}: cells of "
                         f"{1.0 / fineness(finest):.2g} of the model's size, finer than gmsh "
                         f"meshes in double precision (about {SMALLEST:g} of it)")
    largest = max(runs, key=need)
    e = estimate(device, largest, solving, ranks)
    share = ranks_here(comm) / comm.size if solving else 1.0  # of the job, on this machine
    what = (f"about {e.cells:.2g} cells and {e.unknowns:.2g} unknowns, a solve of about "
            f"{_bytes(e.need * share)}" if solving else
            f"about {e.cells:.2g} cells, a mesh of about {_bytes(e.need)}")
    total, available = machine_memory()
    if e.need * share > total:
        raise SceneError(f"{_named(device, scene, largest, need)}: {what} (estimated from the "
                         f"cell sizes), more than this machine's {_bytes(total)}")
    if e.need * share > available and comm.rank == 0:
        log.warning("%s (estimated from the cell sizes), more than the %s of memory free now",
                    what, _bytes(available))


def _named(device, scene: Scene, worst: Scene, score) -> str:
    """"scene key(s) ..." naming what makes `worst`, one of the run's scenes, too large or too
    fine: a swept key by its sweep."""
    sw = scene.sweep
    keys = _culprits(device, worst, score) or [k for k in ("mesh.refinement",)
                                               if device.reads(k)]
    said = [f"'sweep.values' = {sw.values!r} ({k} = {worst.get(k)!r})"
            if worst is not scene and k == sw.parameter else f"'{k}' = {worst.get(k)!r}"
            for k in keys]
    return f"scene key{'s' if len(said) > 1 else ''} {', '.join(said)}"
