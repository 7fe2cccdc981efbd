"""A device's mesh counted before it is made (Device.cells), from its meshed areas (volumes)
and the cell sizes its gmsh builder is given: what fsi.devices.fits weighs against the
machine before gmsh runs."""

from __future__ import annotations

import math
from dataclasses import dataclass

from fsi.scene.physics import Scales
from geometry.meshing import GRADING_RATIO

# Triangles per unit area of size-h cells (equilateral triangles of side h: area sqrt(3)/4 h^2).
TRIANGLES = 4.0 / math.sqrt(3.0)
# Tetrahedra per prism of an extruded triangulation (gmsh splits each prism into three).
TETS_PER_PRISM = 3


@dataclass(frozen=True)
class Cells:
    """A device's mesh as it would be made: cells of the fluid and of the wall, their kind, and
    the smallest cell size relative to the model's largest extent."""

    fluid: float
    solid: float
    kind: str  # "triangle", "quadrilateral", "tetrahedron" or "hexahedron"
    smallest: float


def lengths_in(length: float) -> Scales:
    """Scales for counting a mesh: lengths in units of `length` (nothing else is used)."""
    return Scales(length=length, stress=1.0, velocity=1.0)


def triangles(area: float, h: float) -> float:
    """Triangles of size h covering `area`."""
    return TRIANGLES * area / h**2


def size_at(distance: float, a: float, b: float, reach: float) -> float:
    """The size a Threshold field grading from a to b over `reach` gives at `distance`."""
    return a + (b - a) * min(distance / reach, 1.0)


def graded(length: float, turning: float, reach: float, a: float, b: float) -> tuple[float, float]:
    """(triangles, area) within `reach` of a boundary of `length` whose size grows linearly
    from a on it to b at `reach` (a gmsh Threshold field on a Distance field). `turning` is
    the angle the boundary turns through on the meshed side (2 pi round a convex body, pi/2
    at a convex corner, 2 pi for a point meshed all round): by Steiner's formula the area at
    distance d grows as (length + turning d) dd, so the count is
        TRIANGLES (length reach / (a b) + turning reach^2 / a^2 F(b / a)),
    F(q) = (ln q + 1/q - 1) / (q - 1)^2 (1/2 at q = 1: uniform cells)."""
    q = b / a
    F = 0.5 - 2.0 * (q - 1.0) / 3.0 if abs(q - 1.0) < 1e-6 else \
        (math.log(q) + 1.0 / q - 1.0) / (q - 1.0) ** 2
    cells = TRIANGLES * (length * reach / (a * b) + turning * reach**2 / a**2 * F)
    return cells, length * reach + turning * reach**2 / 2.0


def graded_cells(length: float, h: float, h_edge: float,
                 ratio: float = GRADING_RATIO) -> float:
    """Cells along a side graded by geometry.meshing.graded_fractions: from h_edge at both
    ends growing by `ratio` a cell (a geometric series, 1/(ratio - 1) (h - h_edge) long) to h
    between. Counted in closed form, not by graded_fractions, which would list every cell of
    a size about to be refused."""
    half = length / 2
    graded_len = min(half, (h - h_edge) / (ratio - 1.0)) if h > h_edge else 0.0
    n = math.log(1.0 + (ratio - 1.0) * graded_len / h_edge) / math.log(ratio)
    return 2 * (n + max(half - graded_len, 0.0) / h)
