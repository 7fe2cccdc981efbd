# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Validation: the paper's appendix cases
#
# Couette flow over a neo-Hookean layer, the clamped 3D plate, FEM-N against FEM-C on the
# clamped beam, the rigid rectangular channel and the Oliver–Pharr nanoindentation analysis,
# each against its reference (the same cases as `make validate` and docs/validation.md).
# Generated from `demos/notebook_validation.py`; `FSI_COARSE=1` for the coarse versions.

# %%
import os

from IPython.display import Image, Markdown, display

from fsi.report.scripts import load_script, repository

ROOT = repository()
COARSE = os.environ.get("FSI_COARSE") == "1"
validate = load_script(ROOT / "benchmarks" / "validate.py")  # its CASES, in report order
from benchmarks.validation.report import markdown  # noqa: E402 (validate.py put it on the path)

# %%
out = ROOT / "results" / "notebook_validation"
out.mkdir(parents=True, exist_ok=True)
results = [case.run(out, COARSE) for case in validate.CASES.values()]
display(Markdown(markdown(results).replace("](validation/", f"]({out}/")))

# %%
display(Image(filename=str(out / "beam.png")))
failed = [c.quantity for r in results for c in r.checks if not c.passed]
print("all checks pass" if not failed else f"failed: {failed}")
