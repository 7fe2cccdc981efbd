"""Demo scenes as the cases start from them: loaded with overrides, solved from rest."""

from __future__ import annotations

import math
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def load(path: str, overrides: dict):
    """The scene at path (relative to the checkout) with overrides given as key=value."""
    from fsi import scene as scenes

    return scenes.apply_overrides(scenes.load(ROOT / path), overrides)


def solved(scene):
    """The scene's solver after solving it (the caller destroys its problem)."""
    from fsi.solve import build, solve_scene

    solver = build(scene)
    solve_scene(solver)
    return solver


def max_deflection(scene) -> tuple[float, bool, str]:
    """Solve from rest; (max deflection m, converged, reason)."""
    from fsi.solve.continuation import ContinuationError
    from fsi.report.observables import observables
    from fsi.solve import build, solve_scene

    solver = build(scene)
    try:
        solve_scene(solver)
    except ContinuationError as err:
        return math.nan, False, err.report.message
    finally:
        solver.problem.destroy()
    return observables(solver.disc)["max_deflection"], True, "converged"
