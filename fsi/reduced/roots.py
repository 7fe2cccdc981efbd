"""A root of a function bracketed by a sign change: Brent's method (van Wijngaarden-Dekker-
Brent, in the formulation of scipy.optimize.brentq), here so that the reduced model does not
import scipy.optimize: that import alone took 0.3 s of every `fsi run` on a channel scene,
more than the paper scene's solve."""

from __future__ import annotations

import math
from typing import Callable


class NoRoot(ValueError):
    """The bracket holds no sign change, or the iterations ran out."""


def brent(f: Callable[[float], float], a: float, b: float, xtol: float = 2e-12,
          rtol: float = 4 * 2.220446049250313e-16, maxiter: int = 100) -> float:
    """x in [a, b] with f(x) = 0 to within xtol + rtol |x|, where f(a) and f(b) differ in
    sign: inverse quadratic interpolation or the secant where they shrink the bracket fast
    enough, bisection where they do not (so never slower than bisection by much)."""
    xpre, xcur = a, b
    fpre, fcur = float(f(xpre)), float(f(xcur))
    if fpre == 0.0:
        return xpre
    if fcur == 0.0:
        return xcur
    if math.copysign(1.0, fpre) == math.copysign(1.0, fcur):
        raise NoRoot(f"f({a:g}) = {fpre:g} and f({b:g}) = {fcur:g} have the same sign")
    xblk = fblk = spre = scur = 0.0
    for _ in range(maxiter):
        if fpre != 0.0 and fcur != 0.0 and \
                math.copysign(1.0, fpre) != math.copysign(1.0, fcur):
            xblk, fblk = xpre, fpre  # the bracket's other end
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):  # keep the better end as the current point
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2
        sbis = (xblk - xcur) / 2
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            try:
                if xpre == xblk:  # secant
                    stry = -fcur * (xcur - xpre) / (fcur - fpre)
                else:  # inverse quadratic interpolation
                    dpre = (fpre - fcur) / (xpre - xcur)
                    dblk = (fblk - fcur) / (xblk - xcur)
                    stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            except ZeroDivisionError:  # a flat stretch of f: no step to interpolate, bisect
                stry = math.inf
            if 2 * abs(stry) < min(abs(spre), 3 * abs(sbis) - delta):
                spre, scur = scur, stry
            else:
                spre = scur = sbis
        else:
            spre = scur = sbis
        xpre, fpre = xcur, fcur
        xcur += scur if abs(scur) > delta else math.copysign(delta, sbis)
        fcur = float(f(xcur))
    raise NoRoot(f"no root to {xtol:g} in {maxiter} iterations (last {xcur:g})")
