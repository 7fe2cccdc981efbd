"""Membrane-floor contact: the onset, the gap held, the force balance, a valve's closing."""

import numpy as np
import pytest
import ufl
from dolfinx import fem, la
from mpi4py import MPI

from conftest import coarse, valve as _valve
from fsi.report.contact import closing_pressure, contact_length
from fsi.run import run
from fsi.scene import SceneError
from fsi.solve import build, solve_scene
from geometry import Marker

H, L = 200e-6, 1e-3
MPI_SELF = MPI.COMM_SELF
# The valve demo on the channel's default triangles and mesh motion.
TRIANGLES = {"mesh.cell_type": "triangle", "solver.mesh_motion": "hyperelastic",
             "solver.mesh_poisson_ratio": 0.2}


def _solid_alone(**overrides):
    """The paper's membrane without flow on the coarse mesh, pushed by pe."""
    return coarse(**{"fluid.inlet_velocity": 0.0, **overrides})


def _clamp_reaction(disc) -> float:
    """The clamps' vertical force on the wall (N/m in 2D, N in 3D, both halves of a
    half-width mesh): the residual's vertical rows of the clamped dofs assembled without the
    conditions (the force they add to hold the wall there)."""
    W = disc.state.function_space
    i = disc.parts["displacement"]
    dim = disc.mesh.mesh.geometry.dim
    V, parent = W.sub(i).sub(dim - 1).collapse()
    fdim = disc.mesh.mesh.topology.dim - 1
    facets = disc.mesh.facet_tags.find(Marker.CLAMP)
    dofs = fem.locate_dofs_topological(V, fdim, facets)
    dofs = dofs[dofs < V.dofmap.index_map.size_local]
    b = fem.assemble_vector(fem.form(disc.residual))
    b.scatter_reverse(la.InsertMode.add)
    local = float(np.sum(b.array[np.asarray(parent)[dofs]]))
    mirror = 2.0 if disc.domain.half_width else 1.0
    return (disc.mesh.mesh.comm.allreduce(local) * mirror * disc.scales.stress
            * disc.scales.length ** (dim - 1))


@pytest.mark.parametrize("pe", [16e3, 40e3])
def test_contact_onset_gap_and_force_balance_without_flow(pe, comm):
    """Below the closing pressure (~21 kPa without flow) nothing touches; above it the floor
    carries what the clamps do not, the two together balance pe L, and the gap stays at the
    contact gap (to 1 %)."""
    from fsi.report.observables import observables

    solver = build(_solid_alone(**{"load.external_pressure": pe}), comm)
    reports = []
    solve_scene(solver, lambda v, r, its: reports.append(r))
    assert reports[-1].converged
    disc = solver.disc
    obs = observables(disc)
    gap = 0.005 * H  # wall.contact_gap's default
    if pe < 20e3:
        assert obs["contact_force"] == 0.0 and obs["contact_length"] == 0.0
        assert obs["closed"] == 0.0
        return
    assert obs["closed"] == 1.0 and obs["contact_length"] > 0.1 * L
    assert obs["min_gap"] >= 0.99 * gap
    assert obs["min_gap"] <= 1.05 * gap
    clamps = _clamp_reaction(disc)
    load = pe * L  # a follower pressure on a surface with fixed ends: its vertical resultant
    assert obs["contact_force"] > 0.1 * load
    assert abs(obs["contact_force"] + clamps - load) <= 5e-3 * load


