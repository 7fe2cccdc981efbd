"""Scenes: TOML files read into frozen, validated dataclasses (SI units throughout).

A scene key is ``section.field`` (``fluid.viscosity``). Every field declares its unit, meaning and
check; the loader rejects unknown keys, wrong types and out-of-range values with a `SceneError`
naming the key and the value. ``--set key=value`` overrides go through the same checks.
"""

from __future__ import annotations

import dataclasses
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


class SceneError(ValueError):
    """An invalid scene: the message names the key and the offending value."""


# Checks a field can declare: value -> error text or None.
def _positive(v):
    return None if v > 0 else "must be > 0"


def _non_negative(v):
    return None if v >= 0 else "must be >= 0"


def _fraction(v):
    return None if 0 < v < 0.5 else "must be in (0, 0.5)"


def _poisson(v):
    return None if 0 < v <= 0.5 else "must be in (0, 0.5]"


def _one_of(*choices):
    def check(v):
        return None if v in choices else f"must be one of {', '.join(map(repr, choices))}"

    return check


def param(default, unit: str, doc: str, check=None, **kw):
    """A scene field with its unit, meaning and validity check (kept in dataclass metadata)."""
    meta = {"unit": unit, "doc": doc, "check": check}
    if isinstance(default, (list, dict)):
        return field(default_factory=lambda: type(default)(default), metadata=meta, **kw)
    return field(default=default, metadata=meta, **kw)


def _section(cls):
    """Frozen dataclass whose __post_init__ type-checks and validates every field."""

    def __post_init__(self):
        for f in dataclasses.fields(self):
            key = f"{self._name}.{f.name}"
            value = _coerce(key, getattr(self, f.name), f.type)
            object.__setattr__(self, f.name, value)
            check = f.metadata.get("check")
            if check is not None and not isinstance(value, (list, dict)):
                problem = check(value)
                if problem:
                    raise SceneError(f"scene key '{key}' = {value!r} {problem}")

    cls.__post_init__ = __post_init__  # before dataclass(), which wires it into __init__
    return dataclass(frozen=True)(cls)


def _coerce(key: str, value: Any, type_name: str):
    """Check the TOML value against the declared type; ints are accepted for floats."""
    if type_name == "float":
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise SceneError(f"scene key '{key}' = {value!r} must be a number")
        value = float(value)
        if not math.isfinite(value):
            raise SceneError(f"scene key '{key}' = {value!r} must be finite")
        return value
    if type_name == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise SceneError(f"scene key '{key}' = {value!r} must be an integer")
        return value
    if type_name == "bool":
        if not isinstance(value, bool):
            raise SceneError(f"scene key '{key}' = {value!r} must be true or false")
        return value
    if type_name == "str":
        if not isinstance(value, str):
            raise SceneError(f"scene key '{key}' = {value!r} must be a string")
        return value
    if type_name == "list[float]":
        if not isinstance(value, list):
            raise SceneError(f"scene key '{key}' = {value!r} must be a list of numbers")
        return [_coerce(f"{key}[{i}]", v, "float") for i, v in enumerate(value)]
    if type_name == "dict":
        if not isinstance(value, dict):
            raise SceneError(f"scene key '{key}' = {value!r} must be a table")
        return dict(value)
    raise TypeError(f"unsupported scene field type {type_name}")  # a programming error


@_section
class Geometry:
    _name = "geometry"
    device: str = param(
        "channel", "-", "'channel' (a membrane in the top wall of a channel, the paper's "
        "device) or 'couette' (a fluid layer of height H sheared by a lid at inlet_velocity "
        "over a solid layer of thickness t, length L; Lu, Ld unused) or 'membrane-3d' (a "
        "plate L x W x t clamped on its four sides, pressure on top, no fluid) or "
        "'turek-hron' (Turek & Hron's cylinder and flag; its dimensions are the benchmark's) "
        "or 'mesh-file' (your own gmsh geometry, geometry.mesh_file) or 'channel-3d' (the "
        "channel device in 3D: a duct H x W, the membrane L x W x t over its middle section, "
        "clamped on its four sides)",
        _one_of("channel", "couette", "membrane-3d", "turek-hron", "mesh-file", "channel-3d"),
    )
    mesh_file: str = param(
        "", "-", "mesh-file device: a gmsh .geo or .msh file (path relative to the scene "
        "file) whose physical groups are named by role (README: own geometry)", None,
    )
    mesh_unit: float = param(1.0, "m", "mesh-file device: metres per unit of the file's "
                             "coordinates (1e-6 for a drawing in micrometres)", _positive)
    layer_ends: str = param(
        "free", "-", "couette device: the solid layer's ends 'free' (traction-free) or "
        "'simple-shear' (held at the exact simple shear of an infinite layer)",
        _one_of("free", "simple-shear"),
    )
    H: float = param(200e-6, "m", "channel height (the length scale; for a mesh file, its "
                     "characteristic height)", _positive)
    L: float = param(1e-3, "m", "membrane length", _positive)
    t: float = param(60e-6, "m", "membrane thickness", _positive)
    W: float = param(3e-3, "m", "membrane (and channel) width (membrane-3d and channel-3d "
                     "devices only)", _positive)
    Lu: float = param(14e-3, "m", "rigid channel length upstream of the membrane", _positive)
    Ld: float = param(14e-3, "m", "rigid channel length downstream of the membrane", _positive)


