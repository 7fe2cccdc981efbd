"""Submeshes of a tagged mesh (the fluid or the wall alone) with their tags carried over."""

from __future__ import annotations

import numpy as np
from dolfinx import mesh as dmesh

from geometry import Marker, MeshResult


def restrict(result: MeshResult, cell_marker: Marker) -> MeshResult:
    """The submesh of the cells tagged cell_marker, with cell and facet tags carried over."""
    msh = result.mesh
    tdim = msh.topology.dim
    cells = result.cell_tags.find(cell_marker)
    sub, cell_map, vertex_map, _ = dmesh.create_submesh(msh, tdim, cells)

    sub_cells = np.arange(len(cell_map), dtype=np.int32)
    cell_tags = dmesh.meshtags(sub, tdim, sub_cells, np.full(len(cell_map), int(cell_marker),
                                                                dtype=np.int32))

    # Match facets by their (parent) vertices.
    msh.topology.create_connectivity(tdim - 1, 0)
    sub.topology.create_connectivity(tdim - 1, 0)
    sub.topology.create_connectivity(tdim - 1, tdim)
    sub.topology.create_connectivity(tdim, tdim)
    parent_f2v = msh.topology.connectivity(tdim - 1, 0)
    tagged = {
        tuple(sorted(parent_f2v.links(f))): v
        for f, v in zip(result.facet_tags.indices, result.facet_tags.values)
    }
    sub_f2v = sub.topology.connectivity(tdim - 1, 0)
    n_sub_facets = sub.topology.index_map(tdim - 1).size_local + sub.topology.index_map(
        tdim - 1
    ).num_ghosts
    idx, vals = [], []
    for f in range(n_sub_facets):
        key = tuple(sorted(vertex_map[sub_f2v.links(f)]))
        if key in tagged:
            idx.append(f)
            vals.append(tagged[key])
    order = np.argsort(idx)
    facet_tags = dmesh.meshtags(
        sub, tdim - 1, np.asarray(idx, dtype=np.int32)[order],
        np.asarray(vals, dtype=np.int32)[order],
    )
    return MeshResult(sub, cell_tags, facet_tags)
