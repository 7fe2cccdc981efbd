"""Each device's declaration matches what its builder makes: the boundary roles its mesh
carries are the ones it declares (no more, no fewer), on 1 and on 2 ranks."""

import numpy as np
import pytest
from mpi4py import MPI

from fsi import scene as scenes
from fsi.accuracy.estimate import coarser
from fsi.devices import DEVICES, device_for

from conftest import ROOT

# A coarse scene of each built-in device (mesh-file reads the user's groups instead).
COARSE = {
    "channel": ("microchannel_2d.toml", {"mesh.membrane_cells": 1, "mesh.fluid_cells": 1}),
    "channel-3d": ("channel_3d.toml", {"mesh.plane_cells": 1, "mesh.fluid_cells": 1,
                                       "mesh.membrane_cells": 1}),
    "couette": ("couette_layer.toml", {"mesh.membrane_cells": 1}),
    "membrane-3d": ("membrane_3d.toml", {"mesh.plane_cells": 2, "mesh.membrane_cells": 1}),
    "turek-hron": ("turek_fsi1.toml", {"mesh.membrane_cells": 2, "mesh.fluid_cells": 4}),
    "shallow-channel": ("shallow_channel_3d.toml", {"mesh.plane_cells": 4,
                                                    "mesh.length_cells": 2}),
}


def test_every_built_in_device_has_a_coarse_scene_here():
    assert set(COARSE) == set(DEVICES) - {"mesh-file"}


@pytest.mark.parametrize("name", sorted(COARSE))
def test_mesh_carries_the_declared_roles(name):
    path, overrides = COARSE[name]
    scene = scenes.apply_overrides(scenes.load(ROOT / "demos" / path), overrides)
    device = device_for(scene)
    assert device.name == name
    domain = device.build(scene, device.scales(scene, device.physics(scene)), MPI.COMM_WORLD)
    local = np.concatenate([domain.mesh.cell_tags.values, domain.mesh.facet_tags.values])
    present = set().union(*MPI.COMM_WORLD.allgather({int(v) for v in local}))
    assert present == {int(role) for role in device.roles}


def plate_nodes(**mesh):
    """The x and z coordinates of the membrane-3d plate's nodes (scaled), from every rank."""
    scene = scenes.apply_overrides(scenes.load(ROOT / "demos" / "membrane_3d.toml"), {
        "geometry.W": 1e-3, "mesh.membrane_cells": 1, **mesh})
    device = device_for(scene)
    scales = device.scales(scene, device.physics(scene))
    x = device.build(scene, scales, MPI.COMM_WORLD).mesh.mesh.geometry.x
    gathered = np.concatenate(MPI.COMM_WORLD.allgather(x))
    return (np.unique(np.round(gathered[:, 0], 9)), np.unique(np.round(gathered[:, 2], 9)),
            scene.geometry.L / scales.length)


GEOMETRIC = {"mesh.edge_grading": "geometric"}


@pytest.mark.parametrize("edge_factor", [4.0, 8.0])
def test_membrane_hexahedra_are_graded_toward_the_clamped_edges(edge_factor):
    """At 16 plane cells the cells at x = -L/2 are h / edge_factor across (h = L / 16) and
    grow to about h in the middle. (On coarse meshes the graded cells fill the half before
    reaching h and are stretched to it: the edge cell is then up to 1.4 h / edge_factor.)"""
    xs, _, L = plate_nodes(**{"mesh.plane_cells": 16, "mesh.edge_factor": edge_factor,
                              **GEOMETRIC})
    h = L / 16
    assert xs[1] - xs[0] == pytest.approx(h / edge_factor, rel=1e-6)
    assert 0.95 * h < np.max(np.diff(xs)) <= h * (1 + 1e-9)


def test_membrane_refinement_splits_every_cell():
    """mesh.refinement = 1 halves every cell of the graded mesh and doubles the layers: the
    refined meshes are nested."""
    coarse_x, coarse_z, _ = plate_nodes(**{"mesh.plane_cells": 4, **GEOMETRIC})
    fine_x, fine_z, _ = plate_nodes(**{"mesh.plane_cells": 4, "mesh.refinement": 1, **GEOMETRIC})
    assert len(fine_x) == 2 * len(coarse_x) - 1 and len(fine_z) == 2 * len(coarse_z) - 1
    assert np.allclose(fine_x[::2], coarse_x, atol=1e-8)
    assert np.allclose(fine_z[::2], coarse_z, atol=1e-8)


