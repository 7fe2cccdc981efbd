"""The paper's device in 3D: a duct H x W (y across, z up) whose roof has the membrane
L x W x t over its middle section, clamped on its four sides. Optionally only the half y >= 0
is meshed, with mirror conditions on y = 0; the truncated rigid ends are exact duct flow."""

from __future__ import annotations

from mpi4py import MPI

from fsi.devices.base import Device, Domain, size_factor
from fsi.devices.channel import ROLES, channel_dims
from fsi.devices.sizes import TETS_PER_PRISM, Cells, graded, lengths_in, triangles
from fsi.scene import Scene
from fsi.scene.physics import Scales
from fsi.theory.rigid_channel import mortensen_factor
from geometry import Marker, build_channel_3d


def _sizes(scene: Scene, scales: Scales) -> tuple[float, int, int]:
    """The cell size over the membrane (twice that at the channel's ends), the layers across
    H and through t."""
    g, m = scene.geometry, scene.mesh
    h = min(g.L, g.W) / scales.length / m.plane_cells * size_factor(scene)
    return h, m.fluid_cells * 2**m.refinement, m.membrane_cells * 2**m.refinement


def build(scene: Scene, scales: Scales, comm: MPI.Comm) -> Domain:
    """mesh.plane_cells along the membrane's shorter side (twice that size at the channel's
    ends), mesh.fluid_cells layers across H, membrane_cells through t."""
    g, m = scene.geometry, scene.mesh
    dims, up, down = channel_dims(scene, scales)
    h, fluid_layers, membrane_layers = _sizes(scene, scales)
    mesh = build_channel_3d(dims, g.W / scales.length, h, 2 * h, fluid_layers, membrane_layers,
                            m.half_width, comm)
    # Rigid duct flow needs 1/c(W/H) times plane Poiseuille flow's pressure gradient.
    return Domain(DEVICE, dims, mesh, removed_upstream=up, removed_downstream=down,
                  half_width=m.half_width, duct=1.0 / mortensen_factor(g.W / g.H))


def cells(scene: Scene) -> Cells:
    """build_channel_3d's tetrahedra: its plan's triangles (the ends' sizes growing linearly
    from h at the membrane to 2h at the inlet and outlet), times the layers, three a prism."""
    unit = lengths_in(scene.geometry.H)
    dims, _, _ = channel_dims(scene, unit)
    h, fluid_layers, membrane_layers = _sizes(scene, unit)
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
    geometry_keys=("H", "L", "t", "W", "Lu", "Ld"),
    mesh_keys=("fluid_cells", "plane_cells", "half_width", "truncate", "rigid_length"),
    roles=ROLES + (Marker.SYMMETRY,),
    cells=cells,
    pressure_inlet=True,
    floor=True,
    # Not yet measured on a refinement series of this device: first order, the tetrahedral
    # membrane's, so that the estimate errs large.
    order=1.0,
    sections=lambda scene: [(scene.geometry.Lu, "rigid"), (scene.geometry.L, "roof"),
                            (scene.geometry.Ld, "rigid")],
    reduced_caveat="the membrane is clamped at its ends too (x = +-L/2): the model's "
                   "sections bend across the width only",
)
