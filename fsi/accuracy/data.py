"""Measured data for `fsi fit`, read from CSV and checked: one header line, two columns, SI
units (a unit may be given as a suffix: x_m, external_pressure_Pa).

- a membrane profile: columns x, deflection (the project's own profile.csv is one);
- a curve: a continuable scene key (load.external_pressure, or external_pressure) and a
  quantity the fit can model (max_deflection, min_gap, pressure_drop, flow_rate,
  displacement_A_x, displacement_A_y), one solve per row (inlet_pressure,flow_rate: the
  pressure-controller's Δp-Q curve); or a pressure drop against the flow rate (the Δp-Q
  curve: flow_rate,pressure_drop), solved at the inlet velocities that give those flow rates.

Anything else (other columns, a non-SI unit, NaN, too few points) is a DataError of one line.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fsi.scene import CONTINUABLE, SceneError

QUANTITIES = ("max_deflection", "min_gap", "pressure_drop", "flow_rate", "displacement_A_x",
              "displacement_A_y")
# Units a column may name: SI ones, and others with the SI unit to give instead.
SI = ("m", "Pa", "m^2/s", "m^3/s", "Pa_s", "kg/m^3")
NOT_SI = {"um": "m", "µm": "m", "mm": "m", "nm": "m", "cm": "m", "kPa": "Pa", "MPa": "Pa",
          "mbar": "Pa", "bar": "Pa", "psi": "Pa", "mPa_s": "Pa s"}


class DataError(SceneError):
    """Measured data the fit cannot use: the message names the file and what is wrong."""


@dataclass(frozen=True)
class Data:
    path: Path
    kind: str  # "profile" or "curve"
    key: str  # the curve's scene key ("" for a profile)
    quantity: str  # "profile" or one of QUANTITIES
    x: np.ndarray  # profile positions (m), the key's values, or flow rates
    y: np.ndarray  # measured deflections (m) or the quantity's values
    columns: tuple[str, str]
    flow_rate: bool = False  # x is the flow rate (the key, fluid.inlet_velocity, follows)


def _name_and_unit(column: str, path: Path) -> tuple[str, str]:
    name = column.strip()
    for unit in sorted(list(SI) + list(NOT_SI), key=len, reverse=True):
        if name.endswith(f"_{unit}"):
            if unit in NOT_SI:
                raise DataError(f"data file '{path}': column '{column}' is in {unit}; give it "
                                f"in SI units ({NOT_SI[unit]})")
            return name[: -len(unit) - 1], unit
    return name, ""


def _scene_key(name: str) -> str | None:
    if name in CONTINUABLE:
        return name
    matches = [k for k in CONTINUABLE if k.split(".", 1)[1] == name]
    return matches[0] if len(matches) == 1 else None


def read(path: Path, parameters: int) -> Data:
    """The data of `path`, for a fit of `parameters` parameters."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError:
        raise DataError(f"data file '{path}': cannot read it") from None
    rows = [r for r in csv.reader(text.splitlines()) if r and not r[0].startswith("#")]
    if not rows:
        raise DataError(f"data file '{path}' is empty")
    header, body = rows[0], rows[1:]
    if len(header) != 2:
        raise DataError(f"data file '{path}': header {','.join(header)!r} must name two "
                        "columns (x,deflection or a scene key and a quantity)")
    (a, _), (b, _) = (_name_and_unit(c, path) for c in header)
    flow = a == "flow_rate"
    if (a, b) == ("x", "deflection"):
        kind, key, quantity = "profile", "", "profile"
    elif flow and b != "pressure_drop":
        raise DataError(f"data file '{path}': a flow rate's curve is of the pressure drop "
                        f"(flow_rate,pressure_drop), not of '{header[1]}'")
    elif flow:
        kind, key, quantity = "curve", "fluid.inlet_velocity", "pressure_drop"
    else:
        key = _scene_key(a)
        if key is None:
            raise DataError(f"data file '{path}': first column '{header[0]}' must be x (a "
                            f"profile) or a continuable scene key ({', '.join(CONTINUABLE)})")
        if b not in QUANTITIES:
            raise DataError(f"data file '{path}': second column '{header[1]}' must be one of "
                            f"{', '.join(QUANTITIES)}")
        kind, quantity = "curve", b
    values = []
    for k, row in enumerate(body, start=2):
        if len(row) != 2:
            raise DataError(f"data file '{path}': line {k} has {len(row)} values, not 2")
        try:
            pair = [float(v) for v in row]
        except ValueError:
            raise DataError(f"data file '{path}': line {k} ({','.join(row)}) is not two "
                            "numbers") from None
        if not all(math.isfinite(v) for v in pair):
            raise DataError(f"data file '{path}': line {k} ({','.join(row)}) is not finite")
        values.append(pair)
    need = parameters + 1
    if len(values) < need:
        raise DataError(f"data file '{path}': {len(values)} data points, a fit of "
                        f"{parameters} parameter(s) needs at least {need}")
    xy = np.array(values)
    if kind == "curve" and np.any(xy[:, 0] < 0):
        raise DataError(f"data file '{path}': {header[0]} values must be >= 0")
    return Data(path, kind, key, quantity, xy[:, 0], xy[:, 1], (header[0], header[1]), flow)


def check_against(data: Data, length: float) -> None:
    """Plausibility against the scene: profile positions on the membrane (length L, centred
    at x = 0), deflections smaller than it (a profile in micrometres read as metres)."""
    if data.kind != "profile":
        return
    half = length / 2 * (1 + 1e-9)
    if np.any(np.abs(data.x) > half):
        raise DataError(f"data file '{data.path}': x values up to {np.abs(data.x).max():g} lie "
                        f"outside the membrane (|x| <= {length / 2:g} m): x in metres, "
                        "measured from the membrane's centre")
    if np.any(np.abs(data.y) > length):
        raise DataError(f"data file '{data.path}': deflections up to {np.abs(data.y).max():g} "
                        f"exceed the membrane's length ({length:g} m): deflection in metres")
