"""A static wall alone has a symmetric Jacobian, factorised as LDL^T (MUMPS's symmetric
indefinite factorisation) with the same answer as LU; the systems that are not symmetric
keep LU."""

import pytest
from petsc4py import PETSc

from fsi import scene as scenes
from fsi.scene import SceneError
from fsi.report.observables import observables
from fsi.solve import build, solve_scene

from conftest import ROOT

DEMOS = ROOT / "demos"
MEMBRANE_3D = {"mesh.plane_cells": 2, "mesh.membrane_cells": 1}
# Each a wall alone (no flow), static, and its nominal pairing: the 3D plate (nu = 0.495: a
# compressible law with its pressure unknown), incompressible, on tetrahedra; the 2D paper
# wall; Saint Venant-Kirchhoff under its weight (Turek & Hron's CSM1); the Appendix A beam,
# under pressures on both faces; pressed onto a flat floor (2D valve).
SYMMETRIC = {
    "plate": ("membrane_3d.toml", MEMBRANE_3D),
    "plate, nu = 0.5": ("membrane_3d.toml", {**MEMBRANE_3D, "wall.poisson_ratio": 0.5}),
    "plate, tetrahedra": ("membrane_3d.toml",
                          {**MEMBRANE_3D, "mesh.cell_type": "tetrahedron"}),
    "2D wall": ("microchannel_2d.toml", {"fluid.inlet_velocity": 0.0}),
    "CSM1": ("turek_csm1.toml", {"mesh.membrane_cells": 2}),
    "beam, pressed from both sides": ("beam_fem_n_vs_c.toml", {"mesh.membrane_cells": 4}),
    "2D valve on its floor": ("valve_2d.toml", {"fluid.inlet_velocity": 0.0,
                                                "fluid.inlet_pressure": 0.0}),
    # The half width, with the mirror's conditions on y = 0, pressed onto its flat floor.
    "3D valve on its floor": ("valve_3d.toml", {
        "fluid.inlet_pressure": 0.0, "fluid.inlet_velocity": 0.0, "load.external_pressure": 30e3,
        "mesh.plane_cells": 2, "mesh.fluid_cells": 1, "mesh.membrane_cells": 1}),
}
# The valve's rounded floor pushes along its normal by the vertical distance: not an energy's.
ROUNDED_VALVE = ("valve_3d_rounded.toml", {
    "fluid.inlet_pressure": 0.0, "fluid.inlet_velocity": 0.0, "load.external_pressure": 20e3,
    "mesh.plane_cells": 2, "mesh.fluid_cells": 1, "mesh.membrane_cells": 1})


def _solved(name, overrides):
    solver = build(scenes.apply_overrides(scenes.load(DEMOS / name), overrides))
    solve_scene(solver)
    return solver


def asymmetry(solver) -> float:
    """||J - J^T|| / ||J|| (Frobenius) of the Jacobian at the solver's state."""
    p = solver.problem
    p._J(p.snes, p.u.x.petsc_vec, p.A, p.A)
    transposed = p.A.copy()
    transposed.transpose()
    transposed.axpy(-1.0, p.A)
    return transposed.norm(PETSc.NormType.FROBENIUS) / p.A.norm(PETSc.NormType.FROBENIUS)


def factorisation(solver) -> str:
    return solver.problem.snes.getKSP().getPC().getType()


@pytest.mark.parametrize("case", SYMMETRIC)
def test_static_wall_jacobian_is_symmetric_and_factorised_as_ldlt(case):
    name, overrides = SYMMETRIC[case]
    solver = _solved(name, overrides)
    assert solver.disc.symmetric
    assert factorisation(solver) == "cholesky"
    assert asymmetry(solver) < 1e-12
    if "valve" in case:  # the floor's contact is part of the state checked
        assert observables(solver.disc)["contact_force"] > 0


def test_ldlt_gives_lus_answer():
    name, overrides = SYMMETRIC["plate"]
    ldlt = observables(_solved(name, overrides).disc)["max_deflection"]
    lu = _solved(name, {**overrides, "solver.petsc": {"pc_type": "lu"}})
    assert factorisation(lu) == "lu"
    assert observables(lu.disc)["max_deflection"] == pytest.approx(ldlt, rel=1e-10)


@pytest.mark.parametrize("name, overrides", [
    # Carvalho's transposed pairing is no energy's derivative.
    ("beam_fem_n_vs_c.toml", {"wall.formulation": "FEM-C"}),
    ("microchannel_2d.toml", {}),  # coupled to the flow
    ROUNDED_VALVE,
])
def test_other_systems_keep_lu(name, overrides):
    solver = _solved(name, overrides)
    assert not solver.disc.symmetric
    assert factorisation(solver) == "lu"
    assert asymmetry(solver) > 1e-8  # LU is needed: not symmetric
    if name == ROUNDED_VALVE[0]:
        assert observables(solver.disc)["contact_force"] > 0


def test_wall_in_time_keeps_lu():
    """A moving wall's kinematics rows (v - du/dt against rho dv/dt) make its Jacobian
    unsymmetric once a step's rates are in it."""
    solver = build(scenes.apply_overrides(scenes.load(DEMOS / "turek_csm3.toml"),
                                          {"mesh.membrane_cells": 2}))
    assert not solver.disc.symmetric
    assert factorisation(solver) == "lu"


def test_cholesky_refused_where_the_jacobian_is_not_symmetric():
    scene = scenes.apply_overrides(scenes.load(DEMOS / "microchannel_2d.toml"),
                                   {"solver.petsc": {"pc_type": "cholesky"}})
    with pytest.raises(SceneError, match="pc_type = 'cholesky' needs a symmetric"):
        build(scene)
