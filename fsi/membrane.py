"""The channel with a zero-thickness tension membrane for a wall (wall.model = 'membrane').

Only the fluid is meshed: the membrane is the fluid's INTERFACE boundary. Unknowns on the
fluid cells: velocity v, pressure p, mesh displacement u (on the membrane: its position) and
the tension T (P2, meaningful on the membrane only; fixed to 0 elsewhere). On the membrane
v = 0 (steady, no slip), u_x = 0 (its points move vertically: the shape is a graph over x, the
tangential balance goes to T instead), u_y and T solve the membrane's balances, and T takes
wall.tension at the upstream end. The mesh-motion rows on the membrane are weighted down as
in the coupled solid (fsi.coupled).
"""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import fem

from forms import fluid, membrane
from fsi.channel import restrict
from fsi.coupled import fluid_rows, mesh_motion_rows
from fsi.discretisation import Discretisation
from fsi.spaces import (
    boundary_condition,
    inlet_profile,
    measures,
    mixed_space,
    p1,
    p2_vector,
    pin_dofs_off,
)
from geometry import Marker


def build(domain, coefficients, physics, scales, scene) -> Discretisation:
    result = restrict(domain.mesh, Marker.FLUID)
    msh = result.mesh
    c = coefficients
    p2 = fem.functionspace(msh, ("Lagrange", 2)).ufl_element()
    W = mixed_space(msh, [p2_vector(msh), p1(msh), p2_vector(msh), p2])
    state = fem.Function(W)
    v, p, u, T = ufl.split(state)
    psi, q, phi, chi = ufl.split(ufl.TestFunction(W))
    dx, ds = measures(result, scene.solver.quadrature_degree)
    N = ufl.FacetNormal(msh)

    p_unit = float(c.eta.value)  # as in fsi.coupled: p in units of the viscous stress
    R, momentum = fluid_rows(v, p, psi, q, u, c, physics, domain, dx, ds, N, p_unit)
    R += mesh_motion_rows(u, phi, msh, scene, domain, dx)
    sigma = fluid.cauchy_stress(v, p_unit * p, u, c.eta)
    f = membrane.load_from_fluid(sigma, c.pe_load, u, N)
    R += membrane.equilibrium(u, T, phi, chi, f, N, ds(Marker.INTERFACE))

    Wv, Wu, WT = W.sub(0), W.sub(2), W.sub(3)
    on_membrane = _dofs_on(WT, result, Marker.INTERFACE)

    def rest(x: fem.Function) -> None:
        """A flat membrane at its tension (the tension's own rows are singular at T = 0)."""
        x.x.array[on_membrane] = float(c.tension.value)

    bcs = [
        boundary_condition(Wv, result, [Marker.INLET], inlet_profile(Wv, c, result)),
        boundary_condition(Wv, result, [Marker.WALL, Marker.INTERFACE]),
        boundary_condition(Wu, result, [Marker.INLET, Marker.OUTLET, Marker.WALL]),
        boundary_condition(Wu.sub(0), result, [Marker.INTERFACE]),
        pin_dofs_off(WT, result, [Marker.INTERFACE]),
        _upstream_tension(WT, domain, c),
    ]
    return Discretisation(
        physics=physics, scales=scales, domain=domain, mesh=result, state=state, residual=R,
        bcs=bcs, coefficients=c, parts={"velocity": 0, "pressure": 1, "displacement": 2,
                                        "tension": 3},
        displacement=u, pressure_unit=p_unit, momentum=momentum, rest=rest,
    )


def _dofs_on(W_sub, result, marker) -> np.ndarray:
    V, to_W = W_sub.collapse()
    fdim = result.mesh.topology.dim - 1
    return np.asarray(to_W)[fem.locate_dofs_topological(V, fdim, result.facet_tags.find(marker))]


def _upstream_tension(WT, domain, c):
    """T = wall.tension at the membrane's upstream end, (-L/2, H) (re-set when it changes)."""
    V, _ = WT.collapse()
    x0, top = -domain.dims.L / 2, domain.dims.H
    dofs = fem.locate_dofs_geometrical(
        (WT, V), lambda x: np.isclose(x[0], x0) & np.isclose(x[1], top))
    g = fem.Function(V)

    def update():
        g.x.array[:] = float(c.tension.value)

    update()
    c.on_change(update)
    return fem.dirichletbc(g, dofs, WT)
