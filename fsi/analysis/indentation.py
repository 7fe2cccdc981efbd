"""Young's modulus from a nanoindentation load-displacement curve (Oliver & Pharr 1992), as in
the paper's Appendix B.

The upper part of the unloading curve is fitted by P = alpha (h - h_f)^m; its slope at the
maximum load is the contact stiffness S. Then h_c = h_max - eps P_max / S (eps = 0.75),
A = 24.5 h_c^2 (Berkovich), E_r = sqrt(pi) S / (2 beta sqrt(A)) (beta = 1.034) and
1/E_r = (1 - nu^2)/E + (1 - nu_i^2)/E_i for a diamond indenter. SI units inside.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

BETA_BERKOVICH = 1.034
AREA_BERKOVICH = 24.5  # A = 24.5 h_c^2
EPSILON = 0.75
DIAMOND_E = 1140e9
DIAMOND_NU = 0.07

LENGTH_UNITS = {"m": 1.0, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "μm": 1e-6, "nm": 1e-9}
FORCE_UNITS = {"N": 1.0, "mN": 1e-3, "uN": 1e-6, "µN": 1e-6, "μN": 1e-6, "nN": 1e-9}


class CurveError(ValueError):
    """The curve file cannot be read or analysed; the message says what is wrong."""


@dataclass(frozen=True)
class Indentation:
    youngs_modulus_Pa: float
    reduced_modulus_Pa: float
    stiffness_N_per_m: float
    contact_depth_m: float
    contact_area_m2: float
    max_load_N: float
    max_depth_m: float
    fit_alpha: float  # P = alpha (h - h_f)^m, SI units
    fit_exponent: float
    fit_final_depth_m: float
    fit_points: int
    fit_fraction: float  # unloading points with P >= fit_fraction * P_max were fitted
    poisson_ratio: float
    indenter_modulus_Pa: float
    indenter_poisson_ratio: float

    def to_dict(self) -> dict:
        return asdict(self)


def read_curve(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(depth m, load N) from a CSV whose first row names the columns with units.

    The depth column is the one whose unit is a length, the load column the one whose unit is
    a force; other columns are ignored.
    """
    path = Path(path)
    try:
        rows = list(csv.reader(path.read_text().splitlines()))
    except FileNotFoundError:
        raise CurveError(f"curve file '{path}' does not exist") from None
    rows = [r for r in rows if r and not r[0].lstrip().startswith("#")]
    if len(rows) < 2:
        raise CurveError(f"{path}: needs a header row and data rows")
    header = [h.strip() for h in rows[0]]
    depth_col = load_col = None
    for i, h in enumerate(header):
        unit = _unit_or_none(h)
        if unit in LENGTH_UNITS and depth_col is None:
            depth_col, scale_h = i, LENGTH_UNITS[unit]
        elif unit in FORCE_UNITS and load_col is None:
            load_col, scale_p = i, FORCE_UNITS[unit]
    if depth_col is None or load_col is None:
        raise CurveError(f"{path}: header {header} needs a depth column with a length unit "
                         f"({', '.join(LENGTH_UNITS)}) and a load column with a force unit "
                         f"({', '.join(FORCE_UNITS)}), e.g. 'depth (nm),load (uN)'")
    try:
        data = np.array([[float(r[depth_col]), float(r[load_col])] for r in rows[1:]])
    except (ValueError, IndexError) as err:
        raise CurveError(f"{path}: a data row is not two numbers in the named columns ({err})")
    if not np.all(np.isfinite(data)):
        raise CurveError(f"{path}: the data contain NaN or infinite values")
    return data[:, 0] * scale_h, data[:, 1] * scale_p


def _unit_or_none(header: str):
    """The unit written in a column header, or None."""
    match = re.search(r"[\[(]\s*([^\])]+?)\s*[\])]\s*$", header) or \
        re.search(r"[_ ]([A-Za-zµμ]+)\s*$", header)
    return match.group(1) if match else None


def fit_unloading(h: np.ndarray, P: np.ndarray) -> tuple[float, float, float]:
    """Least-squares fit of P = alpha (h - h_f)^m: for a trial h_f the fit is linear in log
    space; h_f is then chosen to minimise the misfit of P itself (bounded scalar search)."""
    from scipy.optimize import minimize_scalar

    h_low = h.min()
    span = h.max() - h_low

    def linear_fit(h_f):
        x, y = np.log(h - h_f), np.log(P)
        m, log_alpha = np.polyfit(x, y, 1)
        return math.exp(log_alpha), m

    def misfit(h_f):
        alpha, m = linear_fit(h_f)
        return float(np.sum((alpha * (h - h_f) ** m - P) ** 2))

    lower = h_low - 20 * span  # the final depth lies below every fitted point
    result = minimize_scalar(misfit, bounds=(lower, h_low - 1e-9 * span), method="bounded",
                             options={"xatol": 1e-12 * span})
    h_f = float(result.x)
    alpha, m = linear_fit(h_f)
    return alpha, m, h_f


