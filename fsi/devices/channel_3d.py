"""The paper's device in 3D: a duct H x W (y across, z up) whose roof has the membrane
L x W x t over its middle section, clamped on its four sides. Optionally only the half y >= 0
is meshed, with mirror conditions on y = 0; the truncated rigid ends are exact duct flow."""

from __future__ import annotations

import logging

from mpi4py import MPI

from forms.contact import CONTACT_RAMP
from fsi.devices.base import Device, Domain, cell_type, membrane_sections, size_factor
from fsi.devices.channel import ROLES, along_fractions, channel_dims
from fsi.devices.sizes import TETS_PER_PRISM, Cells, graded, lengths_in, triangles
from fsi.scene import Scene, SceneError
from fsi.scene.physics import Scales
from fsi.theory.rigid_channel import mortensen_factor
from geometry import Marker, RoundedFloor, build_channel_3d, build_channel_3d_hex
from geometry.meshing import subdivided
from geometry.shallow3d import cross_fractions

# Its cells where the scene leaves them to the device (mesh.cell_type = 'auto'): graded
# hexahedra (docs/channel_3d.md: the bulge about 1 % low on 39k unknowns with two layers
# through t, where tetrahedra are 10 % low on 36k and 13 % on 12k).
CELLS = "hexahedron"

log = logging.getLogger(__name__)


def _sizes(scene: Scene, scales: Scales) -> tuple[float, int, int]:
    """The cell size over the membrane (twice that at the channel's ends), the layers across
    H and through t."""
    g, m = scene.geometry, scene.mesh
    h = min(g.L, g.W) / scales.length / m.plane_cells * size_factor(scene)
    return h, m.fluid_cells * 2**m.refinement, m.membrane_cells * 2**m.refinement


def _hex_fractions(scene: Scene, dims, W: float) -> tuple[list[list[float]], list[float]]:
    """The hexahedral mesh's node fractions along the upstream duct, the membrane and the
    downstream duct, and across the width, before mesh.refinement splits every cell:
    h / edge_factor at the membrane's clamped edges (and in the fluid beside them), growing by
    1.25 a cell to h over the membrane and to 2 h along the ducts."""
    m = scene.mesh
    h = min(dims.L, W) / m.plane_cells
    edge = h / m.edge_factor
    return along_fractions(dims, h, 2 * h, edge), cross_fractions(W, h, edge, m.half_width)


def rounded_floor(scene: Scene, scales: Scales) -> RoundedFloor | None:
    """The scaled floor of a rounded duct, None for a rectangular one."""
    g = scene.geometry
    if g.cross_section != "rounded":
        return None
    H = g.H / scales.length
    return RoundedFloor(H=H, W=g.W / scales.length, edge=g.edge_depth * H)


def _check(scene: Scene) -> None:
    g, w = scene.geometry, scene.wall
    if g.cross_section != "rounded":
        if g.edge_depth != type(g)().edge_depth:
            raise SceneError(f"scene key 'geometry.edge_depth' = {g.edge_depth!r} is only read "
                             "with geometry.cross_section = 'rounded'; remove it")
        return
    # A fully developed inflow and the rigid ends left out are a rectangular duct's.
    if scene.has_flow and not scene.pressure_controlled:
        raise SceneError("scene key 'geometry.cross_section' = 'rounded' needs a "
                         "pressure-controlled inlet (fluid.inlet_pressure > 0): the inflow "
                         "profile of a rounded duct is not built")
    # The clamped edge cannot move: were it within the touching distance, the floor would
    # push on the wall at rest.
    touching = w.contact_gap * (1.0 + CONTACT_RAMP / 2.0)
    if w.contact_gap > 0 and g.edge_depth <= touching:
        raise SceneError(f"scene key 'geometry.edge_depth' = {g.edge_depth!r} must exceed the "
                         f"contact's touching distance {touching:g} (wall.contact_gap "
                         f"{w.contact_gap:g} and its ramp): the clamped edge would touch at rest")


