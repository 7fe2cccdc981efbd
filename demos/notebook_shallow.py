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
# # A shallow PDMS channel bulged by its own flow
#
# `demos/shallow_channel_3d.toml`: a 20 µm × 1 mm × 20 mm channel under a 25 µm PDMS roof.
# The reduced model (`fsi estimate`: lubrication flow in each cross-section, the roof a
# clamped plate) answers in milliseconds; the full 3D FSI sweep beside it, flow- and
# pressure-controlled, and the closed form of Christov et al. (2018). The full comparison,
# with mesh convergence and geometry variations, is `make shallow` (docs/shallow_channel.md).
# Generated from `demos/notebook_shallow.py`; `FSI_COARSE=1` for a coarse mesh and two flow
# rates.

# %%
import os

from IPython.display import Image, display

from fsi import scene as scenes
from fsi.reduced import model
from fsi.report.scripts import load_script, repository

ROOT = repository()
COARSE = os.environ.get("FSI_COARSE") == "1"
bench = load_script(ROOT / "benchmarks" / "shallow_channel.py")
demo = scenes.load(ROOT / "demos" / "shallow_channel_3d.toml")

# %% [markdown]
# The reduced model's sweep, with the closed form beside it (what `fsi estimate` prints):

# %%
print(model.table(model.estimate(demo)))

# %% [markdown]
# The 3D solve of the same sweep (about 1.5 minutes on one core; coarse: seconds), and the
# pressure-controlled runs at the pressure drops it found:

# %%
out = ROOT / "results" / "notebook_shallow"
result = {"sweeps": bench.sweeps(out, COARSE)}
mesh = {"mesh.plane_cells": 8, "mesh.length_cells": 4} if COARSE else {}
result["local"] = bench.local_check(out / "sweep_flow", bench.scene(**mesh))
for r in result["sweeps"]["flow"]:
    print(f"Q = {r['Q'] * 1e12:.3f} nl/s: dp 3D {r['dp_3d']:.4f} Pa, reduced "
          f"{r['dp_reduced']:.4f}, theory {r['dp_theory']:.4f}, rigid {r['dp_rigid']:.4f}")

# %%
bench.plot(result, out / "shallow.png")
display(Image(filename=str(out / "shallow.png")))
display(Image(filename=str(out / "sweep_flow" / "pressure_along.png")))
