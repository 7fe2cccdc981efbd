"""The sections of a scene (SI units): one frozen, validated dataclass per concern."""

from __future__ import annotations

from fsi.scene.fields import (at_least, contact_fraction, fraction, non_negative, one_of, param,
                              poisson, positive, pseudo_poisson, section)


@section
class Geometry:
    _name = "geometry"
    # The devices and the keys each accepts are declared by their modules (fsi.devices),
    # which check a scene when its device is chosen.
    device: str = param("channel", "-", "the device: one of the modules of fsi.devices "
                        "(fsi scene-keys lists them with what each is)")
    mesh_file: str = param(
        "", "-", "mesh-file device: a gmsh .geo or .msh file (path relative to the scene "
        "file) whose physical groups are named by role (README: own geometry)", None,
    )
    mesh_unit: float = param(1.0, "m", "mesh-file device: metres per unit of the file's "
                             "coordinates (1e-6 for a drawing in micrometres)", positive)
    layer_ends: str = param(
        "free", "-", "couette device: the solid layer's ends 'free' (traction-free) or "
        "'simple-shear' (held at the exact simple shear of an infinite layer)",
        one_of("free", "simple-shear"),
    )
    H: float = param(200e-6, "m", "channel height (the length scale; for a mesh file, its "
                     "characteristic height)", positive)
    L: float = param(1e-3, "m", "membrane length (shallow-channel: the channel's, all of it "
                     "under the compliant roof)", positive)
    t: float = param(60e-6, "m", "membrane thickness", positive)
    W: float = param(3e-3, "m", "membrane (and channel) width (membrane-3d, channel-3d and "
                     "shallow-channel devices only)", positive)
    Lu: float = param(14e-3, "m", "rigid channel length upstream of the membrane", positive)
    Ld: float = param(14e-3, "m", "rigid channel length downstream of the membrane", positive)
    walls: str = param(
        "roof", "-", "shallow-channel device: 'roof' (only the roof, thickness t, deforms; "
        "clamped along the side walls and at both ends) or 'block' (roof and side walls one "
        "PDMS body bonded to the glass floor under the side walls)", one_of("roof", "block"),
    )
    side: float = param(1e-3, "m", "shallow-channel device with walls = 'block': side-wall "
                        "thickness", positive)
    cross_section: str = param(
        "rectangular", "-", "channel-3d device: the duct's cross-section, 'rectangular' or "
        "'rounded' (a parabolic floor rising from the centreline to geometry.edge_depth below "
        "the roof at the side walls, as a reflowed-resist valve channel; pressure-controlled "
        "inlet only)", one_of("rectangular", "rounded"),
    )
    edge_depth: float = param(
        0.05, "-", "channel-3d device with cross_section = 'rounded': the depth left beside "
        "the side walls, as a fraction of H (a cell must have a height there; more than the "
        "contact's touching distance, so that the clamped edge starts free)", fraction,
    )


@section
class Fluid:
    _name = "fluid"
    viscosity: float = param(0.05, "Pa s", "dynamic viscosity eta", positive)
    density: float = param(1000.0, "kg/m^3", "density rho", non_negative)
    inlet_velocity: float = param(6.6e-3, "m/s", "mean inlet velocity U0", non_negative)
    inlet_pressure: float = param(
        0.0, "Pa", "pressure-controlled inlet: when > 0 the inlet holds this pressure (over "
        "the gauge-0 outlet) instead of the inflow velocity, and the flow rate is an output; "
        "channel, channel-3d and shallow-channel devices, the rigid channel then meshed whole",
        non_negative,
    )
    convection: str = param(
        "auto", "-", "'on', 'off' (Stokes) or 'auto' (off when Re = rho U0 H / eta < 1e-3)",
        one_of("auto", "on", "off"),
    )


