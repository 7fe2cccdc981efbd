"""Scene in: a TOML file read into frozen, validated dataclasses, and what it asks to be solved."""

from fsi.scene.fields import SceneError
from fsi.scene.model import (
    Scene,
    apply_overrides,
    at_sweep_value,
    check_resumable,
    describe_keys,
    from_dict,
    load,
    numeric_keys,
    parse_override,
    split_key,
    sweep_value,
)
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

__all__ = [
    "CONTINUABLE", "SECTIONS", "TIME_DEPENDENT", "Fluid", "Geometry", "Load", "Mesh", "Scene",
    "SceneError", "Solver", "Sweep", "Time", "Wall", "apply_overrides", "at_sweep_value",
    "check_resumable", "describe_keys", "from_dict", "load", "numeric_keys", "parse_override",
    "split_key", "sweep_value",
]
