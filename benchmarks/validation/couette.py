"""Couette flow over a neo-Hookean layer (Gkanis & Kumar 2003): the layer in simple shear,
displacement and stresses exact for P2 when the layer's ends are held at that shear."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .report import CaseResult, Check
from .scenes import load

SCENE = "demos/couette_layer.toml"


def couette_errors(scene) -> dict:
    """Solve and compare the middle of the layer (|X - L/2| <= t/2) with simple shear."""
    import ufl
    from dolfinx import fem

    from forms.solid import incompressible_neo_hookean_cauchy
    from fsi.solve import build, solve_scene
    from geometry import Marker

    g, f = scene.geometry, scene.fluid
    G = scene.wall.youngs_modulus / 3
    gamma = f.viscosity * f.inlet_velocity / (G * g.H)
    solver = build(scene)
    solve_scene(solver)
    disc = solver.disc
    s = disc.scales
    msh = disc.mesh.mesh
    tdim = msh.topology.dim
    solid_cells = disc.mesh.cell_tags.find(Marker.SOLID)
    u = disc.state.sub(disc.parts["displacement"]).collapse()
    V = u.function_space
    dofs = fem.locate_dofs_topological(V, tdim, solid_cells)
    X = V.tabulate_dof_coordinates()[dofs] * s.length
    middle = np.abs(X[:, 0] - g.L / 2) <= g.t / 2
    values = u.x.array.reshape(-1, 2)[dofs] * s.length
    exact_x = gamma * (X[:, 1] + g.t)
    disp_error = np.max(np.hypot(values[middle, 0] - exact_x[middle], values[middle, 1])) \
        / (gamma * g.t)
    _, _, uu, pi = ufl.split(disc.state)
    sigma = incompressible_neo_hookean_cauchy(uu, pi, disc.coefficients.G)
    expr = fem.Expression(ufl.as_vector([sigma[0, 1], sigma[0, 0] - sigma[1, 1]]),
                          np.array([[1 / 3, 1 / 3]]))
    centres = np.array([np.mean(msh.geometry.x[msh.geometry.dofmap[c], :2], axis=0)
                        for c in solid_cells]) * s.length
    window = solid_cells[np.abs(centres[:, 0] - g.L / 2) <= g.t / 2]
    stresses = expr.eval(msh, window).reshape(-1, 2) * s.stress
    shear, normal_difference = stresses[:, 0], stresses[:, 1]
    solver.problem.destroy()
    return {"gamma": gamma, "displacement_error": float(disp_error),
            "shear_error": float(np.max(np.abs(shear - G * gamma)) / (G * gamma)),
            "normal_difference_error": float(np.max(np.abs(normal_difference - G * gamma**2))
                                             / (G * gamma**2)),
            "slide": float(np.max(values[middle, 0]))}


def run(out: Path, quick: bool) -> CaseResult:
    gammas = (0.1, 0.175) if quick else (0.1, 0.125, 0.15, 0.175)
    lengths = (10.0, 20.0) if quick else (10.0, 20.0, 30.0)
    G = 0.01
    checks, rows = [], []
    for ends in ("simple-shear", "free"):
        for L in lengths:
            for gamma in (gammas if ends == "simple-shear" else gammas[:1]):
                r = couette_errors(load(SCENE, {"geometry.L": L, "geometry.layer_ends": ends,
                                                "fluid.inlet_velocity": gamma * G}))
                rows.append({"ends": ends, "L": L, **r})
                if ends == "simple-shear":
                    checks.append(Check(f"layer displacement against X + Γ(Y + t), Γ = "
                                        f"{gamma:g}, L = {L:g} m (max error / Γt)", 0.0,
                                        r["displacement_error"], 1e-8, relative=False))
                    checks.append(Check(f"shear stress against G Γ (max error / GΓ), Γ = "
                                        f"{gamma:g}, L = {L:g} m", 0.0, r["shear_error"], 1e-8,
                                        relative=False))
                    checks.append(Check(f"first normal stress difference against G Γ² (max "
                                        f"error / GΓ²), Γ = {gamma:g}, L = {L:g} m", 0.0,
                                        r["normal_difference_error"], 1e-8, relative=False))
    (out / "couette.json").write_text(json.dumps(rows, indent=1))
    lines = [f"| {r['ends']} | {r['L']:g} | {r['gamma']:g} | {r['displacement_error']:.2e} | "
             f"{r['shear_error']:.2e} | {r['normal_difference_error']:.2e} |" for r in rows]
    text = ("Errors in the middle of the layer (|X − L/2| ≤ t/2), relative to Γt and GΓ. With "
            "the layer's ends held at the infinite layer's shear the P2 solution is exact at "
            "every length up to the scene's solver.mesh_weight (1e-12); with free ends the "
            "ends disturb the shear and the error in the middle falls with the length of the "
            "domain:\n\n"
            "| layer ends | L (m) | Γ | displacement error | shear stress error | N1 error |\n"
            "|---|---|---|---|---|---|\n" + "\n".join(lines))
    return CaseResult("Couette flow over a neo-Hookean layer (Gkanis & Kumar 2003)", checks,
                      text)
