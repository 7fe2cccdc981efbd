"""A scene's solver: the device's domain, its discretisation and a Newton problem, loaded
from rest to the scene and swept by continuation, with a stiffer mesh-motion law taking over
where a softer one fails."""

from __future__ import annotations

import dataclasses
import logging
import time
from dataclasses import dataclass, field

from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from fsi import discretisation
from fsi.devices import device_for
from fsi.discretisation import Coefficients
from fsi.fem.transfer import interpolate_state
from fsi.scene import Scene, SceneError, apply_overrides
from fsi.solve import coupled_split, options, solid_split
from fsi.solve.continuation import (
    ArclengthControl,
    ContinuationError,
    StepControl,
    arclength,
    natural,
)
from fsi.solve.snes import NonlinearProblem, PETScError, SolveReport

log = logging.getLogger(__name__)

_prefix_counter = iter(range(1_000_000))

# The iterative linear solver of each kind of system (Discretisation.iterative).
ITERATIVE = {"coupled": coupled_split.use_iterative, "solid": solid_split.use_iterative}


class ParameterSystem:
    """A NonlinearProblem seen by continuation as a function of one coefficient."""

    def __init__(self, problem: NonlinearProblem, coefficients: Coefficients, key: str):
        self.problem, self.coefficients, self.key = problem, coefficients, key
        self.iterations = 0

    def set_parameter(self, value: float) -> None:
        self.coefficients.set(self.key, value)

    def solve(self) -> SolveReport:
        report = self.problem.solve()
        self.iterations += report.iterations
        return report

    def get_state(self):
        return self.problem.get_state()

    def set_state(self, x) -> None:
        self.problem.set_state(x)

    def state_is_valid(self) -> bool:
        """No inverted element in the current state (always true for a mesh that is fixed)."""
        min_det = self.problem.min_jacobian
        return min_det is None or min_det() > 0.0


class ScaledParameterSystem(ParameterSystem):
    """The sweep seen by arclength continuation: parameter s in [0, 1] maps to
    start + s (end - start), so that the parameter and the (scaled) state weigh alike."""

    def __init__(self, problem, coefficients, key, start: float, end: float,
                 fields: list | None = None):
        super().__init__(problem, coefficients, key)
        self.start, self.span = start, end - start
        self._fields = fields
        self.current_parameter = 0.0
        self._r = problem.b.duplicate()
        self._ksp = problem.snes.getKSP()

    def fields(self) -> list | None:
        """The owned indices of each part of the state (the arclength metric's fields)."""
        return self._fields

    def value(self, s: float) -> float:
        return self.start + s * self.span

    def set_parameter(self, s: float) -> None:
        self.current_parameter = s
        super().set_parameter(self.value(s))

    def residual(self):
        return self.problem.assemble_residual(self._r)

    def factor_jacobian(self) -> None:
        A = self.problem.assemble_jacobian()
        self._ksp.setOperators(A)

    def jacobian_solve(self, rhs):
        out = rhs.duplicate()
        self._ksp.solve(rhs, out)
        return out


@dataclass
class Solver:
    """Everything built for a scene, ready to solve."""

    scene: Scene
    disc: discretisation.Discretisation
    problem: NonlinearProblem
    build_time: float
    fallbacks: list = field(default_factory=list)  # mesh-motion laws switched during the run

    @property
    def dofs(self) -> int:
        im = self.disc.state.function_space.dofmap.index_map
        return im.size_global * self.disc.state.function_space.dofmap.index_map_bs


def build(scene: Scene, comm: MPI.Comm = MPI.COMM_WORLD, physics=None) -> Solver:
    """Build the device's domain, the discretisation and the solver; `physics` overrides the
    scene's own choice (so tests can compare a skipped path with the full one)."""
    t0 = time.perf_counter()
    device = device_for(scene)
    physics = physics or device.physics(scene)
    scales = device.scales(scene, physics)
    domain = device.build(scene, scales, comm)
    coefficients = Coefficients(domain.mesh.mesh, scene, scales, duct=domain.duct)
    disc = discretisation.build(domain, coefficients, physics, scales, scene)
    return Solver(scene, disc, _problem(disc, scene), time.perf_counter() - t0)


