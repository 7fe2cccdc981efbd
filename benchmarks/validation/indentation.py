"""Nanoindentation (Appendix B): Young's modulus recovered by the Oliver–Pharr analysis from
synthetic load-depth curves and from the demo's curve."""

from __future__ import annotations

from pathlib import Path

from .report import CaseResult, Check
from .scenes import ROOT


def run(out: Path, quick: bool) -> CaseResult:
    from fsi.analysis.indentation import oliver_pharr, read_curve, synthetic_curve, write_curve

    checks = []
    for E, nu, noise in [(1.95e6, 0.5, 0.0), (1.95e6, 0.5, 2e-3), (0.8e6, 0.5, 2e-3),
                         (70e9, 0.17, 2e-3)]:
        h_max = 2e-6 if E < 1e9 else 200e-9
        h, P = synthetic_curve(E, nu, h_max=h_max, noise=noise, seed=3)
        write_curve(out / "curve.csv", h, P)  # through the file, as a measured curve comes
        result = oliver_pharr(*read_curve(out / "curve.csv"), poisson_ratio=nu)
        checks.append(Check(f"E from a synthetic curve, E = {E:g} Pa, noise {noise:g}", E,
                            result.youngs_modulus_Pa, 0.01 if noise else 1e-6))
    h, P = read_curve(ROOT / "demos" / "indentation_pdms.csv")
    demo = oliver_pharr(h, P)
    checks.append(Check("E of demos/indentation_pdms.csv (made with E = 1.95 MPa)", 1.95e6,
                        demo.youngs_modulus_Pa, 0.01))
    return CaseResult("Nanoindentation, Oliver–Pharr (Appendix B)", checks)
