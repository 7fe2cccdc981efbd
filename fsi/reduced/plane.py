"""The reduced model of a plane channel scene (a wall segment that bends along the flow between
rigid ducts, fsi.reduced.beam): the scene's wall and flow in, the summary's quantities out,
with the assumptions it rests on checked against the scene."""

from __future__ import annotations

import time

import numpy as np

from fsi.reduced import beam
from fsi.reduced.lubrication import Collapsed
from fsi.scene import Scene

# Where the beam-lubrication model holds (docs/reduced_2d.md measures it against the 2D
# solve): a thin wall (plane cross-sections), a gap that varies slowly (the lubrication
# approximation; von Karman's moderate rotations), no inertia.
LIMITS = {"t/L": 0.1, "slope": 0.2, "Re": 1.0}


def solve(scene: Scene, stations: int = 65) -> dict:
    """The model at the scene: the summary's quantities, the wall's tension and largest slope,
    pressure and bulge along the channel (at `stations` points over the wall, and the inlet
    and outlet), and what the scene breaks of its assumptions."""
    t0 = time.perf_counter()
    g, f, w = scene.geometry, scene.fluid, scene.wall
    used = "rigid" if w.model == "rigid" else "membrane" if w.model == "membrane" else "beam"
    channel = beam.Channel(H=g.H, Lu=g.Lu, Ld=g.Ld, eta=f.viscosity)
    pe = scene.load.external_pressure
    held = ({"inlet_pressure": f.inlet_pressure} if scene.pressure_controlled
            else {"flow_rate": f.inlet_velocity * g.H})
    if used == "rigid":
        sol = _rigid(g, channel, stations, **held)
    else:
        wall = beam.wall_of(w.youngs_modulus, w.poisson_ratio, g.t, g.L, w.model, w.tension)
        try:
            sol = beam.solve(wall, channel, pe, stations=stations, **held)
        except Collapsed as err:
            return {"status": "collapsed", "why": str(err), "wall": used, "channel": "plane"}
    d, (least, largest) = sol.deflection, sol.extremes
    x = np.concatenate([[-g.L / 2 - g.Lu], sol.x, [g.L / 2 + g.Ld]])
    return {
        "status": "ok",
        "wall": used,
        "channel": "plane",
        "pressure_drop": sol.pressure_drop,
        "flow_rate": sol.flow_rate,
        "max_outward_deflection": max(-least, 0.0),
        "max_deflection": max(largest, 0.0),
        "min_gap": g.H - max(largest, 0.0),
        "mean_tension": sol.tension,
        "max_slope": sol.max_slope,
        "outside_validity": validity(scene, sol),
        "along": {"x": x.tolist(),
                  "pressure": [sol.pressure_drop, *sol.pressure.tolist(), 0.0],
                  "bulge": [0.0, *(-d).tolist(), 0.0]},
        "time_s": time.perf_counter() - t0,
    }


def _rigid(g, channel: beam.Channel, stations: int, flow_rate=None, inlet_pressure=None):
    """Plane Poiseuille flow through the whole channel."""
    resistance = 12 * channel.eta / g.H**3  # Pa s / m^3 per metre
    q = flow_rate if flow_rate is not None else max(inlet_pressure, 0.0) / (
        resistance * (g.Lu + g.L + g.Ld))
    x = np.linspace(-g.L / 2, g.L / 2, stations)
    p = resistance * q * (g.L / 2 + g.Ld - x)
    return beam.Solution(x=x, deflection=0 * x, extremes=(0.0, 0.0), pressure=p, flow_rate=q,
                         pressure_drop=float(p[0] + resistance * q * g.Lu), tension=0.0,
                         max_slope=0.0, iterations=0)


def validity(scene: Scene, sol: beam.Solution) -> list[str]:
    """The model's assumptions this scene breaks, one line each."""
    g, f = scene.geometry, scene.fluid
    Re = f.density * sol.flow_rate / f.viscosity  # rho U H / eta with U = q / H
    why = {"t/L": "the wall is thick for a beam", "slope": "the gap varies fast for "
           "lubrication and the wall turns far for mid-plane stretching",
           "Re": "inertia is left out (lubrication flow)"}
    ratios = {"slope": sol.max_slope, "Re": Re}
    if scene.wall.model != "membrane":
        ratios["t/L"] = g.t / g.L
    return [f"{k} = {v:.3g} > {LIMITS[k]:g}: {why[k]}" for k, v in ratios.items()
            if v > LIMITS[k]]
