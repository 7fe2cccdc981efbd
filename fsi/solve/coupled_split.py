"""An iterative linear solver for the monolithic fluid-structure Newton system (2D and 3D).

The monolithic rows share test functions across the interface (fsi/discretisation/coupled.py):
at a node of the wall the velocity's row holds the solid's equilibrium and the displacement's
row its kinematics v = 0. Split by unknowns, the velocity block is then empty in the solid and the
displacement block holds only the (weighted-down) mesh motion there: no block preconditioner
can work on that. So the preconditioner works on the same system with those two rows swapped
at every free node of the wall,

    A x = b   <=>   (P A) x = P b,   P the swap (its own inverse),

which has the physics' own diagonal blocks: the wall's displacement with its equilibrium (and
its pressure), the mesh's displacement with the mesh motion, the fluid's velocity with its
momentum (and its pressure). M^-1 = B^-1 P with B ~ P A is a preconditioner of A: Krylov
iterates on the true system, residuals and convergence tests are the true ones.

B^-1 is a multiplicative (block Gauss-Seidel) field split in the order wall, mesh, fluid:
  wall  (u and v at the wall's nodes, its pressure pi): LU (MUMPS) - a thin layer of the mesh;
  mesh  (u at the fluid's nodes): BoomerAMG;
  fluid (v at the fluid's nodes, p): Schur-complement split, smoothed-aggregation AMG with
        ILU(0) smoothing on the velocity; on the pressure Schur complement, in a steady
        channel, the sum of its mass and lubrication limits' inverses
        (fsi/solve/lubrication_schur.py), else BoomerAMG on its 'selfp' approximation.
Measured on the 3D channel demo (Krylov iterations per Newton step):
- The coupling itself costs little: with all three blocks solved exactly FGMRES needs 2-3
  (membrane pushed in by 8 kPa); with the fluid's block alone solved exactly, 2-4 at Re = 40
  (0.2 m/s). What sets the count is the fluid.
- Velocity block, Re = 10, 12k / 66k / 206k dofs: BoomerAMG 12-19 / 16-30 / mean 33, max 42;
  ILU(0) 12-21 / 15-35 / mean 47, max 67; GAMG with ILU(0) smoothing 12-19 / 16-31 / 20-47.
  At Re = 40 (12k) BoomerAMG stalls (965 in one step), ILU(0) needs 48-51, GAMG with ILU(0)
  smoothing 45-48 and an exact solve 44-47: there the 'selfp' Schur approximation limits.
  On the channel's graded Q2 hexahedra (125k dofs, 8 kPa, Re = 10) GAMG is what limits:
  48-61 against 12-23 with BoomerAMG or with the block factorised exactly; but at Re = 40
  BoomerAMG stalls there too (the demo's 45k dofs: beyond 4 minutes against GAMG's 19-86 in
  34 s), so GAMG stays and a scene at low Re chooses BoomerAMG
  (rows_fieldsplit_fluid_fieldsplit_v_pc_type = "hypre"; README). GAMG's aggressive first
  coarsening (PETSc's default) is off. Largest counts per step without it against with it:
  hexahedra 24 / 40 against 24 / 61 at 45k / 125k dofs, 85 against 86 at Re = 40;
  tetrahedra 27, 26, 27, 27, 29 against 27, 27, 28, 28, 31 at 12k, 66k, 206k, 303k, 456k;
  the 2D paper scene 34 against 35, Turek FSI1 88 against 95. Its coarse levels are larger:
  the time per solve was the same within this machine's noise on the tetrahedra (86 against
  97 s at 206k, 155 against 139 s at 303k). Even so, on hexahedra three times as fine in
  plane (256k dofs) GAMG needs 89-96 against BoomerAMG's 19-23, while on the demo's mesh at
  Re = 20 BoomerAMG needs 84-95 against GAMG's 39-41: hence the README's rule (BoomerAMG on
  hexahedra at Re <= 10). AIR restriction in BoomerAMG (restriction_type 1, PETSc's own
  test's C/F relaxation) and l1-scaled Jacobi smoothing did not converge at Re = 40.
  GAMG's graph threshold 0.02 (pc_gamg_threshold, which drops weak couplings of flat cells)
  helps only part way: hexahedra 30 at 125k and 75 at 256k, but 126 at Re = 40 on the demo
  (85 without it); tetrahedra 27 at 12k and 66k, as without it.
- Pressure Schur complement, at Re = 10 with the mesh block on GAMG: selfp + BoomerAMG 12-24;
  selfp + Jacobi 37-51, + GAMG 43-83; LSC 20-62; the pressure mass matrix alone (+eta M_p,
  by Jacobi) 24-52 on the 12k-dof mesh: the channel is 145 heights long, and its long
  pressure modes see the lubrication operator, not the mass (fsi/solve/lubrication_schur.py,
  which also says why 'selfp' grows with the mesh and measures the sum that replaces it).
- Mesh block: BoomerAMG 12-19 against GAMG with the rigid-body modes 12-24 (66k dofs: 16-30
  against 16-53).
"""

