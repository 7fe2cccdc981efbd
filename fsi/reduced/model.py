"""The reduced model of a scene: its channel as segments of cross-sections (rigid ducts, a
compliant roof), solved at the scene's flow rate or inlet pressure, with the assumptions it
rests on checked against the scene."""

from __future__ import annotations

import time

import numpy as np

from fsi.reduced.lubrication import (
    Collapsed,
    Section,
    Segment,
    flow_controlled,
    pressure_controlled,
)
from fsi.reduced import plane
from fsi.reduced.walls import plate_section, strip_section
from fsi.scene import Scene, SceneError
from fsi.theory import shallow_channel as theory
from fsi.theory.rigid_channel import mortensen_factor

# The plate-lubrication theory's regime (Christov et al. 2018); outside it the model is said
# to be rough, never silently used.
LIMITS = {"H/W": 0.02, "t/W": 0.025, "W/L": 0.05, "bulge/H": 0.3}


def devices() -> list[str]:
    """The devices the model describes."""
    from fsi.devices import DEVICES

    return [name for name, d in DEVICES.items() if d.sections is not None]


def _device(scene: Scene):
    from fsi.devices import DEVICES

    return DEVICES.get(scene.geometry.device)


def applies(scene: Scene) -> bool:
    device = _device(scene)
    # Its ducts are rectangular.
    return (device is not None and device.sections is not None and scene.has_flow
            and scene.geometry.cross_section == "rectangular")


def segments(scene: Scene, wall: str = "auto", side_walls: bool = True) -> tuple[list, str]:
    """(segments from the inlet, the wall model used): 'plate' (Kirchhoff, closed form) or
    'strip' (the cross-section solved in 2D); auto: the plate for a roof alone, the strip
    for a block (geometry.walls). side_walls: the rigid duct's side-wall drag on every
    section's conductance."""
    g, w = scene.geometry, scene.wall
    E, nu = w.youngs_modulus, w.poisson_ratio
    block = g.walls == "block"
    if wall == "auto":
        wall = "strip" if block else "plate"
    drag = mortensen_factor(g.W / g.H) if side_walls else 1.0
    rigid = Section(g.W, g.H, np.array([g.W]), np.array([0.0]), drag=drag)
    if w.model == "rigid":
        roof, wall = rigid, "rigid"
    elif wall == "plate":
        roof = plate_section(E, nu, g.t, g.W, g.H, drag=side_walls)
    else:
        roof = strip_section(E, nu, g.t, g.W, g.H, g.side, block, drag=side_walls)
    parts = {"rigid": rigid, "roof": roof}
    return [Segment(length, parts[kind]) for length, kind in _device(scene).sections(scene)
            if length > 0.0], wall


def validity(scene: Scene, bulge: float, flow: float) -> list[str]:
    """The model's assumptions this scene breaks, one line each."""
    g = scene.geometry
    ratios = {"H/W": g.H / g.W, "t/W": g.t / g.W, "W/L": g.W / g.L,
              "bulge/H": abs(bulge) / g.H}
    out = [f"{k} = {v:.3g} > {LIMITS[k]:g}" for k, v in ratios.items() if v > LIMITS[k]]
    caveat = _device(scene).reduced_caveat
    if caveat:
        out.append(caveat)
    f = scene.fluid
    Re = f.density * flow / (g.W * f.viscosity)  # rho U H / eta with U = Q / (W H)
    if Re > 1.0:
        out.append(f"Re = {Re:.3g} > 1: inertia is left out (lubrication flow)")
    return out


def solve(scene: Scene, wall: str = "auto", stations: int = 65) -> dict:
    """The reduced model's answer: pressure drop, flow rate, the roof's bulge, the pressure
    and bulge along the channel, and what the model assumes that the scene breaks."""
    if _device(scene).roof_bends == "along":
        if wall != "auto":
            raise SceneError(f"--wall {wall}: a plane channel's wall is a beam along the "
                             "flow; only 'auto' applies")
        return plane.solve(scene, stations)
    t0 = time.perf_counter()
    g, f = scene.geometry, scene.fluid
    segs, used = segments(scene, wall)
    pe = scene.load.external_pressure
    try:
        if scene.pressure_controlled and f.inlet_pressure <= 0.0:
            sol = flow_controlled(segs, 0.0, f.viscosity, pe, stations)
        elif scene.pressure_controlled:
            sol = pressure_controlled(segs, f.inlet_pressure, f.viscosity, pe, stations)
        else:
            sol = flow_controlled(segs, f.inlet_velocity * g.W * g.H, f.viscosity, pe, stations)
    except Collapsed as err:
        return {"status": "collapsed", "why": str(err), "wall": used}
    out_bulge = float(max(sol.bulge.max(), 0.0))
    in_bulge = float(max(-sol.bulge.min(), 0.0))
    return {
        "status": "ok",
        "wall": used,
        "pressure_drop": sol.pressure_drop,
        "flow_rate": sol.flow_rate,
        "max_outward_deflection": out_bulge,
        "max_deflection": in_bulge,
        "min_gap": g.H - in_bulge,
        "outside_validity": validity(scene, max(out_bulge, in_bulge), sol.flow_rate),
        "along": {"x": (sol.x - _inlet(scene)).tolist(),  # sol.x from the inlet
                  "pressure": sol.pressure.tolist(), "bulge": sol.bulge.tolist()},
        "time_s": time.perf_counter() - t0,
    }


