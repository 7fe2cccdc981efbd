"""The reduced model of a plane channel whose wall segment bends along the flow (the paper's 2D
device): lubrication flow under a clamped Timoshenko beam that stretches as it bends.

Along x in [-L/2, L/2], w the wall's deflection into the channel, theta its cross-sections'
rotation, f = pe - p the load on it (external pressure less the fluid's):

    beam (plane strain): D theta'' + S (w' - theta) = 0,  [S (w' - theta) + N w']' = -f,
        D = E' t^3 / 12, S = 5/6 G t, E' = E / (1 - nu^2), w = theta = 0 at both ends;
        N = N0 + E' t / (2 L) int w'^2 dx: the ends are held, so bending stretches the
        mid-plane (von Karman), N0 the wall's own tension (wall.tension);
    flow (per unit depth): q = -h^3 / (12 eta) dp/dx, h = H - w; rigid ducts Lu upstream and
        Ld downstream (h = H), the outlet at gauge 0.

A tension membrane (wall.model = 'membrane') has D = S = 0 and N = N0 (w = 0 at its ends only).
Discretised with P2 elements for w and theta (the shear term on two Gauss points an element,
which keeps a thin beam from locking) and solved by Newton with its exact Jacobian; q is an
unknown beside them when the inlet pressure is held. Its limits: the beam's cross-sections
stay plane (t / L small), the gap varies slowly (the wall's slope small), inertia is left out
(Re small); docs/reduced_2d.md measures it against the 2D solve.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fsi.reduced.lubrication import Collapsed

ELEMENTS = 24
SHEAR_FACTOR = 5.0 / 6.0
NEWTON_TOLERANCE = 1e-11  # on the scaled update (deflection / H, rotation, flow / q_ref)
MAX_ITERATIONS = 40


@dataclass(frozen=True)
class Wall:
    L: float  # length (m)
    D: float  # bending stiffness E' t^3 / 12 (N m), 0: a membrane
    S: float  # shear stiffness 5/6 G t (N/m)
    EA: float  # stretching stiffness E' t (N/m); 0: no stretching
    tension: float = 0.0  # N0 (N/m)


@dataclass(frozen=True)
class Channel:
    H: float  # height (m)
    Lu: float  # rigid duct upstream (m)
    Ld: float  # rigid duct downstream (m)
    eta: float  # viscosity (Pa s)


@dataclass(frozen=True)
class Solution:
    x: np.ndarray  # stations along the wall (m, 0 at its centre)
    deflection: np.ndarray  # w at x (m, into the channel)
    extremes: tuple[float, float]  # the least and the largest w over the wall (m)
    pressure: np.ndarray  # p at x (Pa)
    flow_rate: float  # q (m^2/s)
    pressure_drop: float  # inlet pressure (Pa)
    tension: float  # N (N/m)
    max_slope: float  # max |w'|
    iterations: int


def wall_of(E: float, nu: float, t: float, L: float, model: str, tension: float) -> Wall:
    """The beam (any meshed or beam wall model) or membrane of a scene's wall."""
    if model == "membrane":
        return Wall(L, 0.0, 0.0, 0.0, tension)
    E_plane = E / (1 - nu * nu)
    G = E / (2 * (1 + nu))
    return Wall(L, E_plane * t**3 / 12, SHEAR_FACTOR * G * t, E_plane * t, tension)