@section
class Wall:
    _name = "wall"
    youngs_modulus: float = param(1.95e6, "Pa", "Young's modulus E (G = E/(2(1 + nu)))",
                                  positive)
    youngs_modulus_from: str = param(
        "", "-", "JSON written by `fsi indent` (path relative to the scene file): its modulus "
        "replaces youngs_modulus", None,
    )
    poisson_ratio: float = param(
        0.5, "-", "Poisson ratio nu: 0.5 incompressible (J = 1), below it a compressible "
        "neo-Hookean wall with bulk modulus E/(3(1 - 2 nu))", poisson,
    )
    shear_modulus: float = param(
        0.0, "Pa", "shear modulus G; if > 0 it sets youngs_modulus = 2 G (1 + nu) (give one "
        "of the two)", non_negative,
    )
    density: float = param(965.0, "kg/m^3", "wall density (PDMS 965); only its weight "
                           "under load.gravity acts in a steady state", positive)
    model: str = param(
        "neo-hookean", "-", "'neo-hookean' (u-pi mixed; see poisson_ratio), "
        "'saint-venant-kirchhoff' (needs poisson_ratio < 0.5), 'membrane' (zero thickness, "
        "tension wall.tension; Luo & Pedley 1995), 'beam' (an extensible plane-strain beam "
        "of thickness t on the fluid's boundary; Luo & Pedley 2007) or 'rigid'",
        one_of("neo-hookean", "saint-venant-kirchhoff", "membrane", "beam", "rigid"),
    )
    tension: float = param(
        0.0, "N/m", "membrane model: the tension at the membrane's upstream end (the wall "
        "shear changes it along the membrane)", non_negative,
    )
    formulation: str = param(
        "FEM-N", "-", "solid weak form: 'FEM-N' (correct) or 'FEM-C' (Carvalho's transpose)",
        one_of("FEM-N", "FEM-C"),
    )
    contact_gap: float = param(
        0.005, "-", "the closest the wall may come to the channel floor, a fraction of H (a "
        "penalty traction holds it; the fluid in the gap still flows: a closed valve's "
        "leakage); 0 turns contact off. Devices with a floor under the wall (channel, "
        "channel-3d)", contact_fraction,
    )
    contact_stiffness: float = param(
        1e3, "-", "the contact penalty in units of G / gap: the gap yields by the contact "
        "pressure / (contact_stiffness G) of itself", positive,
    )
    contact_quadrature_degree: int = param(
        0, "-", "quadrature degree of the contact traction on the wall's underside; 0: auto "
        "(solver.quadrature_degree in 2D, 12 in 3D, where a patch over a few large Q2 faces "
        "otherwise lets their nodes through the gap: docs/valve.md)", non_negative,
    )


@section
class Load:
    _name = "load"
    external_pressure: float = param(8e3, "Pa", "pressure pe on the membrane top", non_negative)
    underside_pressure: float = param(
        0.0, "Pa", "pressure on the membrane underside, a follower load; only without flow "
        "(with flow the fluid's own pressure acts there)", non_negative,
    )
    gravity: float = param(
        0.0, "m/s^2", "gravitational acceleration acting on the wall, along -y (-z in 3D); "
        "the fluid's weight is left out (it only adds a hydrostatic pressure, whose buoyancy "
        "on the wall is not included)", non_negative,
    )