def test_contact_in_3d_holds_the_gap_and_balances_the_load(comm):
    """channel-3d's membrane (3 mm wide, the device's hexahedra on 3 plane cells, half the
    width meshed) pushed onto the floor without flow: a contact patch that holds the gap and
    whose force and the clamps' reactions balance pe L W. (With the contact integrated at the
    volume forms' degree 4 the nodal gap yielded to 0.71 of the held one here: docs/valve.md.)"""
    from conftest import ROOT
    from fsi.report.observables import observables
    from fsi.scene import apply_overrides, load

    scene = apply_overrides(load(ROOT / "demos" / "channel_3d.toml"), {
        "fluid.inlet_velocity": 0.0, "geometry.W": 3e-3, "load.external_pressure": 40e3,
        "mesh.plane_cells": 3, "mesh.membrane_cells": 1,
        "sweep.parameter": "load.external_pressure", "sweep.values": [20e3, 40e3]})
    solver = build(scene, comm)
    reports, widths = [], []
    solve_scene(solver, lambda v, r, its: (reports.append(r),
                                           widths.append(observables(solver.disc))))
    assert all(r.converged for r in reports)
    disc = solver.disc
    obs = observables(disc)
    assert obs["contact_area"] > 0 and obs["contact_force"] > 0
    # Held at the side walls, the membrane touches across part of the width only: the duct
    # stays open beside them (closed 0), and more of it shuts at the higher pressure.
    first, last = (o["contact_width"] for o in widths)
    assert 0.0 <= first < last < 1.0 and obs["closed"] == 0.0
    # The patch is no wider than that fraction of W (sampled every W/40: up to two samples'
    # worth more) nor longer than L.
    assert obs["contact_area"] <= (last + 2 / 40) * 3e-3 * L
    assert obs["min_gap"] >= 0.99 * 0.005 * H
    load_total = 40e3 * L * 3e-3
    clamps = _clamp_reaction(disc)
    assert abs(obs["contact_force"] + clamps - load_total) <= 5e-3 * load_total


def test_a_stopped_valve_is_offered_the_spine_law_or_a_larger_gap_where_either_helps():
    from fsi.run import GAP_THAT_HELPS, gap_advice

    neo = _valve(**{"solver.mesh_motion": "hyperelastic"})
    said = gap_advice(0.005, neo)
    assert "solver.mesh_motion = 'spine' squeezes them evenly" in said
    assert "a larger wall.contact_gap carries it further (now 0.005" in said
    said = gap_advice(0.005, _valve(**TRIANGLES))
    assert "mesh.cell_type = 'quadrilateral' with solver.mesh_motion = 'spine'" in said
    said = gap_advice(GAP_THAT_HELPS, neo)
    assert "'spine'" in said and "carries it further" not in said
    for fraction in (0.005, GAP_THAT_HELPS, 0.05):  # the spine law's limit: the wall's corners
        said = gap_advice(fraction, _valve())
        assert "clamped corners" in said and "did not carry it further" in said
        assert "'spine'" not in said


def test_contact_length_of_a_parabolic_gap():
    """The P2 profile's quadratics are solved for where the gap crosses: exact on a parabola."""
    from types import SimpleNamespace as NS

    disc = NS(scales=NS(length=1.0), domain=NS(dims=NS(H=1.0)), contact=NS(touching=0.1))
    X = np.linspace(-1.0, 1.0, 41)
    assert contact_length(disc, X, 1.0 - X**2) == pytest.approx(2 * np.sqrt(0.1), rel=1e-12)
    assert contact_length(disc, X, 0.5 - X**2) == 0.0


def test_closing_pressure_is_the_onset_interpolated():
    """Inverse interpolation of min_gap(pe) before contact: exact where pe is quadratic in
    the gap; linear with two rows."""
    pe = lambda gap: 1000.0 - 50.0 * gap - 2.0 * gap**2  # noqa: E731
    rows = [{"value": pe(g), "min_gap": g, "contact_force": 0.0} for g in (9.0, 6.0, 4.0)]
    rows.append({"value": 950.0, "min_gap": 0.05, "contact_force": 1.0})
    assert closing_pressure(rows, "load.external_pressure", 2.0) == pytest.approx(pe(2.0))
    two = [{"value": 10.0, "min_gap": 5.0, "contact_force": 0.0},
           {"value": 20.0, "min_gap": 1.0, "contact_force": 0.5}]
    assert closing_pressure(two, "load.external_pressure", 2.0) == pytest.approx(17.5)
    assert closing_pressure(two, "fluid.viscosity", 2.0) is None
    assert closing_pressure(two[1:], "load.external_pressure", 2.0) is None
    # Another key and target (a rounded duct's closure, to 0): the same interpolation.
    closure = [{"value": pe(g), "closure": (g - 2.0) / 7.0, "contact_force": 0.0}
               for g in (9.0, 6.0, 4.0)] + [{"value": 950.0, "closure": -0.1,
                                              "contact_force": 1.0}]
    assert closing_pressure(closure, "load.external_pressure", 0.0, "closure") == \
        pytest.approx(pe(2.0))


