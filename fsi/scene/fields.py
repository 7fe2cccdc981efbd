"""What a scene field is: its unit, meaning and check, and the one-line error naming the key
and the value that fails it."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any


class SceneError(ValueError):
    """An invalid scene: the message names the key and the offending value."""


# Checks a field can declare: value -> error text or None.
def positive(v):
    return None if v > 0 else "must be > 0"


def non_negative(v):
    return None if v >= 0 else "must be >= 0"


def fraction(v):
    return None if 0 < v < 0.5 else "must be in (0, 0.5)"


def contact_fraction(v):
    return None if 0 <= v < 0.5 else "must be in [0, 0.5) (a fraction of H; 0: no contact)"


def pseudo_poisson(v):
    return None if 0 <= v < 0.5 else "must be in [0, 0.5)"


def poisson(v):
    return None if 0 < v <= 0.5 else "must be in (0, 0.5]"


def at_least(lo):
    def check(v):
        return None if v >= lo else f"must be >= {lo}"

    return check


def one_of(*choices):
    def check(v):
        return None if v in choices else f"must be one of {', '.join(map(repr, choices))}"

    return check


def param(default, unit: str, doc: str, check=None, **kw):
    """A scene field with its unit, meaning and validity check (kept in dataclass metadata)."""
    meta = {"unit": unit, "doc": doc, "check": check}
    if isinstance(default, (list, dict)):
        return field(default_factory=lambda: type(default)(default), metadata=meta, **kw)
    return field(default=default, metadata=meta, **kw)


def section(cls):
    """Frozen dataclass whose __post_init__ type-checks and validates every field."""

    def __post_init__(self):
        for f in dataclasses.fields(self):
            key = f"{self._name}.{f.name}"
            value = coerce(key, getattr(self, f.name), f.type)
            object.__setattr__(self, f.name, value)
            check = f.metadata.get("check")
            if check is not None and not isinstance(value, (list, dict)):
                problem = check(value)
                if problem:
                    raise SceneError(f"scene key '{key}' = {value!r} {problem}")

    cls.__post_init__ = __post_init__  # before dataclass(), which wires it into __init__
    return dataclass(frozen=True)(cls)


def coerce(key: str, value: Any, type_name: str):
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
        return [coerce(f"{key}[{i}]", v, "float") for i, v in enumerate(value)]
    if type_name == "dict":
        if not isinstance(value, dict):
            raise SceneError(f"scene key '{key}' = {value!r} must be a table")
        return dict(value)
    raise TypeError(f"unsupported scene field type {type_name}")  # a programming error