@section
class Mesh:
    _name = "mesh"
    # The defaults give the paper scene's max deflection to 0.025 % in about 0.2 s (see
    # docs/performance.md); the clamped corners, not the membrane's bulk, limit accuracy.
    membrane_cells: int = param(2, "-", "cells across the membrane thickness", positive)
    corner_factor: float = param(
        8.0, "-", "membrane cell size / cell size at the membrane corners", positive
    )
    fluid_cells: int = param(2, "-", "cells across the channel height far from the membrane "
                             "(channel-3d, shallow-channel: layers across the height, "
                             "everywhere; not read by the 2D channel's quadrilaterals)",
                             positive)
    wake_cells: int = param(0, "-", "turek-hron: cells across the channel height in the "
                            "wake box (from the cylinder to 5 diameters behind the flag, 1.5 "
                            "diameters each side of its centreline); 0 or at most "
                            "mesh.fluid_cells: no box", non_negative)
    plane_cells: int = param(16, "-", "membrane-3d and channel-3d: cells along the membrane's "
                             "shorter side, in its plane (membrane_cells is the number of "
                             "layers through t); channel-3d's ends have cells twice as large; "
                             "shallow-channel: cells across the channel's width W",
                             positive)
    # Measured on the clamped square plate (t/a = 0.02, nu = 0.495, small deflection):
    # tetrahedra converge at order 1 (-4.3 % at 16 plane cells, 21k dofs); graded hexahedra
    # at order ~2 (-0.43 % at 8 plane cells and edge_factor 8, 22k dofs; -0.11 % at 16,
    # 51k dofs; docs/performance.md, 3D thin walls).
    cell_type: str = param(
        "auto", "-", "membrane-3d and channel-3d: 'hexahedron' (structured Q2/Q1 hexahedra "
        "graded toward the clamped edges, mesh.edge_factor), 'tetrahedron' (P2/P1 on a uniform "
        "triangulation extruded through t) or 'auto' (the device's own: hexahedra for both); "
        "channel: 'triangle' (graded P2/P1 triangles, its 'auto') or 'quadrilateral' "
        "(structured Q2/Q1 columns, graded mesh.corner_factor times toward the clamps)",
        one_of("auto", "hexahedron", "tetrahedron", "triangle", "quadrilateral"),
    )
    edge_factor: float = param(
        8.0, "-", "membrane-3d and channel-3d hexahedra, shallow-channel: plane cell size / "
        "cell size at the clamped edges (cells grow by 1.25 a cell away from them)", positive,
    )
    # Measured on the clamped plate's nested families (docs/performance.md, 3D thin walls):
    # the geometric grading split uniformly converges at order 1.5 at nu = 0.5, the power
    # grading (beta = 2) at about 3, its end cells shrinking 4 times a refinement.
    edge_grading: str = param(
        "geometric", "-", "membrane-3d hexahedra: 'geometric' (cells mesh.edge_factor times "
        "smaller at the clamped edges, growing by 1.25 a cell; mesh.refinement splits each "
        "cell) or 'power' (x = s^beta over each half side, mesh.plane_cells / 2 cells a half, "
        "beta = mesh.grading_exponent; mesh.refinement doubles the cells, the end cells "
        "shrinking 2^beta times: nested meshes that keep the order at the clamped edges)",
        one_of("geometric", "power"),
    )
    grading_exponent: float = param(
        2.0, "-", "membrane-3d, mesh.edge_grading = 'power': the exponent beta of the power "
        "map (1: uniform cells)", at_least(1.0),
    )
    length_cells: int = param(
        8, "-", "shallow-channel: cells along the channel's length in its middle (they shrink "
        "by 1.25 a cell to the plane cell size at the clamped ends)", positive,
    )
    half_width: bool = param(
        True, "-", "channel-3d and shallow-channel: mesh the half y >= 0 of the "
        "(mirror-symmetric) device, with symmetry conditions on y = 0; false meshes the whole "
        "width",
    )
    refinement: int = param(0, "-", "halve every cell size this many times", non_negative)
    truncate: bool = param(
        True, "-", "mesh only rigid_length of the rigid channel each side; the rest is exact "
        "plane Poiseuille flow (a pressure offset); not with a pressure-controlled inlet or in "
        "a transient run, which mesh the rigid channel whole",
    )
    rigid_length: float = param(
        3.0, "H", "meshed rigid channel length each side when truncated, in channel heights",
        positive,
    )


