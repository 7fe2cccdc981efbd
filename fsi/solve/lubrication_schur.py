"""The fluid's pressure Schur complement in a long, thin channel: a preconditioner that holds
under refinement.

With the pressure unknown in units of eta (fsi/discretisation/coupled.py) the Schur complement
of the Stokes block is S = eta B L^-1 B^T, L the viscosity-free momentum operator. Its
spectrum spans two regimes:
  - pressure modes short beside the channel's height H: S ~ eta M_p / 2 (M_p the pressure
    mass matrix; the textbook Stokes choice);
  - modes long beside H: the channel is a lubrication layer, S ~ eta (H^2 / 12 c) K_p (K_p the
    pressure stiffness, c Mortensen's c(W/H) of a duct, 1 between plates).
A channel 145 heights long (the 3D channel demo) has both in its spectrum, so neither limit
alone is close to S: the mass matrix alone needs 24-52 Krylov iterations per Newton step on
the demo's coarsest tetrahedra, against 12-19 for 'selfp' (B diag(A)^-1 B^T). But 'selfp' is
a lubrication operator whose height is the cell's, not the channel's: its long modes fall as
the cells shrink, and its iterations grow with the mesh (mean 15, 24, 37 at 12k, 66k, 206k
dofs). The inverse of S is close to the sum of the two limits' inverses (as Cahouet and
Chabard's preconditioner is for time-dependent Stokes), which is what this applies:

    S^-1 ~ (2 / eta) (M_p^-1 + (12 c / H^2) K_p^-1),

M_p^-1 by six Chebyshev sweeps on its diagonal (MASS_BOUNDS below), K_p^-1 by one BoomerAMG
cycle, both on the reference configuration, assembled once. K_p is held at zero where a
traction condition sets the pressure (the outlet; the inlet when the flow is
pressure-controlled). Measured (Krylov iterations per Newton step, the largest; FGMRES to 1e-8
unless said), with M_p by its diagonal alone:
  - 3D channel on tetrahedra pushed in by 8 kPa: 23, 24, 27 at 12k, 66k, 206k dofs, against
    19, 31, 47 with 'selfp'; to 1e-10 (the default since): 32, 35, 42, 46 up to 456k dofs;
  - shallow channel demo (H/W = 0.02, 51k dofs on hexahedra): 13 against 43 with 'selfp';
    with 3 cells through H, 20 against 116;
  - the 2D paper scene: 24 against 35; Turek & Hron FSI1: 83 against 465.
The Chebyshev sweeps in its place (2026-12-24, to 1e-10): tetrahedra at 12k / 66k dofs
32 / 35 -> 27 / 27; the channel's hexahedra at 45k / 125k 38 / 90 -> 24 / 61 (at 125k the
velocity block's GAMG limits: with that block factorised exactly 22, with BoomerAMG 23,
coupled_split.py); the shallow demo 16 -> 14, the paper scene 35 -> 35, FSI1 98 -> 95.
At Re = 40 (the 3D channel at 0.2 m/s, pushed in by 8 kPa) the count is 54 on 12k tetrahedra
and 85 on the demo's hexahedra (the velocity's GAMG as coupled_split.py sets it; an earlier
measurement on the tetrahedra gave 64 with the sweeps and 62 with the diagonal alone): the
fluid's convection, which neither limit holds, sets it there. The factor 2 was chosen by
measurement (1, 2, 4 on the mass term and 12, 36, 100 on the stiffness give 22-29 at 66k
dofs; 2 and 2 x 12 c the fewest).

Kept to steady scenes (in time the fluid's inertia adds its own term, rho / dt, which this
leaves out) and to domains with a traction boundary (else K_p is singular).
"""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from petsc4py import PETSc

from forms import fluid
from geometry import Marker


# Wathen's bounds (IMA J. Numer. Anal. 7, 1987) on the eigenvalues of diag(M)^-1 M for a
# linear pressure, the element's, which hold for the assembled matrix: the element mass
# matrix is (I + 1 1^T) / (d + 2) |K| / (d + 1) on simplices, a tensor product of
# [[2, 1], [1, 2]] |K| / 6 on boxes. diag(M_p)^-1 alone spans a factor 27 on hexahedra
# (5 on tetrahedra), too coarse there: the 3D channel demo's hexahedra need 38 Krylov
# iterations per Newton step with it and 21-23 with M_p factorised exactly.
# (Quadrilaterals would be (1/4, 9/4); the coupled split refuses them, so they keep the diagonal.)
MASS_BOUNDS = {("triangle", 1): (0.5, 2.0), ("tetrahedron", 1): (0.5, 2.5),
               ("hexahedron", 1): (0.125, 3.375)}
MASS_SWEEPS = 6


def traction_facets(disc) -> list:
    """The markers of the boundaries where the pressure is set by a traction condition."""
    return [Marker.OUTLET] + ([Marker.INLET] if disc.coefficients.pressure_inlet else [])


def applies(disc) -> bool:
    """Whether the preconditioner fits `disc`: steady, with a traction boundary."""
    result = disc.mesh
    comm = result.mesh.comm
    marked = sum(len(result.facet_tags.find(m)) for m in traction_facets(disc))
    return disc.time is None and comm.allreduce(marked) > 0