def test_lubrication_leakage_of_a_uniform_and_a_graded_gap():
    """W g^3 dp / (12 eta L) for a uniform gap; lines in series along x, in parallel
    across y, for a gap that varies (exact up to the trapezoids' error, small here)."""
    from fsi.report.contact import lubrication_leakage

    x, y = np.linspace(-0.5e-3, 0.5e-3, 41), np.linspace(0.0, 1.5e-3, 41)
    g = np.full((41, 41), 6e-6)
    exact = 3e-3 * 6e-6**3 * 3e3 / (12 * 0.05 * 1e-3)
    assert lubrication_leakage(x, y, g, 0.05, 3e3, mirror=2.0) == pytest.approx(exact,
                                                                                  rel=1e-12)
    across = 6e-6 * (1.0 + (y / 1.5e-3) ** 2)  # a gap that grows toward the side
    q = lubrication_leakage(x, y, np.tile(across, (41, 1)), 0.05, 3e3)
    by_parts = 6e-6**3 * 1.5e-3 * (1 + 1 + 3 / 5 + 1 / 7 * 1) * 3e3 / (12 * 0.05 * 1e-3)
    assert q == pytest.approx(by_parts, rel=2e-3)


@pytest.mark.parametrize("overrides, words", [
    ({"wall.contact_gap": -0.01}, "'wall.contact_gap' = -0.01 must be in [0, 0.5)"),
    ({"wall.contact_gap": 0.7}, "'wall.contact_gap' = 0.7 must be in [0, 0.5)"),
    ({"wall.contact_stiffness": 0.0}, "'wall.contact_stiffness' = 0.0 must be > 0"),
    ({"wall.contact_gap": "wide"}, "'wall.contact_gap' = 'wide' must be a number"),
    ({"wall.contact_quadrature_degree": -2}, "'wall.contact_quadrature_degree' = -2 must be >= 0"),
])
def test_bad_contact_keys_are_refused(overrides, words):
    with pytest.raises(SceneError) as err:
        coarse(**overrides)
    assert words in str(err.value) and "\n" not in str(err.value)


def test_contact_keys_on_a_device_without_floor_are_refused():
    from fsi.devices import device_for
    from fsi.scene import apply_overrides, load
    from conftest import ROOT

    scene = apply_overrides(load(ROOT / "demos" / "turek_csm1.toml"),
                            {"wall.contact_gap": 0.01})
    with pytest.raises(SceneError, match="'wall.contact_gap' = 0.01 is not for"):
        device_for(scene).accept(scene)


def test_contact_length_of_a_dip_between_nodes():
    """A contact narrower than an edge, between its nodes (all of them out of contact),
    still counts."""
    from types import SimpleNamespace as NS

    disc = NS(scales=NS(length=1.0), domain=NS(dims=NS(H=1.0)), contact=NS(touching=0.1))
    X = np.array([-0.3, 0.1, 0.5])  # one edge, midpoint in the middle
    gap = 0.099 + X**2  # 0.189, 0.109, 0.349 at the nodes; 0.099 at X = 0
    assert contact_length(disc, X, 1.0 - gap) == pytest.approx(2 * np.sqrt(0.001), rel=1e-9)


def test_valve_closes_and_its_closing_pressure_holds_on_a_finer_mesh(shared_tmp, caplog):
    """The valve sweep converges through closure on a coarse mesh and on the default one; the
    closing pressure agrees to 0.5 %; once closed the flow has fallen to a leakage, which the
    contact's lubrication flow bounds, and which the run says has no error estimate."""
    from fsi.report.contact import UNCHECKED_LEAKAGE_QUADS

    coarse_run = run(_valve(**{"mesh.membrane_cells": 1}), shared_tmp / "coarse",
                     write_fields=False)
    fine = run(_valve(), shared_tmp / "fine", write_fields=False)
    said = [r.getMessage() for r in caplog.records]
    assert said.count(UNCHECKED_LEAKAGE_QUADS) == 2  # once a run
    for s in (coarse_run, fine):
        assert s["converged"] and s["closed"] is True
        assert s["closing_pressure"] is not None
        assert 21e3 < s["closing_pressure"] < 24e3
        open_flow = s["sweep"][0]["flow_rate"]
        assert s["leakage"] == s["flow_rate"] < 0.02 * open_flow
        assert s["contact_length"] > 0
        # Below the lubrication flow through the contact (to the gap's rise within it).
        assert 0.0 < s["leakage"] < 1.05**3 * s["lubrication_flow"]
    assert abs(coarse_run["closing_pressure"] - fine["closing_pressure"]) \
        <= 5e-3 * fine["closing_pressure"]
    assert coarse_run["dofs"] < fine["dofs"]


