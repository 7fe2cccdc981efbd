"""The 3D channel (channel-3d): rigid duct flow converging to Mortensen's solution, the
mirror-plane half against the whole width, its membrane alone against the membrane-3d plate,
the sign of the membrane's effect on the pressure drop, and 1 against 2 ranks."""

import json
import math
import subprocess

import numpy as np
import pytest
from mpi4py import MPI
from petsc4py import PETSc

from fsi.theory import rigid_channel
from fsi import scene as scenes
from fsi.report.observables import membrane_profile, observables
from fsi.solve import build, solve_scene
from fsi.report.scripts import load_script

from conftest import ROOT, env_for_subprocess

DEMO = ROOT / "demos" / "channel_3d.toml"
# The coarsest mesh: one plane cell (graded toward the clamped edges: 6.5k dofs on hexahedra).
COARSE = {"mesh.plane_cells": 1, "mesh.fluid_cells": 1, "mesh.membrane_cells": 1}
TWO = {**COARSE, "mesh.plane_cells": 2}


def solved(**overrides):
    solver = build(scenes.apply_overrides(scenes.load(DEMO), overrides))
    solve_scene(solver)
    X, d = membrane_profile(solver.disc)
    return observables(solver.disc), X, d


def test_rigid_duct_pressure_drop_converges_to_mortensen():
    """A short rigid duct on tetrahedra, meshed whole: the inflow carries exactly Q on every
    mesh, and the pressure drop converges to Mortensen's at more than second order. (On the
    hexahedra the same series is not yet asymptotic: 4.7e-4, 6.1e-4, 7.5e-5;
    test_hexahedra_rigid_duct_is_mortensen.)"""
    g = scenes.load(DEMO).geometry
    short = {"wall.model": "rigid", "geometry.Lu": 0.6e-3, "geometry.Ld": 0.6e-3,
             "mesh.truncate": False, "mesh.cell_type": "tetrahedron"}
    Q = 5e-2 * g.H * g.W
    exact = rigid_channel.pressure_drop(Q, g.W, g.H, 1e-3, 0.6e-3 + g.L + 0.6e-3)
    errors = []
    for n in (1, 2, 4):
        obs, _, _ = solved(**short, **{"mesh.plane_cells": 2 * n, "mesh.fluid_cells": n})
        assert obs["flow_rate"] == pytest.approx(Q, rel=1e-10)
        errors.append(abs(obs["pressure_drop"] / exact - 1))
    rates = [math.log2(a / b) for a, b in zip(errors, errors[1:])]
    assert errors[-1] < 5e-3 and min(rates) > 2.5, (errors, rates)


def test_half_width_with_mirror_plane_matches_the_whole_width():
    """Without its mirror conditions the half would leak flow and free the membrane's edge:
    both would move the results by far more than the 1 % allowed here."""
    half, Xh, dh = solved(**COARSE)
    whole, Xw, dw = solved(**COARSE, **{"mesh.half_width": False})
    assert half["flow_rate"] == pytest.approx(whole["flow_rate"], rel=1e-10)
    assert half["pressure_drop"] == pytest.approx(whole["pressure_drop"], rel=1e-3)
    assert dh.min() < 0 and dh.min() == pytest.approx(dw.min(), rel=1e-2)


def test_membrane_alone_matches_the_membrane_3d_plate():
    """No flow: the channel's (tetrahedral) membrane is the clamped plate of the membrane-3d
    device on tetrahedra, within 1 % (measured 0.25 %: their plans are triangulated apart)."""
    common = {"load.external_pressure": 10e3, "geometry.W": 1e-3, "mesh.plane_cells": 8,
              "mesh.membrane_cells": 2, "wall.poisson_ratio": 0.495, "fluid.inlet_velocity": 0,
              "wall.youngs_modulus": 2e6, "mesh.cell_type": "tetrahedron"}
    channel, _, _ = solved(**common)
    solver = build(scenes.apply_overrides(scenes.load(ROOT / "demos" / "membrane_3d.toml"),
                                          common))
    solve_scene(solver)
    plate = observables(solver.disc)["max_deflection"]
    assert channel["max_deflection"] == pytest.approx(plate, rel=0.01)


HEX = {"mesh.cell_type": "hexahedron"}


