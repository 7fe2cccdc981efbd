"""Turek & Hron 2006 (PHYSICS.md §3): CSM1, CFD1 and FSI1 on the demo meshes against the
published values, with tables on other meshes."""

from __future__ import annotations

from pathlib import Path

from .report import CaseResult, Check
from .scenes import load, solved

LABEL = {"displacement_A_x": "ux(A) (m)", "displacement_A_y": "uy(A) (m)",
         "drag": "drag (N/m)", "lift": "lift (N/m)"}


def _turek(case: str, mesh) -> tuple[dict, int]:
    from fsi.report.observables import observables

    m, f, r = mesh
    solver = solved(load(f"demos/turek_{case}.toml", {
        "mesh.membrane_cells": m, "mesh.fluid_cells": f, "mesh.refinement": r}))
    values, dofs = observables(solver.disc), solver.dofs
    solver.problem.destroy()
    return values, dofs


def run(out: Path, quick: bool) -> CaseResult:
    from fsi.theory.references import TUREK_HRON, TUREK_HRON_DEMO_MESH, TUREK_HRON_MESHES

    checks, lines = [], []
    for case in ("csm1",) if quick else ("csm1", "cfd1", "fsi1"):
        keys = TUREK_HRON[case]
        values, _ = _turek(case, TUREK_HRON_DEMO_MESH)
        checks += [Check(f"{case.upper()} {LABEL[k]}", ref, values[k], tol,
                         note="demo mesh m16 f10 (demos/turek_*.toml)")
                   for k, (ref, tol) in keys.items()]
        if quick:
            continue
        lines += [f"\n{case.upper()} on other meshes (m/f/r = mesh.membrane_cells, "
                  "mesh.fluid_cells, mesh.refinement; error against the reference):\n",
                  "| mesh | dofs | " + " | ".join(LABEL[k] for k in keys) + " |",
                  "|---|---|" + "---|" * len(keys)]
        for mesh in TUREK_HRON_MESHES:
            v, dofs = _turek(case, mesh)
            lines.append(f"| m{mesh[0]} f{mesh[1]} r{mesh[2]} | {dofs} | " + " | ".join(
                f"{v[k]:.5g} ({v[k] / ref - 1:+.2%})" for k, (ref, _) in keys.items()) + " |")
    text = ("Drag and lift are the fluid's momentum residual tested with the unit vector on "
            "cylinder and flag (no interior-facet restriction, so no partition can pick the "
            "solid side; 1 and 2 ranks agree to 1e-8 in tests/test_turek_hron.py).\n"
            + "\n".join(lines))
    return CaseResult("Turek & Hron 2006: CSM1, CFD1, FSI1", checks, text=text)