from __future__ import annotations

import functools

import numpy as np
from petsc4py import PETSc

from fsi.solve import lubrication_schur
from fsi.solve.solid_split import rigid_body_modes, set_options
from geometry import Marker

OUTER_OPTIONS = {
    "ksp_type": "fgmres",
    # The fluid's rows are small beside the wall's (the viscous stress against G), so the
    # residual a relative 1e-8 leaves can hide a state 7e-6 off MUMPS's in the pressure drop
    # (3D channel, 19.5k dofs); 1e-10 holds 4e-11 for about a third more iterations.
    "ksp_rtol": 1e-10,
    "ksp_atol": 1e-14,
    "ksp_max_it": 500,
    "ksp_gmres_restart": 100,  # FGMRES keeps 2 x 100 vectors of the whole system
}
# The split's own options, under the prefix "<problem's prefix>rows_": a scene changes them
# through solver.petsc with that "rows_" in front (e.g. rows_fieldsplit_mesh_pc_type = "gamg").
SPLIT_OPTIONS = {
    "pc_fieldsplit_type": "multiplicative",
    "fieldsplit_wall_ksp_type": "preonly",
    "fieldsplit_wall_pc_type": "lu",
    "fieldsplit_wall_pc_factor_mat_solver_type": "mumps",
    "fieldsplit_wall_mat_mumps_icntl_14": 100,
    "fieldsplit_mesh_ksp_type": "preonly",
    "fieldsplit_mesh_pc_type": "hypre",
    "fieldsplit_fluid_ksp_type": "preonly",
    "fieldsplit_fluid_pc_type": "fieldsplit",
    "fieldsplit_fluid_pc_fieldsplit_type": "schur",
    "fieldsplit_fluid_pc_fieldsplit_schur_fact_type": "full",
    "fieldsplit_fluid_pc_fieldsplit_schur_precondition": "selfp",
    "fieldsplit_fluid_fieldsplit_v_ksp_type": "preonly",
    # Smoothed aggregation with ILU(0) smoothing (on each rank's block): robust to convection.
    "fieldsplit_fluid_fieldsplit_v_pc_type": "gamg",
    # Without the aggressive first coarsening: fewer iterations on every mesh measured, by far
    # the most on the graded hexahedra (the docstring's counts).
    "fieldsplit_fluid_fieldsplit_v_pc_gamg_aggressive_coarsening": 0,
    "fieldsplit_fluid_fieldsplit_v_mg_levels_ksp_type": "richardson",
    "fieldsplit_fluid_fieldsplit_v_mg_levels_pc_type": "bjacobi",
    "fieldsplit_fluid_fieldsplit_v_mg_levels_ksp_max_it": 2,
    "fieldsplit_fluid_fieldsplit_p_ksp_type": "preonly",
    "fieldsplit_fluid_fieldsplit_p_pc_type": "hypre",
}
SPLIT_PREFIX = "rows_"
# A scene that sets either chooses the fluid's Schur preconditioner itself (the options above):
# otherwise, on a steady channel, it is fsi/solve/lubrication_schur.py's.
SCHUR_KEYS = ("fieldsplit_fluid_pc_fieldsplit_schur_precondition",
              "fieldsplit_fluid_fieldsplit_p_")
