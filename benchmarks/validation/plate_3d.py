"""The 3D membrane as a thin clamped rectangular plate in small deflection, against the
plate-theory coefficient (Timoshenko) with its mesh convergence."""

from __future__ import annotations

import math
from pathlib import Path

from .report import CaseResult, Check
from .scenes import load, max_deflection

PLATE_ALPHA = {1.0: 0.00126532, 1.5: 0.00219652, 2.0: 0.00253296}
# The mesh this check was made on (the demo's until 2026-12-23; since then three layers, and
# the power grading since 2026-12-24): two layers through t, cells 8 times smaller at the
# clamped edges (geometric grading).
TWO_LAYERS = {"mesh.edge_grading": "geometric", "mesh.membrane_cells": 2,
              "mesh.edge_factor": 8.0}


def run(out: Path, quick: bool) -> CaseResult:
    """w_max = alpha q a^4 / D of a thin clamped rectangular plate (t/a = 0.02, w = t/20)."""
    E, nu, t, a = 2e6, 0.3, 20e-6, 1e-3
    D = E * t**3 / (12 * (1 - nu**2))
    ratios = (1.0,) if quick else (1.0, 1.5, 2.0)
    meshes = (8, 16) if quick else (8, 16, 32)
    checks, rates, lines = [], [], []
    for ratio in ratios:
        alpha = PLATE_ALPHA[ratio]
        q = 0.05 * t * D / (alpha * a**4)
        coefficient = []
        for cells in meshes:
            d, ok, reason = max_deflection(load("demos/membrane_3d.toml", {
                "geometry.t": t, "geometry.W": ratio * a, "wall.poisson_ratio": nu,
                "wall.youngs_modulus": E, "load.external_pressure": q,
                "mesh.plane_cells": cells, **TWO_LAYERS}))
            coefficient.append(d * D / (q * a**4))
        checks.append(Check(f"clamped plate coefficient alpha, b/a = {ratio:g}, "
                            f"{meshes[-1]} cells across a", alpha, coefficient[-1], 0.02,
                            note="Kirchhoff plate theory (Timoshenko), t/a = 0.02"))
        errors = [abs(c / alpha - 1) for c in coefficient]
        lines.append(f"| {ratio:g} | " + " | ".join(f"{e:.2e}" for e in errors) + " |")
        if len(coefficient) == 3:  # from the changes between meshes: the plate theory the
            c0, c1, c2 = coefficient  # errors are measured against is itself off by O((t/a)^2)
            rates.append(math.log2(abs(c1 - c0) / abs(c2 - c1)))
    text = ("Error of alpha against the in-plane cells across the short side a (two layers "
            "of Q2/Q1 hexahedra through t, graded toward the "
            "clamped edges, edge factor 8; this family is not nested, so its orders are "
            "indicative, and at nu = 0.3 the 3D plate itself lies about +0.4 % above plate "
            "theory, which leaves out its shear):\n\n| b/a | " + " | ".join(str(m) for m in meshes)
            + " |\n|---|" + "---|" * len(meshes) + "\n" + "\n".join(lines))
    return CaseResult("3D clamped plate, small deflection", checks, text,
                      rate=", ".join(f"{r:.2f}" for r in rates))
