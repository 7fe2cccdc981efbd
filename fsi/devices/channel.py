"""The paper's device: a 2D channel H high whose top wall has a clamped membrane L x t, with
rigid channel Lu upstream and Ld downstream. Only mesh.rigid_length H of each rigid section is
meshed by default (mesh.truncate); the rest is exact plane Poiseuille flow."""

from __future__ import annotations

import math

from mpi4py import MPI

from fsi.devices.base import Device, Domain, membrane_sections, size_factor
from fsi.devices.sizes import Cells, graded, lengths_in, size_at, triangles
from fsi.scene import Scene
from fsi.scene.physics import Scales
from geometry import ChannelDims, ChannelSizing, Marker, build_channel_2d

ROLES = (Marker.FLUID, Marker.SOLID, Marker.INLET, Marker.OUTLET, Marker.WALL,
         Marker.INTERFACE, Marker.CLAMP, Marker.TOP)


def channel_dims(scene: Scene, scales: Scales) -> tuple[ChannelDims, float, float]:
    """The meshed dimensions (scaled) and the scaled rigid lengths left out up- and
    downstream."""
    g, m = scene.geometry, scene.mesh
    s = scales.length
    Lu, Ld = g.Lu / s, g.Ld / s
    keep = m.rigid_length * g.H / s
    # A pressure-controlled inlet meshes the rigid channel whole: the drop of a part not
    # meshed would depend on the flow rate the run finds. So does a transient run: while the
    # wall moves, the outflow differs from the inflow the left-out part's drop is computed for.
    truncate = m.truncate and not scene.pressure_controlled and not scene.transient
    Lu_m, Ld_m = (min(Lu, keep), min(Ld, keep)) if truncate else (Lu, Ld)
    dims = ChannelDims(H=g.H / s, L=g.L / s, t=g.t / s, Lu=Lu_m, Ld=Ld_m)
    return dims, Lu - Lu_m, Ld - Ld_m


def channel_sizing(scene: Scene, scales: Scales) -> ChannelSizing:
    g, m = scene.geometry, scene.mesh
    f = size_factor(scene)
    h_solid = g.t / m.membrane_cells / scales.length * f
    return ChannelSizing(
        h_solid=h_solid,
        h_corner=h_solid / m.corner_factor,
        h_fluid=g.H / m.fluid_cells / scales.length * f,
        corner_radius=g.t / scales.length,
        fluid_grading=g.H / scales.length,
    )


def cells(scene: Scene) -> Cells:
    """build_channel_2d's triangles counted from its size fields (fsi.devices.sizes)."""
    unit = lengths_in(scene.geometry.H)
    dims, _, _ = channel_dims(scene, unit)
    s = channel_sizing(scene, unit)
    H, L, t = dims.H, dims.L, dims.t
    # Each corner grades from h_corner over corner_radius: a quarter disc in the membrane at
    # all four, a half disc in the fluid under the lower two; a disc's worth in each.
    disc, disc_area = graded(0.0, 2 * math.pi, s.corner_radius, s.h_corner, s.h_solid)
    corners = disc - triangles(disc_area, s.h_solid)
    # The fluid grades from h_solid under the membrane (and round its two ends) to h_fluid.
    band, band_area = graded(L, math.pi, min(s.fluid_grading, H), s.h_solid, s.h_fluid)
    length = dims.Lu + L + dims.Ld
    fluid = band + corners + triangles(max(H * length - band_area, 0.0), s.h_fluid)
    # The membrane grades the same way from its two faces to its middle.
    middle = size_at(t / 2, s.h_solid, s.h_fluid, s.fluid_grading)
    membrane, _ = graded(2 * L, 0.0, t / 2, s.h_solid, middle)
    return Cells(fluid=fluid, solid=membrane + corners, kind="triangle",
                 smallest=min(s.h_corner, s.h_solid, s.h_fluid) / length)


def build(scene: Scene, scales: Scales, comm: MPI.Comm) -> Domain:
    dims, up, down = channel_dims(scene, scales)
    result = build_channel_2d(dims, channel_sizing(scene, scales), comm)
    return Domain(DEVICE, dims, result, removed_upstream=up, removed_downstream=down)


DEVICE = Device(
    name="channel",
    summary="a membrane L x t in the top wall of a channel H high, rigid channel Lu "
            "upstream and Ld downstream (the paper's device, 2D plane strain)",
    build=build,
    geometry_keys=("H", "L", "t", "Lu", "Ld"),
    mesh_keys=("corner_factor", "fluid_cells", "truncate", "rigid_length"),
    roles=ROLES,
    wall_models=("neo-hookean", "saint-venant-kirchhoff", "membrane", "beam", "rigid"),
    cells=cells,
    pressure_inlet=True,
    floor=True,
    sections=membrane_sections,
    roof_bends="along",
    # Halving every cell of the paper scene (m1 f1 -> m2 -> m4 -> m8, corner factor 8):
    # max deflection and pressure drop both converge at 1.5 (docs/error_estimate.md).
    order=1.5,
)