# Its BoomerAMG on the pressure stiffness, under "rows_fieldsplit_fluid_lubrication_": in 3D
# the strong threshold hypre advises there (0.5; its default 0.25 is for 2D). Measured on the
# shallow channel demo (cells 62 x 2500 heights in plane): Krylov iterations per Newton step
# 5-13 with 0.5, 50-64 with 0.25, 4-9 with K_p factorised exactly.
LUBRICATION_PREFIX = "fieldsplit_fluid_lubrication_"
LUBRICATION_OPTIONS = {2: {}, 3: {"pc_hypre_boomeramg_strong_threshold": 0.5}}


def _owned_sorted(local: np.ndarray, owned: int) -> np.ndarray:
    local = np.unique(local)
    return local[local < owned]


def _constrained(bcs, n_local: int) -> np.ndarray:
    mask = np.zeros(n_local, dtype=bool)
    for bc in bcs:
        dofs, _ = bc.dof_indices()
        mask[dofs] = True
    return mask


class _Partition:
    """Which owned dofs (local indices of the mixed space) go to which split, and the pairs of
    rows swapped."""

    def __init__(self, W, result, parts, bcs):
        owned = W.dofmap.index_map.size_local
        n_local = owned + W.dofmap.index_map.num_ghosts
        fixed = _constrained(bcs, n_local)
        solid = result.cell_tags.find(Marker.SOLID)
        v_list, u_list = (W.sub(parts[k]).dofmap.list for k in ("velocity", "displacement"))
        # Cell-local positions match between two equal sub-elements: same node, same component.
        pairs = np.unique(np.column_stack([v_list[solid].ravel(), u_list[solid].ravel()]),
                          axis=0)
        pairs = pairs[pairs[:, 0] < owned]  # a node's dofs of all fields have one owner
        free = ~fixed[pairs[:, 0]] & ~fixed[pairs[:, 1]]
        self.swapped = pairs[free]

        def all_of(name):
            i = parts.get(name)
            return np.zeros(0, np.int32) if i is None else _owned_sorted(
                W.sub(i).dofmap.list.ravel(), owned)

        v_all, u_all = all_of("velocity"), all_of("displacement")
        v_wall, u_wall = (_owned_sorted(pairs[:, k], owned) for k in (0, 1))
        self.wall = np.union1d(np.union1d(v_wall, u_wall), all_of("solid_pressure"))
        self.mesh = np.setdiff1d(u_all, u_wall)
        self.velocity = np.setdiff1d(v_all, v_wall)
        self.pressure = all_of("pressure")
        self.pressure_fixed = np.flatnonzero(fixed[self.pressure])
        self.fluid = np.union1d(self.velocity, self.pressure)
        self.owned = owned
        # The mesh dofs as unrolled dofs of the collapsed displacement space (rigid-body modes).
        self.displacement, parent = W.sub(parts["displacement"]).collapse()
        where = np.full(n_local, -1)
        where[np.asarray(parent)] = np.arange(len(parent))
        self.mesh_in_displacement = where[self.mesh]


def _is(local: np.ndarray, start: int, comm, block: int = 1) -> PETSc.IS:
    index = PETSc.IS().createGeneral((local + start).astype(PETSc.IntType), comm=comm)
    if block > 1:
        index.setBlockSize(block)
    return index


def _swap_matrix(part: _Partition, start: int, comm) -> PETSc.Mat:
    """The permutation P of the owned rows: P A has A's rows of each swapped pair exchanged."""
    n = part.owned
    target = np.arange(n, dtype=PETSc.IntType)
    v, u = part.swapped[:, 0], part.swapped[:, 1]
    target[v], target[u] = u, v
    P = PETSc.Mat().createAIJ(((n, None), (n, None)), nnz=(1, 0), comm=comm)
    P.setValuesCSR(np.arange(n + 1, dtype=PETSc.IntType), (target + start).astype(PETSc.IntType),
                   np.ones(n))
    P.assemble()
    return P


