"""The channel with a wall of no meshed thickness: a tension membrane (wall.model =
'membrane', Luo & Pedley 1995) or an extensible beam (wall.model = 'beam', Luo & Pedley 2007).

Only the fluid is meshed: the wall is the fluid's INTERFACE boundary. Unknowns on the fluid
cells: velocity v, pressure p, mesh displacement u (on the wall: its position) and one scalar
of the wall, P2, meaningful on the wall only (fixed to 0 elsewhere): the membrane's tension T
or the beam's cross-section rotation theta. On the wall v = 0 (steady, no slip).
  membrane: u_x = 0 (its points move vertically: the shape is a graph over x, the tangential
      balance goes to T instead); u_y and T solve its balances; T = wall.tension upstream.
  beam: u and theta make its energy stationary under the fluid's load; clamped ends (u = 0,
      theta = 0); plane strain E' = E/(1 - nu^2), A = t, I = t^3/12, shear area 5/6 t.
The mesh-motion rows on the wall are weighted down as in the coupled solid
(fsi.discretisation.coupled).
"""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import fem

from forms import beam, fluid, membrane
from fsi.discretisation.coupled import fluid_rows, mesh_motion_rows
from fsi.discretisation.system import Discretisation
from fsi.fem.conditions import boundary_condition, on_facets, pin_dofs_off
from fsi.fem.inflow import inlet_profile
from fsi.fem.spaces import measures, mixed_space, p1, p2_vector
from fsi.fem.submesh import restrict
from geometry import Marker

# Quadrature of the beam's shear energy: two Gauss points per (quadratic) boundary facet,
# the reduced integration that keeps thin P2 beams from locking in shear.
SHEAR_QUADRATURE_DEGREE = 2


def build(domain, coefficients, physics, scales, scene) -> Discretisation:
    result = restrict(domain.mesh, Marker.FLUID)
    msh = result.mesh
    c = coefficients
    is_beam = scene.wall.model == "beam"
    p2 = fem.functionspace(msh, ("Lagrange", 2)).ufl_element()
    W = mixed_space(msh, [p2_vector(msh), p1(msh), p2_vector(msh), p2])
    state = fem.Function(W)
    w = ufl.TestFunction(W)
    v, p, u, s = ufl.split(state)  # s: the tension T, or the rotation theta
    psi, q, phi, chi = ufl.split(w)
    dx, ds = measures(result, scene.solver.quadrature_degree)
    N = ufl.FacetNormal(msh)

    p_unit = float(c.eta.value)  # as in coupled.py: p in units of the viscous stress
    R, momentum = fluid_rows(v, p, psi, q, u, c, physics, domain, dx, ds, N, p_unit)
    R += mesh_motion_rows(u, phi, msh, scene, domain, dx)
    f = membrane.load_from_fluid(fluid.cauchy_stress(v, p_unit * p, u, c.eta), c.pe_load, u, N)
    if is_beam:
        R += _beam_rows(state, w, u, s, phi, f, N, c, domain, result, ds)
    else:
        R += membrane.equilibrium(u, s, phi, chi, f, N, ds(Marker.INTERFACE))

    Wv, Wu, Ws = W.sub(0), W.sub(2), W.sub(3)
    bcs = [
        boundary_condition(Wv, result, [Marker.INLET], inlet_profile(Wv, c, result)),
        boundary_condition(Wv, result, [Marker.WALL, Marker.INTERFACE]),
        boundary_condition(Wu, result, [Marker.INLET, Marker.OUTLET, Marker.WALL]),
        pin_dofs_off(Ws, result, [Marker.INTERFACE]),
    ]
    rest = None
    if is_beam:
        bcs.append(_at_ends(Ws, domain, (-1, 1), lambda: 0.0, c))  # clamped: theta = 0
    else:
        bcs += [boundary_condition(Wu.sub(0), result, [Marker.INTERFACE]),
                _at_ends(Ws, domain, (-1,), lambda: float(c.tension.value), c)]
        on_wall = _dofs_on(Ws, result, Marker.INTERFACE)

        def rest(x: fem.Function) -> None:
            """A flat membrane at its tension (its rows are singular at T = 0)."""
            x.x.array[on_wall] = float(c.tension.value)

    return Discretisation(
        physics=physics, scales=scales, domain=domain, mesh=result, state=state, residual=R,
        bcs=bcs, coefficients=c, parts={"velocity": 0, "pressure": 1, "displacement": 2,
                                        "rotation" if is_beam else "tension": 3},
        displacement=u, pressure_unit=p_unit, momentum=momentum, rest=rest,
    )


def _beam_rows(state, w, u, theta, phi, f, N, c, domain, result, ds):
    t = domain.dims.t
    E_plane = 2 * c.G / (1 - c.nu)  # E / (1 - nu^2) with E = 2 G (1 + nu)
    EA, EI, GA = E_plane * t, E_plane * t**3 / 12, 5.0 / 6.0 * c.G * t
    ds_shear = ufl.Measure("ds", domain=result.mesh, subdomain_data=result.facet_tags,
                           metadata={"quadrature_degree": SHEAR_QUADRATURE_DEGREE})
    Pi = beam.energy(u, theta, membrane.tangent(N), EA, GA, EI, ds(Marker.INTERFACE),
                     ds_shear(Marker.INTERFACE))
    return ufl.derivative(Pi, state, w) - ufl.dot(f, phi) * ds(Marker.INTERFACE)


def _at_ends(Ws, domain, sides, value, c):
    """The wall's scalar fixed at its ends (-L/2, H) (side -1) and/or (L/2, H) (side 1), to
    value(), re-set whenever a coefficient changes."""
    V, _ = Ws.collapse()
    L, top = domain.dims.L, domain.dims.H
    dofs = fem.locate_dofs_geometrical(
        (Ws, V), lambda x: np.isclose(x[1], top) & np.any(
            [np.isclose(x[0], k * L / 2) for k in sides], axis=0))
    g = fem.Function(V)

    def update():
        g.x.array[:] = value()

    update()
    c.on_change(update)
    return fem.dirichletbc(g, dofs, Ws)


def _dofs_on(W_sub, result, marker) -> np.ndarray:
    V, to_W = W_sub.collapse()
    return np.asarray(to_W)[on_facets(V, result, [marker]).x.array > 0]
