"""The wall's constitutive law as the scene asks for it, shared by the coupled and the
solid-only discretisations."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import ufl
from dolfinx import fem
from petsc4py import PETSc

from forms import contact as forms_contact
from forms.contact import CONTACT_RAMP
from forms import loads, solid
from geometry import Marker, RoundedFloor
from fsi.scene.physics import wall_has_pressure


def has_pressure(scene) -> bool:
    """Whether the scene's wall has a pressure unknown pi (fsi.scene.physics)."""
    return wall_has_pressure(scene.wall.model)


def wall_residual(u, pi, psi, r, c, scene, dx, symmetric: bool = False):
    """Static equilibrium of the wall under its weight, plus the volume constraint of a
    mixed law; pi and r are None for a pure-displacement law.

    symmetric: the constraint enters with the opposite sign, so that the Jacobian of a wall
    alone is symmetric (the momentum rows hold -pi J F^-T, the constraint's derivative
    +J F^-T): the same solution and Newton iterates, and a factorisation (LDL^T) of about
    two thirds of LU's time and memory (measured at 400k dofs: docs/performance.md)."""
    if has_pressure(scene):
        P = solid.neo_hookean_piola(u, pi, c.G, isochoric=c.compliance is not None)
        R = solid.equilibrium(P, psi, dx, solid.Pairing(scene.wall.formulation))
        constraint = solid.volume_constraint(u, pi, r, dx, c.compliance)
        R += -constraint if symmetric else constraint
    else:
        P = solid.saint_venant_kirchhoff_piola(u, c.G, c.lam)
        R = solid.equilibrium(P, psi, dx, solid.Pairing(scene.wall.formulation))
    if scene.load.gravity or scene.sweep.parameter == "load.gravity":
        R += loads.body_force(c.weight(len(u)), psi, dx)
    return R


def split_state(state, test, scene, extra: int = 0):
    """(fields, tests) of a mixed state whose last part is pi when the law has one, with
    None in pi's place otherwise; `extra` parts after pi (or its place) follow it."""
    fields, tests = list(ufl.split(state)), list(ufl.split(test))
    if not has_pressure(scene):
        at = len(fields) - extra
        fields.insert(at, None)
        tests.insert(at, None)
    return fields, tests


# The contact's quadrature degree in 3D: measured on channel-3d's hexahedra (docs/valve.md),
# degree 4 lets a patch's nodes through to 0.71 of the gap at 40 kPa, 8 to 0.90; 12 holds
# them at 0.96-1.005 of it from 25 to 40 kPa (higher degrees: a ragged contact width).
CONTACT_DEGREE_3D = 12


@dataclass(frozen=True)
class Contact:
    """The floor the wall may touch (the plane last coordinate = 0, or a rounded duct's
    floor), in scaled units."""

    gap: float  # the distance held (scaled)
    stiffness: float  # the penalty, in units of G / gap
    quadrature_degree: int
    floor: Optional[RoundedFloor] = None

    @property
    def touching(self) -> float:
        """The distance below which the floor pushes: the gap plus half the ramp."""
        return self.gap * (1.0 + CONTACT_RAMP / 2.0)


def contact_of(scene, domain) -> Optional[Contact]:
    """The scene's contact, or None: a device with a floor, a meshed solid, a gap > 0."""
    if not (domain.device.floor and scene.wall.contact_gap > 0
            and scene.wall.model in ("neo-hookean", "saint-venant-kirchhoff")):
        return None
    degree = scene.wall.contact_quadrature_degree or (
        CONTACT_DEGREE_3D if domain.mesh.mesh.geometry.dim == 3
        else scene.solver.quadrature_degree)
    return Contact(gap=scene.wall.contact_gap * domain.dims.H,
                   stiffness=scene.wall.contact_stiffness, quadrature_degree=degree,
                   floor=domain.floor)


def contact_terms(u, c, contact: Contact, msh):
    """(pressure, normal) of the floor on the wall's underside as UFL expressions of the
    displacement u (restricted to a side on interior facets). Over a rounded floor the
    distance is the vertical one, to the floor below the deformed point, and the floor
    pushes along its own normal there (the distance is within cos(slope) >= 0.96 of the
    normal one on the demo's duct, W/H = 15)."""
    d = msh.geometry.dim
    x = ufl.SpatialCoordinate(msh)
    distance = x[d - 1] + u[d - 1]
    normal = ufl.as_vector([0.0] * (d - 1) + [1.0])
    if contact.floor is not None:
        y = x[1] + u[1]
        distance = distance - contact.floor.height(y)
        slope = contact.floor.slope(y)
        normal = ufl.as_vector([0.0, -slope, 1.0]) / ufl.sqrt(1.0 + slope * slope)
    k = fem.Constant(msh, PETSc.ScalarType(contact.stiffness / contact.gap))
    pressure = forms_contact.contact_pressure(distance, contact.gap, k * c.G,
                                              CONTACT_RAMP * contact.gap)
    return pressure, normal


def underside(result, u, contact: Contact):
    """(u as the underside needs it, the underside's measure): interior facets where the mesh
    holds the fluid too (u continuous there, so one side serves), exterior ones otherwise."""
    interior = Marker.FLUID in result.cell_tags.values
    measure = ufl.Measure("dS" if interior else "ds", domain=result.mesh,
                          subdomain_data=result.facet_tags,
                          metadata={"quadrature_degree": contact.quadrature_degree})
    return (u("+") if interior else u), measure(Marker.INTERFACE), interior


def floor_contact(u, psi, c, contact: Optional[Contact], result):
    """The floor's contact traction on the underside (Marker.INTERFACE), or 0 without one."""
    if contact is None:
        return 0
    u_s, dA, interior = underside(result, u, contact)
    psi_s = psi("+") if interior else psi
    return forms_contact.floor_contact(*contact_terms(u_s, c, contact, result.mesh), psi_s, dA)
