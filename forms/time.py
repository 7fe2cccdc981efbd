"""Time derivatives of a backward differentiation formula (BDF), written once for every field.

d/dt x(t_n+1) ~ a0 x_n+1 + a1 x_n + a2 x_n-1, the coefficients (divided by the step) being
constants of the forms, so that backward Euler (a2 = 0), BDF2 and a change of step only change
their values, never the compiled forms.
"""

from __future__ import annotations


def bdf_rate(coefficients, current, previous, before):
    """a0 x + a1 x_n + a2 x_n-1 for the (UFL) field x and its two previous values."""
    a0, a1, a2 = coefficients
    return a0 * current + a1 * previous + a2 * before


def bdf2_coefficients(step: float, previous_step: float | None) -> tuple[float, float, float]:
    """(a0, a1, a2) of variable-step BDF2 (backward Euler when there is no previous step),
    with the step ratio w = step / previous_step:
    a0 = (1 + 2w) / (1 + w), a1 = -(1 + w), a2 = w^2 / (1 + w), all over the step."""
    if previous_step is None:
        return 1.0 / step, -1.0 / step, 0.0
    w = step / previous_step
    return ((1 + 2 * w) / (1 + w) / step, -(1 + w) / step, w * w / (1 + w) / step)
