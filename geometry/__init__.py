"""gmsh builders of the devices: parameters in, a distributed dolfinx mesh with named tags out."""

from geometry.channel2d import (
    ChannelDims,
    ChannelSizing,
    Marker,
    build_channel_2d,
    build_straight_channel_2d,
)
from geometry.couette2d import build_couette_2d
from geometry.membrane3d import build_membrane_3d
from geometry.meshing import MeshResult
from geometry.turek_hron import TurekHronDims, TurekHronSizing, build_turek_hron

__all__ = [
    "ChannelDims",
    "ChannelSizing",
    "Marker",
    "MeshResult",
    "TurekHronDims",
    "TurekHronSizing",
    "build_channel_2d",
    "build_couette_2d",
    "build_membrane_3d",
    "build_straight_channel_2d",
    "build_turek_hron",
]