def test_hexahedra_rigid_duct_is_mortensen():
    """The structured hexahedra (graded toward the membrane's clamped edges) conform across
    the ducts and the membrane section: the inflow carries exactly Q, and the coarsest mesh's
    pressure drop is Mortensen's to 0.1 % (the tetrahedra need four times the cells)."""
    g = scenes.load(DEMO).geometry
    Q = 5e-2 * g.H * g.W
    exact = rigid_channel.pressure_drop(Q, g.W, g.H, 1e-3, 0.6e-3 + g.L + 0.6e-3)
    obs, _, _ = solved(**HEX, **TWO, **{"wall.model": "rigid", "geometry.Lu": 0.6e-3,
                                          "geometry.Ld": 0.6e-3, "mesh.truncate": False})
    assert obs["flow_rate"] == pytest.approx(Q, rel=1e-10)
    assert obs["pressure_drop"] == pytest.approx(exact, rel=1e-3)


def test_hexahedra_membrane_alone_is_the_plate():
    """No flow: the channel's hexahedral membrane is the membrane-3d device's hexahedral plate
    (the same grading toward the clamped edges), to 1e-6."""
    common = {"load.external_pressure": 10e3, "geometry.W": 1e-3, "mesh.plane_cells": 4,
              "mesh.membrane_cells": 1, "wall.poisson_ratio": 0.495, "fluid.inlet_velocity": 0,
              "wall.youngs_modulus": 2e6, "mesh.edge_factor": 8.0, **HEX}
    channel, _, _ = solved(**common)
    solver = build(scenes.apply_overrides(scenes.load(ROOT / "demos" / "membrane_3d.toml"),
                                          {**common, "mesh.edge_grading": "geometric"}))
    solve_scene(solver)
    plate = observables(solver.disc)["max_deflection"]
    assert channel["max_deflection"] == pytest.approx(plate, rel=1e-6)


def test_hexahedra_bulge_converges_fast():
    """The demo's flow bulging the membrane out: on hexahedra 2 and 4 plane cells agree to
    1.5 % (measured 1.3 %; 4 and 8 to 0.07 %), where the tetrahedra on 4 are still 14 % below
    the hexahedra (docs/channel_3d.md)."""
    coarse, _, _ = solved(**HEX, **TWO)
    finer, _, _ = solved(**HEX, **{**TWO, "mesh.plane_cells": 4})
    tets, _, _ = solved(**{**TWO, "mesh.plane_cells": 4, "mesh.cell_type": "tetrahedron"})
    bulge = [r["max_outward_deflection"] for r in (coarse, finer, tets)]
    assert bulge[0] == pytest.approx(bulge[1], rel=1.5e-2)
    assert bulge[2] < 0.9 * bulge[1]


def test_hexahedra_layers_through_the_wall_converge_at_second_order():
    """One Q2 layer through t leaves the bulge a few % low (docs/channel_3d.md); 1, 2 and 4
    layers converge at more than second order (measured 3.0 on 2 plane cells, 3.5 on 1)."""
    bulge = [solved(**{**TWO, "mesh.membrane_cells": n})[0]["max_outward_deflection"]
             for n in (1, 2, 4)]
    rate = math.log2((bulge[1] - bulge[0]) / (bulge[2] - bulge[1]))
    assert rate > 2.0 and bulge[2] == pytest.approx(bulge[1], rel=5e-3), (bulge, rate)


def test_stiffened_mesh_motion_on_hexahedra():
    """solver.stiffening on hexahedra (no cell volume in the form compiler: the local |det J|
    stands in): it solves, and moves only the fluid's mesh, so the bulge and the pressure
    drop stay those of the unstiffened law (measured: 6e-10 and 4e-8 apart)."""
    plain, _, _ = solved(**COARSE)
    stiff, _, _ = solved(**COARSE, **{"solver.stiffening": 0.5})
    assert stiff["max_outward_deflection"] == pytest.approx(plain["max_outward_deflection"],
                                                            rel=1e-6)
    assert stiff["pressure_drop"] == pytest.approx(plain["pressure_drop"], rel=1e-6)
    assert stiff["pressure_drop"] != plain["pressure_drop"]  # the law did move the mesh


def test_tetrahedra_are_flagged_as_too_stiff(caplog):
    """The run says that tetrahedra leave the membrane's bulge 10-13 % low."""
    from fsi.devices import device_for
    from fsi.devices.sizes import lengths_in

    scene = scenes.apply_overrides(scenes.load(DEMO), {**COARSE,
                                                       "mesh.cell_type": "tetrahedron"})
    with caplog.at_level("WARNING"):
        device_for(scene).build(scene, lengths_in(scene.geometry.H), MPI.COMM_WORLD)
    assert "too stiff on tetrahedra" in caplog.text


