"""Validation report: the paper's appendix cases against their references.

    scripts/fsi-env python benchmarks/validate.py [--quick] [--out results/validation]
                                                  [--docs docs/validation.md]
                                                  [--cases couette,plate,...]
    make validate

One module per case in benchmarks/validation/. Each case prints and writes a table (quantity,
reference, computed, error, tolerance, pass), figures (PNG) and its JSON; a published value
whose setting the source does not give is set beside the computed one for each candidate
setting, without pass or fail. With --docs the tables replace the generated part of
docs/validation.md. `--quick` runs coarse versions (what the tests run). Exit code 1 if a
check fails.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # benchmarks/ is not installed: its cases come from the checkout

from benchmarks.validation import (beam_fem_n_vs_c, couette, indentation,  # noqa: E402
                                   luo_pedley_1995, luo_pedley_2007, plate_3d, rigid_channel,
                                   turek_hron)
from benchmarks.validation.report import write  # noqa: E402

# --cases names to their modules (each has run(out, quick) -> CaseResult), in report order.
CASES = {"couette": couette, "plate": plate_3d, "beam": beam_fem_n_vs_c, "rigid": rigid_channel,
         "indentation": indentation, "turek": turek_hron, "lp2007": luo_pedley_2007,
         "lp1995": luo_pedley_1995}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--out", type=Path, default=ROOT / "results" / "validation")
    p.add_argument("--docs", type=Path, default=None)
    p.add_argument("--quick", action="store_true")
    p.add_argument("--cases", default=",".join(CASES),
                   help="comma-separated, of: " + ", ".join(CASES))
    args = p.parse_args(argv)
    unknown = set(args.cases.split(",")) - set(CASES)
    if unknown:
        p.error(f"unknown cases {', '.join(sorted(unknown))}; known: {', '.join(CASES)}")
    args.out.mkdir(parents=True, exist_ok=True)
    results = []
    for name in args.cases.split(","):
        t0 = time.perf_counter()
        result = CASES[name].run(args.out, args.quick)
        results.append(result)
        print(f"{result.name}: {sum(c.passed for c in result.checks)}/{len(result.checks)} "
              f"passed, {time.perf_counter() - t0:.1f} s", flush=True)
    print(write(results, args.out, args.docs, args.quick))
    return 0 if all(c.passed for r in results for c in r.checks) else 1


if __name__ == "__main__":
    sys.exit(main())
