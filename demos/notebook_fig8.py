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
# # Paper Fig. 8: flow rate and viscosity
#
# (a) With water (η = 0.001 Pa·s) the membrane hardly moves up to U0 = 5 cm/s (Q = 108 ml/h);
# (b) at U0 = 5 mm/s the deflection depends strongly on the viscosity — why the experiments
# used sucrose syrup. pe = 8 kPa, E = 1.95 MPa.
#
# Generated from `demos/notebook_fig8.py`; `FSI_COARSE=1` for a coarse mesh.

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


def sweep(name: str, **overrides):
    scene = scenes.apply_overrides(scenes.load(ROOT / "demos" / f"{name}.toml"),
                                   {**(mesh if COARSE else {}), **overrides})
    out = ROOT / "results" / f"notebook_{name}"
    summary = run(scene, out, write_fields=False)
    return [(row, *read_profile(out / f"profile_{k:03d}.csv"))
            for k, row in enumerate(summary["sweep"])]


# %%
water = sweep("fig8a_water", **({"sweep.values": [0.0, 2.5e-2, 5e-2]} if COARSE else {}))
viscous = sweep("fig8b_viscosity",
                **({"sweep.values": [0.001, 0.05, 0.1]} if COARSE else {}))

# %%
fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
profile_axes(a, [(f"U0 = {r['value'] * 1e2:g} cm/s", X, d) for r, X, d in water])
a.set_title("(a) water, varying U0")
profile_axes(b, [(f"η = {r['value']:g} Pa·s", X, d) for r, X, d in viscous])
b.set_title("(b) U0 = 5 mm/s, varying η")
plt.show()

# %%
change_a = 1 - water[-1][0]["max_deflection"] / water[0][0]["max_deflection"]
change_b = 1 - viscous[-1][0]["max_deflection"] / viscous[0][0]["max_deflection"]
print(f"(a) deflection change over the water sweep: {change_a:.1%}")
print(f"(b) deflection change over the viscosity sweep: {change_b:.1%}")
assert change_a < 0.02 < change_b
