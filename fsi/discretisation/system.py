"""What a solve needs from a discretisation, whichever physics the scene asked for."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional

import basix
import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from fsi.devices.base import Domain
from fsi.discretisation.coefficients import Coefficients
from fsi.discretisation.history import TimeLevels
from fsi.scene.physics import Physics, Scales
from geometry import MeshResult


@dataclass
class Discretisation:
    physics: Physics
    scales: Scales
    domain: Domain
    mesh: MeshResult  # the mesh the unknowns live on (the whole channel, or a part of it)
    state: fem.Function  # all unknowns, scaled
    residual: ufl.Form
    bcs: list
    coefficients: Coefficients
    # Named parts of `state` (index into the mixed space), absent ones are None.
    parts: dict[str, Optional[int]] = field(default_factory=dict)
    displacement: Optional[ufl.core.expr.Expr] = None  # u as a UFL expression (or None)
    pressure_unit: float = 1.0  # the fluid pressure unknown is in units of this (scaled) stress
    compiled: dict = field(default_factory=dict)  # forms of the observables, compiled once
    # The fluid's momentum residual as a function of its test function (forces), or None.
    momentum: Optional[Callable] = None
    # Sets the parts of the rest state that are not zero (a membrane's tension), or None.
    rest: Optional[Callable[[fem.Function], None]] = None
    # Which iterative linear solver fits this system (fsi.solve.linear_solvers): 'coupled'
    # (a solid wall coupled to a flow), 'solid' (a u-pi wall alone), None where there is none.
    iterative: Optional[str] = None
    # A transient discretisation's previous states and BDF constants (None: steady).
    time: Optional[TimeLevels] = None
    # The floor the wall may touch (fsi.discretisation.walls.Contact), or None.
    contact: Optional[object] = None
    # Whether the Jacobian is symmetric (a static wall alone): factorised as LDL^T.
    symmetric: bool = False

    def set_rest(self) -> None:
        """The state at rest: no load, no flow, no deformation."""
        self.state.x.array[:] = 0.0
        if self.rest is not None:
            self.rest(self.state)

    def integral(self, name: str, build: Callable[[], ufl.Form]) -> float:
        """A scalar form of the state, compiled on first use (kept under `name`) and reused
        for every sweep value or time step; summed over the ranks."""
        if name not in self.compiled:
            self.compiled[name] = fem.form(build())
        local = fem.assemble_scalar(self.compiled[name])
        return self.mesh.mesh.comm.allreduce(local, op=MPI.SUM)

    def dofs_of(self, name: str, owned: bool = False) -> Optional[np.ndarray]:
        """Where the named part sits in the state's local array (the owned entries only, the
        PETSc vector's, with owned=True), or None for a part the state does not have."""
        i = self.parts.get(name)
        if i is None:
            return None
        W = self.state.function_space
        dofs = np.asarray(W.sub(i).collapse()[1])
        if owned:
            dofs = np.sort(dofs[dofs < W.dofmap.index_map.size_local * W.dofmap.index_map_bs])
        return dofs.astype(np.int32)

    def part(self, name: str) -> Optional[fem.Function]:
        i = self.parts.get(name)
        return None if i is None else self.state.sub(i).collapse()

    def mesh_map_fn(self) -> Optional[Callable[[], tuple[float, float]]]:
        """(min det F, min shape quality) of the map X -> X + u over all cells, sampled at
        the vertices and centroids, or None for a mesh that does not move.

        Shape quality is d J^(2/d) / |F|^2: 1 where the map only scales and rotates a cell,
        falling to 0 as it flattens one; det F <= 0 is an inverted element.
        """
        if self.displacement is None:
            return None
        msh = self.mesh.mesh
        d = msh.geometry.dim
        F = ufl.Identity(d) + ufl.grad(self.displacement)
        J = ufl.det(F)
        quality = d * abs(J) ** (2.0 / d) / ufl.inner(F, F)
        # The reference cell's vertices and its centroid.
        vertices = basix.geometry(msh.basix_cell())
        points = np.vstack([vertices, vertices.mean(axis=0)])
        expr = fem.Expression(ufl.as_vector([J, quality]), points)
        cmap = msh.topology.index_map(msh.topology.dim)
        cells = np.arange(cmap.size_local, dtype=np.int32)
        comm = msh.comm

        def mesh_map() -> tuple[float, float]:
            if len(cells):
                values = expr.eval(msh, cells).reshape(len(cells), len(points), 2)
                local = values.min(axis=(0, 1))
            else:
                local = np.full(2, np.inf)
            return tuple(float(comm.allreduce(float(v), op=MPI.MIN)) for v in local)

        return mesh_map

    def min_jacobian_fn(self) -> Optional[Callable[[], float]]:
        """min det F over all cells (vertices and centroid), or None for a rigid mesh."""
        mesh_map = self.mesh_map_fn()
        return None if mesh_map is None else (lambda: mesh_map()[0])