def test_membrane_effect_on_the_pressure_drop_has_the_right_sign():
    """The flow's pressure pushes an unloaded membrane out (a wider duct: a lower pressure
    drop than the rigid one on the same mesh); a chamber pressure pushes it in (higher)."""
    rigid, _, _ = solved(**COARSE, **{"wall.model": "rigid"})
    out, _, d_out = solved(**COARSE)
    pushed, _, d_in = solved(**COARSE, **{"load.external_pressure": 8e3})
    assert d_out.max() <= 0 < -d_out.min() and d_in.max() > 0
    # Its largest bulge lies on the centreline (the profile): the observable finds it there.
    assert out["max_outward_deflection"] == pytest.approx(-d_out.min(), rel=1e-12)
    assert out["max_deflection"] == 0 and pushed["max_outward_deflection"] == 0
    assert out["pressure_drop"] < rigid["pressure_drop"] < pushed["pressure_drop"]


def test_iterative_solver_matches_mumps_and_its_iterations_stay_bounded():
    """The swapped-rows field split (fsi/solve/coupled_split.py) on the coupled channel with the
    membrane pushed in, on tetrahedra: MUMPS's state, and Krylov iterations per Newton step
    within 1.5 times from the coarsest to a mesh 9 times larger (measured: max 22 then 26 from
    2.1k to 19.5k dofs, FGMRES to 1e-10)."""
    pushed = {"load.external_pressure": 8e3, "mesh.cell_type": "tetrahedron"}
    worst, dofs = [], []
    for n in (1, 3):
        mesh = {"mesh.plane_cells": 2 * n, "mesh.fluid_cells": n, "mesh.membrane_cells": 1}
        direct, _, _ = solved(**pushed, **mesh)
        solver = build(scenes.apply_overrides(scenes.load(DEMO), {
            **pushed, **mesh, "solver.linear_solver": "iterative"}))
        steps = []
        solver.problem.snes.setMonitor(
            lambda snes, it, norm: steps.append(snes.getKSP().getIterationNumber()) if it else None)
        solve_scene(solver)
        iterative = observables(solver.disc)
        for key in ("pressure_drop", "max_deflection"):
            assert iterative[key] == pytest.approx(direct[key], rel=1e-6), key
        worst.append(max(steps))
        dofs.append(solver.dofs)
    assert dofs[1] > 8 * dofs[0] and worst[1] <= 1.5 * worst[0], (worst, dofs)


def test_iterative_solver_matches_mumps_on_hexahedra():
    """The same split on the device's hexahedra (membrane pushed in): MUMPS's state to
    Newton's tolerance."""
    pushed = {**COARSE, "load.external_pressure": 8e3}
    direct, _, _ = solved(**pushed)
    iterative, _, _ = solved(**pushed, **{"solver.linear_solver": "iterative"})
    for key in ("pressure_drop", "max_deflection"):
        assert iterative[key] == pytest.approx(direct[key], rel=1e-6), key


def test_scene_petsc_keys_reach_the_coupled_split():
    """'rows_' keys of solver.petsc tune the split's blocks, a user's pc_type replaces it."""
    iterative = {**COARSE, "load.external_pressure": 8e3, "solver.linear_solver": "iterative"}
    solver = build(scenes.apply_overrides(scenes.load(DEMO), {
        **iterative, "solver.petsc": {"rows_fieldsplit_mesh_pc_type": "gamg"}}))
    solve_scene(solver)
    split = solver.problem.snes.getKSP().getPC().getPythonContext().inner
    wall, mesh, fluid = (k.getPC().getType() for k in split.getFieldSplitSubKSP())
    assert (wall, mesh, fluid) == ("lu", "gamg", "fieldsplit")
    own = build(scenes.apply_overrides(scenes.load(DEMO), {
        **iterative, "solver.petsc": {"pc_type": "jacobi"}})).problem.snes.getKSP()
    assert own.getPC().getType() == "jacobi" and own.getType() == "fgmres"


def test_the_fluids_schur_complement_is_the_lubrication_sum_unless_the_scene_chooses():
    """By default the fluid's pressure Schur complement is preconditioned by the sum of the
    mass and lubrication inverses (fsi/solve/lubrication_schur.py); a scene's own Schur key
    gives PETSc's choice back."""
    from fsi.solve.lubrication_schur import LubricationSchur

    iterative = {**COARSE, "load.external_pressure": 8e3, "solver.linear_solver": "iterative"}

    def schur_pc(petsc):
        solver = build(scenes.apply_overrides(scenes.load(DEMO), {
            **iterative, "solver.petsc": petsc}))
        solve_scene(solver)
        split = solver.problem.snes.getKSP().getPC().getPythonContext().inner
        fluid = split.getFieldSplitSubKSP()[2].getPC()
        return fluid.getFieldSplitSubKSP()[1].getPC()

    own = schur_pc({})
    assert own.getType() == "python" and isinstance(own.getPythonContext(), LubricationSchur)
    theirs = schur_pc({"rows_fieldsplit_fluid_fieldsplit_p_pc_type": "jacobi"})
    assert theirs.getType() == "jacobi"