class _Basis:
    """P2 Lagrange on n equal elements of [-L/2, L/2]: the value and x-derivative matrices at
    sets of points, and the quadratures the residual uses."""

    def __init__(self, L: float, n: int):
        self.L, self.n, self.h = L, n, L / n
        self.nodes = -L / 2 + np.arange(2 * n + 1) * self.h / 2
        g4, w4 = np.polynomial.legendre.leggauss(4)
        g2, w2 = np.polynomial.legendre.leggauss(2)
        self.full = self._points((g4 + 1) / 2, w4 / 2)  # (element, xi, weight) arrays
        self.reduced = self._points((g2 + 1) / 2, w2 / 2)
        self.V4, self.D4, self.W4 = self._matrices(*self.full)
        self.V2, self.D2, self.W2 = self._matrices(*self.reduced)
        e4, xi4, _ = self.full
        self.A, self.VY = self.to_end(-L / 2 + (e4 + xi4) * self.h)

    def _points(self, xi, w):
        e = np.repeat(np.arange(self.n), len(xi))
        return e, np.tile(xi, self.n), np.tile(w, self.n) * self.h

    def _locate(self, x):
        """(element, xi) of points x in [-L/2, L/2]."""
        s = np.clip((np.asarray(x, dtype=float) + self.L / 2) / self.h, 0.0, self.n)
        e = np.minimum(s.astype(int), self.n - 1)
        return e, s - e

    def _matrices(self, e, xi, w=None):
        """Values and x-derivatives of the 2n+1 basis functions at the points (e, xi)."""
        phi = np.stack([(1 - xi) * (1 - 2 * xi), 4 * xi * (1 - xi), xi * (2 * xi - 1)], 1)
        dphi = np.stack([4 * xi - 3, 4 - 8 * xi, 4 * xi - 1], 1) / self.h
        V = np.zeros((len(e), 2 * self.n + 1))
        Dx = np.zeros_like(V)
        rows = np.arange(len(e))
        for k in range(3):
            V[rows, 2 * e + k] = phi[:, k]
            Dx[rows, 2 * e + k] = dphi[:, k]
        return V, Dx, w

    def to_end(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(A, VY): the integral of a function from each of the points x to L/2 as weights A
        on its values at points Y (the full quadrature's, then four for each x on the rest
        of x's own element), and the basis at Y; exact for polynomials of degree 7."""
        g, w = np.polynomial.legendre.leggauss(4)
        e4, xi4, w4 = self.full
        m = len(e4)
        e, xi = self._locate(x)
        sub_xi = xi[:, None] + (1 - xi[:, None]) * (g[None, :] + 1) / 2
        sub_w = (1 - xi[:, None]) * w[None, :] / 2 * self.h
        A = np.zeros((len(e), m + len(e) * len(g)))
        A[:, :m] = np.where(e4[None, :] > e[:, None], w4[None, :], 0.0)
        for i in range(len(e)):
            A[i, m + i * len(g): m + (i + 1) * len(g)] = sub_w[i]
        eY = np.concatenate([e4, np.repeat(e, len(g))])
        return A, self._matrices(eY, np.concatenate([xi4, sub_xi.ravel()]))[0]

    def at(self, x: np.ndarray) -> np.ndarray:
        """The value matrix at points x in [-L/2, L/2]."""
        return self._matrices(*self._locate(x))[0]


def solve(wall: Wall, channel: Channel, pe: float, flow_rate: float | None = None,
          inlet_pressure: float | None = None, stations: int = 65,
          elements: int = ELEMENTS) -> Solution:
    """The wall and the flow at external pressure pe and either the flow rate q (m^2/s) or the
    inlet pressure (Pa). Newton from the flat wall; when it cannot finish, the external
    pressure is brought on in steps. Raises Collapsed when no state is found (the gap
    closes)."""
    if flow_rate is None and inlet_pressure <= 0.0:
        flow_rate = 0.0  # nothing drives a flow
    b = _Basis(wall.L, elements)
    problem = _Problem(b, wall, channel, flow_rate, inlet_pressure)
    for parts in (1, 4, 16):
        try:
            state = None
            for k in range(1, parts + 1):
                state = problem.newton(pe * k / parts, state)
            break
        except _NotConverged:
            continue
    else:
        raise Collapsed(f"the reduced model found no state at external pressure {pe:g} Pa "
                        "(the wall is pressed to the floor, or buckles)")
    a, q, its = state
    w = a[: b.nodes.size]
    x = np.linspace(-wall.L / 2, wall.L / 2, stations)
    A, VY = b.to_end(x)
    p_x = 12 * channel.eta * q * (channel.Ld / channel.H**3
                                  + A @ (channel.H - VY @ w) ** -3.0)
    return Solution(
        x=x, deflection=b.at(x) @ w, extremes=_extremes(w), pressure=p_x, flow_rate=float(q),
        pressure_drop=float(p_x[0] + 12 * channel.eta * q * channel.Lu / channel.H**3),
        tension=problem.tension(w), max_slope=float(np.abs(b.D4 @ w).max()), iterations=its,
    )


def _extremes(w: np.ndarray) -> tuple[float, float]:
    """The least and the largest value of the P2 field with nodal values w: on each element
    the quadratic through its three nodes, at its ends or at its vertex inside."""
    a, m, c = w[:-1:2], w[1::2], w[2::2]  # xi = 0, 1/2, 1
    k = 2 * (a - 2 * m + c)  # w(xi) = a + s xi + k xi^2
    s = 4 * m - 3 * a - c
    with np.errstate(divide="ignore", invalid="ignore"):
        xi = np.where(k != 0.0, -s / (2 * k), -1.0)
    inside = (xi > 0.0) & (xi < 1.0)
    vertex = a[inside] + s[inside] * xi[inside] + k[inside] * xi[inside] ** 2
    values = np.concatenate([w, vertex])
    return float(values.min()), float(values.max())


class _NotConverged(RuntimeError):
    pass


class _Problem:
    """The discrete equations: R(a, q) = 0 for the nodal w and theta (and q when the inlet
    pressure is held), with their Jacobian."""

    def __init__(self, b: _Basis, wall: Wall, ch: Channel, q_held, p_held):
        self.b, self.wall, self.ch = b, wall, ch
        self.q_held, self.p_held = q_held, p_held
        nn = self.nn = b.nodes.size
        inner = np.arange(1, nn - 1)  # w (and theta) held at both ends
        self.free_w = inner
        self.free = np.concatenate([inner, nn + inner]) if wall.D > 0.0 else inner
        self.K = b.D4.T @ (b.W4[:, None] * b.D4)  # int w' v'
        self.Ks = b.D2.T @ (b.W2[:, None] * b.D2)
        self.Cs = b.D2.T @ (b.W2[:, None] * b.V2)
        self.Ms = b.V2.T @ (b.W2[:, None] * b.V2)
        self.load = b.V4.T * b.W4[None, :]  # int f v from f at the full quadrature
        self.m = len(b.W4)
        length = ch.Lu + b.L + ch.Ld
        self.q_ref = (q_held if q_held is not None else
                      p_held * ch.H**3 / (12 * ch.eta * length)) or 1.0
        # Scales: the rows by the load a flat wall carries (pe or the rigid channel's
        # pressure) times L (w-rows) or L^2 (theta-rows); the unknowns by H, H / L, q_ref.
        self.p_flow = 12 * ch.eta * self.q_ref * length / ch.H**3

    def tension(self, w) -> float:
        return self.wall.tension + self.wall.EA / (2 * self.b.L) * float(w @ self.K @ w)

    def newton(self, pe: float, start):
        b, ch, wall, nn, free = self.b, self.ch, self.wall, self.nn, self.free
        unknown_q = self.q_held is None
        a, q = (np.zeros(2 * nn), self.q_ref if unknown_q else self.q_held) \
            if start is None else (start[0].copy(), start[1])
        p_scale = max(abs(pe), self.p_flow)
        rows = np.concatenate([np.full(nn, 1 / (p_scale * b.L)),
                               np.full(nn, 1 / (p_scale * b.L**2))])[free]
        cols = np.concatenate([np.full(nn, ch.H), np.full(nn, ch.H / b.L)])[free]
        for its in range(1, MAX_ITERATIONS + 1):
            w, th = a[:nn], a[nn:]
            h = ch.H - b.VY @ w
            inv3 = h**-3.0
            c = 12 * ch.eta
            p4 = c * q * (ch.Ld / ch.H**3 + b.A @ inv3)
            N = self.tension(w)
            gamma = b.D2 @ w - b.V2 @ th
            Rw = wall.S * (b.D2.T @ (b.W2 * gamma)) + N * (self.K @ w) - self.load @ (pe - p4)
            Rt = wall.D * (self.K @ th) - wall.S * (b.V2.T @ (b.W2 * gamma))
            Kw = self.K @ w
            dp_dw = c * q * (b.A * (3 * h**-4.0)[None, :]) @ b.VY
            J = np.zeros((2 * nn, 2 * nn))
            J[:nn, :nn] = (wall.S * self.Ks + N * self.K + wall.EA / b.L * np.outer(Kw, Kw)
                           + self.load @ dp_dw)
            J[:nn, nn:] = -wall.S * self.Cs
            J[nn:, :nn] = -wall.S * self.Cs.T
            J[nn:, nn:] = wall.D * self.K + wall.S * self.Ms
            R = np.concatenate([Rw, Rt])[free] * rows
            J = J[np.ix_(free, free)] * rows[:, None] * cols[None, :]
            if unknown_q:  # the inlet pressure's row and q's column
                total = (ch.Lu + ch.Ld) / ch.H**3 + b.W4 @ inv3[: self.m]
                dpin_dw = np.zeros(2 * nn)
                dpin_dw[:nn] = c * q * (b.W4 * 3 * h[: self.m] ** -4.0) @ b.VY[: self.m]
                dR_dq = self.load @ (c * (ch.Ld / ch.H**3 + b.A @ inv3))
                dR_dq = np.concatenate([dR_dq, np.zeros(nn)])[free] * rows * self.q_ref
                J = np.block([[J, dR_dq[:, None]],
                              [(dpin_dw[free] * cols / p_scale)[None, :],
                               np.array([[c * total * self.q_ref / p_scale]])]])
                R = np.concatenate([R, [(c * q * total - self.p_held) / p_scale]])
            try:
                step = -np.linalg.solve(J, R)
            except np.linalg.LinAlgError:
                raise _NotConverged from None
            if not np.all(np.isfinite(step)):
                raise _NotConverged
            # Back off a step that would close the gap (the flow's pressure is singular there)
            # or reverse the flow.
            for _ in range(30):
                trial = a.copy()
                trial[free] += step[: len(free)] * cols
                q_trial = q + step[-1] * self.q_ref if unknown_q else q
                if (ch.H - b.VY @ trial[:nn]).min() > 0.0 and q_trial >= 0.0:
                    break
                step = step / 2
            else:
                raise _NotConverged
            a, q = trial, q_trial
            if np.abs(step).max() < NEWTON_TOLERANCE:
                return a, q, its
        raise _NotConverged