@_section
class Fluid:
    _name = "fluid"
    viscosity: float = param(0.05, "Pa s", "dynamic viscosity eta", _positive)
    density: float = param(1000.0, "kg/m^3", "density rho", _non_negative)
    inlet_velocity: float = param(6.6e-3, "m/s", "mean inlet velocity U0", _non_negative)
    convection: str = param(
        "auto", "-", "'on', 'off' (Stokes) or 'auto' (off when Re = rho U0 H / eta < 1e-3)",
        _one_of("auto", "on", "off"),
    )


@_section
class Wall:
    _name = "wall"
    youngs_modulus: float = param(1.95e6, "Pa", "Young's modulus E (G = E/(2(1 + nu)))",
                                  _positive)
    youngs_modulus_from: str = param(
        "", "-", "JSON written by `fsi indent` (path relative to the scene file): its modulus "
        "replaces youngs_modulus", None,
    )
    poisson_ratio: float = param(
        0.5, "-", "Poisson ratio nu: 0.5 incompressible (J = 1), below it a compressible "
        "neo-Hookean wall with bulk modulus E/(3(1 - 2 nu))", _poisson,
    )
    shear_modulus: float = param(
        0.0, "Pa", "shear modulus G; if > 0 it sets youngs_modulus = 2 G (1 + nu) (give one "
        "of the two)", _non_negative,
    )
    density: float = param(965.0, "kg/m^3", "wall density (PDMS 965); only its weight "
                           "under load.gravity acts in a steady state", _positive)
    model: str = param(
        "neo-hookean", "-", "'neo-hookean' (u-pi mixed; see poisson_ratio), "
        "'saint-venant-kirchhoff' (needs poisson_ratio < 0.5), 'membrane' (zero thickness, "
        "tension wall.tension; Luo & Pedley 1995), 'beam' (an extensible plane-strain beam "
        "of thickness t on the fluid's boundary; Luo & Pedley 2007) or 'rigid'",
        _one_of("neo-hookean", "saint-venant-kirchhoff", "membrane", "beam", "rigid"),
    )
    tension: float = param(
        0.0, "N/m", "membrane model: the tension at the membrane's upstream end (the wall "
        "shear changes it along the membrane)", _non_negative,
    )
    formulation: str = param(
        "FEM-N", "-", "solid weak form: 'FEM-N' (correct) or 'FEM-C' (Carvalho's transpose)",
        _one_of("FEM-N", "FEM-C"),
    )


@_section
class Load:
    _name = "load"
    external_pressure: float = param(8e3, "Pa", "pressure pe on the membrane top", _non_negative)
    underside_pressure: float = param(
        0.0, "Pa", "pressure on the membrane underside, a follower load; only without flow "
        "(with flow the fluid's own pressure acts there)", _non_negative,
    )
    gravity: float = param(
        0.0, "m/s^2", "gravitational acceleration acting on the wall, along -y (-z in 3D); "
        "the fluid's weight is left out (it only adds a hydrostatic pressure, whose buoyancy "
        "on the wall is not included)", _non_negative,
    )


