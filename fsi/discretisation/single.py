"""Single-physics discretisations, used when the scene does not need the other field.

No flow: the fluid is at rest at the outlet pressure (gauge 0), so it exerts no traction and
only the membrane is solved. Rigid wall: only the fluid is solved, on a mesh that does not move.
Both live on the matching part of the full channel mesh, so they agree with the coupled solve.
In time, the solid alone gains its velocity as an unknown (the last part, `wall_velocity`),
with its inertia and kinematics.
"""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import fem

from forms import loads, solid
from fsi.discretisation import walls
from fsi.discretisation.coupled import fluid_rows
from fsi.discretisation.history import TimeLevels
from fsi.discretisation.system import Discretisation
from fsi.fem.conditions import boundary_condition, mirror_conditions
from fsi.fem.inflow import inlet_conditions
from fsi.fem.spaces import measures, mixed_space, p1, p2_vector
from fsi.fem.submesh import restrict
from geometry import Marker


def _taylor_hood_on(domain, part: Marker, scene):
    """The part's submesh with a P2 vector / P1 scalar mixed space, its state and measures."""
    result = restrict(domain.mesh, part)
    msh = result.mesh
    W = mixed_space(msh, [p2_vector(msh), p1(msh)])
    state = fem.Function(W)
    dx, ds = measures(result, scene.solver.quadrature_degree)
    return result, W, state, ufl.TestFunction(W), dx, ds, ufl.FacetNormal(msh)


def build_solid(domain, coefficients, physics, scales, scene) -> Discretisation:
    result = restrict(domain.mesh, Marker.SOLID)
    msh = result.mesh
    mixed = walls.has_pressure(scene)
    moving = scene.transient
    # One part without pi; in time the wall's velocity last.
    W = mixed_space(msh, [p2_vector(msh)] + [p1(msh)] * mixed + [p2_vector(msh)] * moving)
    state = fem.Function(W)
    dx, ds = measures(result, scene.solver.quadrature_degree)
    n = ufl.FacetNormal(msh)
    c = coefficients
    test = ufl.TestFunction(W)
    fields, tests = walls.split_state(state, test, scene, extra=moving)
    (u, pi), (phi, r) = fields[:2], tests[:2]
    contact = walls.contact_of(scene, domain)
    # A static wall in the nominal pairing is the stationary point of an energy (the stored
    # one, the follower pressure's on edges held fixed, a flat floor's penalty), so its
    # Jacobian is symmetric once the constraint is signed to match (tested to round-off).
    # Carvalho's transposed pairing, the kinematics of a moving wall and a rounded floor's
    # push (along its normal, by the vertical distance: 5e-7 off symmetric) are not.
    symmetric = (not moving
                 and solid.Pairing(scene.wall.formulation) is solid.Pairing.NOMINAL
                 and (contact is None or contact.floor is None))
    R = walls.wall_residual(u, pi, phi, r, c, scene, dx, symmetric=symmetric)
    time = TimeLevels(state, scene.time.scheme, scene.time.theta) if moving else None
    if time:
        velocity = 1 + mixed
        R += solid.inertia(time.rate(velocity), phi, c.wall_inertia, dx)
        R += solid.kinematics(fields[2], time.rate(0), tests[2], dx)
    R += loads.follower_pressure(u, phi, c.pe_load, n, ds(Marker.TOP))
    R += walls.floor_contact(u, phi, c, contact, result)
    if scene.load.underside_pressure or scene.sweep.parameter == "load.underside_pressure":
        # n is the solid's outward normal: on the underside it points into the channel.
        R += loads.follower_pressure(u, phi, c.underside_load, n, ds(Marker.INTERFACE))
    held = [W.sub(0)] + ([W.sub(1 + mixed)] if moving else [])  # displacement (velocity)
    bcs = [boundary_condition(V, result, [Marker.CLAMP]) for V in held]
    if domain.half_width:
        bcs += mirror_conditions(held, result)
    parts = {"displacement": 0, "solid_pressure": 1} if mixed else {"displacement": 0}
    if moving:
        parts["wall_velocity"] = 1 + mixed
    return Discretisation(
        physics=physics, scales=scales, domain=domain, mesh=result, state=state, residual=R,
        bcs=bcs, coefficients=c, parts=parts, displacement=u, contact=contact,
        iterative="solid" if mixed and not moving else None, time=time, symmetric=symmetric,
    )


def build_fluid(domain, coefficients, physics, scales, scene) -> Discretisation:
    result, W, state, w, dx, ds, n = _taylor_hood_on(domain, Marker.FLUID, scene)
    c = coefficients
    v, p = ufl.split(state)
    psi, q = ufl.split(w)
    u = fem.Constant(result.mesh, np.zeros(result.mesh.geometry.dim))  # the mesh does not move
    time = TimeLevels(state, scene.time.scheme, scene.time.theta) if scene.transient else None
    rates = (time.rate(0), None) if time else None
    R, momentum = fluid_rows(v, p, psi, q, u, c, physics, domain, dx, ds, n, rates=rates)
    Wv = W.sub(0)
    bcs = inlet_conditions(Wv, result, c, domain.half_width) + [
        boundary_condition(Wv, result, [Marker.WALL, Marker.OBSTACLE, Marker.INTERFACE]),
    ]
    if domain.half_width:
        bcs += mirror_conditions([Wv], result)
    return Discretisation(
        physics=physics, scales=scales, domain=domain, mesh=result, state=state, residual=R,
        bcs=bcs, coefficients=c, parts={"velocity": 0, "pressure": 1}, momentum=momentum,
        time=time,
    )
