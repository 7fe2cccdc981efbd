"""The one adapter between UFL residuals and PETSc SNES (shaped like dolfinx 0.10's
`NonlinearProblem`, so that upgrading deletes it).

Newton with the exact Jacobian (the UFL derivative of the residual), MUMPS LU by default
(its LDL^T where the Jacobian is symmetric); any PETSc option can be set through
`petsc_options` (PETSc's own keys, without the prefix).
A step that would invert an element is shortened before it is taken.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from petsc4py import PETSc

from fsi.solve.options import ProblemOptions, petsc_message

log = logging.getLogger(__name__)

DEFAULT_OPTIONS = {
    "snes_type": "newtonls",
    "snes_linesearch_type": "basic",
    "ksp_type": "preonly",
    "pc_type": "lu",
    "pc_factor_mat_solver_type": "mumps",
    "mat_mumps_icntl_14": 100,  # workspace margin: ALE Jacobians fill in more than estimated
    "snes_stol": 0.0,
}
# Below this (relative to the state's size) a Dirichlet value's mismatch is round-off of the
# Newton update x - (x - g), whose lifting would change the residual by less than that.
LIFTING_ROUNDOFF = 1e-13
# A Jacobian (jacobian_lag > 1) whose last step reduced the residual by less than this factor
# is replaced at the next iteration: it has gone stale, and a fresh one's quadratic step is
# then cheaper than more of its linear ones (measured: docs/transient.md). A fresh one's own
# first step is judged too: kept after a step that did not reach its quadratic range, it took
# the 3D membrane demo at 40 kPa (55k dofs, its coarse solve's state carried) through chord
# steps that stalled near 7e-3 until the iteration limit and a load ramp from rest: 34 Newton
# iterations and 106 s of solve; judged so, 9 and 17 s (a fresh one at every iteration: 6).
STALE = 0.1
# Newton has stalled against the elements' validity when the pre-check cut each of the last
# STALL_STEPS steps and the residual stayed within STALL_DROP over them: its iterates creep
# along states whose next step would invert an element, and no later iteration leaves that
# boundary (measured: the wide membrane on 4 plane cells and 3 layers, from rest at the full
# load, held a residual of 0.4505 from its 13th iteration to its 25th, the last, before the
# load step was halved). Stopping there hands the step back to continuation at once.
# Newton is as lost when those cut steps all leave the residual above the one it started
# from: the iterate is further from a solution than the start (measured: the wide membrane on
# 6 plane cells and 3 layers, from rest at the full load, whose first, uncut step raised the
# residual 31 times and whose cut steps then crept down by about 1 % each; stopped there, the
# load step is halved and both halves converge fast: 15 Newton iterations in all, 45.6 s,
# where waiting for the residual to flatten took 19, 54.2 s).
STALL_STEPS = 3
STALL_DROP = 0.01
STALLED = ("stalled: each of its last steps was cut to keep every element valid and the "
           "residual stopped falling")
LOST = ("stalled: each of its last steps was cut to keep every element valid and the "
        "residual stayed above the one it started from")
# The pre-check halves a step at most this many times looking for a valid one.
MAX_CUTS = 30
# The default's keys that only a MUMPS factorisation uses (an iterative solve drops them).
DIRECT_ONLY = ("pc_factor_mat_solver_type", "mat_mumps_icntl_14")

# Why SNES stopped, in words a user can act on.
_REASONS = {
    "DIVERGED_FUNCTION_DOMAIN": "inverted element (det F <= 0)",
    "DIVERGED_FNORM_NAN": "residual is NaN (inverted element or overflow)",
    "DIVERGED_MAX_IT": "maximum Newton iterations reached",
    "DIVERGED_LINE_SEARCH": "line search failed (diverging Newton)",
    "DIVERGED_DTOL": "residual grew beyond the divergence tolerance",
    "DIVERGED_FUNCTION_COUNT": "too many residual evaluations",
}


# Why the linear solver failed, when Newton stops with DIVERGED_LINEAR_SOLVE (KSP reasons).
_LINEAR_REASONS = {
    "DIVERGED_MAX_IT": "the Krylov solver reached its maximum iterations (solver.petsc "
                       "ksp_max_it)",
    "DIVERGED_PCSETUP_FAILED": "the preconditioner failed (zero pivot: singular Jacobian?)",
    "DIVERGED_NANORINF": "NaN or Inf in the linear solve",
    "DIVERGED_DTOL": "the Krylov residual diverged",
    "DIVERGED_BREAKDOWN": "the Krylov method broke down",
}


def _reason_name(code: int, reasons=PETSc.SNES.ConvergedReason) -> str:
    for name, value in vars(reasons).items():
        if not name.startswith("_") and value == code and name != "ITERATING":
            return name.removeprefix("CONVERGED_").removeprefix("REASON_")
    return str(code)


@dataclass(frozen=True)
class SolveReport:
    converged: bool
    reason: str  # PETSc's reason, e.g. FNORM_RELATIVE or DIVERGED_MAX_IT
    message: str  # the reason in words
    iterations: int
    residual_norms: tuple[float, ...]

    @property
    def final_residual(self) -> float:
        return self.residual_norms[-1] if self.residual_norms else float("nan")


# PETSc error codes a failing linear solver raises, in words (petscerror.h).
_PETSC_ERRORS = {55: "out of memory", 56: "operation not supported by this solver",
                 62: "invalid argument", 71: "zero pivot (singular matrix)",
                 73: "object in the wrong state", 76: "error in an external library (MUMPS?)",
                 92: "no such factorisation for this matrix (solver package and pc_type "
                     "do not match)"}


class PETScError(RuntimeError):
    """PETSc itself failed (not Newton): a solver that cannot be set up or run. `said` is
    PETSc's own message (fsi.solve.options.petsc_message), '' if it gave none."""

    def __init__(self, code: int, said: str = ""):
        self.code, self.said = code, said
        super().__init__(f"PETSc error {code}: {said or _PETSC_ERRORS.get(code, 'see PETSc docs')}")

    @classmethod
    def of(cls, err: PETSc.Error) -> "PETScError":
        return cls(err.ierr, petsc_message(err))


