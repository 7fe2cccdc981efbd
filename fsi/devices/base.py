"""What a device is: one module declares its geometry builder, boundary roles, Dirichlet
conditions, the scene keys it accepts and its observables; `fsi.devices` maps
`geometry.device` to it. Generic code asks the device, never its name."""

from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import logging
from dataclasses import dataclass, field
from typing import Callable, Optional

from fsi.fem.conditions import boundary_condition, held_on, mirror_conditions, split_facets
from fsi.fem.inflow import inlet_conditions
from fsi.scene import Geometry, Mesh, Scene, SceneError, Wall
from fsi.scene.physics import Physics, Scales, choose_physics, choose_scales
from geometry import ChannelDims, Marker, MeshResult, RoundedFloor

# Wall models with a meshed, deformable solid (or none); 'membrane' and 'beam' are walls of
# no thickness on the fluid's boundary, which only the 2D channel has.
SOLID_WALLS = ("neo-hookean", "saint-venant-kirchhoff", "rigid")
# Keys every device reads: the mesh-motion weight scales with the wall's cell size,
# geometry.t / mesh.membrane_cells halved mesh.refinement times (fsi.discretisation.coupled).
COMMON_MESH_KEYS = ("membrane_cells", "refinement")
# The unread mesh keys already named, by device (a run builds several meshes).
_WARNED: set = set()

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Domain:
    """A device's meshed domain, in scaled units: what the discretisations and observables read."""

    device: "Device"
    dims: ChannelDims  # meshed dimensions, scaled by the length scale
    mesh: MeshResult
    removed_upstream: float = 0.0  # scaled length of rigid channel replaced by Poiseuille flow
    removed_downstream: float = 0.0
    probes: dict = field(default_factory=dict)  # name -> reference point (scaled) reported
    half_width: bool = False  # only y >= 0 of a mirror-symmetric 3D duct is meshed
    duct: float = 1.0  # rigid-duct pressure gradient over plane Poiseuille flow's, 1/c(W/H)
    floor: Optional[RoundedFloor] = None  # a rounded duct's floor (scaled); None: z = 0

    @property
    def profile(self) -> bool:
        """The wetted wall is a membrane whose deflection profile is reported."""
        return self.device.profile


def channel_conditions(W, result: MeshResult, coefficients, domain: Domain, scene) -> list:
    """The coupled system's conditions in a channel: fully developed inflow, no slip on the
    rigid walls, the obstacle and the clamp, the mesh held at the inlet, outlet and rigid
    walls, mirror conditions on a symmetry plane. W's parts are (v, p, u, ...)."""
    Wv, Wu = W.sub(0), W.sub(2)
    rigid = [Marker.WALL, Marker.OBSTACLE, Marker.CLAMP]
    bcs = inlet_conditions(Wv, result, coefficients, domain.half_width) + [
        boundary_condition(Wv, result, rigid)]
    if scene.solver.mesh_motion == "spine":
        bcs += sliding_floor(Wu, result, domain)
        rigid.remove(Marker.WALL)
    bcs.append(boundary_condition(Wu, result, [Marker.INLET, Marker.OUTLET] + rigid))
    if domain.half_width:
        bcs += mirror_conditions([Wv, Wu], result)
    return bcs


def sliding_floor(Wu, result: MeshResult, domain: Domain) -> list:
    """The mesh held on the rigid walls but free to slide along the floor: only its normal
    displacement held on a flat floor, and on a rounded duct's (a parabola across the width,
    the same all along) its displacement across the flow too. A spine law's columns then
    follow the wall above them sideways as a whole instead of shearing (forms.mesh_motion)."""
    d = result.mesh.geometry.dim
    floor = domain.floor
    floor_facets, walls = split_facets(
        result, Marker.WALL, (lambda y: 0.0 * y) if floor is None else floor.height)
    held = [d - 1] if floor is None else [1, d - 1]
    return [held_on(Wu, result, walls)] + [held_on(Wu.sub(k), result, floor_facets)
                                          for k in held]


# Advice on a scene's own mesh (cells too coarse for its wall, say) is about the mesh the user
# asked for: the error estimate's coarser copy of it is built without (fsi.accuracy.estimate),
# or its advice would name that copy's halved cell counts.
MESH_ADVICE: contextvars.ContextVar[bool] = contextvars.ContextVar("mesh_advice", default=True)


@contextlib.contextmanager
def without_mesh_advice():
    token = MESH_ADVICE.set(False)
    try:
        yield
    finally:
        MESH_ADVICE.reset(token)


def _warn_unread(device: str, mesh: Mesh, keys: list[str], why: str = "") -> None:
    """Name the mesh keys given that the device does not read, once a run."""
    unread = tuple(f"mesh.{k} = {getattr(mesh, k)!r}" for k in keys)
    if unread and (device, unread) not in _WARNED:
        _WARNED.add((device, unread))
        log.warning("%s: not used by the %s device%s, no effect", ", ".join(unread), device,
                    why)


