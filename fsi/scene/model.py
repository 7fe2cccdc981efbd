"""Scenes: TOML files read into frozen, validated dataclasses (SI units throughout).

A scene key is ``section.field`` (``fluid.viscosity``). Every field declares its unit, meaning and
check; the loader rejects unknown keys, wrong types and out-of-range values with a `SceneError`
naming the key and the value. ``--set key=value`` overrides go through the same checks. What a
device accepts is its own module's business (fsi.devices), checked when the device is chosen.
"""

from __future__ import annotations

import dataclasses
import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fsi.scene import histories, petsc
from fsi.scene.fields import SceneError
from fsi.scene.sections import (
    CONTINUABLE,
    SECTIONS,
    TIME_DEPENDENT,
    Fluid,
    Geometry,
    Load,
    Mesh,
    Solver,
    Sweep,
    Time,
    Wall,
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
    time: Time = field(default_factory=Time)

    def __post_init__(self):
        if self.wall.shear_modulus > 0:  # resolved into youngs_modulus, the key continued
            E = 2.0 * self.wall.shear_modulus * (1.0 + self.wall.poisson_ratio)
            object.__setattr__(self, "wall", dataclasses.replace(
                self.wall, youngs_modulus=E, shear_modulus=0.0))
        self._check_wall()
        problem = petsc.check(self.solver.petsc)
        if problem:
            raise SceneError(f"scene key 'solver.petsc' = {self.solver.petsc!r}: {problem}")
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
        self._check_time()
        flow = self.has_flow
        if self.load.underside_pressure and flow:
            raise SceneError(
                f"scene key 'load.underside_pressure' = {self.load.underside_pressure!r} needs "
                "a scene without flow (fluid.inlet_velocity = 0): with flow the fluid's "
                "pressure acts on the underside"
            )

    def _check_wall(self):
        w = self.wall
        if w.model == "saint-venant-kirchhoff" and w.poisson_ratio >= 0.5:
            raise SceneError(f"scene key 'wall.poisson_ratio' = {w.poisson_ratio!r} must be "
                             "< 0.5 for wall.model = 'saint-venant-kirchhoff' (no volume "
                             "constraint: its bulk modulus would be infinite)")
        if w.model == "membrane" and not w.tension > 0:
            raise SceneError(f"scene key 'wall.tension' = {w.tension!r} must be > 0 for "
                             "wall.model = 'membrane'")

    def _check_time(self):
        t = self.time
        if not t.end:
            changed = [f"time.{f.name}" for f in dataclasses.fields(Time)
                       if getattr(t, f.name) != f.default and f.name != "end"]
            if changed:
                raise SceneError(f"scene key '{changed[0]}' = {self.get(changed[0])!r} "
                                 "given without time.end (a steady scene)")
            return
        if not 0 < t.step <= t.end:
            raise SceneError(f"scene key 'time.step' = {t.step!r} must be > 0 and at most "
                             f"time.end = {t.end!r}")
        if self.sweep.parameter:
            raise SceneError(f"scene key 'sweep.parameter' = {self.sweep.parameter!r}: a "
                             "transient scene (time.end > 0) cannot also sweep")
        if self.solver.target_error:
            raise SceneError(f"scene key 'solver.target_error' = {self.solver.target_error!r}"
                             ": not available for a transient scene (time.end > 0)")
        if self.wall.model in ("membrane", "beam"):
            raise SceneError(f"scene key 'wall.model' = {self.wall.model!r} is steady only; "
                             "a transient scene (time.end > 0) needs a meshed wall "
                             "('neo-hookean', 'saint-venant-kirchhoff') or 'rigid'")
        if self.solver.linear_solver != "direct":
            raise SceneError(f"scene key 'solver.linear_solver' = "
                             f"{self.solver.linear_solver!r}: a transient scene (time.end > 0) "
                             "is solved with 'direct' (MUMPS)")
        if not 0.5 <= t.theta <= 1.0:
            raise SceneError(f"scene key 'time.theta' = {t.theta!r} must be from 0.5 to 1")
        if t.theta != 0.5 and t.scheme != "crank-nicolson":
            raise SceneError(f"scene key 'time.theta' = {t.theta!r} is the 'crank-nicolson' "
                             f"scheme's; time.scheme is {t.scheme!r}")
        if t.adaptive and t.scheme == "crank-nicolson":
            raise SceneError("scene key 'time.adaptive' = true: adaptive steps follow BDF2's "
                             "error estimate; time.scheme is 'crank-nicolson'")
        for key in TIME_DEPENDENT:
            history = self.history(key)
            low = history.smallest(self.get(key))
            if low < 0:
                raise SceneError(f"scene key 'time.{key.split('.')[1]}' = "
                                 f"{self.get('time.' + key.split('.')[1])!r} takes {key} to "
                                 f"{low:g} < 0")

    @property
    def transient(self) -> bool:
        """A run in time (time.end > 0) rather than a steady solve."""
        return self.time.end > 0

    def history(self, key: str) -> histories.History:
        """How the load `key` (one of TIME_DEPENDENT) follows time."""
        name = key.split(".")[1]
        return histories.parse(f"time.{name}", getattr(self.time, name))

    def run_values(self, key: str) -> list[float]:
        """Every value `key` takes during the run: the scene's own, the swept ones, and a
        time history's extremes."""
        values = [self.get(key)]
        if self.sweep.parameter == key:
            values += list(self.sweep.values)
        if self.transient and key in TIME_DEPENDENT:
            history = self.history(key)
            values += [history.largest(values[0]), history.smallest(values[0])]
        return values

    @property
    def pressure_controlled(self) -> bool:
        """The inlet holds fluid.inlet_pressure (> 0 at some point of the run) instead of an
        inflow velocity."""
        return max(self.run_values("fluid.inlet_pressure")) > 0

    @property
    def has_flow(self) -> bool:
        """Whether the fluid moves at some point of the run (the scene, a swept value, a
        time history)."""
        return self.pressure_controlled or max(self.run_values("fluid.inlet_velocity")) > 0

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


def at_sweep_value(scene: Scene, value: float) -> Scene:
    """The scene at one value of its sweep key, as a single solve (how a sweep of a key that
    is not continuable runs: a new mesh and a single solve per value)."""
    key = scene.sweep.parameter
    return apply_overrides(scene, {key: sweep_value(key, value), "sweep.parameter": "",
                                   "sweep.values": [], "sweep.method": "natural"})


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
    time = data.get("time")
    if isinstance(time, dict):  # a history's table file, given relative to the scene file
        for key in TIME_DEPENDENT:
            name = key.split(".")[1]
            if isinstance(time.get(name), str):
                time[name] = histories.resolve(time[name], path.parent)
    scene = from_dict(data)
    scene = apply_overrides(scene, dict(parse_override(o) for o in overrides))
    scene = mesh_file_from(scene, path.parent)
    return modulus_from_indentation(scene, path.parent)


# The keys a resumed transient run may change: how far it goes and how often it writes its
# fields, not the states already computed (time.end later than where the run got extends
# it). Not the checkpoints' cadence: a Jacobian is kept across steps up to each checkpoint.
RESUME_MAY_CHANGE = ("time.end", "time.output_every")


def check_resumable(scene: Scene, out_dir: Path) -> None:
    """SceneError unless out_dir holds a run of this very scene (what --resume continues);
    a transient scene may differ in RESUME_MAY_CHANGE."""
    if not (Path(out_dir) / "scene.toml").exists():
        raise SceneError(f"--resume '{out_dir}': no run to resume there (no scene.toml)")
    before = load(Path(out_dir) / "scene.toml")
    may = RESUME_MAY_CHANGE if scene.transient and before.transient else ()
    for section, fields in scene.to_dict().items():
        for name, value in fields.items():
            key, was = f"{section}.{name}", before.get(f"{section}.{name}")
            if value != was and key not in may:
                raise SceneError(f"--resume '{out_dir}': scene key '{key}' = {value!r} differs "
                                 f"from the run there ({was!r})" + (
                                     "; a transient run may change only "
                                     + ", ".join(RESUME_MAY_CHANGE) if may else ""))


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
