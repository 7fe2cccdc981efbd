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
# # Paper Fig. 5(a): the 3D membrane against the 2D model
#
# Maximum deflection of a 1 mm × W × 60 µm PDMS plate clamped on its four sides, against its
# width W, at three external pressures, beside the 2D plane-strain (infinitely wide) model;
# and the width from which the two agree within 5 % (the paper: about 2L). Generated from
# `demos/notebook_fig5a.py`; `FSI_COARSE=1` for coarse meshes and two widths.

# %%
import os

from IPython.display import Image, display

from fsi.report.scripts import load_script, repository

ROOT = repository()
COARSE = os.environ.get("FSI_COARSE") == "1"
fig5a = load_script(ROOT / "demos" / "fig5a_width.py")

# %%
out = ROOT / "results" / "notebook_fig5a"
kw = {"plane_cells": 3, "widths": (0.5e-3, 3e-3)} if COARSE else {}
result = fig5a.main(out=str(out), **kw)
display(Image(filename=str(out / "fig5a.png")))

# %%
for pe, width in result["threshold_width_m"].items():
    print(f"pe = {float(pe) / 1e3:g} kPa: 3D within 5 % of 2D from W = "
          f"{'-' if width is None else f'{width * 1e3:g} mm'}")
