"""Published reference values the tests, the validation report and the benchmarks compare
with, kept once.

Turek & Hron (2006): per case, quantity -> (value, relative tolerance at the demo meshes);
ux(A) of FSI1 is small, hence its 3 %. Lengths in m, forces in N per unit depth.
"""

TUREK_HRON = {
    "csm1": {"displacement_A_x": (-7.187e-3, 0.01), "displacement_A_y": (-6.610e-2, 0.01)},
    "cfd1": {"drag": (14.29, 0.01), "lift": (1.119, 0.01)},
    "fsi1": {"displacement_A_x": (2.27e-5, 0.03), "displacement_A_y": (8.209e-4, 0.01),
             "drag": (14.295, 0.01), "lift": (0.7638, 0.01)},
}

# The Turek-Hron mesh series of the report and the benchmark: (mesh.membrane_cells,
# mesh.fluid_cells, mesh.refinement); the demo scenes use TUREK_HRON_DEMO_MESH.
TUREK_HRON_DEMO_MESH = (16, 10, 0)
TUREK_HRON_MESHES = [(4, 10, 0), (8, 10, 0), TUREK_HRON_DEMO_MESH, (16, 20, 0), (8, 20, 1)]
