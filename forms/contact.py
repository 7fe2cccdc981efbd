"""Contact of the wall with a rigid floor: a penalty traction that holds a small gap.

The floor pushes back along its normal n with a pressure (per reference area)
p = k ramp(delta + w/2 - g), g the deformed distance to the floor and delta the gap to keep.
ramp is C1 (quadratic over a small width w, then linear: p = k (delta - g) once g < delta - w/2),
so Newton's tangent has no jump at the onset; with k large the gap yields by p / k below delta,
and the fluid cells in the gap stay valid.
"""

from __future__ import annotations

import ufl

# The ramp's width as a fraction of the gap: the penalty's slope grows from 0 to the full
# stiffness over it, so that Newton's tangent is continuous at the onset.
CONTACT_RAMP = 0.1


def smooth_ramp(x, width):
    """0 for x <= 0, x^2 / (2 w) up to w, x - w/2 beyond: a ramp whose slope goes from 0 to 1
    over the width w."""
    return ufl.conditional(
        ufl.le(x, 0.0), 0.0,
        ufl.conditional(ufl.lt(x, width), x * x / (2.0 * width), x - width / 2.0),
    )


def contact_pressure(distance, gap, stiffness, width):
    """The floor's pressure on the wall where it is closer than gap + w/2 (distance: its
    deformed distance to the floor). Past the ramp p = k (gap - distance): the gap the wall is
    held at is `gap` less p / k."""
    return stiffness * smooth_ramp(gap + width / 2.0 - distance, width)


def floor_contact(pressure, normal, psi, ds):
    """The traction `pressure` n on the wall's reference surface: residual -int p n . psi dA."""
    return -pressure * ufl.dot(normal, psi) * ds