@section
class Solver:
    _name = "solver"
    # Measured on the paper scene: 'hyperelastic' goes on to 56 kPa (gap 5.6 % of H) where
    # 'laplace' fails near 22 kPa, and it is no slower (docs/performance.md, robustness.md).
    # 'spine' carries the valve demo's sweep with the default contact gap to 3.5 times its
    # closing pressure where 'hyperelastic' stops at 1.24 times (docs/valve.md); on triangles
    # it fails early (no columns), so it is refused there.
    mesh_motion: str = param(
        "hyperelastic", "-", "fluid mesh extension: 'laplace', 'elastic' (linear pseudo-solid), "
        "'hyperelastic' (neo-Hookean pseudo-solid, resists inversion near collapse) or 'spine' "
        "(each column of a structured mesh moves with the wall above it, sliding along the "
        "floor: valves that close)",
        one_of("laplace", "elastic", "hyperelastic", "spine"),
    )
    # Measured on the paper scene: 0.3 needs 62 Newton iterations (253 step cuts) from rest
    # without flow, 0.45 needs 67 with flow; 0.2 needs 7 and 5 (docs/robustness.md). On the
    # valve demo's quadrilaterals 0 carries the sweep through closure to 66 kPa, where 0.2
    # pushes the squeezed columns sideways and stalls at 52.6 kPa (docs/valve.md).
    mesh_poisson_ratio: float = param(
        0.2, "-", "Poisson ratio of the 'elastic' and 'hyperelastic' mesh motions (0: a "
        "squeezed cell does not push its neighbours sideways)", pseudo_poisson,
    )
    mesh_weight: float = param(
        1e-9, "-", "weight of the mesh-motion equations where they share rows with the "
        "solid's kinematics: the interface velocity is exact to about this, relative",
        positive,
    )
    # With 'laplace', chi = 1 (small cells stiffer) squeezes the coarse cells under the
    # membrane and fails near 15 kPa on the paper scene; chi = 0 reaches 22 kPa.
    stiffening: float = param(
        0.0, "-", "Jacobian-based stiffening exponent chi of the mesh motion, (V_ref / V)^chi: "
        "small cells stiffer (V the cell's volume; on quadrilaterals and hexahedra the local "
        "|det J|)", non_negative,
    )
    quadrature_degree: int = param(4, "-", "quadrature degree of every volume form", positive)
    rtol: float = param(1e-9, "-", "Newton relative residual tolerance", positive)
    atol: float = param(1e-10, "-", "Newton absolute residual tolerance (scaled units)",
                        positive)
    max_iterations: int = param(25, "-", "Newton iterations per solve", positive)
    load_steps: int = param(1, "-", "initial number of load steps from rest to the scene",
                            positive)
    max_retries: int = param(8, "-", "step halvings after a failed Newton before giving up",
                             non_negative)
    # Measured 2026-12-25 (one core each): the shallow-channel demo's sweep 15 Jacobians and
    # 69.5 s of solve at 1, 5 and 29.2 s at 10; the 2D valve demo's 186 and 25.5 s against
    # 152 and 22.2 s; the 3D valve demo's (contact: its steps seldom cut tenfold) 171 and
    # 497 s against 163 and 485 s; every result the same to the Newton tolerance. Not the
    # default: not measured on the iterative solvers nor on Turek & Hron's steady scenes, and
    # the Newton counts the benchmarks report are of fresh Jacobians.
    jacobian_reuse: int = param(
        1, "-", "steady solves (the load ramp and a sweep's steps): Newton keeps a Jacobian "
        "and its factorisation for up to this many iterations, from one step to the next too, "
        "while each of its steps cuts the residual tenfold (a fresh one after a step that "
        "does not and after a failed solve); 1: a fresh one at every iteration. Pays where "
        "factorising dominates and the problem is nearly linear in the swept value (the "
        "shallow channel's sweep: 0.42 of the time). time.jacobian_reuse is a transient "
        "run's; [solver.petsc] snes_lag_jacobian overrides both", positive,
    )
    linear_solver: str = param(
        "direct", "-", "'direct' (MUMPS: LU, or LDL^T for a static wall alone, whose Jacobian "
        "is symmetric) or 'iterative' (FGMRES with field splits and AMG; "
        "for deformable solid walls: alone, e.g. membrane-3d, or coupled to the flow, e.g. "
        "channel-3d)",
        one_of("direct", "iterative"),
    )
    petsc: dict = param({}, "-", "extra PETSc options, PETSc's own keys (e.g. snes_monitor)")
    error_estimate: str = param(
        "auto", "-", "discretisation error estimate of every reported quantity in "
        "summary.json: 'on' (the scene solved again with every cell twice as large, "
        "Richardson with the device's measured order; a count of 1 is kept and its "
        "direction's error named as left out), 'off' (a single 3D solve still solves the "
        "coarse mesh first, as its first guess: faster than from rest), or 'auto' (on where "
        "that is predicted to cost at most 30 % of the run, or at most 1 s); a transient "
        "scene's 'on' "
        "also runs it at twice time.step (its 'auto' is off: the two runs cost about as much "
        "as it)",
        one_of("auto", "on", "off"),
    )
    target_error: float = param(
        0.0, "-", "relative discretisation error every estimated quantity must meet (e.g. "
        "1e-3): the mesh is refined (mesh.refinement + 1 at a time) and the scene re-solved "
        "until the estimate says so; 0 = off", non_negative,
    )


@section
class Sweep:
    _name = "sweep"
    parameter: str = param("", "-", "scene key swept by continuation ('' for a single solve)")
    values: list[float] = param([], "key's unit", "values of the swept key, in order")
    method: str = param(
        "natural", "-", "'natural' (predictor + adaptive steps) or 'arclength' (passes folds)",
        one_of("natural", "arclength"),
    )