@_section
class Mesh:
    _name = "mesh"
    # The defaults give the paper scene's max deflection to 0.025 % in about 0.2 s (see
    # docs/performance.md); the clamped corners, not the membrane's bulk, limit accuracy.
    membrane_cells: int = param(2, "-", "cells across the membrane thickness", _positive)
    corner_factor: float = param(
        8.0, "-", "membrane cell size / cell size at the membrane corners", _positive
    )
    fluid_cells: int = param(2, "-", "cells across the channel height far from the membrane "
                             "(channel-3d: layers across the height, everywhere)", _positive)
    plane_cells: int = param(16, "-", "membrane-3d and channel-3d: cells along the membrane's "
                             "shorter side, in its plane (membrane_cells is the number of "
                             "layers through t); channel-3d's ends have cells twice as large",
                             _positive)
    half_width: bool = param(
        True, "-", "channel-3d: mesh the half y >= 0 of the (mirror-symmetric) device, with "
        "symmetry conditions on y = 0; false meshes the whole width",
    )
    refinement: int = param(0, "-", "halve every cell size this many times", _non_negative)
    truncate: bool = param(
        True, "-", "mesh only rigid_length of the rigid channel each side; the rest is exact "
        "plane Poiseuille flow (a pressure offset)",
    )
    rigid_length: float = param(
        3.0, "H", "meshed rigid channel length each side when truncated, in channel heights",
        _positive,
    )


@_section
class Solver:
    _name = "solver"
    # Measured on the paper scene: 'hyperelastic' goes on to 56 kPa (gap 5.6 % of H) where
    # 'laplace' fails near 22 kPa, and it is no slower (docs/performance.md, robustness.md).
    mesh_motion: str = param(
        "hyperelastic", "-", "fluid mesh extension: 'laplace', 'elastic' (linear pseudo-solid) or "
        "'hyperelastic' (neo-Hookean pseudo-solid, resists inversion near collapse)",
        _one_of("laplace", "elastic", "hyperelastic"),
    )
    mesh_weight: float = param(
        1e-9, "-", "weight of the mesh-motion equations where they share rows with the "
        "solid's kinematics: the interface velocity is exact to about this, relative",
        _positive,
    )
    # With 'laplace', chi = 1 (small cells stiffer) squeezes the coarse cells under the
    # membrane and fails near 15 kPa on the paper scene; chi = 0 reaches 22 kPa.
    stiffening: float = param(0.0, "-", "Jacobian-based stiffening exponent chi", _non_negative)
    quadrature_degree: int = param(4, "-", "quadrature degree of every volume form", _positive)
    rtol: float = param(1e-9, "-", "Newton relative residual tolerance", _positive)
    atol: float = param(1e-10, "-", "Newton absolute residual tolerance (scaled units)",
                        _positive)
    max_iterations: int = param(25, "-", "Newton iterations per solve", _positive)
    load_steps: int = param(1, "-", "initial number of load steps from rest to the scene",
                            _positive)
    max_retries: int = param(8, "-", "step halvings after a failed Newton before giving up",
                             _non_negative)
    linear_solver: str = param(
        "direct", "-", "'direct' (MUMPS LU) or 'iterative' (FGMRES with field splits and AMG; "
        "for deformable solid walls: alone, e.g. membrane-3d, or coupled to the flow, e.g. "
        "channel-3d)",
        _one_of("direct", "iterative"),
    )
    petsc: dict = param({}, "-", "extra PETSc options, PETSc's own keys (e.g. snes_monitor)")


@_section
class Sweep:
    _name = "sweep"
    parameter: str = param("", "-", "scene key swept by continuation ('' for a single solve)")
    values: list[float] = param([], "key's unit", "values of the swept key, in order")
    method: str = param(
        "natural", "-", "'natural' (predictor + adaptive steps) or 'arclength' (passes folds)",
        _one_of("natural", "arclength"),
    )


SECTIONS = {
    cls._name: cls for cls in (Geometry, Fluid, Wall, Load, Mesh, Solver, Sweep)
}

# Keys whose change needs no new mesh or forms: continuation updates them in place.
CONTINUABLE = (
    "load.external_pressure",
    "load.underside_pressure",
    "fluid.inlet_velocity",
    "fluid.viscosity",
    "fluid.density",
    "wall.youngs_modulus",
    "load.gravity",
    "wall.density",
    "wall.tension",
)