class SolveError(RuntimeError):
    """Newton did not converge; `report` says why."""

    def __init__(self, report: SolveReport, where: str = ""):
        self.report = report
        self.where = where
        super().__init__(f"Newton failed{where}: {report.message} after {report.iterations} "
                         f"iterations (residual {report.final_residual:.3e})")


class NonlinearProblem:
    """F(u) = 0 with Dirichlet conditions, solved by SNES.

    Args:
        F: residual form (linear in the test function).
        u: the unknown; holds the initial guess and, after `solve`, the solution.
        bcs: Dirichlet conditions.
        petsc_options_prefix: required, so options of several problems never mix.
        petsc_options: PETSc options (keys without the prefix) over `DEFAULT_OPTIONS`; those
            PETSc does not read by the end of the first solve are named in a warning.
        options_label: how the caller's user gave petsc_options (named in that warning).
        min_jacobian: optional callable giving min det F of the current `u` (all ranks); a
            Newton step that would make it non-positive is halved until it does not.
        form_compiler_options / jit_options: passed to `fem.form`.
        symmetric: the Jacobian is symmetric, so the default factorisation is MUMPS's LDL^T
            (pc_type = cholesky: its symmetric-indefinite one), about two thirds of LU's
            time and memory; PETSc hands MUMPS only the upper triangle, so a Jacobian that
            is not symmetric would be factorised wrongly.
    """

    def __init__(
        self,
        F: ufl.Form,
        u: fem.Function,
        bcs: list[fem.DirichletBC],
        petsc_options_prefix: str,
        petsc_options: Optional[dict] = None,
        J: Optional[ufl.Form] = None,
        min_jacobian: Optional[Callable[[], float]] = None,
        form_compiler_options: Optional[dict] = None,
        jit_options: Optional[dict] = None,
        options_label: str = "petsc_options",
        symmetric: bool = False,
    ):
        if not petsc_options_prefix:
            raise ValueError("petsc_options_prefix is required")
        self.u = u
        self.bcs = bcs
        if J is None:
            J = ufl.derivative(F, u, ufl.TrialFunction(u.function_space))
        kw = dict(form_compiler_options=form_compiler_options, jit_options=jit_options)
        self.L = fem.form(F, **kw)
        self.a = fem.form(J, **kw)
        self.b = fem_petsc.create_vector(self.L)
        self.A = fem_petsc.create_matrix(self.a)
        self.x = self.b.duplicate()
        self._bc_gap = None  # work vector of _lifting_needed
        self.min_jacobian = min_jacobian
        self.assembly_time = 0.0
        self.newton_time = 0.0  # inside SNES: assembly, linear solves, step checks
        self.step_cuts = 0
        self.jacobians = 0  # Jacobians assembled (a factorisation each, with MUMPS)
        self._steps = []  # this solve's (residual norm, whether the step was cut) per step
        self.stalled = ""  # why the last solve stopped, stalled (STALL_STEPS); "" if it did not

        comm = u.function_space.mesh.comm
        # Newton assembles the Jacobian at every this many iterations (1: at every one); a
        # solve starts with a fresh one unless keep_across_solves (a transient run's steps, a
        # sweep's) and the last solve converged, and a kept one that has gone stale is
        # replaced.
        self.jacobian_lag = 1
        self.keep_across_solves = False
        self._age = None  # iterations since the Jacobian was assembled (None: assemble)
        self._kept_from = None  # the residual norm where the Jacobian was last used
        self._last_converged = True
        self.snes = PETSc.SNES().create(comm)
        self.snes.setOptionsPrefix(petsc_options_prefix)
        user = dict(petsc_options or {})
        self.options = ProblemOptions(self, petsc_options_prefix, user, options_label)
        defaults = dict(DEFAULT_OPTIONS)
        if symmetric:
            defaults["pc_type"] = "cholesky"
        if user.get("pc_type", "lu") not in ("lu", "cholesky"):
            # A user's own preconditioner does not inherit the default's MUMPS settings
            # (pc_type = ilu would otherwise ask MUMPS for an ILU and fail).
            for key in DIRECT_ONLY:
                defaults.pop(key)
        for key, value in {**defaults, **user}.items():
            self.options.set(key, value)
        # The options stay in the database under this problem's own prefix until its first
        # solve (MUMPS reads its ICNTLs only when the first factorisation is made).
        self.set_from_options()
        self.snes.setFunction(self._F, self.b)
        self.snes.setJacobian(self._J, self.A)
        self.snes.setConvergenceHistory(reset=True)  # each report: its own solve's norms
        if min_jacobian is not None:
            self.snes.setLineSearchPreCheck(self._keep_elements_valid)

    def set_from_options(self) -> None:
        """SNES (and its KSP and PC) read the options; PETSc refusing them is a PETScError."""
        try:
            self.snes.setFromOptions()
        except PETSc.Error as err:
            raise PETScError.of(err) from None

    def set_tolerances(self, rtol: float, atol: float, max_it: int) -> None:
        self.snes.setTolerances(rtol=rtol, atol=atol, max_it=max_it)

    # -- state as PETSc vectors, for continuation ------------------------------------------
    def _to_u(self, x: PETSc.Vec) -> None:
        x.copy(self.u.x.petsc_vec)
        self.u.x.scatter_forward()

    def get_state(self) -> PETSc.Vec:
        return self.u.x.petsc_vec.copy()

    def set_state(self, x: PETSc.Vec) -> None:
        self._to_u(x)

    # -- SNES callbacks ----------------------------------------------------------------------
    def _F(self, snes, x: PETSc.Vec, b: PETSc.Vec) -> None:
        t0 = PETSc.Log.getTime()
        # The lifting below reads x at Dirichlet dofs a rank holds as ghosts: SNES hands over
        # vectors whose ghost values are stale (a copy carries only the owned part), and a
        # non-zero boundary value crossing a partition (the Couette cell's lid) then made the
        # rows next to it wrong on several ranks.
        x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        self._to_u(x)
        with b.localForm() as b_local:
            b_local.set(0.0)
        fem_petsc.assemble_vector(b, self.L)
        if self._lifting_needed(x):
            fem_petsc.apply_lifting(b, [self.a], bcs=[self.bcs], x0=[x], alpha=-1.0)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        fem_petsc.set_bc(b, self.bcs, x, -1.0)
        self.assembly_time += PETSc.Log.getTime() - t0

    def _lifting_needed(self, x: PETSc.Vec) -> bool:
        """Whether x misses a Dirichlet value (g - x != 0 on some condition's dof, beyond
        round-off): only then does the lifting A (g - x) add anything. It costs a pass of the
        Jacobian's kernel over every cell holding a condition's dof, which with the pinned
        pressures is every cell; after the first Newton step of a solve x holds the values."""
        if self._bc_gap is None:
            self._bc_gap = x.duplicate()
        gap = self._bc_gap
        with gap.localForm() as local:
            local.set(0.0)
        fem_petsc.set_bc(gap, self.bcs, x, 1.0)  # g - x on the conditions' dofs, 0 elsewhere
        scale = max(1.0, x.norm(PETSc.NormType.NORM_INFINITY))
        return not gap.norm(PETSc.NormType.NORM_INFINITY) <= LIFTING_ROUNDOFF * scale

    def fresh_jacobian(self) -> None:
        """The next Newton iteration assembles the Jacobian whatever the lag."""
        self._age = None

    def _J(self, snes, x: PETSc.Vec, A: PETSc.Mat, P: PETSc.Mat) -> None:
        if snes is not None and self._age is not None:
            first = snes.getIterationNumber() == 0
            norm = snes.getFunctionNorm()
            stale = not first and self._kept_from is not None and norm > STALE * self._kept_from
            if (self._age + 1 < self.jacobian_lag and not stale
                    and (self.keep_across_solves or not first)):
                self._age += 1
                self._kept_from = norm
                return  # A unchanged: PETSc keeps its factorisation too
        # The residual it is assembled at: its own first step is judged against it.
        self._age = 0
        self._kept_from = snes.getFunctionNorm() if snes is not None else None
        self.jacobians += 1
        t0 = PETSc.Log.getTime()
        A.zeroEntries()
        fem_petsc.assemble_matrix(A, self.a, bcs=self.bcs)
        A.assemble()
        self.assembly_time += PETSc.Log.getTime() - t0

    def _keep_elements_valid(self, x: PETSc.Vec, y: PETSc.Vec, *args):
        """Line-search pre-check: halve the step y (x_new = x - y) while it inverts an element;
        no step (and SNES stopped) where Newton has stalled against that (STALL_STEPS)."""
        norm = self.snes.getFunctionNorm()
        last = self._steps[-STALL_STEPS:]
        norms = [r for r, _ in last] + [norm]
        flat = min(norms) > (1.0 - STALL_DROP) * max(norms)
        above = min(norms) > (self._steps[0][0] if self._steps else norm)  # above the start
        if len(last) == STALL_STEPS and all(cut for _, cut in last) and (flat or above):
            self.stalled = STALLED if flat else LOST
            y.scale(0.0)
            self.snes.setConvergedReason(PETSc.SNES.ConvergedReason.DIVERGED_LINE_SEARCH)
            return y, True
        trial = x.duplicate()
        cut = False
        for _ in range(MAX_CUTS):
            x.copy(trial)
            trial.axpy(-1.0, y)
            self._to_u(trial)
            if self.min_jacobian() > 0.0:
                break
            y.scale(0.5)
            self.step_cuts += 1
            cut = True
        else:
            # An iterate within 2^-MAX_CUTS of a step from the validity bound: no valid step
            # was found, so none is taken (the stall test above then stops Newton).
            y.scale(0.0)
        self._steps.append((norm, cut))
        self._to_u(x)
        trial.destroy()
        return y, True

    # -- solve -----------------------------------------------------------------------------
    def solve(self) -> SolveReport:
        """Newton from the current `u`; `u` holds the last iterate on return (check the report)."""
        self.u.x.petsc_vec.copy(self.x)
        self._steps, self.stalled = [], ""
        if not self._last_converged:  # a kept Jacobian outlives a converged solve only
            self._age = None
        t0 = PETSc.Log.getTime()
        try:
            self.snes.solve(None, self.x)
        except PETSc.Error as err:
            raise PETScError.of(err) from None
        if self.snes.getIterationNumber() > 0:  # a linear solve was set up: all are read
            self.options.settle(self.u.function_space.mesh.comm)
        self.newton_time += PETSc.Log.getTime() - t0
        reason = self.snes.getConvergedReason()
        name = _reason_name(reason)
        message = self.stalled or _REASONS.get(name, name.lower().replace("_", " "))
        if name == "DIVERGED_LINEAR_SOLVE":
            ksp = self.snes.getKSP()
            why = _reason_name(ksp.getConvergedReason(), PETSc.KSP.ConvergedReason)
            message = (f"linear solve failed: {_LINEAR_REASONS.get(why, why)} after "
                       f"{ksp.getIterationNumber()} Krylov iterations")
        history, _ = self.snes.getConvergenceHistory()
        self._to_u(self.x)
        report = SolveReport(
            converged=reason > 0,
            reason=name,
            message=message,
            iterations=self.snes.getIterationNumber(),
            residual_norms=tuple(float(r) for r in np.atleast_1d(history)),
        )
        self._last_converged = report.converged
        log.debug("newton: %s in %d iterations", report.reason, report.iterations)
        return report

    def assemble_residual(self, out: PETSc.Vec) -> PETSc.Vec:
        """The residual at the current `u` (used by arclength continuation)."""
        x = self.u.x.petsc_vec.copy()
        self._F(None, x, out)
        x.destroy()
        return out

    def assemble_jacobian(self) -> PETSc.Mat:
        self._J(None, self.u.x.petsc_vec, self.A, self.A)
        return self.A

    def destroy(self) -> None:
        self.options.remove()
        for obj in (self.snes, self.A, self.b, self.x, self._bc_gap):
            if obj is not None:
                obj.destroy()
