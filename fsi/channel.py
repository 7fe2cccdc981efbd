"""The meshed domain of a channel scene: scaled dimensions, truncation and graded sizing."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from dolfinx import mesh as dmesh
from mpi4py import MPI

from geometry import (
    ChannelDims,
    ChannelSizing,
    Marker,
    MeshResult,
    build_channel_2d,
    build_channel_3d,
    build_couette_2d,
    build_membrane_3d,
    build_turek_hron,
    exporting,
    MeshFileError,
    read_mesh_file,
    roles_present,
    TurekHronDims,
    TurekHronSizing,
)
from fsi.physics import Scales, choose_physics
from fsi.spaces import facet_extent
from fsi.scene import Scene, SceneError


@dataclass(frozen=True)
class ChannelDomain:
    dims: ChannelDims  # meshed dimensions, scaled by the length scale
    removed_upstream: float  # scaled length of rigid channel replaced by Poiseuille flow
    removed_downstream: float
    mesh: MeshResult
    device: str = "channel"  # geometry.device
    probes: dict = field(default_factory=dict)  # name -> reference point (scaled) reported
    profile: bool = True  # the wetted wall is a membrane whose deflection profile is reported
    half_width: bool = False  # only y >= 0 of a mirror-symmetric 3D duct is meshed


def channel_dims(scene: Scene, scales: Scales) -> tuple[ChannelDims, float, float]:
    g, m = scene.geometry, scene.mesh
    s = scales.length
    Lu, Ld = g.Lu / s, g.Ld / s
    keep = m.rigid_length * g.H / s
    Lu_m, Ld_m = (min(Lu, keep), min(Ld, keep)) if m.truncate else (Lu, Ld)
    dims = ChannelDims(H=g.H / s, L=g.L / s, t=g.t / s, Lu=Lu_m, Ld=Ld_m)
    return dims, Lu - Lu_m, Ld - Ld_m


def channel_sizing(scene: Scene, scales: Scales) -> ChannelSizing:
    g, m = scene.geometry, scene.mesh
    f = 0.5**m.refinement
    h_solid = g.t / m.membrane_cells / scales.length * f
    return ChannelSizing(
        h_solid=h_solid,
        h_corner=h_solid / m.corner_factor,
        h_fluid=g.H / m.fluid_cells / scales.length * f,
        corner_radius=g.t / scales.length,
        fluid_grading=g.H / scales.length,
    )


def build_domain(scene: Scene, scales: Scales, comm: MPI.Comm) -> ChannelDomain:
    if scene.geometry.device == "membrane-3d":
        g, m, s = scene.geometry, scene.mesh, scales.length
        f = 0.5**m.refinement
        dims = ChannelDims(H=g.H / s, L=g.L / s, t=g.t / s, Lu=0.0, Ld=0.0)
        mesh = build_membrane_3d(dims.L, g.W / s, dims.t, min(g.L, g.W) / s / m.plane_cells * f,
                                 m.membrane_cells * 2**m.refinement, comm)
        return ChannelDomain(dims, 0.0, 0.0, mesh, "membrane-3d")
    if scene.geometry.device == "channel-3d":
        return channel_3d_domain(scene, scales, comm)
    if scene.geometry.device == "turek-hron":
        return turek_hron_domain(scene, scales, comm)
    if scene.geometry.device == "mesh-file":
        return mesh_file_domain(scene, scales, comm)
    if scene.geometry.device == "couette":
        g, s = scene.geometry, scales.length
        dims = ChannelDims(H=g.H / s, L=g.L / s, t=g.t / s, Lu=0.0, Ld=0.0)
        h = g.t / scene.mesh.membrane_cells / s * 0.5**scene.mesh.refinement
        return ChannelDomain(dims, 0.0, 0.0, build_couette_2d(dims.L, dims.H, dims.t, h, comm),
                             "couette")
    dims, up, down = channel_dims(scene, scales)
    result = build_channel_2d(dims, channel_sizing(scene, scales), comm)
    return ChannelDomain(dims, up, down, result)


def channel_3d_domain(scene: Scene, scales: Scales, comm: MPI.Comm) -> ChannelDomain:
    """The duct with its membrane: mesh.plane_cells along the membrane's shorter side (twice
    that size at the channel's ends), mesh.fluid_cells layers across H, membrane_cells
    through t; the rigid ends truncated as in 2D (the removed part is exact duct flow)."""
    g, m = scene.geometry, scene.mesh
    dims, up, down = channel_dims(scene, scales)
    f = 0.5**m.refinement
    h = min(g.L, g.W) / scales.length / m.plane_cells * f
    mesh = build_channel_3d(dims, g.W / scales.length, h, 2 * h, m.fluid_cells * 2**m.refinement,
                            m.membrane_cells * 2**m.refinement, m.half_width, comm)
    return ChannelDomain(dims, up, down, mesh, "channel-3d", half_width=m.half_width)


def turek_hron_domain(scene: Scene, scales: Scales, comm: MPI.Comm) -> ChannelDomain:
    """The benchmark's geometry: mesh.membrane_cells cells across the flag (and that size on
    the cylinder), mesh.fluid_cells across the channel far from them."""
    m, s = scene.mesh, scales.length
    d = TurekHronDims().scaled(s)
    f = 0.5**m.refinement
    h = d.flag_thickness / m.membrane_cells * f
    sizing = TurekHronSizing(h_flag=h, h_cylinder=h, h_far=d.height / m.fluid_cells * f,
                             grading=TUREK_HRON_GRADING / s)
    dims = ChannelDims(H=d.height, L=d.length, t=d.flag_thickness, Lu=0.0, Ld=0.0)
    return ChannelDomain(dims, 0.0, 0.0, build_turek_hron(d, sizing, comm), "turek-hron",
                         probes={"A": d.point_a}, profile=False)


# Distance (m) over which the Turek-Hron mesh grows from the flag's cell size to the far one.
TUREK_HRON_GRADING = 0.1


def mesh_file_domain(scene: Scene, scales: Scales, comm: MPI.Comm) -> ChannelDomain:
    """The user's gmsh file, scaled, with the groups the scene's physics needs checked."""
    g = scene.geometry
    key = f"scene key 'geometry.mesh_file' = {g.mesh_file!r}"
    try:
        result = read_mesh_file(Path(g.mesh_file), comm)
    except MeshFileError as err:
        raise SceneError(f"{key}: {err}") from None
    result.mesh.geometry.x[:] *= g.mesh_unit / scales.length
    physics = choose_physics(scene)
    need = set()
    if physics.fluid:
        need |= {"fluid", "inlet", "outlet"}
    if physics.solid:
        need |= {"solid", "clamp"}
    if physics.fluid and physics.solid:
        need.add("interface")
    missing = sorted(need - roles_present(result))
    if missing:
        raise SceneError(f"{key} has no physical group {', '.join(repr(m) for m in missing)}, "
                         f"which a scene with {physics.label} needs")
    if physics.fluid:
        if result.mesh.geometry.dim != 2:
            raise SceneError(f"{key}: flow in a 3D mesh file is not supported yet (a 3D file "
                             "runs the solid alone: fluid.inlet_velocity = 0)")
        x0, x1 = facet_extent(result, Marker.INLET, axis=0)
        y0, y1 = facet_extent(result, Marker.INLET, axis=1)
        if not x1 - x0 <= 1e-6 * (y1 - y0):
            raise SceneError(f"{key}: the 'inlet' group must be a straight segment x = const "
                             "(the inflow is plane Poiseuille flow along +x across it)")
    dims = ChannelDims(H=g.H / scales.length, L=g.L / scales.length, t=g.t / scales.length,
                       Lu=0.0, Ld=0.0)
    return ChannelDomain(dims, 0.0, 0.0, result, "mesh-file")


def export_mesh(scene: Scene, path: Path, unit: float, comm: MPI.Comm = MPI.COMM_WORLD) -> None:
    """Write the scene's mesh with role-named groups to a gmsh file, coordinates in units of
    `unit` metres: a start for a geometry of your own (geometry.device = 'mesh-file',
    geometry.mesh_unit = unit). gmsh's geometric tolerances are absolute (1e-8), so
    micrometre-sized devices are built in micrometres, not metres."""
    with exporting(Path(path)):
        build_domain(scene, Scales(length=unit, stress=1.0, velocity=1.0), comm)


def restrict(result: MeshResult, cell_marker: Marker) -> MeshResult:
    """The submesh of the cells tagged cell_marker, with cell and facet tags carried over."""
    msh = result.mesh
    tdim = msh.topology.dim
    cells = result.cell_tags.find(cell_marker)
    sub, cell_map, vertex_map, _ = dmesh.create_submesh(msh, tdim, cells)

    sub_cells = np.arange(len(cell_map), dtype=np.int32)
    cell_tags = dmesh.meshtags(sub, tdim, sub_cells, np.full(len(cell_map), int(cell_marker),
                                                                dtype=np.int32))

    # Match facets by their (parent) vertices.
    msh.topology.create_connectivity(tdim - 1, 0)
    sub.topology.create_connectivity(tdim - 1, 0)
    sub.topology.create_connectivity(tdim - 1, tdim)
    sub.topology.create_connectivity(tdim, tdim)
    parent_f2v = msh.topology.connectivity(tdim - 1, 0)
    tagged = {
        tuple(sorted(parent_f2v.links(f))): v
        for f, v in zip(result.facet_tags.indices, result.facet_tags.values)
    }
    sub_f2v = sub.topology.connectivity(tdim - 1, 0)
    n_sub_facets = sub.topology.index_map(tdim - 1).size_local + sub.topology.index_map(
        tdim - 1
    ).num_ghosts
    idx, vals = [], []
    for f in range(n_sub_facets):
        key = tuple(sorted(vertex_map[sub_f2v.links(f)]))
        if key in tagged:
            idx.append(f)
            vals.append(tagged[key])
    order = np.argsort(idx)
    facet_tags = dmesh.meshtags(
        sub, tdim - 1, np.asarray(idx, dtype=np.int32)[order],
        np.asarray(vals, dtype=np.int32)[order],
    )
    return MeshResult(sub, cell_tags, facet_tags)
