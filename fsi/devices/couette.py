"""The Couette cell (Gkanis & Kumar 2003; the paper's Appendix C1): a fluid layer H sheared by
a lid at fluid.inlet_velocity over a neo-Hookean layer t clamped at its base, length L. The
layer's ends are free, or held at the exact simple shear of an infinite layer
(geometry.layer_ends = 'simple-shear')."""

from __future__ import annotations

import numpy as np
from dolfinx import fem
from mpi4py import MPI

from fsi.devices.base import Device, Domain, scaled_dims, size_factor
from fsi.devices.sizes import Cells, lengths_in, triangles
from fsi.fem.conditions import boundary_condition
from fsi.fem.inflow import inlet_profile
from fsi.scene import Scene
from fsi.scene.physics import Scales
from geometry import Marker, build_couette_2d


def build(scene: Scene, scales: Scales, comm: MPI.Comm) -> Domain:
    dims = scaled_dims(scene, scales)
    h = dims.t / scene.mesh.membrane_cells * size_factor(scene)
    return Domain(DEVICE, dims, build_couette_2d(dims.L, dims.H, dims.t, h, comm))


def cells(scene: Scene) -> Cells:
    """build_couette_2d's uniform triangles."""
    dims = scaled_dims(scene, lengths_in(scene.geometry.H))
    h = dims.t / scene.mesh.membrane_cells * size_factor(scene)
    return Cells(fluid=triangles(dims.L * dims.H, h), solid=triangles(dims.L * dims.t, h),
                 kind="triangle", smallest=h / max(dims.L, dims.H + dims.t))


def conditions(W, result, c, domain: Domain, scene: Scene) -> list:
    """Couette flow v_x = U y enters and leaves, the lid (y = 1) slides at U, the layer's base
    is clamped. The fluid's end nodes slide horizontally (u_y = 0), so the layer's top corners
    follow the layer; with layer_ends = 'simple-shear' the layer's ends are held at the exact
    shear x = X + Gamma (Y + t), Gamma = eta U / G (scaled, H = 1), as an infinite layer's."""
    Wv, Wu = W.sub(0), W.sub(2)
    bcs = [
        boundary_condition(Wv, result, [Marker.INLET, Marker.OUTLET, Marker.LID],
                           inlet_profile(Wv, c, shape=lambda x: x[1])),
        _pressure_level(W.sub(1), domain),
        boundary_condition(Wv, result, [Marker.CLAMP]),
        boundary_condition(Wu, result, [Marker.LID, Marker.CLAMP]),
        boundary_condition(Wu.sub(1), result, [Marker.INLET, Marker.OUTLET]),
    ]
    if scene.geometry.layer_ends == "simple-shear":
        V, _ = Wu.collapse()
        held = fem.Function(V)
        t = domain.dims.t

        def update():
            gamma = float(c.eta.value) * c.inflow_value() / float(c.G.value)
            held.interpolate(lambda x: np.vstack([gamma * (x[1] + t), 0.0 * x[0]]))

        update()
        c.on_change(update)
        bcs += [boundary_condition(Wu, result, [Marker.SIDE], held),
                boundary_condition(Wv, result, [Marker.SIDE])]
    return bcs


def _pressure_level(Wp, domain: Domain):
    """p = 0 at the lid's downstream corner (L, H). The Couette cell's fluid has velocity
    conditions all round, and with the layer's ends held the incompressible layer is confined:
    a uniform pressure in both (p = pi = const) would be a null vector of the Jacobian."""
    V, _ = Wp.collapse()
    L, H = domain.dims.L, domain.dims.H
    dofs = fem.locate_dofs_geometrical((Wp, V),
                                       lambda x: np.isclose(x[0], L) & np.isclose(x[1], H))
    return fem.dirichletbc(fem.Function(V), dofs, Wp)


DEVICE = Device(
    name="couette",
    summary="a fluid layer H sheared by a lid at fluid.inlet_velocity over a solid layer t, "
            "length L (geometry.layer_ends: free or simple-shear)",
    build=build,
    geometry_keys=("H", "L", "t", "layer_ends"),
    mesh_keys=(),
    roles=(Marker.FLUID, Marker.SOLID, Marker.INLET, Marker.OUTLET, Marker.LID,
           Marker.INTERFACE, Marker.CLAMP, Marker.SIDE),
    # The lid drives the flow through the coupled system's conditions; a rigid layer would
    # need conditions of its own (not built).
    wall_models=("neo-hookean", "saint-venant-kirchhoff"),
    conditions=conditions,
    cells=cells,
    # The layer's simple shear and the Couette flow are in the P2 spaces: two meshes agree
    # to rounding, and the estimate is ~0 whatever the order.
    order=2.0,
)