@pytest.mark.parametrize("scene_file, overrides", [
    (DEMO, {**COARSE, "mesh.cell_type": "hexahedron", "load.external_pressure": 8e3}),
    (DEMO, {**COARSE, "mesh.cell_type": "tetrahedron", "load.external_pressure": 8e3}),
    (ROOT / "demos" / "microchannel_2d.toml", {"mesh.cell_type": "triangle"})],
    ids=["hexahedron", "tetrahedron", "triangle"])
def test_the_schur_complements_mass_solve_converges_at_chebyshevs_rate(scene_file, overrides):
    """M_p^-1 in the lubrication sum: Chebyshev sweeps on diag(M_p)^-1 M_p with the element's
    eigenvalue bounds. Its error in the M_p norm falls at least as 1 / T_k(sigma) (T_k the
    Chebyshev polynomial); with a wrong interval it does not (checked: (0.3, 2.0) on
    hexahedra fails)."""
    from fsi.solve.lubrication_schur import LubricationSchur

    scene = scenes.apply_overrides(scenes.load(scene_file), {
        **overrides, "solver.linear_solver": "iterative"})
    solver = build(scene)
    solve_scene(solver)
    split = solver.problem.snes.getKSP().getPC().getPythonContext().inner
    schur = split.getFieldSplitSubKSP()[2].getPC().getFieldSplitSubKSP()[1].getPC()
    ctx = schur.getPythonContext()
    assert isinstance(ctx, LubricationSchur) and ctx.bounds is not None
    lu = PETSc.KSP().create(ctx.M.getComm())
    lu.setOperators(ctx.M)
    lu.setType("preonly")
    lu.getPC().setType("lu")
    lu.getPC().setFactorSolverType("mumps")
    x, exact, y, e, Me = (ctx.M.createVecLeft() for _ in range(5))
    x.setRandom(PETSc.Random().create(ctx.M.getComm()))
    lu.solve(x, exact)

    def error(sweeps):
        ctx._mass_solve(x, y, sweeps)
        exact.copy(e)
        e.axpy(-1.0, y)
        ctx.M.mult(e, Me)
        return np.sqrt(e.dot(Me))

    lo, hi = ctx.bounds
    sigma = (hi + lo) / (hi - lo)
    ctx.M.mult(exact, Me)
    first = np.sqrt(exact.dot(Me))
    for k in (1, 2, 4, 8):
        assert error(k) <= first / np.cosh(k * np.arccosh(sigma)) * (1 + 1e-8), k


def test_a_krylov_failure_says_why():
    from fsi.solve.continuation import ContinuationError

    scene = scenes.apply_overrides(scenes.load(DEMO), {
        **COARSE, "load.external_pressure": 8e3, "solver.linear_solver": "iterative",
        "solver.petsc": {"ksp_max_it": 2}, "solver.max_retries": 0})
    with pytest.raises(ContinuationError, match="Krylov solver reached its maximum iterations "
                                                r"\(solver.petsc ksp_max_it\) after 2 Krylov"):
        solve_scene(build(scene))


@pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="launches its own 2-rank run")
def test_one_and_two_ranks_agree(shared_tmp):
    results = {}
    for n in (1, 2):
        out = shared_tmp / f"n{n}"
        cmd = ["mpirun", "-n", str(n), "fsi", "run", str(DEMO), "--out", str(out), "--quiet",
               "--no-fields"] + [a for k, v in COARSE.items() for a in ("--set", f"{k}={v}")]
        subprocess.run(cmd, check=True, env=env_for_subprocess())
        results[n] = (json.loads((out / "summary.json").read_text()),
                      np.loadtxt(out / "profile.csv", delimiter=",", skiprows=1))
    for key in ("pressure_drop", "flow_rate"):
        assert results[2][0][key] == pytest.approx(results[1][0][key], rel=1e-8), key
    np.testing.assert_allclose(results[2][1], results[1][1], rtol=1e-6, atol=1e-13)


