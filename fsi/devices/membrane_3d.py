"""The paper's Sec. II.B membrane: a plate L x W x t clamped on its four side faces, pressure on
top, no fluid."""

from __future__ import annotations

import logging
import math

from mpi4py import MPI

from fsi.devices.base import (MESH_ADVICE, Device, Domain, cell_type, scaled_dims,
                              size_factor)
from fsi.devices.sizes import TETS_PER_PRISM, Cells, graded_cells, triangles
from fsi.scene import Scene
from fsi.scene.physics import Scales
from geometry import (Marker, build_membrane_3d, build_membrane_3d_hex,
                      build_membrane_3d_power, power_plan)

log = logging.getLogger(__name__)

# Its cells where the scene leaves them to the device (mesh.cell_type = 'auto'): measured on
# the clamped plate, graded hexahedra converge at order 1.5-3 (by their grading), tetrahedra
# at 1.
CELLS = "hexahedron"

# The longer side's cells are at most this many times h (its middle varies slowly).
LONG_ASPECT = 4.0
# The same for the power grading, relative to the shorter side's middle cells: measured on the
# wide membrane (W = 6 mm, 12 plane cells, 3 layers), 4 gave +0.12 % from the 2D plane-strain
# deflection (a fourfold jump in size where the end zones meet the middle), 2 and 1 -0.088 %.
POWER_LONG_ASPECT = 2.0


def build(scene: Scene, scales: Scales, comm: MPI.Comm) -> Domain:
    """mesh.plane_cells across the shorter side, mesh.membrane_cells layers through t; with
    hexahedra the cells shrink toward the clamped edges: mesh.edge_factor times
    (mesh.edge_grading = 'geometric') or by the power map of mesh.grading_exponent ('power')."""
    g, m, s = scene.geometry, scene.mesh, scales.length
    dims = scaled_dims(scene, scales)
    h = min(g.L, g.W) / s / m.plane_cells
    if power_graded(scene):  # refinement doubles the cells: nested
        _warn_coarse_edges(scene)
        mesh = build_membrane_3d_power(dims.L, g.W / s, dims.t, half_cells(scene),
                                       m.grading_exponent, m.membrane_cells, m.refinement,
                                       POWER_LONG_ASPECT, comm=comm)
    elif cell_type(scene, CELLS) == "hexahedron":  # refinement splits the graded cells: nested
        mesh = build_membrane_3d_hex(dims.L, g.W / s, dims.t, h, h / m.edge_factor,
                                     m.membrane_cells, m.refinement, LONG_ASPECT,
                                     comm=comm)
    else:
        mesh = build_membrane_3d(dims.L, g.W / s, dims.t, h * size_factor(scene),
                                 m.membrane_cells * 2**m.refinement, comm)
    return Domain(DEVICE, dims, mesh)


def power_graded(scene: Scene) -> bool:
    return (cell_type(scene, CELLS) == "hexahedron"
            and scene.mesh.edge_grading == "power")


# Measured on the thin clamped plate (t/a = 0.02, nu = 0.5, 3 layers): power-graded end
# cells of 0.69 t, 0.39 t and 0.25 t give -1.20, -0.51 and -0.27 % against plate theory.
# Coarser than EDGE_CELL_PER_T is said, with the plane cells that give ADVISED_EDGE_CELL_PER_T.
EDGE_CELL_PER_T = 0.5
ADVISED_EDGE_CELL_PER_T = 0.25


def end_cell(scene: Scene) -> float:
    """The power grading's cell at the clamped edges (m): (min(L, W) / 2) / n^beta."""
    g, m = scene.geometry, scene.mesh
    n = half_cells(scene) * 2**m.refinement
    return 0.5 * min(g.L, g.W) / n**m.grading_exponent