def _inlet(scene: Scene) -> float:
    """How far upstream of x = 0 (the roof's centre) the inlet is."""
    before = 0.0
    for length, kind in _device(scene).sections(scene):
        if kind == "roof":
            return before + length / 2
        before += length
    return before


def theory_pressure_drop(scene: Scene, Q: float) -> float:
    """Christov et al.'s closed form at flow rate Q (no side-wall drag, no end effects, no
    external pressure)."""
    g, w = scene.geometry, scene.wall
    beta = theory.compliance(w.youngs_modulus, w.poisson_ratio, g.t, g.W, g.H)
    return theory.pressure_drop(Q, g.W, g.H, scene.fluid.viscosity, g.L, beta)


QUANTITIES = ("pressure_drop", "flow_rate", "max_outward_deflection", "max_deflection",
              "max_slope")


def _with_theory(scene: Scene, r: dict) -> dict:
    """The closed form's pressure drop at the model's flow rate, where it describes the scene
    (a compliant roof over the whole channel, no external pressure)."""
    if (r["status"] == "ok" and _device(scene).sections(scene) == [(scene.geometry.L, "roof")]
            and scene.load.external_pressure == 0.0 and scene.wall.model != "rigid"):
        r["theory_pressure_drop"] = theory_pressure_drop(scene, r["flow_rate"])
    return r


def estimate(scene: Scene, wall: str = "auto") -> dict:
    """The model at the scene (a sweep: at each value, the profile along the channel at the
    last), with the closed-form theory's pressure drop beside it."""
    from fsi.scene.model import at_sweep_value

    t0 = time.perf_counter()
    sw = scene.sweep
    if not sw.parameter or sw.method != "natural":
        at = at_sweep_value(scene, sw.values[-1]) if sw.parameter else scene
        block = _with_theory(at, solve(at, wall))
    else:
        rows = []
        for k, value in enumerate(sw.values):
            at = at_sweep_value(scene, value)
            last = k == len(sw.values) - 1  # the profile along the channel: only the last's
            r = _with_theory(at, solve(at, wall, stations=65 if last else 2))
            rows.append({"value": value, "status": r["status"],
                         **{q: r.get(q) for q in QUANTITIES + ("theory_pressure_drop",)
                            if q in r}})
        block = {**r, "sweep_parameter": sw.parameter, "sweep": rows}
    block["time_s"] = time.perf_counter() - t0
    return block


def summary_block(scene: Scene) -> dict | None:
    """summary.json's `reduced_model`, None where the model does not apply."""
    return estimate(scene) if applies(scene) else None


def table(result: dict) -> str:
    """What `fsi estimate` prints."""
    plane_wall = result.get("channel") == "plane"
    if plane_wall:
        what = ("rigid walls, plane Poiseuille flow" if result["wall"] == "rigid" else
                f"a clamped {result['wall']} along the flow over lubrication flow")
    else:
        what = (f"{result['wall']} cross-sections, lubrication flow with the side walls' "
                "drag")
    lines = [f"reduced model ({what}), {result['time_s'] * 1e3:.1f} ms"]
    rows = result.get("sweep") or [result]
    head = f"{'value':>12s} " if "sweep" in result else ""
    flux = "q (m^2/s)" if plane_wall else "Q (m^3/s)"
    lines.append(head + f"{'dp (Pa)':>12s} {flux:>12s} {'bulge (m)':>12s} "
                 f"{'theory dp':>12s}")
    for r in rows:
        if r["status"] != "ok":
            lines.append((f"{r['value']:12.4g} " if head else "") + r.get("why", r["status"]))
            continue
        theory_dp = r.get("theory_pressure_drop")
        lines.append((f"{r['value']:12.4g} " if head else "")
                     + f"{r['pressure_drop']:12.5g} {r['flow_rate']:12.5g} "
                     f"{r['max_outward_deflection'] - r['max_deflection']:12.4g} "
                     + (f"{theory_dp:12.5g}" if theory_dp is not None else f"{'-':>12s}"))
    for why in result.get("outside_validity", []):
        lines.append(f"outside the model's validity: {why}")
    return "\n".join(lines)
