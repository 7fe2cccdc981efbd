"""A stepped load's response in time: when a quantity made 63 % (1 - 1/e, the time constant
of a first-order response) and 90 % of its way from its value at the step to its value at the
run's end, how far it overshot that end, and whether it had settled there.

A scene responds to a step where one of its loads is a step in time ("step T0") and every
other one is constant or steps at the same T0 (a ramp, a sine or a table has no single switch
to time a response from). A quantity that ends where it started (the valve's outflow, which
returns to the held inflow: a pulse, not a step), or nearly so next to how far it went, has no
response time; nor has one that made 63 % of its way within the first step (it jumped: the
step cannot time it). Its end is the run's last value: where that is still moving the times
are a transient's, and `settled` says so. A wall bulged out of the channel at the step
(displaced_volume < 0) has no max_deflection response: that reads 0 until the wall passes
its rest; displaced_volume times its motion.
"""

from __future__ import annotations

import math

import numpy as np

from fsi.scene import Scene
from fsi.scene.sections import TIME_DEPENDENT

FRACTIONS = {"t63_s": 1.0 - math.exp(-1.0), "t90_s": 0.9}
# A quantity whose end differs from its start by less than this share of its largest excursion
# is mostly a pulse (its overshoot above 150 %: the valve's pressure drop, which leaps at the
# step and relaxes to a tenth of that): no response time.
RETURNED = 0.4
# Settled: over the last tenth of the time since the step it stayed within this share of its
# change of its last value.
SETTLED = 0.01
LAST_SHARE = 0.1


def switch_time(scene: Scene) -> float | None:
    """When the scene's loads step (s), or None where they do not make one step."""
    steps, others = set(), False
    for key in TIME_DEPENDENT:
        history = scene.history(key)
        if history.shape == "step":
            steps.add(history.args[0])
        elif history.shape != "constant":
            others = True
    return steps.pop() if len(steps) == 1 and not others else None


def step_row(times, t_step: float) -> int | None:
    """The last row at or before the step (the state the step starts from; None if there
    is none, or no row after it)."""
    before = np.flatnonzero(np.asarray(times) <= t_step * (1.0 + 1e-12) + 1e-300)
    return before[-1] if len(before) and before[-1] < len(times) - 1 else None


def response(times, values, t_step: float) -> dict | None:
    """The response of one series to a step at t_step: {"start", "end", "t63_s", "t90_s"
    (times from the step), "overshoot" (beyond the end, a share of the change), "settled",
    "last_change" (the largest distance from the end over the last tenth, a share of the
    change)}; None if it did not move, came back, jumped within the first step, or the run
    ends at the step."""
    t, y = np.asarray(times, dtype=float), np.asarray(values, dtype=float)
    k0 = step_row(t, t_step)
    if k0 is None:
        return None
    t, y = t[k0:], y[k0:]
    start, end = y[0], y[-1]
    change = end - start
    excursion = np.abs(y - start).max()
    if excursion == 0.0 or abs(change) < RETURNED * excursion:
        return None
    out = {"start": float(start), "end": float(end)}
    s = (y - start) / change  # 0 at the step, 1 at the end
    for name, f in FRACTIONS.items():
        k = int(np.argmax(s >= f))  # s[-1] = 1 > f: always found, k >= 1
        if k == 1 and name == "t63_s":
            return None
        out[name] = float(t[k - 1] + (f - s[k - 1]) / (s[k] - s[k - 1]) * (t[k] - t[k - 1])
                          - t[0])
    last = t >= t[-1] - LAST_SHARE * (t[-1] - t[0])
    out["overshoot"] = float(max(s.max() - 1.0, 0.0))
    out["last_change"] = float(np.abs(s[last] - 1.0).max())
    out["settled"] = out["last_change"] <= SETTLED
    return out


def responses(scene: Scene, rows: list[dict], keys) -> dict:
    """summary.json's "response" block: {"step_at_s", and each of `keys` that responded}; {}
    where the scene's loads do not make one step."""
    t_step = switch_time(scene)
    if t_step is None:
        return {}
    times = [r["time"] for r in rows]
    k0 = step_row(times, t_step)
    if k0 is not None and rows[k0].get("max_deflection") == 0.0 \
            and rows[k0].get("displaced_volume", 0.0) < 0.0:
        # Bulged out at the step, the wall reads no deflection into the channel until it
        # passes its rest: that time is not its response's (displaced_volume times it).
        keys = [k for k in keys if k != "max_deflection"]
    got = {k: r for k in keys if k in rows[-1]
           for r in [response(times, [row[k] for row in rows], t_step)] if r is not None}
    return {"response": {"step_at_s": t_step, **got}} if got else {}
