"""The monolithic ALE fluid-structure discretisation on the whole channel mesh.

Unknowns on every cell: velocity v (P2), fluid pressure p (P1), displacement u (P2: material in
the solid, mesh in the fluid), solid pressure pi (P1). Rows:
  psi (tests v): fluid momentum in the fluid + solid equilibrium in the solid. Sharing psi across
      the interface makes the traction balance exact without an interface integral.
  q   (tests p): continuity in the fluid.
  phi (tests u): mesh motion in the fluid + kinematics in the solid (v = 0 when steady,
      v = du/dt in time).
  r   (tests pi): incompressibility J = 1 in the solid (or J - 1 = -pi/kappa); absent for a
      Saint Venant-Kirchhoff wall, which has no pressure unknown.
p on solid-only dofs and pi on fluid-only dofs are fixed to 0. Where the membrane is clamped,
u = 0 and v = 0 (otherwise those psi-rows would have no unknown of their own).
"""

from __future__ import annotations

import ufl
from dolfinx import fem
from petsc4py import PETSc

from forms import fluid, loads, mesh_motion, solid
from fsi.discretisation import walls
from fsi.discretisation.history import TimeLevels
from fsi.discretisation.system import Discretisation
from fsi.fem.conditions import pin_dofs_outside
from fsi.fem.spaces import measures, mixed_space, p1, p2_vector
from geometry import Marker

# The mesh-motion rows share the interface dofs' phi-rows with the solid's kinematics v = 0.
# Being homogeneous in u, the extension is unchanged by a constant factor, so it is weighted
# down (solver.mesh_weight, 1e-9) until the kinematics dominate: the interface velocity it
# leaves is of that order (measured on the Couette case: errors proportional to the weight).


def build(domain, coefficients, physics, scales, scene) -> Discretisation:
    result = domain.mesh
    msh = result.mesh
    c = coefficients
    mixed = walls.has_pressure(scene)
    W = mixed_space(msh, [p2_vector(msh), p1(msh), p2_vector(msh)] + ([p1(msh)] * mixed))
    state = fem.Function(W)
    (v, p, u, pi), (psi, q, phi, r) = walls.split_state(state, ufl.TestFunction(W), scene)
    dx, ds = measures(result, scene.solver.quadrature_degree)
    dxF, dxS = dx(Marker.FLUID), dx(Marker.SOLID)
    # In time, u's rate is the mesh's velocity in the fluid and the wall's in the solid.
    time = TimeLevels(state, scene.time.scheme, scene.time.theta) if scene.transient else None
    rates = (time.rate(0), time.rate(2)) if time else None

    # Fluid. Its pressure unknown is in units of the viscous stress (eta_hat in stress units),
    # and continuity is weighted alike, so the Stokes block keeps its balance however small
    # the viscous stress is next to the solid's G (eta = 0.001 Pa s gives eta_hat ~ 1e-8).
    p_unit = float(c.eta.value)
    n = ufl.FacetNormal(msh)
    R, momentum = fluid_rows(v, p, psi, q, u, c, physics, domain, dxF, ds, n, p_unit, rates)
    R += mesh_motion_rows(u, phi, msh, scene, domain, dxF)

    # Solid.
    R += walls.wall_residual(u, pi, psi, r, c, scene, dxS)
    if time:
        R += solid.inertia(rates[0], psi, c.wall_inertia, dxS)
        R += solid.kinematics(v, rates[1], phi, dxS)
    else:
        R += solid.steady_kinematics(v, phi, dxS)
    R += loads.follower_pressure(u, psi, c.pe_load, n, ds(Marker.TOP))
    contact = walls.contact_of(scene, domain)
    R += walls.floor_contact(u, psi, c, contact, result)

    # The device's own conditions (inflow, no slip, held mesh; a Couette cell's lid ...).
    bcs = domain.device.conditions(W, result, c, domain, scene)
    bcs.append(pin_dofs_outside(W.sub(1), result, inside=Marker.FLUID, outside=Marker.SOLID))
    if mixed:
        bcs.append(pin_dofs_outside(W.sub(3), result, inside=Marker.SOLID,
                                    outside=Marker.FLUID))
    parts = {"velocity": 0, "pressure": 1, "displacement": 2}
    if mixed:
        parts["solid_pressure"] = 3
    return Discretisation(
        physics=physics, scales=scales, domain=domain, mesh=result, state=state, residual=R,
        bcs=bcs, coefficients=c, parts=parts, displacement=u, contact=contact,
        pressure_unit=p_unit,
        momentum=momentum, iterative="coupled", time=time,
    )


def fluid_rows(v, p, psi, q, u, c, physics, domain, dx, ds, n, p_unit=1.0, rates=None):
    """ALE Navier-Stokes (or Stokes) on dx with the fully developed outflow on ds(OUTLET);
    the pressure unknown is in units of p_unit. `rates`: (dv/dt, mesh velocity or None) in
    time, None when steady. Returns (residual, momentum), momentum(test) being the momentum
    residual for another test function (drag and lift)."""
    v_rate, w = rates if rates else (None, None)

    def momentum(test):
        R = fluid.viscous_momentum(v, p_unit * p, test, u, c.eta, dx)
        if physics.convection:
            R += fluid.convection(v, test, u, c.rho, dx, w)
        if v_rate is not None:
            R += fluid.acceleration(v_rate, test, u, c.rho, dx)
        return R

    R = momentum(psi) + fluid.continuity(v, p_unit * q, u, dx)
    p_out = c.poiseuille_drop(domain.removed_downstream)
    R += fluid.outflow(v, psi, c.eta, p_out, n, ds(Marker.OUTLET))
    if c.pressure_inlet:  # the inlet's fully developed flow holds the pressure asked for
        R += fluid.outflow(v, psi, c.eta, c.inlet_pressure_load, n, ds(Marker.INLET))
    return R, momentum


def mesh_motion_rows(u, phi, msh, scene, domain, dx):
    """The pseudo-solid extension of the wall's displacement into the fluid (on dx), weighted
    by solver.mesh_weight times the wall's cell area."""
    # Constants, not literals: the forms then do not depend on the mesh's resolution, and
    # a finer or coarser mesh of the same scene (a refinement sweep, the error estimate's
    # coarse solve) reuses the compiled forms instead of spending ~2 s in the JIT.
    area = fem.Constant(msh, PETSc.ScalarType(reference_cell_area(scene, domain)))
    weight = fem.Constant(msh, PETSc.ScalarType(scene.solver.mesh_weight))
    k = weight * area * mesh_motion.jacobian_stiffening(msh, area, scene.solver.stiffening)
    law, nu = scene.solver.mesh_motion, scene.solver.mesh_poisson_ratio
    if law == "hyperelastic":
        return mesh_motion.hyperelastic(u, phi, k, nu, dx)
    if law == "elastic":
        return mesh_motion.linear_elastic(u, phi, k, nu, dx)
    if law == "spine":
        return mesh_motion.spine(u, phi, k, dx)
    return mesh_motion.laplace(u, phi, k, dx)


def reference_cell_area(scene, domain) -> float:
    """The area scale of the wall's cells (scaled units): its thickness over membrane_cells."""
    h = domain.dims.t / scene.mesh.membrane_cells * 0.5**scene.mesh.refinement
    return h * h