def test_arclength_through_closure(shared_tmp):
    """Pseudo-arclength continuation, its metric weighted per field, follows the valve
    through the contact onset to the end value; its closing pressure is the natural
    sweep's."""
    overrides = {"mesh.membrane_cells": 1, "sweep.values": [15e3, 30e3]}
    arc = run(_valve(**overrides, **{"sweep.method": "arclength"}), shared_tmp / "arc",
              write_fields=False)
    values = [r["value"] for r in arc["sweep"]]
    assert arc["converged"] and values[-1] == 30e3 and len(values) > 3
    assert values == sorted(values)  # no fold here: the branch only goes up
    assert arc["closed"] is True and arc["contact_length"] > 0
    natural = run(_valve(**{"mesh.membrane_cells": 1}), shared_tmp / "natural",
                  write_fields=False)
    assert abs(arc["closing_pressure"] - natural["closing_pressure"]) \
        <= 5e-3 * natural["closing_pressure"]


def test_valve_at_the_default_gap_goes_to_three_times_its_closing_pressure(shared_tmp, comm):
    """The demo's spine mesh motion on a coarse mesh: every value of the sweep to 70 kPa, 3
    times the closing pressure, converges with the default 0.5 % gap; the gap is held (to 5 %:
    with flow the penalty gives a little under the syrup's pressure, 0.957 um of the 1 um on
    this coarse mesh; without flow it holds to 1 %, as the onset test asserts), and the fluid
    mesh's floor nodes have slid along the floor (their normal displacement held at 0) under
    the closed valve."""
    values = [0.0, 15e3, 20e3, 22e3, 23e3, 24e3, 26e3, 30e3, 40e3, 50e3, 60e3, 70e3]
    scene = _valve(**{"mesh.membrane_cells": 1, "sweep.values": values})
    assert scene.wall.contact_gap == 0.005 and scene.solver.mesh_motion == "spine"
    s = run(scene, shared_tmp / "spine", write_fields=False)
    assert s["converged"] and s["closed"] is True
    assert values[-1] >= 3.0 * s["closing_pressure"] > 3.0 * 21e3
    assert min(r["min_gap"] for r in s["sweep"]) >= 0.95 * 0.005 * H
    solver = build(scene)
    solve_scene(solver, values=[0.0, 20e3, 24e3, 30e3])
    x = solver.disc.state
    moved = []
    for k in (0, 1):  # along the floor, normal to it
        V, to_W = x.function_space.sub(2).sub(k).collapse()
        on = fem.locate_dofs_geometrical(V, lambda p: np.isclose(p[1], 0.0))
        local = np.abs(x.x.array[np.asarray(to_W)[on]])
        moved.append(comm.allreduce(float(local.max(initial=0.0)), op=MPI.MAX))
    assert moved[1] == 0.0 and moved[0] > 1e-3  # scaled by H


def test_spine_mesh_motion_is_refused_without_columns():
    """Only a mesh of columns over a floor takes it: the channel's quadrilaterals and
    channel-3d's hexahedra; the channel's triangles and a device without floor are refused
    with one line naming the key."""
    from fsi.devices import device_for
    from fsi.scene import apply_overrides, load
    from conftest import ROOT

    for scene, where in (
            (_valve(**{"mesh.cell_type": "triangle"}), "take mesh.cell_type = 'quadrilateral'"),
            (apply_overrides(load(ROOT / "demos" / "turek_fsi1.toml"),
                             {"solver.mesh_motion": "spine"}), "'turek-hron' has no such mesh")):
        with pytest.raises(SceneError) as err:
            device_for(scene)
        said = str(err.value)
        assert "'solver.mesh_motion' = 'spine' is not for" in said and where in said
        assert "\n" not in said
    device_for(apply_overrides(load(ROOT / "demos" / "valve_3d.toml"),
                               {"solver.mesh_motion": "spine"}))  # hexahedra: taken


