"""A shallow PDMS channel bonded to glass: H x W x L, its roof (thickness t) compliant over the
whole length, so that the flow's own pressure bulges it (Gervais et al. 2006, Christov et al.
2018). No rigid sections: the pressure drop is over L. geometry.walls = 'block' makes the side
walls (thickness geometry.side) part of the same PDMS body."""

from __future__ import annotations

from mpi4py import MPI

from fsi.devices.base import Device, Domain
from fsi.devices.channel import ROLES
from fsi.devices.sizes import Cells, graded_cells
from fsi.scene import Scene, SceneError
from fsi.scene.physics import Scales
from fsi.theory.rigid_channel import mortensen_factor
from geometry import ChannelDims, Marker
from geometry.meshing import graded_fractions, subdivided
from geometry.shallow3d import build_shallow_channel, cross_fractions, side_fractions


def _sizes(scene: Scene, unit: float) -> dict:
    """Scaled cell sizes: h across the width (h / edge_factor at the side walls), along the
    length L / length_cells (h at the clamped ends)."""
    g, m = scene.geometry, scene.mesh
    h = g.W / unit / m.plane_cells
    return {"h": h, "edge": h / m.edge_factor, "along": max(g.L / unit / m.length_cells, h)}


def build(scene: Scene, scales: Scales, comm: MPI.Comm) -> Domain:
    g, m, s = scene.geometry, scene.mesh, scales.length
    z = _sizes(scene, s)
    H, W, L, t, side = g.H / s, g.W / s, g.L / s, g.t / s, g.side / s
    # Refinement splits every cell of the graded mesh: nested meshes.
    cross = subdivided(cross_fractions(W, z["h"], z["edge"], m.half_width), m.refinement)
    along = subdivided(graded_fractions(L, z["along"], z["h"]), m.refinement)
    through = subdivided(side_fractions(side, z["h"], z["edge"]), m.refinement)
    n = 2**m.refinement
    mesh = build_shallow_channel(H, W, L, t, side, cross, along, through, m.fluid_cells * n,
                                 m.membrane_cells * n, g.walls == "block", m.half_width, comm)
    return Domain(DEVICE, ChannelDims(H=H, L=L, t=t, Lu=0.0, Ld=0.0), mesh,
                  half_width=m.half_width, duct=1.0 / mortensen_factor(g.W / g.H))


def cells(scene: Scene) -> Cells:
    """The plan's rectangles (graded as build grades them) times the layers; hexahedra."""
    g, m = scene.geometry, scene.mesh
    z = _sizes(scene, g.H)
    W, L, t, side = g.W / g.H, g.L / g.H, g.t / g.H, g.side / g.H
    n = 2**m.refinement
    across = graded_cells(W, z["h"], z["edge"]) / (2 if m.half_width else 1) * n
    along = graded_cells(L, z["along"], z["h"]) * n
    walls = 0.0
    if g.walls == "block":
        walls = graded_cells(2 * side, z["h"], z["edge"]) / 2 * n * (1 if m.half_width else 2)
    fluid = across * along * m.fluid_cells * n
    solid = (across + walls) * along * m.membrane_cells * n + walls * along * m.fluid_cells * n
    return Cells(fluid=fluid, solid=solid, kind="hexahedron",
                 smallest=min(z["edge"], 1.0 / m.fluid_cells, t / m.membrane_cells) / n / L)


def _check(scene: Scene) -> None:
    g = scene.geometry
    if g.walls == "roof" and g.side != type(g)().side:
        raise SceneError(f"scene key 'geometry.side' = {g.side!r} is only read with "
                         "geometry.walls = 'block'; remove it")
    if scene.sweep.parameter == "geometry.side" and g.walls == "roof":
        raise SceneError("scene key 'sweep.parameter' = 'geometry.side' needs geometry.walls "
                         "= 'block'")


DEVICE = Device(
    name="shallow-channel",
    summary="a shallow channel H x W x L bonded to glass, its roof of thickness t compliant "
            "over the whole length (walls = 'block': side walls too)",
    build=build,
    geometry_keys=("H", "L", "t", "W", "walls", "side"),
    mesh_keys=("fluid_cells", "plane_cells", "length_cells", "edge_factor", "half_width"),
    roles=ROLES + (Marker.SYMMETRY,),
    cells=cells,
    check=_check,
    pressure_inlet=True,
    # In-plane cells halved twice from the demo's coarse mesh (make shallow): the pressure
    # drop converges at 2.2, the roof's bulge at 2.0 (the layers through H and t moved the
    # demo's values by at most 0.05 % and 0.17 %).
    order=2.0,
    sections=lambda scene: [(scene.geometry.L, "roof")],
)