@pytest.mark.skipif(MPI.COMM_WORLD.size > 1, reason="the benchmark runs serially")
def test_benchmark_smoke(tmp_path):
    bench = load_script(ROOT / "benchmarks" / "channel_3d.py")
    docs = tmp_path / "channel_3d.md"
    docs.write_text("# 3D\n<!-- channel-3d:begin -->\nold\n<!-- channel-3d:end -->\ntail\n")
    result = bench.main(out=str(tmp_path), docs=str(docs), coarse=True)
    assert json.loads((tmp_path / "channel_3d.json").read_text()) == result
    for name in ("narrow/coarse/0", "wide/coarse/0"):
        s = result["series"][name]
        assert s["fsi"]["pressure_drop"][-1] < s["rigid"]["pressure_drop"][-1]
        assert s["fsi"]["outward_deflection"][-1] > 0
        assert s["rigid"]["pressure_drop"][-1] == pytest.approx(s["mortensen"][-1], rel=0.05)
    text = docs.read_text()
    assert "old" not in text and "| narrow (0.5 mm) | coarse | direct | 0 |" in text
    assert (tmp_path / "channel_3d" / "channel_3d.png").stat().st_size > 0


def test_truncated_rigid_ends_are_exact_duct_flow():
    """Only 3H of each rigid end is meshed; the rest adds the rigid duct's pressure drop,
    1/c(W/H) times plane Poiseuille flow's. On a mesh whose meshed part is accurate to 0.01 %
    the whole 29 mm channel's drop is Mortensen's (the plane value would be 25 % off)."""
    g = scenes.load(DEMO).geometry
    obs, _, _ = solved(**{"wall.model": "rigid", "mesh.plane_cells": 3, "mesh.fluid_cells": 2})
    exact = rigid_channel.pressure_drop(5e-2 * g.H * g.W, g.W, g.H, 1e-3, g.Lu + g.L + g.Ld)
    assert obs["pressure_drop"] == pytest.approx(exact, rel=1e-3)


def _rounded_duct(cells: str, refinement: int):
    from fsi.devices import device_for

    scene = scenes.apply_overrides(scenes.load(ROOT / "demos" / "valve_3d_rounded.toml"), {
        **COARSE, "mesh.cell_type": cells, "mesh.refinement": refinement,
        "geometry.Lu": 1e-3, "geometry.Ld": 1e-3})
    device = device_for(scene)
    return scene, device.build(scene, device.scales(scene, device.physics(scene)),
                               MPI.COMM_WORLD)


@pytest.mark.parametrize("cells", ["hexahedron", "tetrahedron"])
def test_rounded_duct_floor_is_the_parabola_and_its_volume_converges(cells):
    """geometry.cross_section = 'rounded': every floor node on the parabola, the roof and the
    membrane where they were, and the fluid's volume converging at second order to the
    cross-section's area times the length (the faces are straight between the nodes)."""
    from dolfinx import fem
    from dolfinx.mesh import entities_to_geometry
    import ufl
    from geometry import Marker

    errors = []
    for refinement in (0, 1):  # every cell halved
        scene, domain = _rounded_duct(cells, refinement)
        floor, msh = domain.floor, domain.mesh.mesh
        assert floor.H == pytest.approx(1.0) and floor.edge == pytest.approx(0.05)
        x = msh.geometry.x
        walls = domain.mesh.facet_tags.find(Marker.WALL)
        nodes = np.unique(entities_to_geometry(msh, 2, walls).reshape(-1)) if len(walls) else []
        on_floor = [i for i in nodes if x[i, 2] < floor.H - floor.edge * 0.999]
        assert np.allclose(x[on_floor, 2], floor.height(x[on_floor, 1]), rtol=0, atol=1e-12)
        assert MPI.COMM_WORLD.allreduce(len(on_floor)) > 10
        top = msh.comm.allreduce(x[:, 2].max(), op=MPI.MAX)
        assert top == pytest.approx(floor.H + scene.geometry.t / scene.geometry.H, abs=1e-12)
        dx = ufl.Measure("dx", domain=msh, subdomain_data=domain.mesh.cell_tags)
        volume = msh.comm.allreduce(fem.assemble_scalar(fem.form(1.0 * dx(Marker.FLUID))))
        d = domain.dims
        # The half width meshed: the area of H - f over it.
        exact = (d.Lu + d.L + d.Ld) * floor.W / 2 * (floor.H - (floor.H - floor.edge) / 3.0)
        assert volume < exact  # the chords lie above the parabola
        errors.append(1.0 - volume / exact)
    # Measured: hexahedra 0.93 % then 0.23 %; tetrahedra (two cells across the half width
    # at first) 6.1 % then 1.9 %.
    assert errors[0] < (0.02 if cells == "hexahedron" else 0.1), errors
    assert math.log2(errors[0] / errors[1]) > 1.5, errors