def _problem(disc: discretisation.Discretisation, scene: Scene) -> NonlinearProblem:
    s = scene.solver
    if s.linear_solver == "iterative" and disc.iterative is None:
        raise SceneError(f"scene key 'solver.linear_solver' = {s.linear_solver!r} is for "
                         "deformable solid walls (alone, or coupled to a flow); this scene "
                         "has none")
    if (s.linear_solver == "iterative" and disc.iterative == "coupled"
            and scene.mesh.cell_type == "quadrilateral"):
        # Measured on the paper scene and the 2D valve: 500 Krylov iterations without
        # converging in the first load step (the valve's with either Schur preconditioner).
        raise SceneError("scene key 'solver.linear_solver' = 'iterative' does not converge on "
                         "quadrilateral cells (mesh.cell_type = 'quadrilateral'); use 'direct' "
                         "or mesh.cell_type = 'triangle'")
    if s.petsc.get("pc_type") == "cholesky" and not disc.symmetric:
        # MUMPS would factorise the upper triangle alone: Newton with a wrong Jacobian.
        raise SceneError("scene key 'solver.petsc' pc_type = 'cholesky' needs a symmetric "
                         "Jacobian, which only a static wall alone has (nominal pairing, no "
                         "rounded floor); this scene's is not: use 'lu'")
    try:
        problem = NonlinearProblem(
            disc.residual, disc.state, disc.bcs,
            petsc_options_prefix=f"fsi{next(_prefix_counter)}_",
            petsc_options=s.petsc,
            min_jacobian=disc.min_jacobian_fn(),
            options_label="scene key 'solver.petsc'",
            symmetric=disc.symmetric,
        )
        if s.linear_solver == "iterative":
            ITERATIVE[disc.iterative](problem, disc, s.petsc)
    except (PETScError, PETSc.Error) as err:  # PETSc refused an option at set-up
        if not s.petsc:
            raise  # not the user's: a defect here
        err = err if isinstance(err, PETScError) else PETScError.of(err)
        raise options.refusal(s.petsc, err, "PETSc cannot set up the solver") from None
    problem.set_tolerances(rtol=s.rtol, atol=s.atol, max_it=s.max_iterations)
    return problem


# When continuation fails with one mesh-motion law, the next one in this order is tried from
# the last converged state (stiffer against the cell inversion that stops the softer ones).
STIFFER_MESH_LAW = {"laplace": "elastic", "elastic": "hyperelastic"}
# Step halvings a law gets before the stiffer one takes over (the stiffest gets max_retries):
# a law that needs more is spending Newton iterations on a mesh it can barely keep valid.
RETRIES_BEFORE_FALLBACK = 3
HEALTHY_JACOBIAN = 0.25


def switch_mesh_law(solver: Solver, law: str) -> None:
    """Rebuild the forms with another mesh-motion law on the same mesh, keeping the state."""
    t0 = time.perf_counter()
    old = solver.disc
    scene = apply_overrides(solver.scene, {"solver.mesh_motion": law})
    disc = discretisation.build(old.domain, old.coefficients, old.physics, old.scales, scene)
    disc.state.x.array[:] = old.state.x.array  # same mesh and spaces: the same dof layout
    problem = _problem(disc, scene)
    problem.assembly_time = solver.problem.assembly_time
    solver.problem.destroy()
    solver.scene, solver.disc, solver.problem = scene, disc, problem
    solver.build_time += time.perf_counter() - t0