def _warn_coarse_edges(scene: Scene) -> None:
    """The clamped edges carry bending boundary layers about t wide: the power grading's end
    cells follow the plane cells, not t, so a thinner wall can leave them coarse. Said of the
    run's own mesh only (not of the error estimate's coarser copy: MESH_ADVICE)."""
    g, m = scene.geometry, scene.mesh
    edge = end_cell(scene)
    if MESH_ADVICE.get() and edge > EDGE_CELL_PER_T * g.t:
        n = (0.5 * min(g.L, g.W) / (ADVISED_EDGE_CELL_PER_T * g.t)) ** (1 / m.grading_exponent)
        need = 2 * math.ceil(n / 2**m.refinement)
        log.warning("mesh.plane_cells = %d: the cells at the clamped edges are %.3g t across "
                    "(t = geometry.t = %g m), more than %g t: the bending boundary layers there "
                    "are under-resolved (the thin plate 1.2 %% low at 0.69 t); mesh.plane_cells "
                    "= %d gives %g t", m.plane_cells, edge / g.t, g.t, EDGE_CELL_PER_T, need,
                    ADVISED_EDGE_CELL_PER_T)


def half_cells(scene: Scene) -> int:
    """The power grading's cells over each half of the shorter side (plane_cells rounded up to
    an even count: the middle has a node)."""
    return max(1, -(-scene.mesh.plane_cells // 2))


def cells(scene: Scene) -> Cells:
    """The plate's cells: its plan's (uniform triangles, or hexahedra graded toward the
    clamped edges, the longer side's cells up to LONG_ASPECT times longer) times the layers
    through t; three tetrahedra a prism."""
    g, m = scene.geometry, scene.mesh
    L, W, t = g.L / g.H, g.W / g.H, g.t / g.H
    h = min(L, W) / m.plane_cells
    layers = m.membrane_cells * 2**m.refinement
    if power_graded(scene):
        n, k = half_cells(scene), 2**m.refinement
        _, middle = power_plan(L, W, n, m.grading_exponent, POWER_LONG_ASPECT)
        plan = (2 * n * k) * ((2 * n + middle) * k)
        return Cells(fluid=0.0, solid=plan * layers, kind="hexahedron",
                     smallest=min(end_cell(scene) / g.H, t / layers) / max(L, W))
    if cell_type(scene, CELLS) == "hexahedron":
        short, long_ = min(L, W), max(L, W)
        plan = (graded_cells(short, h, h / m.edge_factor)
                * graded_cells(long_, h * min(LONG_ASPECT, long_ / short), h / m.edge_factor)
                * 4**m.refinement)
        return Cells(fluid=0.0, solid=plan * layers, kind="hexahedron",
                     smallest=min(h / m.edge_factor / 2**m.refinement, t / layers) / max(L, W))
    h *= size_factor(scene)
    return Cells(fluid=0.0, solid=triangles(L * W, h) * layers * TETS_PER_PRISM,
                 kind="tetrahedron", smallest=min(h, t / layers) / max(L, W))


def _unread(scene: Scene) -> dict[str, str]:
    if cell_type(scene, CELLS) != "hexahedron":
        return {}
    if power_graded(scene):
        return {"edge_factor": "the power grading's end cells are set by mesh.plane_cells and "
                               "mesh.grading_exponent"}
    return {"grading_exponent": "it is read with mesh.edge_grading = 'power'"}


DEVICE = Device(
    name="membrane-3d",
    summary="a plate L x W x t clamped on its four sides, pressure on top, no fluid",
    build=build,
    # H is the length scale of the scaled units (and of min_gap).
    geometry_keys=("H", "L", "t", "W"),
    mesh_keys=("plane_cells", "cell_type", "edge_factor", "edge_grading", "grading_exponent"),
    unread=_unread,
    cell_types=("hexahedron", "tetrahedron"),
    roles=(Marker.SOLID, Marker.INTERFACE, Marker.CLAMP, Marker.TOP),
    fluid=False,
    wall_models=("neo-hookean", "saint-venant-kirchhoff"),
    cells=cells,
    # Graded Q2 hexahedra: order 2.0 on the 1 mm square membrane (docs/error_estimate.md;
    # the clamped plate's nested family 1.5-1.7 graded geometrically, 2.8-3.2 by the power
    # map, where 2 keeps the estimate on the safe side: 1.1e-3 against the wide membrane's
    # true 6.7e-4); P2 tetrahedra: 1.0 (docs/performance.md).
    order=lambda scene: 2.0 if cell_type(scene, CELLS) == "hexahedron" else 1.0,
)