class LubricationSchur:
    """PETSc python PC for the Schur complement's KSP of the fluid's split: the sum above.

    `pressure` holds the owned dofs of the pressure in the monolithic space (local indices,
    sorted: the order of the Schur complement's rows), `fixed` which of them are pinned
    (rows of the identity in S)."""

    def __init__(self, disc, pressure: np.ndarray, fixed: np.ndarray, prefix: str):
        W = disc.state.function_space
        result = disc.mesh
        msh = result.mesh
        Q, parent = W.sub(disc.parts["pressure"]).collapse()
        where = np.full(W.dofmap.index_map.size_local + W.dofmap.index_map.num_ghosts, -1)
        where[np.asarray(parent)] = np.arange(len(parent))
        # A node's dofs of all fields have one owner: each row of S is an owned dof of Q.
        self.order = where[pressure]
        assert (self.order >= 0).all() and (self.order < Q.dofmap.index_map.size_local).all()
        self.fixed = fixed
        self.coefficients = disc.coefficients

        p, q = ufl.TrialFunction(Q), ufl.TestFunction(Q)
        dx = ufl.Measure("dx", domain=msh, subdomain_data=result.cell_tags)
        # A zero term on the other cells gives their pressure dofs (pinned, no fluid cell)
        # a diagonal in the matrices' pattern for the identity rows below.
        zero = fem.Constant(msh, PETSc.ScalarType(0.0))
        elsewhere = zero * p * q * dx(Marker.SOLID)
        fdim = msh.topology.dim - 1
        # The pinned rows are S's own (decided on their owner across the ranks: a rank's own
        # fluid cells need not touch every dof that some fluid cell touches).
        pinned = self.order[fixed].astype(np.int32)
        held = [fem.dirichletbc(PETSc.ScalarType(0.0), pinned, Q)]
        traction = np.concatenate([result.facet_tags.find(m) for m in traction_facets(disc)])
        set_by_traction = fem.locate_dofs_topological(Q, fdim, traction)
        held.append(fem.dirichletbc(PETSc.ScalarType(0.0), set_by_traction, Q))

        self.M = fem_petsc.assemble_matrix(
            fem.form(fluid.pressure_mass(p, q, dx(Marker.FLUID)) + elsewhere), bcs=held[:1])
        self.M.assemble()
        self.mass_inverse = self.M.getDiagonal()
        self.mass_inverse.reciprocal()
        self.bounds = MASS_BOUNDS.get((msh.topology.cell_name(), Q.ufl_element().degree))
        self.K = fem_petsc.assemble_matrix(
            fem.form(fluid.pressure_stiffness(p, q, dx(Marker.FLUID)) + elsewhere), bcs=held)
        self.K.assemble()
        self.amg = PETSc.PC().create(msh.comm)
        self.amg.setOptionsPrefix(prefix)
        self.amg.setOperators(self.K)
        self.amg.setType("hypre")
        self.amg.setFromOptions()
        self.amg.setUp()
        self.xq, self.yq = self.K.createVecs()
        self.t = self.K.createVecLeft()
        self.r, self.d, self.w = (self.K.createVecLeft() for _ in range(3))

    def setUp(self, pc):
        pass

    def _mass_solve(self, x, y, sweeps=None):
        """y ~ M_p^-1 x: Chebyshev iteration on diag(M_p)^-1 M_p (Saad, Iterative Methods,
        algorithm 12.1), with the element's eigenvalue bounds; a fixed number of sweeps, so
        a linear operator. Without known bounds (other elements), diag(M_p)^-1."""
        sweeps = MASS_SWEEPS if sweeps is None else sweeps
        if self.bounds is None or sweeps == 0:
            y.pointwiseMult(self.mass_inverse, x)
            return
        lo, hi = self.bounds
        theta, delta = (hi + lo) / 2, (hi - lo) / 2
        sigma = theta / delta
        r, d, w = self.r, self.d, self.w
        x.copy(r)
        d.pointwiseMult(self.mass_inverse, r)
        d.scale(1 / theta)
        y.set(0.0)
        rho = 1 / sigma
        for k in range(sweeps):
            y.axpy(1.0, d)
            if k == sweeps - 1:
                break
            self.M.mult(d, w)
            r.axpy(-1.0, w)
            rho_next = 1 / (2 * sigma - rho)
            w.pointwiseMult(self.mass_inverse, r)
            d.scale(rho_next * rho)
            d.axpy(2 * rho_next / delta, w)
            rho = rho_next

    def apply(self, pc, x, y):
        c = self.coefficients
        eta = float(c.eta.value)
        self.xq.array[self.order] = x.array_r
        self.amg.apply(self.xq, self.t)
        self._mass_solve(self.xq, self.yq)
        self.yq.axpy(12.0 * c.duct, self.t)
        self.yq.scale(2.0 / eta)
        out = self.yq.array_r[self.order]
        out[self.fixed] = x.array_r[self.fixed]
        y.array[:] = out