def test_valve_closes_in_time_to_its_steady_leakage(shared_tmp):
    """The control pressure stepped to 40 kPa at t = 0: the membrane closes in a few ms
    (closing_time_s), and the leakage it settles to is the steady valve's at 40 kPa. With a
    3 % gap: the squeeze film drains into the default 0.5 % one (1 um) about (6 / 1)^3 times
    more slowly, past the 10 ms run (at 10 ms its flow still runs back out of the gap)."""
    coarse_40 = {"mesh.membrane_cells": 1, "load.external_pressure": 40e3,
                 "wall.contact_gap": 0.03}
    steady = run(_valve(**coarse_40, **{"sweep.values": [0.0, 20e3, 30e3, 40e3]}),
                 shared_tmp / "steady", write_fields=False)
    timed = run(_valve(**coarse_40, **{
        "sweep.parameter": "", "sweep.values": [], "wall.density": 965.0, "time.end": 0.01,
        "time.step": 5e-4, "time.initial": "steady", "time.external_pressure": "step 0"}),
        shared_tmp / "time", write_fields=False)
    assert timed["status"] == "done" and timed["closed"] is True
    assert 0.0 < timed["closing_time_s"] < 0.01
    assert timed["leakage"] == pytest.approx(steady["leakage"], rel=1e-3)


def test_contact_law_starts_where_touching_says_and_holds_the_gap():
    """The floor's pressure: 0 beyond `touching` (gap + w/2), C1 over the ramp, and past it
    k (gap - distance), so that the wall is held at the gap less p / k."""
    from dolfinx.mesh import create_unit_square

    from forms.contact import contact_pressure
    from fsi.discretisation.walls import CONTACT_RAMP, Contact

    msh = create_unit_square(MPI_SELF, 1, 1)
    gap, k = 0.01, 50.0
    w = CONTACT_RAMP * gap
    touching = Contact(gap=gap, stiffness=1.0, quadrature_degree=2).touching

    def p(distance):
        return fem.assemble_scalar(fem.form(contact_pressure(
            fem.Constant(msh, distance), gap, k, w) * ufl.dx(domain=msh)))

    assert p(touching * (1 + 1e-9)) == 0.0 and p(touching * (1 - 1e-6)) > 0.0
    assert p(touching - w) == pytest.approx(k * w / 2)  # the ramp's end, where it turns linear
    for distance in (gap - w, 0.5 * gap):
        assert p(distance) == pytest.approx(k * (gap - distance))
    # C1: the slope from both sides of the ramp's ends agrees.
    h = 1e-7 * gap
    for at in (touching, touching - w):
        left, right = (p(at) - p(at - h)) / h, (p(at + h) - p(at)) / h
        assert left == pytest.approx(right, abs=1e-4 * k)


def test_arclength_metric_weighs_each_field_by_its_share_of_the_tangent():
    """Two fields of very different size in the first tangent count alike; without fields
    every unknown counts 1/n."""
    from petsc4py import PETSc

    from fsi.solve.continuation import Metric

    t = PETSc.Vec().createWithArray(np.array([1e3, 2e3, 1e-3, 0.0]), comm=MPI_SELF)
    fields = [np.array([0, 1], dtype=np.int32), np.array([2, 3], dtype=np.int32)]
    metric = Metric.of(t, fields)
    share = [metric.dot(part, part) for part in _parts(t, fields)]
    assert share == pytest.approx([0.5, 0.5], rel=1e-12)  # each field half of |t|^2 = 1
    plain = Metric.of(t, None)
    assert plain.dot(t, t) == pytest.approx(t.dot(t) / 4)


def _parts(v, fields):
    """v restricted to each field (zero elsewhere)."""
    out = []
    for idx in fields:
        part = v.duplicate()
        part.set(0.0)
        part.array[idx] = v.array_r[idx]
        out.append(part)
    return out