@dataclass(frozen=True)
class Scene:
    geometry: Geometry = field(default_factory=Geometry)
    fluid: Fluid = field(default_factory=Fluid)
    wall: Wall = field(default_factory=Wall)
    load: Load = field(default_factory=Load)
    mesh: Mesh = field(default_factory=Mesh)
    solver: Solver = field(default_factory=Solver)
    sweep: Sweep = field(default_factory=Sweep)

    def __post_init__(self):
        if self.wall.shear_modulus > 0:  # resolved into youngs_modulus, the key continued
            E = 2.0 * self.wall.shear_modulus * (1.0 + self.wall.poisson_ratio)
            object.__setattr__(self, "wall", dataclasses.replace(
                self.wall, youngs_modulus=E, shear_modulus=0.0))
        self._check_device()
        sw = self.sweep
        if sw.parameter:
            if sw.parameter not in numeric_keys():
                raise SceneError(
                    f"scene key 'sweep.parameter' = {sw.parameter!r} must be a numeric scene "
                    "key (fsi scene-keys lists them)"
                )
            if sw.method == "arclength" and sw.parameter not in CONTINUABLE:
                raise SceneError(
                    f"scene key 'sweep.method' = 'arclength' needs a continuable sweep key "
                    f"({', '.join(CONTINUABLE)}), not {sw.parameter!r}"
                )
            if not sw.values:
                raise SceneError(f"scene key 'sweep.values' = {sw.values!r} must not be empty")
            if sw.method == "arclength" and len(sw.values) < 2:
                raise SceneError(
                    f"scene key 'sweep.values' = {sw.values!r} needs a start and an end for "
                    "arclength continuation"
                )
            section, name = sw.parameter.split(".")
            probe = dataclasses.asdict(getattr(self, section))
            for v in sw.values:  # each value must be valid for the key it sets
                SECTIONS[section](**{**probe, name: sweep_value(sw.parameter, v)})
        elif sw.values:
            raise SceneError(
                f"scene key 'sweep.values' = {sw.values!r} given without 'sweep.parameter'"
            )
        flow = self.fluid.inlet_velocity > 0 or (sw.parameter == "fluid.inlet_velocity"
                                                 and max(sw.values) > 0)
        if self.geometry.device == "membrane-3d" and flow:
            raise SceneError(
                f"scene key 'fluid.inlet_velocity' = {self.fluid.inlet_velocity!r}: the "
                "membrane-3d device has no fluid; set it to 0"
            )
        if self.load.underside_pressure and flow:
            raise SceneError(
                f"scene key 'load.underside_pressure' = {self.load.underside_pressure!r} needs "
                "a scene without flow (fluid.inlet_velocity = 0): with flow the fluid's "
                "pressure acts on the underside"
            )

    def _check_device(self):
        g, w = self.geometry, self.wall
        if w.model == "saint-venant-kirchhoff" and w.poisson_ratio >= 0.5:
            raise SceneError(f"scene key 'wall.poisson_ratio' = {w.poisson_ratio!r} must be "
                             "< 0.5 for wall.model = 'saint-venant-kirchhoff' (no volume "
                             "constraint: its bulk modulus would be infinite)")
        if w.model == "membrane" and not w.tension > 0:
            raise SceneError(f"scene key 'wall.tension' = {w.tension!r} must be > 0 for "
                             "wall.model = 'membrane'")
        if w.model in ("membrane", "beam") and g.device != "channel":
            raise SceneError(f"scene key 'wall.model' = {w.model!r} is for the channel device, "
                             f"not geometry.device = {g.device!r}")
        if g.device == "turek-hron":
            defaults = Geometry()
            for name in ("H", "L", "t", "Lu", "Ld"):
                if getattr(g, name) != getattr(defaults, name):
                    raise SceneError(
                        f"scene key 'geometry.{name}' = {getattr(g, name)!r} is not used by "
                        "the turek-hron device (its dimensions are the benchmark's); remove it")
        if (g.device == "mesh-file") != bool(g.mesh_file):
            raise SceneError(f"scene key 'geometry.mesh_file' = {g.mesh_file!r} goes with "
                             "geometry.device = 'mesh-file' (and that device needs a file)")

    def get(self, key: str):
        section, name = split_key(key)
        return getattr(getattr(self, section), name)

    def with_value(self, key: str, value) -> "Scene":
        return apply_overrides(self, {key: value})

    def to_dict(self) -> dict:
        return {name: dataclasses.asdict(getattr(self, name)) for name in SECTIONS}


def numeric_keys() -> list[str]:
    """Keys that a sweep can take: every float or integer field outside the sweep itself."""
    return [f"{section}.{f.name}" for section, cls in SECTIONS.items() if section != "sweep"
            for f in dataclasses.fields(cls) if f.type in ("float", "int")]


def sweep_value(key: str, value: float):
    """Sweep values are numbers; an integer key takes those that are whole."""
    section, name = split_key(key)
    f = next(f for f in dataclasses.fields(SECTIONS[section]) if f.name == name)
    if f.type == "int" and isinstance(value, float) and value.is_integer():
        return int(value)
    return value


def split_key(key: str) -> tuple[str, str]:
    section, _, name = key.partition(".")
    cls = SECTIONS.get(section)
    if cls is None or name not in {f.name for f in dataclasses.fields(cls)}:
        raise SceneError(f"unknown scene key '{key}'")
    return section, name


