"""The flow rate-pressure drop relation of a long shallow channel whose roof is a thin plate
(Christov, Cognet, Shidhore & Stone, J. Fluid Mech. 841, 267, 2018):

Each cross-section bends as a Kirchhoff plate clamped at the side walls y = +-W/2 under the
local pressure p(x) (lubrication: p uniform across the section), bending stiffness
B = E t^3 / (12 (1 - nu^2)),

    w(y) = p W^4 / (24 B) (1/4 - (y/W)^2)^2 = beta H p phi(y/W),   phi(s) = 16 (1/4 - s^2)^2,

(beta = W^4 / (384 B H): the bulge at the centre per unit pressure, in units of H), and the
flow is plane Poiseuille in the gap H + w: q = -p' / (12 eta) int (H + w)^3 dy. With
<phi> = 8/15, <phi^2> = 128/315, <phi^3> = 1024/3003 (means over the width), integrating
q L = int_0^dp (...) dp gives the quartic

    Q = W H^3 / (12 eta L) [dp + 4/5 beta dp^2 + 128/315 beta^2 dp^3 + 256/3003 beta^3 dp^4]

(outlet at gauge 0, no external pressure). No side-wall drag (W >> H) and no end effects
(L >> W): the limits of validity are those of the derivation, H/W, t/W, H/L << 1 and a bulge
small next to W.
"""

from __future__ import annotations

import numpy as np

# Means of phi, phi^2, phi^3 over the width: int_0^1 (1 - s^2)^(2k) ds.
PHI_MEANS = (8.0 / 15.0, 128.0 / 315.0, 1024.0 / 3003.0)


def bending_stiffness(E: float, nu: float, t: float) -> float:
    return E * t**3 / (12.0 * (1.0 - nu**2))


def compliance(E: float, nu: float, t: float, W: float, H: float) -> float:
    """beta (1/Pa): the roof's centre bulge per unit pressure, relative to H."""
    return W**4 / (384.0 * bending_stiffness(E, nu, t) * H)


def quartic(W: float, H: float, eta: float, L: float, beta: float) -> np.ndarray:
    """Coefficients (dp^1 .. dp^4) of Q(dp)."""
    m1, m2, m3 = PHI_MEANS
    k = W * H**3 / (12.0 * eta * L)
    return k * np.array([1.0, 1.5 * m1 * beta, m2 * beta**2, m3 / 4.0 * beta**3])


def flow_rate(dp: float, W: float, H: float, eta: float, L: float, beta: float) -> float:
    a = quartic(W, H, eta, L, beta)
    return float(sum(c * dp ** (n + 1) for n, c in enumerate(a)))


def pressure_drop(Q: float, W: float, H: float, eta: float, L: float, beta: float) -> float:
    """The dp > 0 at which Q(dp) = Q (Q increases monotonically with dp)."""
    a = quartic(W, H, eta, L, beta)
    roots = np.roots([a[3], a[2], a[1], a[0], -Q])
    real = [r.real for r in roots if abs(r.imag) <= 1e-9 * abs(r) and r.real >= 0.0]
    return float(min(real))
