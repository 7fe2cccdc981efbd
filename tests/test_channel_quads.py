"""The 2D channel on structured quadrilaterals (mesh.cell_type = "quadrilateral"): counted
before it is made, converging at its rate to the triangles' solution, a valve that closes
with its leakage under the lubrication bound, refused on the 3D devices."""

import numpy as np
import pytest

from conftest import coarse, valve
from fsi.devices import device_for
from fsi.report.observables import observables
from fsi.run import run
from fsi.scene import SceneError, apply_overrides
from fsi.solve import build, solve_scene

QUADS = {"mesh.cell_type": "quadrilateral"}


def _observed(scene) -> dict:
    solver = build(scene)
    solve_scene(solver)
    return observables(solver.disc)


def test_quadrilateral_mesh_is_the_counted_one(comm):
    """Every cell a quadrilateral, as many as the device counts before meshing, the fluid's
    and the membrane's cells meeting on the interface's columns."""
    from dolfinx import mesh as dmesh
    from geometry import Marker

    scene = coarse(**QUADS, **{"mesh.refinement": 1})
    disc = build(scene).disc
    msh = disc.mesh.mesh
    assert msh.topology.cell_type == dmesh.CellType.quadrilateral
    counted = device_for(scene).cells(scene)
    tags = disc.mesh.cell_tags
    local = msh.topology.index_map(2).size_local
    for marker, expected in ((Marker.FLUID, counted.fluid), (Marker.SOLID, counted.solid)):
        cells = tags.find(marker)
        assert comm.allreduce(int(np.sum(cells < local))) == expected
    # The interface's facets: one per membrane column (the fluid's top and the wall's bottom
    # are the same facets, so both meshes conform there).
    facets = disc.mesh.facet_tags.find(Marker.INTERFACE)
    owned = facets[facets < msh.topology.index_map(1).size_local]
    columns = round(counted.solid / (scene.mesh.membrane_cells * 2))
    assert comm.allreduce(len(owned)) == columns


def test_paper_scene_on_quadrilaterals_converges_to_the_triangles():
    """Three nested refinements: the observed orders of the deflection and pressure drop
    (measured 1.41, 1.49), and their extrapolation against the triangles twice refined
    (measured 3.5e-5 and 9e-6 apart)."""
    values = []
    for level in range(3):
        o = _observed(coarse(**QUADS, **{"mesh.membrane_cells": 1, "mesh.fluid_cells": 1,
                                         "mesh.corner_factor": 8.0, "mesh.refinement": level}))
        values.append([o["max_deflection"], o["pressure_drop"]])
    v = np.array(values)
    orders = np.log2(np.abs(v[1] - v[0]) / np.abs(v[2] - v[1]))
    assert np.all(orders > 1.3), (v, orders)
    extrapolated = v[2] + (v[2] - v[1]) / (2.0**orders - 1.0)
    tri = _observed(coarse(**{"mesh.corner_factor": 8.0, "mesh.refinement": 2}))
    reference = np.array([tri["max_deflection"], tri["pressure_drop"]])
    assert np.all(np.abs(extrapolated - reference) < 1e-4 * np.abs(reference)), \
        (extrapolated, reference)


def test_valve_on_quadrilaterals_closes_under_the_lubrication_bound(shared_tmp, caplog):
    """The valve demo (2 mm leads) on quadrilaterals with the default mesh motion (neo-Hookean,
    Poisson ratio 0.2) and a 3 % gap (the demo's spine motion and 0.5 % gap are
    tests/test_contact.py's): closes near the triangles' 21.8 kPa, its leakage stays under the
    lubrication flow through its contact, and the run says what the quadrilaterals'
    unchecked leakage is worth."""
    from fsi.report.contact import UNCHECKED_LEAKAGE_QUADS

    s = run(valve(**QUADS, **{"solver.mesh_motion": "hyperelastic", "wall.contact_gap": 0.03,
                              "solver.mesh_poisson_ratio": 0.2,
                              "sweep.values": [0.0, 16e3, 20e3, 22e3, 24e3]}),
            shared_tmp / "quads", write_fields=False)
    assert s["converged"] and s["closed"] is True
    assert 21e3 < s["closing_pressure"] < 23e3
    assert 0.0 < s["leakage"] < 1.05**3 * s["lubrication_flow"]
    assert [r.getMessage() for r in caplog.records].count(UNCHECKED_LEAKAGE_QUADS) == 1


@pytest.mark.parametrize("device, kind", [("channel", "hexahedron"),
                                          ("channel", "tetrahedron"),
                                          ("membrane-3d", "quadrilateral"),
                                          ("channel-3d", "triangle")])
def test_a_cell_type_the_device_has_not_is_refused(device, kind):
    scene = apply_overrides(coarse(), {"geometry.device": device, "mesh.cell_type": kind,
                                       **({"fluid.inlet_velocity": 0.0}
                                          if device == "membrane-3d" else {})})
    with pytest.raises(SceneError, match=f"'mesh.cell_type' = '{kind}' is not for "):
        device_for(scene)


def test_the_iterative_solver_is_refused_on_quadrilaterals():
    """The coupled field split does not converge on quadrilateral cells (measured on the
    paper scene and the valve): said in one line instead of 500 Krylov iterations."""
    scene = coarse(**{"mesh.cell_type": "quadrilateral", "solver.linear_solver": "iterative"})
    with pytest.raises(SceneError, match=r"'solver.linear_solver' = 'iterative' does not "
                                         r"converge on quadrilateral cells"):
        build(scene)