def test_membrane_power_grading_steepens_as_it_refines():
    """mesh.edge_grading = 'power' (the demo's): x = s^2 over each half side, plane_cells / 2
    cells a half, so the end cell is (L / 2) / n^2 and the middle ones about L / n, with a
    node on the centreline; mesh.refinement doubles n (and the layers): every node kept, the
    end cell 4 times smaller, not 2."""
    coarse_x, coarse_z, L = plate_nodes(**{"mesh.plane_cells": 8})
    fine_x, fine_z, _ = plate_nodes(**{"mesh.plane_cells": 8, "mesh.refinement": 1})
    n = 4
    assert len(coarse_x) == 2 * n + 1 and np.min(np.abs(coarse_x)) < 1e-12
    assert coarse_x[1] - coarse_x[0] == pytest.approx(L / 2 / n**2, rel=1e-6)
    assert np.max(np.diff(coarse_x)) == pytest.approx(L / 2 * (1 - ((n - 1) / n) ** 2))
    assert len(fine_x) == 2 * len(coarse_x) - 1 and np.allclose(fine_x[::2], coarse_x, atol=1e-8)
    assert (fine_x[1] - fine_x[0]) == pytest.approx((coarse_x[1] - coarse_x[0]) / 4, rel=1e-6)
    assert np.allclose(fine_z[::2], coarse_z, atol=1e-8) and len(fine_z) == 3  # 1 layer, 2
    # The exponent is the scene's: beta = 3 makes the end cell (L / 2) / n^3.
    cubic_x, _, _ = plate_nodes(**{"mesh.plane_cells": 8, "mesh.grading_exponent": 3.0})
    assert cubic_x[1] - cubic_x[0] == pytest.approx(L / 2 / n**3, rel=1e-6)


def test_membrane_power_grading_of_the_longer_side():
    """Along the longer side: end zones half the shorter side long, graded as its halves (the
    same cells at the clamped edges), uniform cells between, at most twice the shorter side's
    middle cell, an even count of them (a node at y = 0); nested under refinement."""
    from fsi.devices.membrane_3d import POWER_LONG_ASPECT

    def plan_y(**mesh):
        scene = scenes.apply_overrides(scenes.load(ROOT / "demos" / "membrane_3d.toml"), {
            "geometry.W": 3e-3, "mesh.membrane_cells": 1, "mesh.plane_cells": 8, **mesh})
        device = device_for(scene)
        x = device.build(scene, device.scales(scene, device.physics(scene)),
                         MPI.COMM_WORLD).mesh.mesh.geometry.x
        g = np.concatenate(MPI.COMM_WORLD.allgather(x))
        return np.unique(np.round(g[:, 0], 9)), np.unique(np.round(g[:, 1], 9))

    xs, ys = plan_y()
    short_cells, long_cells = np.diff(xs), np.diff(ys)
    assert np.allclose(long_cells[:4], short_cells[:4], rtol=1e-6)  # the end zone
    middle = long_cells[4:-4]
    assert np.allclose(middle, middle[0]) and len(middle) % 2 == 0
    assert middle[0] <= POWER_LONG_ASPECT * 2 * (xs[-1] - xs[0]) / (2 * 4) * (1 + 1e-9)
    assert np.min(np.abs(ys)) < 1e-12
    _, fine_ys = plan_y(**{"mesh.refinement": 1})
    assert np.allclose(fine_ys[::2], ys, atol=1e-8)


def test_a_mesh_key_the_device_does_not_read_is_named(caplog):
    """Mesh keys are shared across devices (not refused), but one a device does not read is
    named in a warning, once; the demos set none."""
    import logging

    base = scenes.load(ROOT / "demos" / "microchannel_2d.toml")
    with caplog.at_level(logging.WARNING):
        device_for(scenes.apply_overrides(base, {"mesh.plane_cells": 7}))
        device_for(scenes.apply_overrides(base, {"mesh.plane_cells": 7}))
    said = [r.getMessage() for r in caplog.records if "not used by" in r.getMessage()]
    assert said == ["mesh.plane_cells = 7: not used by the channel device, no effect"]
    # A key the device reads on one cell type and not on another: named with why, and not
    # halved (nor its parity asked) for the error estimate's coarser mesh.
    caplog.clear()
    quads = scenes.apply_overrides(base, {"mesh.cell_type": "quadrilateral",
                                          "mesh.fluid_cells": 3})
    with caplog.at_level(logging.WARNING):
        device = device_for(quads)
    said = [r.getMessage() for r in caplog.records if "not used by" in r.getMessage()]
    assert len(said) == 1 and said[0].startswith(
        "mesh.fluid_cells = 3: not used by the channel device (its quadrilaterals' layers")
    coarse, why = coarser(quads, device)
    assert why == "" and coarse.mesh.fluid_cells == 3
    assert coarse.mesh.membrane_cells == quads.mesh.membrane_cells // 2
    caplog.clear()
    with caplog.at_level(logging.WARNING):
        for demo in sorted((ROOT / "demos").glob("*.toml")):
            device_for(scenes.load(demo))
    assert not [r for r in caplog.records if "not used by" in r.getMessage()]


def test_the_grading_keys_the_chosen_grading_does_not_read_are_named(caplog):
    """mesh.edge_factor means nothing to the power grading, mesh.grading_exponent nothing to
    the geometric one: each is named in a warning (with why) where the other grading is on."""
    import logging

    demo = scenes.load(ROOT / "demos" / "membrane_3d.toml")
    cases = [({"mesh.edge_factor": 4.0}, "mesh.edge_factor = 4.0"),
             ({"mesh.edge_grading": "geometric", "mesh.grading_exponent": 3.0},
              "mesh.grading_exponent = 3.0")]
    for overrides, named in cases:
        caplog.clear()
        with caplog.at_level(logging.WARNING):
            device_for(scenes.apply_overrides(demo, overrides))
        said = [r.getMessage() for r in caplog.records if "not used by" in r.getMessage()]
        assert len(said) == 1 and said[0].startswith(named) and "membrane-3d" in said[0]


