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
# # Paper Fig. 7: pressure drop against flow rate
#
# The 2D model's pressure drop (per unit width, Q = U0 H W with W = 3 mm) beside the rigid
# rectangular channel (Mortensen et al. 2005) and its 2D limit c = 1. Generated from
# `demos/notebook_fig7.py`; `FSI_COARSE=1` for coarse meshes.

# %%
import os

from IPython.display import Image, display

from fsi.report.scripts import load_script, repository

ROOT = repository()
COARSE = os.environ.get("FSI_COARSE") == "1"
fig7 = load_script(ROOT / "demos" / "fig7_pressure_flow.py")

# %%
out = ROOT / "results" / "notebook_fig7"
kw = {"velocities": (0.0, 2.5e-2, 5e-2)} if COARSE else {}
result = fig7.main(out=str(out), coarse=COARSE, **kw)
display(Image(filename=str(out / "fig7.png")))

# %%
q, free = result["fsi"]["0"][-1]
plane = result["rigid"]["plane_poiseuille"][-1][1]
mortensen = result["rigid"]["mortensen"][-1][1]
print(f"Q = {q / fig7.ML_PER_HOUR:.0f} ml/h: 2D-FEM-FSI (pe = 0) {free:.1f} Pa, "
      f"rigid 2D {plane:.1f} Pa, Mortensen (W = 3 mm) {mortensen:.1f} Pa")
