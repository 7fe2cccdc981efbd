"""Off-screen pyvista pictures of a solved state: the deformed mesh coloured by the fluid
pressure and by the membrane's von Mises stress. Collective (the mesh is gathered to rank 0,
which renders); needs an X server, started with Xvfb when there is none."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import ufl
from dolfinx import fem, plot

from forms.solid import incompressible_neo_hookean_cauchy, von_mises, von_mises_plane_strain
from fsi.discretisation.system import Discretisation
from geometry import Marker


def _cell_values(disc: Discretisation, expr, marker: Marker, V0) -> np.ndarray:
    """Cell-wise (DG0) values of expr on the cells tagged marker, NaN elsewhere."""
    f = fem.Function(V0)
    f.interpolate(fem.Expression(expr, V0.element.interpolation_points()))
    values = f.x.array[V0.dofmap.list[:, 0]].copy()
    mask = np.ones(len(values), dtype=bool)
    mask[disc.mesh.cell_tags.find(marker)] = False
    values[mask] = np.nan
    return values


def _gathered_grid(disc: Discretisation, cell_data: dict):
    """The deformed P1 mesh of all ranks on rank 0, in mm, with the given cell data."""
    import pyvista

    msh = disc.mesh.mesh
    comm = msh.comm
    s = disc.scales
    V1 = fem.functionspace(msh, ("Lagrange", 1, (msh.geometry.dim,)))
    topology, cell_types, x = plot.vtk_mesh(V1)
    x = x.copy()
    u = disc.part("displacement")
    if u is not None:
        u1 = fem.Function(V1)
        u1.interpolate(u)
        x[:, : msh.geometry.dim] += u1.x.array.reshape(-1, msh.geometry.dim)
    x *= s.length * 1e3
    parts = comm.gather((topology, cell_types, x, cell_data), root=0)
    if comm.rank != 0:
        return None
    tops, types, xs, datas, offset = [], [], [], {k: [] for k in cell_data}, 0
    for top, ct, xx, data in parts:
        top = top.reshape(len(ct), -1).copy()  # per cell: vertex count, then vertices
        top[:, 1:] += offset
        tops.append(top.ravel())
        types.append(ct)
        xs.append(xx)
        offset += len(xx)
        for k in data:
            datas[k].append(data[k][: len(ct)])
    grid = pyvista.UnstructuredGrid(np.concatenate(tops), np.concatenate(types),
                                    np.concatenate(xs))
    for k, v in datas.items():
        grid.cell_data[k] = np.concatenate(v)
    return grid


def render(disc: Discretisation, folder: Path) -> list[Path]:
    """render_pressure.png and render_von_mises.png (those that apply) in folder."""
    msh = disc.mesh.mesh
    V0 = fem.functionspace(msh, ("DG", 0))
    s = disc.scales
    parts = ufl.split(disc.state)
    data = {}
    if disc.parts.get("pressure") is not None:
        p = parts[disc.parts["pressure"]] * disc.pressure_unit * s.stress
        data["pressure [Pa]"] = _cell_values(disc, p, Marker.FLUID, V0)
    if disc.parts.get("solid_pressure") is not None:
        u, pi = parts[disc.parts["displacement"]], parts[disc.parts["solid_pressure"]]
        # G's value on this mesh: a solid-only state lives on a submesh, and an Expression
        # refuses a coefficient of the parent mesh ("multiple domains").
        G = fem.Constant(msh, float(disc.coefficients.G.value))
        sigma = incompressible_neo_hookean_cauchy(u, pi, G)
        plane = msh.geometry.dim == 2
        vm = (von_mises_plane_strain(sigma, -pi) if plane else von_mises(sigma)) * s.stress
        data["von Mises stress [Pa]"] = _cell_values(disc, vm, Marker.SOLID, V0)
    grid = _gathered_grid(disc, data)
    if grid is None:
        return []
    import pyvista

    if not os.environ.get("DISPLAY"):
        pyvista.start_xvfb()
    d, L = disc.domain.dims, disc.domain.dims.L * s.length * 1e3
    box = [-L, L, -1.0, (d.H + d.t) * s.length * 1e3 + 1.0, -1.0, 1.0]
    three_d = msh.geometry.dim == 3
    # 3D: the outer surface of the whole device, in an isometric view.
    view = grid if three_d else grid.clip_box(box, invert=False)
    written = []
    for name, field in data.items():
        plotter = pyvista.Plotter(off_screen=True, window_size=(1600, 700))
        plotter.add_mesh(view, scalars=name, show_edges=True, edge_color="gray",
                         line_width=0.3, nan_color="lightgray",
                         scalar_bar_args={"title": name, "vertical": False})
        if three_d:
            plotter.view_isometric()
            plotter.camera.zoom(1.5)
        else:
            plotter.view_xy()
            plotter.enable_parallel_projection()
            plotter.camera.zoom(2.0)
        path = folder / f"render_{name.split(' [')[0].replace(' ', '_').lower()}.png"
        plotter.screenshot(str(path))
        plotter.close()
        written.append(path)
    return written