@dataclass(frozen=True)
class Device:
    name: str  # geometry.device
    summary: str  # one line: what it is (fsi scene-keys)
    # build(scene, scales, comm) -> Domain: the gmsh builder of geometry/, scaled and tagged.
    build: Callable[..., Domain]
    geometry_keys: tuple[str, ...]  # the geometry.* keys it reads; others stay at their defaults
    mesh_keys: tuple[str, ...]  # the mesh.* keys it reads (besides COMMON_MESH_KEYS)
    roles: tuple[Marker, ...]  # the boundary roles (tags) its meshes carry
    # unread(scene) -> {mesh key: why}: keys of mesh_keys that this scene's mesh does not read
    # (a cell type that does without them), warned of as the keys it never reads are.
    unread: Optional[Callable[[Scene], dict[str, str]]] = None
    fluid: bool = True  # has a fluid (False: a solid alone, no flow allowed)
    wall_models: tuple[str, ...] = SOLID_WALLS
    profile: bool = True  # observables: the membrane's profile, max deflection and gap
    # Dirichlet conditions of the coupled fluid-wall system (the pressures' pins are generic).
    conditions: Callable[..., list] = channel_conditions
    length: Optional[Callable[[Scene], float]] = None  # length scale; default geometry.H
    check: Optional[Callable[[Scene], None]] = None  # the device's own rules
    # cells(scene) -> fsi.devices.sizes.Cells: its mesh estimated before it is made (so that
    # one too large is refused before gmsh runs); None where that is unknown (a user's file).
    cells: Optional[Callable[[Scene], object]] = None
    why_fixed: str = ""  # said when a geometry key it does not read is given
    # The order at which its observables converge when every cell size is halved (measured
    # by benchmarks/error_estimate.py): the error estimate's Richardson factor. A callable
    # takes the scene (an order that depends on, say, the cell type).
    order: float | Callable[[Scene], float] = 1.0
    coarsens: bool = True  # its mesh can be made with every cell twice as large
    cell_types: tuple[str, ...] = ()  # the mesh.cell_type values it takes (besides 'auto')
    pressure_inlet: bool = False  # takes fluid.inlet_pressure (a channel with an inlet)
    # The wall's underside faces a flat rigid floor (the last coordinate = 0) that it may
    # touch: wall.contact_gap holds it off (fsi.discretisation.walls.floor_contact).
    floor: bool = False
    # columns(scene): its mesh is stacked in columns across the channel, from the floor to the
    # wall, that solver.mesh_motion = 'spine' moves each as a whole (structured cells).
    columns: Optional[Callable[[Scene], bool]] = None
    # The reduced model's channel (fsi.reduced): its lengths from the inlet, each "rigid" (a
    # rigid duct) or "roof" (the compliant wall, centred on x = 0), and what the model's
    # cross-sections leave out of this device; None where the model does not apply.
    sections: Optional[Callable[[Scene], list[tuple[float, str]]]] = None
    reduced_caveat: str = ""
    # How the compliant wall bends in the reduced model: "across" the width, each section
    # on its own (a 3D duct's roof: fsi.reduced.walls), or "along" the flow, one clamped
    # beam over the whole segment (a plane channel: fsi.reduced.beam).
    roof_bends: str = "across"

    def convergence_order(self, scene: Scene) -> float:
        return self.order(scene) if callable(self.order) else self.order

    def length_scale(self, scene: Scene) -> float:
        return scene.geometry.H if self.length is None else self.length(scene)

    def physics(self, scene: Scene) -> Physics:
        return choose_physics(scene, self.length_scale(scene))

    def scales(self, scene: Scene, physics: Physics) -> Scales:
        return choose_scales(scene, physics, self.length_scale(scene))

    def reads(self, key: str, scene: Scene | None = None) -> bool:
        """Whether a geometry.* or mesh.* key means anything to this device (keys of the
        other sections always do); with `scene`, to that scene's mesh (`unread`)."""
        section, _, name = key.partition(".")
        if section == "geometry":
            return name == "device" or name in self.geometry_keys
        if section == "mesh":
            return name in COMMON_MESH_KEYS + self.mesh_keys and (
                scene is None or name not in self.unread_by(scene))
        return True

    def unread_by(self, scene: Scene) -> dict[str, str]:
        return self.unread(scene) if self.unread is not None else {}

    def accept(self, scene: Scene) -> None:
        """Raise SceneError (one line, naming the key and value) where the scene asks this
        device for what it does not have or does not read."""
        w = scene.wall
        if w.model not in self.wall_models:
            raise SceneError(f"scene key 'wall.model' = {w.model!r} is not for "
                             f"geometry.device = {self.name!r} (it takes "
                             f"{', '.join(map(repr, self.wall_models))})")
        if scene.pressure_controlled and w.model in ("membrane", "beam"):
            raise SceneError(f"scene key 'fluid.inlet_pressure' = "
                             f"{scene.fluid.inlet_pressure!r} is not available with "
                             f"wall.model = {w.model!r} (a wall of finite thickness or rigid)")
        if not self.fluid and scene.has_flow:
            raise SceneError(f"scene key 'fluid.inlet_velocity' = "
                             f"{scene.fluid.inlet_velocity!r}: the {self.name} device has no "
                             "fluid; set it to 0")
        if not self.floor:
            for name in ("contact_gap", "contact_stiffness", "contact_quadrature_degree"):
                value = getattr(w, name)
                if value != getattr(Wall(), name):
                    raise SceneError(f"scene key 'wall.{name}' = {value!r} is not for "
                                     f"geometry.device = {self.name!r}: it has no floor for "
                                     "the wall to touch; remove it")
        # Geometry keys it does not read are refused (a silent no-op otherwise). Mesh keys
        # are shared settings that scripts set across devices: those it does not read are
        # named in a warning (once a run), not refused.
        changed = [f.name for f in dataclasses.fields(Mesh)
                   if getattr(scene.mesh, f.name) != getattr(Mesh(), f.name)]
        _warn_unread(self.name, scene.mesh, [k for k in changed if not self.reads(f"mesh.{k}")])
        why = self.unread_by(scene)
        for k in (k for k in changed if k in why):
            _warn_unread(self.name, scene.mesh, [k], f" ({why[k]})")
        given, default = scene.geometry, Geometry()
        for f in dataclasses.fields(Geometry):
            key = f"geometry.{f.name}"
            if self.reads(key):
                continue
            if getattr(given, f.name) != getattr(default, f.name):
                raise SceneError(f"scene key '{key}' = {getattr(given, f.name)!r} is not used "
                                 f"by the {self.name} device{self.why_fixed}; remove it")
            if scene.sweep.parameter == key:
                raise SceneError(f"scene key 'sweep.parameter' = {key!r} is not used by the "
                                 f"{self.name} device{self.why_fixed}")
        kind = scene.mesh.cell_type
        if kind != "auto" and self.reads("mesh.cell_type") and kind not in self.cell_types:
            raise SceneError(f"scene key 'mesh.cell_type' = {kind!r} is not for "
                             f"geometry.device = {self.name!r} (it takes 'auto', "
                             f"{', '.join(map(repr, self.cell_types))})")
        if scene.solver.mesh_motion == "spine" and not self.has_columns(scene):
            kinds = self.column_cell_types(scene)
            where = (f"take mesh.cell_type = {' or '.join(map(repr, kinds))}" if kinds
                     else f"geometry.device = {self.name!r} has no such mesh")
            raise SceneError(f"scene key 'solver.mesh_motion' = 'spine' is not for this "
                             f"scene's mesh: it needs a floor and cells stacked in columns "
                             f"across the channel ({where})")
        if self.check is not None:
            self.check(scene)

    def has_columns(self, scene: Scene) -> bool:
        """The scene's mesh is stacked in columns from a floor to the wall (Device.columns)."""
        return self.floor and self.columns is not None and self.columns(scene)

    def column_cell_types(self, scene: Scene) -> list[str]:
        """The mesh.cell_type values that would give this scene a mesh of columns."""
        return [k for k in self.cell_types if self.has_columns(dataclasses.replace(
            scene, mesh=dataclasses.replace(scene.mesh, cell_type=k)))]


def scaled_dims(scene: Scene, scales: Scales, Lu: float = 0.0, Ld: float = 0.0) -> ChannelDims:
    """The scene's H, L, t in scaled units, with the given (scaled) rigid lengths."""
    g, s = scene.geometry, scales.length
    return ChannelDims(H=g.H / s, L=g.L / s, t=g.t / s, Lu=Lu, Ld=Ld)


def size_factor(scene: Scene) -> float:
    """Every cell size is multiplied by this: halved mesh.refinement times."""
    return 0.5**scene.mesh.refinement


def membrane_sections(scene: Scene) -> list[tuple[float, str]]:
    """The reduced model's channel of a membrane between rigid ducts (Device.sections)."""
    g = scene.geometry
    return [(g.Lu, "rigid"), (g.L, "roof"), (g.Ld, "rigid")]


def cell_type(scene: Scene, default: str) -> str:
    """mesh.cell_type, or the device's `default` where the scene leaves it to the device."""
    return default if scene.mesh.cell_type == "auto" else scene.mesh.cell_type
