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
# # Fitting Young's modulus to a profile, and what the 2D model's assumption costs
#
# "Measured" profiles made by the 3D model (a 1 mm × W × 60 µm PDMS plate clamped on its four
# sides, E = 2 MPa, ν = 0.495, pe = 10 kPa, 10 points of the centreline with 1 % noise) fitted
# with the 2D plane-strain model by `fsi fit`'s machinery: the fitted E with its 95 % interval
# and the share of the mesh. A narrow plate is stiffer than the 2D strip, so the 2D fit
# overestimates E. Generated from `demos/notebook_fit.py`; `FSI_COARSE=1` for coarse meshes.

# %%
import os

from fsi.report.scripts import load_script, repository

ROOT = repository()
COARSE = os.environ.get("FSI_COARSE") == "1"
demo = load_script(ROOT / "demos" / "fit_3d_profile.py")

# %%
out = ROOT / "results" / "notebook_fit"
kw = {"plane_cells": 4, "widths": (1e-3, 3e-3)} if COARSE else {}
result = demo.main(out=str(out), **kw)

# %%
import matplotlib.pyplot as plt

W = [r["W_m"] * 1e3 for r in result["rows"]]
E = [r["E_fitted_Pa"] / 1e6 for r in result["rows"]]
err = [[(r["E_fitted_Pa"] - r["interval95_Pa"][0]) / 1e6 for r in result["rows"]],
       [(r["interval95_Pa"][1] - r["E_fitted_Pa"]) / 1e6 for r in result["rows"]]]
fig, ax = plt.subplots(figsize=(6, 3.5))
ax.errorbar(W, E, yerr=err, fmt="o", capsize=4, label="fitted with the 2D model (95 %)")
ax.axhline(result["E_true_Pa"] / 1e6, color="k", ls="--", label="true E (3D data)")
ax.set_xlabel("membrane width W [mm]")
ax.set_ylabel("E [MPa]")
ax.legend()
ax.grid(alpha=0.3)
plt.show()
for r in result["rows"]:
    print(f"W = {r['W_m'] * 1e3:g} mm: 2D fit E = {r['E_fitted_Pa'] / 1e6:.3f} MPa "
          f"({r['bias']:+.1%}); the mesh shifts it by {r['mesh_shift']:+.1e}")