def build(scene: Scene, scales: Scales, comm: MPI.Comm) -> Domain:
    """mesh.plane_cells along the membrane's shorter side (twice that size at the channel's
    ends), mesh.fluid_cells layers across H, membrane_cells through t; hexahedra graded
    mesh.edge_factor times toward the clamped edges, or tetrahedra on a uniform plan."""
    g, m = scene.geometry, scene.mesh
    dims, up, down = channel_dims(scene, scales)
    h, fluid_layers, membrane_layers = _sizes(scene, scales)
    W = g.W / scales.length
    floor = rounded_floor(scene, scales)
    if cell_type(scene, CELLS) == "hexahedron":
        along, cross = _hex_fractions(scene, dims, W)
        # Every cell split 2**refinement times: nested meshes.
        along = [subdivided(f, m.refinement) for f in along]
        cross = subdivided(cross, m.refinement)
        n = 2**m.refinement
        mesh = build_channel_3d_hex(dims, W, along, cross, m.fluid_cells * n,
                                    m.membrane_cells * n, m.half_width, comm, floor)
    else:
        if scene.wall.model != "rigid":
            log.warning("mesh.cell_type = 'tetrahedron': channel-3d's membrane is too stiff on "
                        "tetrahedra (the demo's bulge 13 % low on 12k unknowns, 10 % on 36k, "
                        "docs/channel_3d.md); the default hexahedra are within about 1 %")
        mesh = build_channel_3d(dims, W, h, 2 * h, fluid_layers, membrane_layers,
                                m.half_width, comm, floor)
    # Rigid duct flow needs 1/c(W/H) times plane Poiseuille flow's pressure gradient.
    return Domain(DEVICE, dims, mesh, removed_upstream=up, removed_downstream=down,
                  half_width=m.half_width, duct=1.0 / mortensen_factor(g.W / g.H),
                  floor=floor)


def cells(scene: Scene) -> Cells:
    """build_channel_3d's tetrahedra: its plan's triangles (the ends' sizes growing linearly
    from h at the membrane to 2h at the inlet and outlet), times the layers, three a prism."""
    unit = lengths_in(scene.geometry.H)
    dims, _, _ = channel_dims(scene, unit)
    h, fluid_layers, membrane_layers = _sizes(scene, unit)
    if cell_type(scene, CELLS) == "hexahedron":
        along, cross = _hex_fractions(scene, dims, scene.geometry.W / unit.length)
        n = 2**scene.mesh.refinement  # counted, not split: a refusal must come at once
        plan = [len(f) * n * len(cross) * n for f in along]
        edge = min(dims.L, scene.geometry.W / unit.length) / scene.mesh.plane_cells / (
            scene.mesh.edge_factor * n)
        length = dims.Lu + dims.L + dims.Ld
        return Cells(fluid=sum(plan) * scene.mesh.fluid_cells * n,
                     solid=plan[1] * scene.mesh.membrane_cells * n, kind="hexahedron",
                     smallest=min(edge, dims.H / (scene.mesh.fluid_cells * n),
                                  dims.t / (scene.mesh.membrane_cells * n)) / length)
    width = scene.geometry.W / unit.length / (2 if scene.mesh.half_width else 1)
    middle = triangles(dims.L * width, h)
    plan = middle + sum(graded(width, 0.0, end, h, 2 * h)[0] for end in (dims.Lu, dims.Ld))
    length = dims.Lu + dims.L + dims.Ld
    return Cells(fluid=plan * fluid_layers * TETS_PER_PRISM,
                 solid=middle * membrane_layers * TETS_PER_PRISM, kind="tetrahedron",
                 smallest=min(h, dims.H / fluid_layers, dims.t / membrane_layers) / length)


DEVICE = Device(
    name="channel-3d",
    summary="the channel device in 3D: a duct H x W, the membrane L x W x t over its middle "
            "section, clamped on its four sides",
    build=build,
    geometry_keys=("H", "L", "t", "W", "Lu", "Ld", "cross_section", "edge_depth"),
    mesh_keys=("fluid_cells", "plane_cells", "half_width", "truncate", "rigid_length",
               "cell_type", "edge_factor"),
    cell_types=("hexahedron", "tetrahedron"),
    roles=ROLES + (Marker.SYMMETRY,),
    cells=cells,
    check=_check,
    pressure_inlet=True,
    floor=True,
    columns=lambda scene: cell_type(scene, CELLS) == "hexahedron",
    # Tetrahedra: not measured on a refinement series of this device; first order, the
    # tetrahedral membrane's, so that the estimate errs large. Hexahedra: faster than second
    # order on the demo (docs/channel_3d.md), taken as 2.
    order=lambda scene: 2.0 if cell_type(scene, CELLS) == "hexahedron" else 1.0,
    sections=membrane_sections,
    reduced_caveat="the membrane is clamped at its ends too (x = +-L/2): the model's "
                   "sections bend across the width only",
)