def _continue(solver: Solver, system: "ParameterSystem", start: float, targets: list[float],
              control: StepControl, on_step=None, first=None) -> list[SolveReport]:
    """Natural continuation of `system` through `targets`; if it fails in a moving mesh and
    a stiffer mesh-motion law exists, go on with that law.

    The stiffer law starts from the last converged state whose mesh was still healthy (min
    det F >= HEALTHY_JACOBIAN): a mesh the failing law has nearly folded is a poor start.
    """
    reached: list[SolveReport] = []
    healthy = (start, system.get_state())

    def step(value, report, is_target):
        nonlocal healthy
        if is_target:
            reached.append(report)
        min_det = solver.problem.min_jacobian
        if min_det is not None and min_det() >= HEALTHY_JACOBIAN:
            healthy[1].destroy()
            healthy = (value, system.get_state())
        if on_step is not None:
            on_step(value, report, is_target)

    name = "load factor" if system.key == "ramp" else system.key
    moving = solver.disc.physics.fluid and solver.disc.physics.solid
    while True:
        law = STIFFER_MESH_LAW.get(solver.scene.solver.mesh_motion) if moving else None
        attempt = control if law is None else dataclasses.replace(
            control, max_retries=min(control.max_retries, RETRIES_BEFORE_FALLBACK))
        try:
            # Kept from one step to the next too: the last step's converged Jacobian is a
            # good one for the next where the problem is nearly linear in the parameter.
            settings = solver.scene.solver
            solver.problem.jacobian_lag = options.jacobian_reuse(settings.petsc,
                                                                 settings.jacobian_reuse)
            solver.problem.keep_across_solves = solver.problem.jacobian_lag > 1
            natural(system, start, targets[len(reached):], attempt, step, name=name,
                    first=first)
            return reached
        except ContinuationError as err:
            if law is None:
                raise
            start = healthy[0]
            log.warning("mesh motion '%s' failed (%s) at %s = %.6g; continuing with '%s' from "
                        "%.6g", solver.scene.solver.mesh_motion, err.report.message, name,
                        err.last_value, law, start)
            solver.fallbacks.append({"parameter": name, "value": err.last_value,
                                     "restart": start, "from": solver.scene.solver.mesh_motion,
                                     "to": law, "reason": err.report.message})
            system.set_state(healthy[1])
            system.set_parameter(start)
            switch_mesh_law(solver, law)
            system.problem = solver.problem
        finally:
            solver.problem.jacobian_lag = 1
            solver.problem.keep_across_solves = False


def solve_scene(solver: Solver, on_value=None, values: list[float] | None = None,
                report_first: bool = True, initial=None, predictor=None) -> None:
    """Load from rest to the scene (or to the first of `values`, default the sweep's), then
    sweep through the rest of them.

    on_value(value, report, newton_iterations) is called at the scene and at every sweep
    value (at every step for arclength); value is None for a single solve. With
    report_first=False the first value is solved but not reported (a resumed sweep).
    `initial`: a state of this scene's first value on another mesh of the same domain (a
    finer or coarser one), or a callable filling the discretisation's state (a reduced
    model's); Newton starts from it at the full load, and from rest with the load ramp if
    that fails. `predictor(disc, value, x, next_value)`: the sweep's prediction for a step
    the secant cannot make yet (its first), a state or None (then the last state).
    """
    scene, c = solver.scene, solver.disc.coefficients
    sw = scene.sweep
    values = list(sw.values) if values is None else list(values)
    control = StepControl(initial_fraction=1.0 / scene.solver.load_steps,
                          max_retries=scene.solver.max_retries)
    if sw.parameter:
        c.set(sw.parameter, values[0])
    ramp = ParameterSystem(solver.problem, c, "ramp")
    first = _from_state(solver, ramp, initial) if initial is not None else None
    if first is None:
        c.set("ramp", 0.0)
        solver.disc.set_rest()  # no load, no flow, no deformation, pi = 0
        first = _continue(solver, ramp, 0.0, [1.0], control)[-1]
    if on_value and report_first:
        on_value(values[0] if sw.parameter else None, first, ramp.iterations)
    if sw.parameter and len(values) > 1:
        if sw.method == "arclength":
            _arclength_sweep(solver, on_value, values[0], values[-1])
            return
        system = ParameterSystem(solver.problem, c, sw.parameter)

        def at_target(value, report, is_target):
            if is_target and on_value:
                on_value(value, report, system.iterations)
                system.iterations = 0

        sweep_control = StepControl(initial_fraction=1.0, max_retries=scene.solver.max_retries)
        first = None if predictor is None else (
            lambda v, x, value: predictor(solver.disc, v, x, value))
        _continue(solver, system, values[0], values[1:], sweep_control, at_target, first)


