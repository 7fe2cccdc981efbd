"""Lubrication flow along a channel of slowly varying cross-sections.

A section's gap grows linearly with the pressure over the external one, s = p - pe: by
c(y) s across the width (the wall's bulge per unit pressure) and its width by 2 d s (side
walls pushed apart). The flow per unit pressure gradient is then a cubic in s,

    g(s) = 1 / (12 eta) [int (H + c s)^3 dy + 2 d H^3 s - (1 - k) W H^3],

k = 1, or the rigid duct's side-wall factor c(W/H) (Mortensen et al.): the side walls' drag
acts within about H of them, where the wall is held and the gap stays H, so it takes the rigid
duct's share off the conductance whatever the bulge. Mass conservation,
Q = -g(p) dp/dx, integrates along a segment to G(s_in) - G(s_out) = Q length (G the quartic
antiderivative of g), marched from the outlet (gauge 0) to the inlet.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fsi.reduced.roots import brent


@dataclass(frozen=True)
class Section:
    W: float  # width at rest (m)
    H: float  # height at rest (m)
    weights: np.ndarray  # quadrature weights across the width (they sum to W)
    bulge: np.ndarray  # gap change per unit pressure at the quadrature points (m/Pa)
    widening: float = 0.0  # displacement of each side wall per unit pressure (m/Pa)
    drag: float = 1.0  # the rigid duct's side-wall factor c(W/H) (1: no side-wall drag)
    peak: float | None = None  # the largest gap change per unit pressure (m/Pa), if known

    def conductance(self, eta: float) -> np.ndarray:
        """Coefficients g0..g3 of g(s) (m^4/(Pa s) per Pa^k)."""
        H, w, c = self.H, self.weights, self.bulge
        g = np.array([H**3 * (w.sum() - (1.0 - self.drag) * self.W),
                      3 * H**2 * (w * c).sum() + 2 * self.widening * H**3,
                      3 * H * (w * c**2).sum(), (w * c**3).sum()])
        return g / (12.0 * eta)

    @property
    def max_bulge(self) -> float:
        """The largest gap change per unit pressure (m/Pa) across the section (by default
        the largest at its quadrature points)."""
        if self.peak is not None:
            return self.peak
        return float(self.bulge.max()) if len(self.bulge) else 0.0


@dataclass(frozen=True)
class Segment:
    length: float
    section: Section


class Collapsed(ValueError):
    """The gap closes somewhere: beyond the model (contact)."""


def _antiderivative(g: np.ndarray, s):
    return sum(gk * np.asarray(s, dtype=float) ** (k + 1) / (k + 1) for k, gk in enumerate(g))


def _inverse(g: np.ndarray, target: float, start: float, limit: float) -> float:
    """The s > start with G(s) = target (G increases while the gap is open, up to limit)."""
    top = start + max(1.0, abs(start))
    while _antiderivative(g, min(top, limit)) < target:
        if top >= limit:
            raise Collapsed("the gap closes before the flow rate is carried")
        top = start + 2 * (top - start)
    top = min(top, limit)
    return brent(lambda s: float(_antiderivative(g, s)) - target, start, top,
                 xtol=1e-14 * max(1.0, abs(top)), rtol=1e-15, maxiter=200)


def _open_range(section: Section, pe: float) -> tuple[float, float]:
    """The range of s = p - pe where the gap stays open at every point of the section."""
    c = section.bulge
    lo = max([-section.H / ck for ck in c if ck > 0], default=-np.inf)
    hi = min([-section.H / ck for ck in c if ck < 0], default=np.inf)
    return lo, hi


@dataclass(frozen=True)
class Solution:
    pressure_drop: float  # Pa (inlet over the gauge-0 outlet)
    flow_rate: float  # m^3/s
    x: np.ndarray  # stations from the inlet (m)
    pressure: np.ndarray  # p(x) (Pa)
    bulge: np.ndarray  # the largest gap change of the section at x (m; > 0 out of the channel)


def flow_controlled(segments: list[Segment], Q: float, eta: float, pe: float,
                    stations: int = 65) -> Solution:
    """March from the outlet (p = 0) to the inlet at flow rate Q."""
    s = -pe
    xs, ps, bs = [], [], []
    end = sum(seg.length for seg in segments)
    for seg in reversed(segments):
        g = seg.section.conductance(eta)
        lo, hi = _open_range(seg.section, pe)
        if not lo < s < hi:
            raise Collapsed(f"the gap closes at p = {s + pe:.4g} Pa (external {pe:.4g} Pa)")
        G0 = float(_antiderivative(g, s))
        local = np.linspace(seg.length, 0.0, stations)  # distance from the segment's inlet
        limit = hi * (1.0 - 1e-12) if np.isfinite(hi) else np.inf
        for x_local in local:
            s_x = _inverse(g, G0 + Q * (seg.length - x_local), s, limit)
            xs.append(end - seg.length + x_local)
            ps.append(s_x + pe)
            bs.append(seg.section.max_bulge * s_x)
        end -= seg.length
        s = ps[-1] - pe
    order = np.argsort(xs, kind="stable")
    x, p, b = np.array(xs)[order], np.array(ps)[order], np.array(bs)[order]
    return Solution(float(p[0]), Q, x, p, b)


def pressure_controlled(segments: list[Segment], dp: float, eta: float, pe: float,
                        stations: int = 65) -> Solution:
    """The flow rate at which the inlet is dp over the outlet."""
    rigid = sum(seg.length / seg.section.conductance(eta)[0] for seg in segments)
    Q0 = dp / rigid  # the rigid channel's: the bulge changes it by a bounded factor

    def excess(Q):
        try:
            return flow_controlled(segments, Q, eta, pe, stations=2).pressure_drop - dp
        except Collapsed:
            return np.inf
    lo, hi = Q0 * 1e-3, Q0
    while excess(hi) < 0:
        hi *= 2
    while excess(lo) > 0 and lo > Q0 * 1e-12:
        lo /= 10
    if excess(lo) > 0:  # even a vanishing flow needs more than dp: the gap is closed
        raise Collapsed(f"the gap is closed for any flow at external {pe:.4g} Pa")
    Q = brent(excess, lo, hi, xtol=1e-15 * Q0, rtol=1e-13, maxiter=200)
    return flow_controlled(segments, Q, eta, pe, stations)