@section
class Time:
    _name = "time"
    # A scene without [time] (end = 0) is steady.
    end: float = param(0.0, "s", "end time of a transient run from t = 0 (0: a steady "
                       "solve)", non_negative)
    step: float = param(0.0, "s", "time step (the first step when time.adaptive)",
                        non_negative)
    scheme: str = param(
        "bdf2", "-", "'bdf2' (second order, A-stable, little numerical damping at small "
        "steps; its first step is backward Euler), 'backward-euler' (first order, heavily "
        "damped: for a state reached through time) or 'crank-nicolson' (the theta scheme, "
        "time.theta: at 1/2 second order and no numerical damping, so a sudden load rings "
        "on; the continuity rows stay at the new time)",
        one_of("bdf2", "backward-euler", "crank-nicolson"),
    )
    theta: float = param(
        0.5, "-", "time.scheme = 'crank-nicolson': the new state's weight, from 1/2 (Crank-"
        "Nicolson: second order, energy kept) to 1 (backward Euler); above 1/2 damped and "
        "first order, unless it is 1/2 plus a multiple of the step", None,
    )
    adaptive: bool = param(
        False, "-", "choose every step from BDF2's local error estimate (the predictor's "
        "distance to the solution) so that it stays near time.tolerance",
    )
    tolerance: float = param(1e-4, "-", "time.adaptive: local error per step, relative to "
                             "the largest displacement and velocity", positive)
    jacobian_reuse: int = param(
        10, "-", "Newton keeps a Jacobian and its factorisation for up to this many "
        "iterations, from step to step while the step stays the same; a fresh one after every "
        "checkpoint (so a resumed run repeats the uninterrupted one), when the step changes, "
        "when its last step (a fresh one's first included) reduced the residual less than "
        "tenfold, and at every iteration of a failed step's retry; 1: a fresh Jacobian at "
        "every iteration. [solver.petsc] snes_lag_jacobian overrides it",
        positive,
    )
    initial: str = param(
        "rest", "-", "the state at t = 0: 'rest' (no flow, no deformation) or 'steady' (the "
        "steady solution at the loads' t = 0 values, e.g. a valve before its control "
        "pressure switches)", one_of("rest", "steady"),
    )
    output_every: int = param(0, "-", "write the fields every this many steps (one VTX "
                              "series, an animation in ParaView); 0: only at the end",
                              non_negative)
    checkpoint_every: int = param(0, "-", "write a restart checkpoint every this many steps "
                                  "(fsi run --resume DIR continues from it); 0: never",
                                  non_negative)
    # How a load follows time: "constant" (the scene's value throughout), "step T0" (0 up
    # to T0, the value after it: "step 0" switches it on at the start), "ramp T" (linear
    # from 0 to the value over [0, T]), "smooth-ramp T" ((1 - cos(pi t / T)) / 2 times the
    # value over [0, T]), "quintic-ramp T" (10 s^3 - 15 s^4 + 6 s^5 times the value, s = t / T:
    # its acceleration continuous too), "sine F A" (the value plus A sin(2 pi F t), A in the
    # key's unit), "table FILE.csv" (columns time, value in SI units, linear between rows,
    # held beyond them; path relative to the scene file).
    external_pressure: str = param("constant", "-", "how load.external_pressure follows "
                                   "time: 'constant', 'step T0', 'ramp T', 'smooth-ramp T', "
                                   "'quintic-ramp T', 'sine F A' or 'table FILE.csv' (README: "
                                   "transient runs)",
                                   None)
    inlet_velocity: str = param("constant", "-", "how fluid.inlet_velocity follows time",
                                None)
    inlet_pressure: str = param("constant", "-", "how fluid.inlet_pressure follows time",
                                None)
    gravity: str = param("constant", "-", "how load.gravity follows time", None)


SECTIONS = {
    cls._name: cls for cls in (Geometry, Fluid, Wall, Load, Mesh, Solver, Sweep, Time)
}

# The keys a [time] section can make follow time (time.<name> says how).
TIME_DEPENDENT = ("load.external_pressure", "fluid.inlet_velocity", "fluid.inlet_pressure",
                  "load.gravity")

# Keys whose change needs no new mesh or forms: continuation updates them in place.
CONTINUABLE = (
    "load.external_pressure",
    "load.underside_pressure",
    "fluid.inlet_velocity",
    "fluid.inlet_pressure",
    "fluid.viscosity",
    "fluid.density",
    "wall.youngs_modulus",
    "load.gravity",
    "wall.density",
    "wall.tension",
)
