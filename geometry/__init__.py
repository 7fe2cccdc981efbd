"""gmsh builders of the devices: parameters in, a distributed dolfinx mesh with named tags out."""

from geometry.channel2d import (
    ChannelDims,
    ChannelSizing,
    Marker,
    build_channel_2d,
    build_channel_2d_quads,
    build_straight_channel_2d,
)
from geometry.channel3d import RoundedFloor, build_channel_3d, build_channel_3d_hex
from geometry.couette2d import build_couette_2d
from geometry.membrane3d import (
    build_membrane_3d,
    build_membrane_3d_hex,
    build_membrane_3d_power,
    power_plan,
)
from geometry.mesh_file import MeshFileError, read_mesh_file, roles_present
from geometry.meshing import MeshResult, exporting
from geometry.turek_hron import TurekHronDims, TurekHronSizing, build_turek_hron

__all__ = [
    "ChannelDims",
    "ChannelSizing",
    "Marker",
    "MeshFileError",
    "MeshResult",
    "RoundedFloor",
    "TurekHronDims",
    "TurekHronSizing",
    "build_channel_2d",
    "build_channel_2d_quads",
    "build_channel_3d",
    "build_channel_3d_hex",
    "build_couette_2d",
    "build_membrane_3d",
    "build_membrane_3d_hex",
    "build_membrane_3d_power",
    "build_straight_channel_2d",
    "build_turek_hron",
    "exporting",
    "power_plan",
    "read_mesh_file",
    "roles_present",
]
