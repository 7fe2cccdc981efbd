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
# # Paper Fig. 9: the membrane profile against the flow rate
#
# A PDMS membrane (E = 1.95 MPa, 60 µm thick, 1 mm long) in the top wall of a 200 µm channel
# is pushed in by pe = 8 kPa while sucrose syrup (η = 0.05 Pa·s) flows below it at mean
# inlet velocities U0 = 0, 2.2, 4.4 and 6.6 mm/s. The flow's pressure under the membrane
# pushes it back: the deflection falls as U0 grows.
#
# This notebook is generated from `demos/notebook_fig9.py` (`make notebooks`). Set
# `FSI_COARSE=1` for a quick look on a coarse mesh.

# %%
import os

import matplotlib.pyplot as plt

from fsi import scene as scenes
from fsi.report.plots import profile_axes, read_profile
from fsi.run import run
from fsi.report.scripts import repository


ROOT = repository()
COARSE = os.environ.get("FSI_COARSE") == "1"
mesh = {"mesh.membrane_cells": 2, "mesh.fluid_cells": 2, "mesh.corner_factor": 2.0}

# %%
scene = scenes.load(ROOT / "demos" / "fig9_profiles.toml")
if COARSE:
    scene = scenes.apply_overrides(scene, mesh)
out = ROOT / "results" / "notebook_fig9"
summary = run(scene, out, write_fields=False)

# %%
fig, ax = plt.subplots(figsize=(7, 4))
curves = [(f"U0 = {row['value'] * 1e3:g} mm/s", *read_profile(out / f"profile_{k:03d}.csv"))
          for k, row in enumerate(summary["sweep"])]
profile_axes(ax, curves)
ax.set_title("Fig. 9: membrane profiles, pe = 8 kPa, η = 0.05 Pa·s")
plt.show()

# %%
for row in summary["sweep"]:
    print(f"U0 = {row['value'] * 1e3:4.1f} mm/s: max deflection {row['max_deflection'] * 1e6:7.2f} µm, "
          f"pressure drop {row['pressure_drop']:7.1f} Pa")
deflections = [row["max_deflection"] for row in summary["sweep"]]
assert deflections == sorted(deflections, reverse=True), "the flow should push the membrane back"