CARRIED_MAX_ITERATIONS = 10
# Newton from a carried state keeps its Jacobian (and the factorisation) for up to this many
# iterations while each one reduces the residual at least tenfold (fsi.solve.snes.STALE): near
# the solution a kept factorisation's step costs a residual and a back-solve. Measured on the
# wide 3D membrane's demo mesh (87k dofs, its coarse solve's state carried): 5 iterations and
# 14.7 s of fine solve where a fresh Jacobian at every one took 4 and 24.6 s, the deflection
# alike to 1e-13. The load ramp's and a sweep's steps keep one only with solver.jacobian_reuse
# (default 1): kept there before a fresh one's first step was judged (fsi.solve.snes.STALE),
# it made the coarse solve 22.8 s instead of 7.3 and the 3D valve demo's sweep 682 iterations
# and 815 s instead of 170 and 406; judged so (and kept across its steps), 230 iterations and
# 485 s against 168 and 497 (measured 2026-12-25).
CARRIED_JACOBIAN_REUSE = 10


def _from_state(solver: Solver, system: ParameterSystem, initial) -> SolveReport | None:
    """Newton at the full load from `initial` carried onto this mesh (or filled in by it);
    None (and the Newton iterations still counted) where it does not converge to a valid
    state."""
    system.set_parameter(1.0)
    # Converged means what it means from rest: the residual below rtol times rest's (at the
    # full load) or below atol. Relative to the start's own residual it would mean less for
    # a good start (far smaller than rest's) and more for one that misses the boundary
    # values (larger).
    s, problem = solver.scene.solver, solver.problem
    solver.disc.set_rest()
    rest = problem.assemble_residual(problem.b.duplicate())
    atol = max(s.atol, s.rtol * rest.norm())
    rest.destroy()
    if isinstance(initial, fem.Function):  # a state on another mesh (callable too: UFL)
        interpolate_state(solver.disc.state, initial)
    else:  # it fills the state itself (the reduced model's guess)
        initial(solver.disc)
    # A good start converges in a few iterations; one that needs more is left for the ramp.
    problem.set_tolerances(rtol=0.0, atol=atol,
                           max_it=min(s.max_iterations, CARRIED_MAX_ITERATIONS))
    problem.jacobian_lag = options.jacobian_reuse(
        s.petsc, max(CARRIED_JACOBIAN_REUSE, s.jacobian_reuse))
    try:
        report = system.solve()
    finally:
        problem.jacobian_lag = 1
        problem.set_tolerances(rtol=s.rtol, atol=s.atol, max_it=s.max_iterations)
    if report.converged and system.state_is_valid():
        return report
    log.info("Newton from the first guess did not converge (%s); loading from rest",
             report.message)
    return None


def _owned_parts(disc) -> list:
    """The owned indices of each named part of the state, into its PETSc vector."""
    return [disc.dofs_of(name, owned=True) for name in disc.parts
            if disc.parts[name] is not None]


def _arclength_sweep(solver: Solver, on_value, start: float, end: float) -> None:
    """From start to end along the solution branch, through folds; every step is recorded,
    and the end value is solved exactly."""
    sw = solver.scene.sweep
    system = ScaledParameterSystem(solver.problem, solver.disc.coefficients, sw.parameter,
                                   start, end, fields=_owned_parts(solver.disc))
    control = ArclengthControl(step=0.1, max_step=0.25, min_step=1e-4,
                               tol=solver.scene.solver.atol * 10)

    def step(s, its):
        if s < 1.0 and on_value:
            on_value(system.value(s), None, its)

    arclength(system, 0.0, stop=lambda s, k: s >= 1.0, control=control, on_step=step,
              name=sw.parameter)
    natural(ParameterSystem(solver.problem, solver.disc.coefficients, sw.parameter),
            system.value(system.current_parameter), [end],
            StepControl(initial_fraction=1.0),
            on_step=lambda v, r, t: on_value and t and on_value(v, r, r.iterations))