def oliver_pharr(h: np.ndarray, P: np.ndarray, poisson_ratio: float = 0.5,
                 fit_fraction: float = 0.5, indenter_modulus: float = DIAMOND_E,
                 indenter_poisson_ratio: float = DIAMOND_NU) -> Indentation:
    """E of the sample from a loading-unloading curve (depth m, load N)."""
    if len(h) < 4:
        raise CurveError("the curve has fewer than 4 points")
    if not 0 < fit_fraction < 1:
        raise CurveError(f"fit fraction {fit_fraction} must be in (0, 1)")
    k_max = int(np.argmax(P))
    P_max, h_max = float(P[k_max]), float(h[k_max])
    if P_max <= 0:
        raise CurveError("the load never rises above zero")
    unload_h, unload_P = h[k_max:], P[k_max:]
    upper = unload_P >= fit_fraction * P_max
    if upper.sum() < 4:
        raise CurveError(f"only {int(upper.sum())} unloading points above {fit_fraction} P_max: "
                         "the curve needs an unloading part after its maximum load")
    alpha, m, h_f = fit_unloading(unload_h[upper], unload_P[upper])
    S = alpha * m * (h_max - h_f) ** (m - 1)
    h_c = h_max - EPSILON * P_max / S
    if h_c <= 0:
        raise CurveError(f"contact depth h_c = {h_c:.3g} m is not positive: the unloading "
                         "slope is too small for the Oliver-Pharr analysis")
    A = AREA_BERKOVICH * h_c**2
    E_r = math.sqrt(math.pi) * S / (2 * BETA_BERKOVICH * math.sqrt(A))
    compliance = 1 / E_r - (1 - indenter_poisson_ratio**2) / indenter_modulus
    if compliance <= 0:
        raise CurveError(f"reduced modulus {E_r:.3g} Pa is not below the indenter's")
    E = (1 - poisson_ratio**2) / compliance
    return Indentation(E, E_r, S, h_c, A, P_max, h_max, alpha, m, h_f, int(upper.sum()),
                       fit_fraction, poisson_ratio, indenter_modulus, indenter_poisson_ratio)


def synthetic_curve(E: float, poisson_ratio: float = 0.5, h_max: float = 2e-6,
                    exponent: float = 1.5, load_fraction: float = 0.5, points: int = 200,
                    noise: float = 0.0, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """A loading (Kick's law P ~ h^2) and power-law unloading curve consistent with
    Oliver-Pharr for modulus E: the forward model the analysis inverts (for tests, demos).

    load_fraction in (0, 1] places P_max between 0 and the largest load the relations allow
    at this depth; noise is Gaussian, relative to P_max.
    """
    E_r = 1 / ((1 - poisson_ratio**2) / E + (1 - DIAMOND_NU**2) / DIAMOND_E)
    k = 2 * BETA_BERKOVICH * E_r * math.sqrt(AREA_BERKOVICH) / math.sqrt(math.pi)  # S = k h_c
    P_max = load_fraction * k * h_max**2 / (4 * EPSILON)
    S = (k * h_max + math.sqrt((k * h_max) ** 2 - 4 * EPSILON * k * P_max)) / 2
    h_f = h_max - exponent * P_max / S
    h_load = np.linspace(0, h_max, points)
    h_unload = np.linspace(h_max, h_f, points)[1:]
    P = np.concatenate([P_max * (h_load / h_max) ** 2,
                        P_max * ((h_unload - h_f) / (h_max - h_f)) ** exponent])
    if noise:
        P = P + np.random.default_rng(seed).normal(0, noise * P_max, P.shape)
    return np.concatenate([h_load, h_unload]), P


def write_curve(path: str | Path, h: np.ndarray, P: np.ndarray) -> None:
    """CSV in nm and uN, the usual instrument units."""
    lines = ["depth (nm),load (uN)"] + [f"{a * 1e9:.6f},{b * 1e6:.8f}" for a, b in zip(h, P)]
    Path(path).write_text("\n".join(lines) + "\n")
