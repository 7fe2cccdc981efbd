"""Fully developed flow in a rigid rectangular channel (Mortensen, Okkels & Bruus 2005):

    Q = H^3 W dp / (12 eta L) c(W/H),  c = 1 - (192 H / (pi^5 W)) sum_{n odd} tanh(n pi W/2H)/n^5,

with c -> 1 for an infinitely wide channel (plane Poiseuille flow, the 2D model's limit).
"""

from __future__ import annotations

import math


def mortensen_factor(aspect: float, terms: int = 200) -> float:
    """c(W/H); the series' terms fall like 1/n^5, so 200 odd terms are exact to round-off."""
    if not aspect > 0:
        raise ValueError(f"aspect ratio W/H = {aspect!r} must be > 0")
    s = sum(math.tanh(n * math.pi * aspect / 2) / n**5 for n in range(1, 2 * terms, 2))
    return 1.0 - 192.0 / (math.pi**5 * aspect) * s


def flow_rate(dp: float, W: float, H: float, eta: float, L: float) -> float:
    """Volume flow rate Q (m^3/s) of a channel W x H, length L, at pressure drop dp."""
    return H**3 * W * dp / (12 * eta * L) * mortensen_factor(W / H)


def pressure_drop(Q: float, W: float, H: float, eta: float, L: float,
                  two_dimensional: bool = False) -> float:
    """The pressure drop that drives Q; two_dimensional=True takes c = 1 (infinite width)."""
    c = 1.0 if two_dimensional else mortensen_factor(W / H)
    return 12 * eta * L * Q / (H**3 * W * c)


def duct_profile(y, z, aspect: float, terms: int = 100):
    """The fully developed velocity of unit mean in a rigid duct |y| <= aspect/2, 0 <= z <= 1
    (lengths in units of its height H; Mortensen et al.'s series, divided by its mean
    pi^3 c / 48). cosh(n pi y)/cosh(n pi W/2) is written with decaying exponentials, which
    do not overflow in wide ducts."""
    import numpy as np

    y, z = np.abs(np.asarray(y, dtype=float)), np.asarray(z, dtype=float)
    half = aspect / 2
    v = np.zeros(np.broadcast(y, z).shape)
    for n in range(1, 2 * terms, 2):
        a = n * math.pi
        ratio = np.exp(a * (y - half)) * (1 + np.exp(-2 * a * y)) / (1 + math.exp(-2 * a * half))
        v += (1 - ratio) * np.sin(a * z) / n**3
    return v * 48.0 / (math.pi**3 * mortensen_factor(aspect))