class SwappedRowsPC:
    """PETSc python PC: y = B^-1 (P x), B the field split of P A (module docstring)."""

    def __init__(self, part: _Partition, W, prefix: str, schur=None):
        comm = W.mesh.comm
        # A callable making the python PC of the fluid's Schur complement (None: the options').
        self.schur = schur
        self.comm = comm
        start = W.dofmap.index_map.local_range[0]
        self.P = _swap_matrix(part, start, comm)
        self.prefix = prefix
        dim = W.mesh.geometry.dim
        self.splits = {"wall": _is(part.wall, start, comm),
                       "mesh": _is(part.mesh, start, comm, dim),
                       "fluid": _is(part.fluid, start, comm)}
        # For a user who puts the mesh block on GAMG (BoomerAMG ignores them).
        self.mesh_modes = rigid_body_modes(part.displacement, part.mesh_in_displacement, comm)
        self.splits["mesh"].compose("nearnullspace", self.mesh_modes)
        # The fluid split's own numbering (its rows in the order of part.fluid).
        offset = comm.exscan(len(part.fluid)) or 0
        pos_v = np.flatnonzero(np.isin(part.fluid, part.velocity))
        pos_p = np.flatnonzero(np.isin(part.fluid, part.pressure))
        self.fluid_splits = {"v": _is(pos_v, offset, comm, dim), "p": _is(pos_p, offset, comm)}
        self.B = None
        self.inner = None
        self.w = None

    def setUp(self, pc):
        A, _ = pc.getOperators()
        if self.B is None:
            self.B = self.P.matMult(A)
            self.w = self.B.createVecLeft()
            self.inner = PETSc.PC().create(self.comm)
            self.inner.setOptionsPrefix(self.prefix)
            self.inner.setOperators(self.B, self.B)
            self.inner.setType("fieldsplit")
            self.inner.setFieldSplitIS(*self.splits.items())
            self.inner.setFromOptions()
            self.inner.setUp()
            fluid = self.inner.getFieldSplitSubKSP()[2].getPC()
            fluid.setType("fieldsplit")
            fluid.setFieldSplitIS(*self.fluid_splits.items())
            fluid.setFromOptions()
            if self.schur is not None:
                fluid.setUp()
                schur = fluid.getFieldSplitSubKSP()[1].getPC()
                schur.setType("python")
                schur.setPythonContext(self.schur())
        else:  # the split sees B's new state and rebuilds its blocks
            self.P.matMult(A, result=self.B)
        self.inner.setUp()

    def apply(self, pc, x, y):
        self.P.mult(x, self.w)
        self.inner.apply(self.w, y)


def use_iterative(problem, disc, user_options=()) -> None:
    """Switch `problem` (the monolithic FSI NonlinearProblem of `disc`) to FGMRES with the
    swapped-rows field split; keys in user_options (the scene's solver.petsc) keep the user's
    values."""
    W = disc.state.function_space
    prefix = problem.snes.getOptionsPrefix()
    split = {SPLIT_PREFIX + key: value for key, value in SPLIT_OPTIONS.items()}
    set_options(problem, {**OUTER_OPTIONS, **split}, user_options)
    if "pc_type" in user_options:  # the user's own preconditioner, on the FGMRES above
        problem.set_from_options()
        return
    problem.options.set("pc_type", "python")  # so that setFromOptions keeps the context
    part = _Partition(W, disc.mesh, disc.parts, disc.bcs)
    schur = None
    own_schur = any(k.startswith(tuple(SPLIT_PREFIX + s for s in SCHUR_KEYS))
                    for k in user_options)
    if lubrication_schur.applies(disc) and not own_schur:
        # The Schur complement's own matrix is not used: its product is not built.
        problem.options.set(SPLIT_PREFIX + SCHUR_KEYS[0], "a11")
        lubrication = SPLIT_PREFIX + LUBRICATION_PREFIX
        set_options(problem, {lubrication + key: value
                              for key, value in LUBRICATION_OPTIONS[W.mesh.geometry.dim].items()},
                    user_options)
        schur = functools.partial(lubrication_schur.LubricationSchur, disc, part.pressure,
                                  part.pressure_fixed, prefix + lubrication)
    context = SwappedRowsPC(part, W, prefix + SPLIT_PREFIX, schur)
    ksp = problem.snes.getKSP()
    pc = ksp.getPC()
    pc.setType("python")
    pc.setPythonContext(context)
    ksp.setFromOptions()
    problem.set_from_options()
