"""A scene's mesh written to a gmsh file with role-named groups: a start for a geometry of
your own (geometry.device = 'mesh-file')."""

from __future__ import annotations

from pathlib import Path

from mpi4py import MPI

from fsi.devices import device_for
from fsi.scene import Scene
from fsi.scene.physics import Scales
from geometry import exporting


def export_mesh(scene: Scene, path: Path, unit: float, comm: MPI.Comm = MPI.COMM_WORLD) -> None:
    """Write the scene's mesh, coordinates in units of `unit` metres (geometry.mesh_unit =
    unit reads it back). gmsh's geometric tolerances are absolute (1e-8), so micrometre-sized
    devices are built in micrometres, not metres."""
    with exporting(Path(path)):
        # The mesh alone has to fit here (it may be solved on a larger machine).
        device = device_for(scene, solving=False)
        device.build(scene, Scales(length=unit, stress=1.0, velocity=1.0), comm)