def test_3d_valve_touches_holds_the_gap_and_leaks_at_its_corners(shared_tmp):
    """demos/valve_3d.toml on its coarsest mesh, swept through the contact onset with flow:
    it converges, the patch holds the gap, and the duct stays open beside the side walls —
    the flow past closure is still more than half the open valve's."""
    from conftest import ROOT
    from fsi.scene import apply_overrides, load

    scene = apply_overrides(load(ROOT / "demos" / "valve_3d.toml"), {
        "mesh.plane_cells": 1, "sweep.values": [0.0, 15e3, 22e3, 26e3]})
    s = run(scene, shared_tmp / "valve_3d", write_fields=False)
    assert s["converged"] and s["closing_pressure"] is not None
    assert 20e3 < s["closing_pressure"] < 26e3
    flows = [r["flow_rate"] for r in s["sweep"]]
    assert flows == sorted(flows, reverse=True) and flows[-1] > 0.5 * flows[0]
    assert s["contact_area"] > 0 and s["contact_force"] > 0 and s["closed"] is False
    assert s["leakage"] is None  # not closed: no leakage through a closed valve to report
    assert s["min_gap"] >= 0.99 * 0.03 * 200e-6
    # The last value's contact patch: its touching points are those of the reported width,
    # the gap held between the nodes too, the duct open away from the wall's middle.
    patch = np.loadtxt(shared_tmp / "valve_3d" / "contact_patch_003.csv", delimiter=",",
                       skiprows=1)
    shut = patch[:, 3].reshape(41, -1)
    assert shut.mean(axis=1).max() == pytest.approx(s["contact_width"], abs=1e-12)
    assert patch[:, 2].min() >= 0.99 * 0.03 * 200e-6 and patch[:, 2].max() > 0.9 * 200e-6
    if MPI.COMM_WORLD.rank == 0:  # the picture (fsi plot) from those files alone
        from fsi.report.plots import plot_contact_patches

        assert plot_contact_patches(shared_tmp / "valve_3d").stat().st_size > 10_000
    MPI.COMM_WORLD.barrier()


def test_contact_quadrature_degree_auto_and_given():
    """0 (auto): the volume forms' degree in 2D, 12 in 3D; a degree given is the degree used."""
    from types import SimpleNamespace as NS

    from fsi.discretisation.walls import CONTACT_DEGREE_3D, contact_of
    from fsi.scene import apply_overrides

    def domain(dim):
        return NS(device=NS(floor=True), dims=NS(H=1.0), floor=None,
                  mesh=NS(mesh=NS(geometry=NS(dim=dim))))

    scene = coarse()
    assert contact_of(scene, domain(2)).quadrature_degree == scene.solver.quadrature_degree
    assert contact_of(scene, domain(3)).quadrature_degree == CONTACT_DEGREE_3D == 12
    given = apply_overrides(scene, {"wall.contact_quadrature_degree": 7})
    assert contact_of(given, domain(2)).quadrature_degree == 7
    assert contact_of(given, domain(3)).quadrature_degree == 7


ROUNDED = {"geometry.cross_section": "rounded"}


@pytest.mark.parametrize("overrides, words", [
    ({"geometry.cross_section": "round"},
     "'geometry.cross_section' = 'round' must be one of 'rectangular', 'rounded'"),
    ({**ROUNDED, "fluid.inlet_pressure": 0.0},
     "'geometry.cross_section' = 'rounded' needs a pressure-controlled inlet"),
    ({**ROUNDED, "geometry.edge_depth": 0.031},
     "'geometry.edge_depth' = 0.031 must exceed the contact's touching distance 0.0315"),
    ({"geometry.edge_depth": 0.1},
     "'geometry.edge_depth' = 0.1 is only read with geometry.cross_section = 'rounded'"),
])
def test_bad_rounded_channel_keys_are_refused(overrides, words):
    from fsi.devices import device_for
    from fsi.scene import apply_overrides, load
    from conftest import ROOT

    with pytest.raises(SceneError) as err:
        scene = apply_overrides(load(ROOT / "demos" / "valve_3d.toml"), overrides)
        device_for(scene).accept(scene)
    assert words in str(err.value) and "\n" not in str(err.value)


def test_rounded_cross_section_is_for_channel_3d_only():
    from fsi.devices import device_for

    with pytest.raises(SceneError, match="'geometry.cross_section' = 'rounded' is not used by "
                                         "the channel device"):
        scene = coarse(**ROUNDED)
        device_for(scene).accept(scene)