def from_dict(data: dict) -> Scene:
    """Build a Scene from nested tables, rejecting unknown sections and keys."""
    if not isinstance(data, dict):
        raise SceneError(f"scene must be a table of sections, got {data!r}")
    sections = {}
    for section, table in data.items():
        if section not in SECTIONS:
            raise SceneError(f"unknown scene section '{section}'")
        if not isinstance(table, dict):
            raise SceneError(f"scene section '{section}' = {table!r} must be a table")
        for name in table:
            split_key(f"{section}.{name}")
        sections[section] = SECTIONS[section](**table)
    return Scene(**sections)


def apply_overrides(scene: Scene, overrides: dict[str, Any]) -> Scene:
    data = scene.to_dict()
    for key, value in overrides.items():
        section, name = split_key(key)
        data[section][name] = value
    return from_dict(data)


def parse_override(text: str) -> tuple[str, Any]:
    """'key=value' with a TOML value; a bare word that is not TOML is taken as a string."""
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise SceneError(f"override {text!r} must look like section.key=value")
    split_key(key)
    try:
        value = tomllib.loads(f"v = {raw.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    return key, value


def load(path: str | Path, overrides: list[str] = ()) -> Scene:
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise SceneError(f"scene file '{path}' does not exist") from None
    except tomllib.TOMLDecodeError as err:
        raise SceneError(f"scene file '{path}' is not valid TOML: {err}") from None
    wall = data.get("wall", {}) if isinstance(data.get("wall"), dict) else {}
    if wall.get("shear_modulus") and (wall.get("youngs_modulus")
                                      or wall.get("youngs_modulus_from")):
        raise SceneError(f"scene key 'wall.shear_modulus' = {wall['shear_modulus']!r} given "
                         "with wall.youngs_modulus: give one of the two")
    scene = from_dict(data)
    scene = apply_overrides(scene, dict(parse_override(o) for o in overrides))
    scene = mesh_file_from(scene, path.parent)
    return modulus_from_indentation(scene, path.parent)


def mesh_file_from(scene: Scene, base: Path) -> Scene:
    """geometry.mesh_file made absolute (it is given relative to the scene file, or to the
    working directory in a --set override), so the resolved scene runs from anywhere."""
    source = scene.geometry.mesh_file
    if not source:
        return scene
    path = Path(source) if Path(source).is_absolute() else base / source
    if not path.is_file() and Path(source).is_file():
        path = Path(source)
    if not path.is_file():
        raise SceneError(f"scene key 'geometry.mesh_file' = {source!r}: no such file")
    if path.suffix not in (".geo", ".msh"):
        raise SceneError(f"scene key 'geometry.mesh_file' = {source!r} must be a gmsh .geo "
                         "or .msh file")
    return apply_overrides(scene, {"geometry.mesh_file": str(path.resolve())})


def modulus_from_indentation(scene: Scene, base: Path) -> Scene:
    """Resolve wall.youngs_modulus_from: the result's E is put in youngs_modulus and the key
    cleared, so the resolved scene (written with every run) stands on its own."""
    source = scene.wall.youngs_modulus_from
    if not source:
        return scene
    key = "wall.youngs_modulus_from"
    try:
        path = Path(source) if Path(source).is_absolute() else base / source
        if not path.is_file() and Path(source).is_file():
            path = Path(source)  # given relative to the working directory (a --set override)
        E = json.loads(path.read_text())["youngs_modulus_Pa"]
    except (OSError, ValueError) as err:
        if not isinstance(err, json.JSONDecodeError):
            raise SceneError(f"scene key '{key}' = {source!r}: cannot read it as a file") \
                from None
        raise SceneError(f"scene key '{key}' = {source!r} is not a result of `fsi indent` "
                         "(not JSON)") from None
    except (KeyError, TypeError):
        raise SceneError(f"scene key '{key}' = {source!r} is not a result of `fsi indent` "
                         "(no youngs_modulus_Pa)") from None
    return apply_overrides(scene, {"wall.youngs_modulus": E, key: ""})


def describe_keys() -> list[tuple[str, str, Any, str]]:
    """(key, unit, default, meaning) for every scene key."""
    rows = []
    for section, cls in SECTIONS.items():
        defaults = cls()
        for f in dataclasses.fields(cls):
            rows.append(
                (f"{section}.{f.name}", f.metadata["unit"], getattr(defaults, f.name),
                 f.metadata["doc"])
            )
    return rows