def test_power_graded_edges_coarser_than_the_wall_is_thin_are_named(caplog):
    """The power grading's end cells follow mesh.plane_cells, not t: where they exceed t / 2
    (the thin plate at 12 plane cells: 0.69 t, 1.2 % low) the build says so and names the
    plane cells that give t / 4; the demo (0.08 t) and the plate at 20 cells (0.25 t) not."""
    import logging

    demo = scenes.load(ROOT / "demos" / "membrane_3d.toml")
    plate = {"geometry.t": 20e-6, "geometry.W": 1e-3, "mesh.membrane_cells": 1}
    said = {}
    for name, overrides in (("demo", {"mesh.membrane_cells": 1}),
                            ("plate 12", {**plate, "mesh.plane_cells": 12}),
                            ("plate 20", {**plate, "mesh.plane_cells": 20})):
        scene = scenes.apply_overrides(demo, overrides)
        device = device_for(scene)
        caplog.clear()
        with caplog.at_level(logging.WARNING):
            device.build(scene, device.scales(scene, device.physics(scene)), MPI.COMM_WORLD)
        said[name] = [r.getMessage() for r in caplog.records if "clamped edges" in r.getMessage()]
    assert said["demo"] == [] and said["plate 20"] == []
    assert len(said["plate 12"]) == 1 and "0.694 t" in said["plate 12"][0]
    assert "mesh.plane_cells = 20 gives 0.25 t" in said["plate 12"][0]


def turek_cells(**mesh):
    """Centroids (m) and diameters (m) of the turek-hron fluid mesh's triangles, every rank's
    own (not its ghosts: how many a rank has depends on the partition)."""
    scene = scenes.apply_overrides(scenes.load(ROOT / "demos" / "turek_fsi1.toml"), {
        "mesh.membrane_cells": 2, "mesh.fluid_cells": 5, **mesh})
    device = device_for(scene)
    scales = device.scales(scene, device.physics(scene))
    msh = device.build(scene, scales, MPI.COMM_WORLD).mesh.mesh
    x = msh.geometry.x[:, :2] * scales.length
    cells = msh.geometry.dofmap[:msh.topology.index_map(2).size_local, :3]
    corners = x[cells]
    sides = np.linalg.norm(corners - np.roll(corners, 1, axis=1), axis=2)
    return (np.concatenate(MPI.COMM_WORLD.allgather(corners.mean(axis=1))),
            np.concatenate(MPI.COMM_WORLD.allgather(sides.max(axis=1))))


def test_turek_hron_wake_box_refines_the_wake_only(caplog):
    """mesh.wake_cells = 20 puts cells of about H / 20 in the box behind the flag (x from the
    cylinder to 5 diameters behind its tail, 1.5 diameters each side) and leaves the far
    field as it was; a box no finer than mesh.fluid_cells is no box, and says so."""
    import logging

    H = 0.41
    plain_x, plain_h = turek_cells()
    wake_x, wake_h = turek_cells(**{"mesh.wake_cells": 20})
    with caplog.at_level(logging.WARNING):
        assert len(turek_cells(**{"mesh.wake_cells": 5})[0]) == len(plain_x)
    said = [r.getMessage() for r in caplog.records if "wake" in r.getMessage()]
    assert said == ["mesh.wake_cells = 5 is not more than mesh.fluid_cells = 5: no wake box (the "
                    "wake has the far field's cells)"]
    inside = ((wake_x[:, 0] > 0.65) & (wake_x[:, 0] < 1.05)
              & (np.abs(wake_x[:, 1] - 0.2) < 0.1))
    assert wake_h[inside].max() < 1.3 * H / 20 < 0.7 * plain_h[
        (plain_x[:, 0] > 0.65) & (plain_x[:, 0] < 1.05)].max()
    # The outlet's end, beyond the box's grading.
    assert wake_h[wake_x[:, 0] > 1.8].max() == pytest.approx(
        plain_h[plain_x[:, 0] > 1.8].max(), rel=0.15)


def test_error_estimate_coarsens_the_wake_box_with_the_rest():
    """The error estimate's coarser mesh halves the wake box's cells too (CFD3's demo: 40 to
    20 with the far field's 20 to 10), so every cell is twice as large."""
    scene = scenes.load(ROOT / "demos" / "turek_cfd3.toml")
    coarse, why = coarser(scene, device_for(scene))
    assert why == ""
    assert (coarse.mesh.wake_cells, coarse.mesh.fluid_cells, coarse.mesh.membrane_cells) == (
        scene.mesh.wake_cells // 2, scene.mesh.fluid_cells // 2, scene.mesh.membrane_cells // 2)
    assert scene.mesh.wake_cells == 40
