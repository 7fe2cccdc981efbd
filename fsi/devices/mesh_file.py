"""Your own device: a gmsh .geo or .msh file (geometry.mesh_file) whose physical groups are
named by role (fluid, solid, inlet, outlet, wall, obstacle, interface, clamp, top), its
coordinates in units of geometry.mesh_unit metres."""

from __future__ import annotations

from pathlib import Path

from mpi4py import MPI

from fsi.devices.base import Device, Domain, scaled_dims
from fsi.fem.conditions import facet_extent
from fsi.scene import Scene, SceneError
from fsi.scene.physics import Scales, choose_physics
from geometry import Marker, MeshFileError, read_mesh_file, roles_present


def build(scene: Scene, scales: Scales, comm: MPI.Comm) -> Domain:
    """The user's gmsh file, scaled, with the groups the scene's physics needs checked."""
    g = scene.geometry
    key = f"scene key 'geometry.mesh_file' = {g.mesh_file!r}"
    try:
        result = read_mesh_file(Path(g.mesh_file), comm)
    except MeshFileError as err:
        raise SceneError(f"{key}: {err}") from None
    result.mesh.geometry.x[:] *= g.mesh_unit / scales.length
    physics = choose_physics(scene, DEVICE.length_scale(scene))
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
    return Domain(DEVICE, scaled_dims(scene, scales), result)


def check(scene: Scene) -> None:
    if not scene.geometry.mesh_file:
        raise SceneError(f"scene key 'geometry.mesh_file' = {scene.geometry.mesh_file!r}: "
                         "geometry.device = 'mesh-file' needs a file")


DEVICE = Device(
    name="mesh-file",
    summary="your own gmsh geometry (geometry.mesh_file, groups named by role)",
    build=build,
    # H: the length scale and the gap reference; t: the wall's cell-size scale (mesh weight).
    geometry_keys=("mesh_file", "mesh_unit", "H", "t"),
    mesh_keys=(),
    roles=(Marker.FLUID, Marker.SOLID, Marker.INLET, Marker.OUTLET, Marker.WALL,
           Marker.OBSTACLE, Marker.INTERFACE, Marker.CLAMP, Marker.TOP),
    check=check,
    coarsens=False,  # the file fixes the mesh
)
