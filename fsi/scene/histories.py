"""How a load follows time in a transient scene: the text of a time.<key> field read into a
history, a function of time times (or, for a table, instead of) the scene's value.

"constant", "step T0", "ramp T", "smooth-ramp T", "quintic-ramp T", "sine F A" or
"table FILE.csv"; the loads' values at every step come from here (fsi.solve.transient), and
so do the scales (a table may go above the scene's value).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fsi.scene.fields import SceneError

# Words and their numeric arguments (after the word): what each history reads.
SHAPES = {"constant": (), "step": ("T0",), "ramp": ("T",), "smooth-ramp": ("T",),
          "quintic-ramp": ("T",), "sine": ("F", "A")}
FORMS = ("'constant', 'step T0', 'ramp T', 'smooth-ramp T', 'quintic-ramp T', 'sine F A' or "
         "'table FILE.csv'")


@dataclass(frozen=True)
class History:
    shape: str
    args: tuple[float, ...] = ()
    times: tuple[float, ...] = ()  # a table's rows
    values: tuple[float, ...] = ()

    def at(self, t: float, value: float) -> float:
        """The load at time t, `value` being the scene's own value of the key."""
        if self.shape == "constant":
            return value
        if self.shape == "step":
            return value if t > self.args[0] else 0.0
        if self.shape == "ramp":
            return value * min(t / self.args[0], 1.0)
        if self.shape == "smooth-ramp":
            T = self.args[0]
            return value * (0.5 - 0.5 * math.cos(math.pi * t / T)) if t < T else value
        if self.shape == "quintic-ramp":  # its rate and acceleration continuous at 0 and T
            s = min(t / self.args[0], 1.0)
            return value * s**3 * (10.0 - 15.0 * s + 6.0 * s * s)
        if self.shape == "sine":
            F, A = self.args
            return value + A * math.sin(2.0 * math.pi * F * t)
        return float(np.interp(t, self.times, self.values))

    def largest(self, value: float) -> float:
        """The largest load of the run (what sets the scales and the physics)."""
        if self.shape == "sine":
            return value + abs(self.args[1])
        if self.shape == "table":
            return max(self.values)
        return value

    def smallest(self, value: float) -> float:
        if self.shape == "sine":
            return value - abs(self.args[1])
        if self.shape == "table":
            return min(self.values)
        return 0.0 if self.shape != "constant" else value


def parse(key: str, text: str, base: Path | None = None) -> History:
    """The history a time.<key> text describes; SceneError (one line, naming the key and the
    text) when it is malformed. A table's file is read relative to `base` (the scene's
    folder) or the working directory."""
    words = text.split()
    if not words:
        raise SceneError(f"scene key '{key}' = {text!r} must be one of {FORMS}")
    shape, rest = words[0], words[1:]
    if shape == "table":
        if len(rest) != 1:
            raise SceneError(f"scene key '{key}' = {text!r}: 'table' takes one CSV file")
        return _table(key, text, rest[0], base)
    if shape not in SHAPES:
        raise SceneError(f"scene key '{key}' = {text!r} must be one of {FORMS}")
    names = SHAPES[shape]
    if len(rest) != len(names):
        raise SceneError(f"scene key '{key}' = {text!r}: '{shape}' takes "
                         f"{len(names)} number(s) ({' '.join(names) or 'none'})")
    try:
        args = tuple(float(w) for w in rest)
    except ValueError:
        raise SceneError(f"scene key '{key}' = {text!r}: '{shape}' takes numbers "
                         f"({' '.join(names)})") from None
    if not all(math.isfinite(a) for a in args):
        raise SceneError(f"scene key '{key}' = {text!r}: its numbers must be finite")
    if shape in ("ramp", "smooth-ramp", "quintic-ramp", "sine") and not args[0] > 0:
        raise SceneError(f"scene key '{key}' = {text!r}: {names[0]} must be > 0")
    if shape == "step" and args[0] < 0:
        raise SceneError(f"scene key '{key}' = {text!r}: T0 must be >= 0")
    return History(shape, args)


def resolve(text: str, base: Path) -> str:
    """The text with a table's file made absolute (relative to `base` when it is there)."""
    words = text.split()
    if len(words) == 2 and words[0] == "table" and not Path(words[1]).is_absolute():
        path = base / words[1]
        if path.is_file() or not Path(words[1]).is_file():
            return f"table {path.resolve()}"
        return f"table {Path(words[1]).resolve()}"
    return text


def _table(key: str, text: str, name: str, base: Path | None) -> History:
    path = Path(name)
    if not path.is_absolute() and base is not None and (base / path).is_file():
        path = base / path
    try:
        lines = [ln.strip() for ln in path.read_text().splitlines() if ln.strip()]
    except OSError:
        raise SceneError(f"scene key '{key}' = {text!r}: cannot read {name!r}") from None
    if lines and not _numbers(lines[0]):
        lines = lines[1:]  # a header row
    rows = []
    for k, line in enumerate(lines):
        values = _numbers(line)
        if values is None or len(values) != 2:
            raise SceneError(f"scene key '{key}' = {text!r}: row {k + 1} of the table, "
                             f"{line!r}, is not two numbers (time, value)")
        rows.append(values)
    if len(rows) < 2:
        raise SceneError(f"scene key '{key}' = {text!r}: the table needs at least two rows")
    t = np.array([r[0] for r in rows])
    v = np.array([r[1] for r in rows])
    if np.any(np.diff(t) <= 0):
        raise SceneError(f"scene key '{key}' = {text!r}: the table's times must increase")
    if np.any(v < 0):
        raise SceneError(f"scene key '{key}' = {text!r}: the table's values must be >= 0")
    return History("table", (), tuple(t), tuple(v))


def _numbers(line: str) -> list[float] | None:
    try:
        values = [float(w) for w in line.replace(",", " ").split()]
    except ValueError:
        return None
    return values if all(math.isfinite(x) for x in values) else None