def test_contact_over_a_rounded_floor_seals_and_balances_the_load(comm):
    """The rounded valve's membrane (demos/valve_3d_rounded.toml) pushed without flow onto the
    parabolic floor: the patch spreads to the clamped strip, so that a line across the width
    is shut (closed, where the rectangular duct's stays open), the gap is held, and the
    floor's vertical force (its pressure along the floor's normal) and the clamps' reactions
    balance pe L W."""
    from conftest import ROOT
    from fsi.discretisation import walls
    from fsi.report.observables import observables
    from fsi.scene import apply_overrides, load

    scene = apply_overrides(load(ROOT / "demos" / "valve_3d_rounded.toml"), {
        "fluid.inlet_pressure": 0.0, "fluid.inlet_velocity": 0.0,
        "load.external_pressure": 60e3, "sweep.values": [0.0, 20e3, 60e3],
        "mesh.plane_cells": 1})
    solver = build(scene, comm)
    reports, rows = [], []
    solve_scene(solver, lambda v, r, its: (reports.append(r),
                                           rows.append(observables(solver.disc))))
    assert all(r.converged for r in reports)
    disc, (rest, touching, obs) = solver.disc, rows
    # At rest: the gap is the clamped edge's, every point's closure 1; once touching, about
    # 0 (nodal: the patch's nodes sit within the penalty's yield of the touching distance).
    assert rest["min_gap"] == pytest.approx(0.05 * H, rel=1e-9)
    assert rest["closure"] == pytest.approx(1.0, abs=1e-9) and rest["contact_force"] == 0.0
    assert abs(touching["closure"]) < 0.01 and touching["contact_force"] > 0.0
    assert touching["closed"] == 0.0 and obs["closed"] == 1.0
    assert 0.0 < touching["contact_width"] < obs["contact_width"] < 1.0
    gap = 0.03 * H
    assert obs["min_gap"] >= 0.99 * gap
    u = ufl.split(disc.state)[disc.parts["displacement"]]
    u_s, dA, _ = walls.underside(disc.mesh, u, disc.contact)
    pressure, normal = walls.contact_terms(u_s, disc.coefficients, disc.contact, disc.mesh.mesh)
    assert disc.contact.floor is not None
    vertical = comm.allreduce(fem.assemble_scalar(fem.form(pressure * normal[2] * dA)))
    vertical *= 2.0 * disc.scales.stress * disc.scales.length**2  # both halves, in N
    assert vertical < 0.999 * obs["contact_force"]  # the floor's slope tilts the push
    # The discrete equilibrium, held to Newton's tolerance (measured 1.3e-5 on this sweep,
    # 6e-14 on 20 and 60 kPa alone), well inside the 0.5 % target.
    load_total = 60e3 * L * 3e-3
    assert abs(vertical + _clamp_reaction(disc) - load_total) <= 1e-4 * load_total


def test_lubrication_flow_bounds_a_closed_valves_leakage():
    """g^3 dp / (12 eta l) of a closed 2D row, 0 while open, None in 3D or without flow; a
    leakage more than twice it is called unresolved, naming the gap key."""
    from fsi.report.contact import UNRESOLVED_LEAKAGE, lubrication_flow, unresolved_leakage

    closed = {"closed": 1.0, "contact_length": 20e-6, "min_gap": 1e-6, "pressure_drop": 3e3,
              "flow_rate": 1e-10}
    bound = lubrication_flow(closed, 0.05)
    assert bound == pytest.approx(1e-18 * 3e3 / (12 * 0.05 * 20e-6), rel=1e-14)
    assert lubrication_flow({**closed, "closed": 0.0, "contact_length": 0.0}, 0.05) == 0.0
    assert lubrication_flow({**closed, "pressure_drop": 0.0}, 0.05) is None
    assert lubrication_flow({k: v for k, v in closed.items() if k != "contact_length"},
                            0.05) is None
    resolved = {**closed, "lubrication_flow": bound, "flow_rate": UNRESOLVED_LEAKAGE * bound}
    assert unresolved_leakage(resolved) is None
    why = unresolved_leakage({**resolved, "flow_rate": 30 * bound})
    assert "30 times" in why and "wall.contact_gap" in why


def test_valve_at_the_default_gap_says_its_leakage_is_unresolved(shared_tmp, caplog):
    """The default 0.5 % gap on the channel's default triangles closes, but the triangles
    squeezed into the 1 um gap carry far more than the gap's lubrication flow: the run says
    so."""
    s = run(_valve(**TRIANGLES, **{"wall.contact_gap": 0.005, "solver.stiffening": 0.0,
                      "sweep.values": [0.0, 20e3, 22e3, 24e3]}),
            shared_tmp / "default_gap", write_fields=False)
    assert s["converged"] and s["closed"] is True
    assert s["leakage"] > 2.0 * s["lubrication_flow"] > 0.0
    assert any("times the lubrication flow" in r.getMessage() for r in caplog.records)
