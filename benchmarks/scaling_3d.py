"""3D solver scaling: Krylov and Newton iterations against refinement, time and memory against
dofs, 1 against 2 MPI ranks, for the direct (MUMPS) and the iterative solver.

    scripts/fsi-env python benchmarks/scaling_3d.py [--quick] [--out results/scaling_3d]
                                    [--docs docs/performance.md] [--only "channel 8 kPa"]
    make scaling

Cases: the 3D membrane (demos/membrane_3d.toml, W = 3 mm, 10 kPa) on tetrahedra refined in its
plane and on the demo's own hexahedra (direct and block low-rank), and
the 3D channel (demos/channel_3d.toml), as it is (no chamber pressure) and with the membrane
pushed in by 8 kPa, direct and iterative (fsi/solve/coupled_split.py). Each case runs in its own
`mpirun -n N` process after an untimed warm-up solve on a tiny mesh (so JIT compilation is not
timed); peak memory is the sum over ranks of their maximum resident size. One timing per
case: on these machines single timings vary by 20-30 %. Prints a table, writes
scaling_3d.json; with --docs the table replaces the generated part of docs/performance.md.
"""

from __future__ import annotations

import argparse
import json
import re
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

MEMBRANE = ROOT / "demos" / "membrane_3d.toml"
# The membrane rows measure the P2/P1 tetrahedra (the iterative split's home ground): on the
# graded hexahedra that are now the default the split needs twice the Krylov iterations
# (docs/performance.md, 3D thin walls), and MUMPS's cost per dof is another table's.
TETS = {"mesh.cell_type": "tetrahedron"}
PLATE_TETS = {**TETS, "mesh.membrane_cells": 2}  # two layers through t, as measured
CHANNEL = ROOT / "demos" / "channel_3d.toml"
# The channel rows too: tetrahedra with 0.1 mm cells over the membrane (the channel's
# hexahedra are measured in docs/channel_3d.md).
COARSER = {"mesh.plane_cells": 5, "mesh.membrane_cells": 1, **TETS}
ITERATIVE = {"solver.linear_solver": "iterative"}
PUSHED = {"load.external_pressure": 8e3}
BOOMER_VELOCITY = {"solver.petsc": {"rows_fieldsplit_fluid_fieldsplit_v_pc_type": "hypre"}}
FINER = {"mesh.plane_cells": 10, "mesh.fluid_cells": 4, "mesh.membrane_cells": 2, **TETS}
FINEST = {"mesh.plane_cells": 15, "mesh.fluid_cells": 6, "mesh.membrane_cells": 3, **TETS}
# 303k dofs: the largest both solvers fit here (MUMPS about 11 GB).
LARGE = {"mesh.plane_cells": 18, "mesh.fluid_cells": 7, "mesh.membrane_cells": 3, **TETS}
# 456k dofs: the iterative solver about 8 GB (MUMPS, about twice that, failed in its one run).
LARGER = {"mesh.plane_cells": 20, "mesh.fluid_cells": 8, "mesh.membrane_cells": 4, **TETS}
# (name, scene, overrides, ranks)
CASES = (
    [(f"membrane, {n} plane cells, direct", MEMBRANE, {"mesh.plane_cells": n, **PLATE_TETS}, r)
     for n in (4, 8, 16, 32) for r in (1, 2)]
    + [(f"membrane, {n} plane cells, iterative", MEMBRANE,
        {"mesh.plane_cells": n, **ITERATIVE, **PLATE_TETS}, r)
       for n, r in ((4, 1), (8, 1), (16, 1), (8, 2))]
    + [(f"channel, {mesh}, direct", CHANNEL, overrides, r)
       for mesh, overrides in (("0.1 mm cells", COARSER), ("0.05 mm cells", FINER))
       for r in (1, 2)]
    # The coupled problem proper: the membrane pushed 25 um into the channel (8 kPa).
    + [(f"channel 8 kPa, {mesh}, {solver}", CHANNEL,
        {**PUSHED, **overrides, **({} if solver == "direct" else ITERATIVE)}, r)
       for mesh, overrides, runs in (
           ("0.1 mm cells", COARSER, ((s, r) for s in ("direct", "iterative") for r in (1, 2))),
           ("0.05 mm cells", FINER, (("direct", 1), ("iterative", 1), ("iterative", 2))),
           ("0.033 mm cells", FINEST, (("direct", 1), ("iterative", 1))),
           ("0.028 mm cells", LARGE, (("direct", 1), ("iterative", 1))),
           ("0.025 mm cells", LARGER, (("iterative", 1),)))
       for solver, r in runs]
    # The channel's own graded hexahedra (Q2/Q1): the demo's mesh and ones two and three times
    # as fine in plane and across H. There the AMG on the fluid's velocity is what limits the
    # split (fsi/solve/coupled_split.py), so BoomerAMG there too (the README's choice for
    # hexahedra at low Re).
    + [(f"channel 8 kPa, hexahedra, {mesh}, {solver}", CHANNEL,
        {**PUSHED, **overrides, **({} if solver == "direct" else ITERATIVE),
         **(BOOMER_VELOCITY if "BoomerAMG" in solver else {})}, 1)
       for mesh, overrides in (("demo's 3 plane cells", {}),
                               ("6 plane cells", {"mesh.plane_cells": 6, "mesh.fluid_cells": 4}),
                               ("9 plane cells", {"mesh.plane_cells": 9, "mesh.fluid_cells": 6}))
       for solver in ("direct", "iterative", "iterative (BoomerAMG velocity)")]
)
# The demo's own mesh (power-graded hexahedra, 55k dofs), where the field split does not
# converge (docs/performance.md): MUMPS exact, and its block low-rank factors under GMRES
# (the README's recipe for large walls; at 400k dofs measured in docs/performance.md).
LOW_RANK = {"solver.petsc": {"ksp_type": "gmres", "ksp_rtol": 1e-10, "ksp_max_it": 200,
                             "mat_mumps_icntl_35": 2, "mat_mumps_cntl_7": 1e-4}}
CASES += ([("membrane, demo's hexahedra, direct", MEMBRANE, {}, r) for r in (1, 2)]
          + [("membrane, demo's hexahedra, low-rank", MEMBRANE, LOW_RANK, 1)])
QUICK = [c for c in CASES if "4 plane" in c[0] and c[3] == 1] + [
    (f"channel 8 kPa, coarse, {solver}", CHANNEL,
     {**PUSHED, **TETS, "mesh.plane_cells": 2, "mesh.fluid_cells": 1, "mesh.membrane_cells": 1,
      **({} if solver == "direct" else ITERATIVE)}, 1) for solver in ("direct", "iterative")]
# The largest 3D problem solved here (its own row; about 4 minutes and 7 GB).
LARGEST = ("membrane, 48 plane cells, direct", MEMBRANE, {"mesh.plane_cells": 48, **PLATE_TETS}, 1)


def measure(scene_file: Path, overrides: dict) -> dict:
    """One case in this (MPI) process: an untimed warm-up, then one timed build and solve."""
    from mpi4py import MPI

    from fsi import scene as scenes
    from fsi.report.observables import observables
    from fsi.solve import build, solve_scene

    comm = MPI.COMM_WORLD
    scene = scenes.apply_overrides(scenes.load(scene_file), overrides)
    warm = {"mesh.plane_cells": 2, "mesh.fluid_cells": 1, "mesh.membrane_cells": 1}
    solve_scene(build(scenes.apply_overrides(scene, warm)))
    comm.barrier()
    t0 = time.perf_counter()
    solver = build(scene)
    comm.barrier()
    t1 = time.perf_counter()
    steps = []
    solver.problem.snes.setMonitor(
        lambda snes, it, norm: steps.append(snes.getKSP().getIterationNumber()) if it else None)
    solve_scene(solver)
    comm.barrier()
    t2 = time.perf_counter()
    obs = observables(solver.disc)
    memory = comm.allreduce(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
    pc = solver.problem.snes.getKSP().getPC().getType()
    return {"ranks": comm.size, "dofs": solver.dofs, "build_s": t1 - t0, "solve_s": t2 - t1,
            "newton_steps": len(steps), "krylov_per_newton_step": steps,
            # MUMPS's LU, or its LDL^T where the Jacobian is symmetric (a static wall alone).
            "factorisation": {"lu": "LU", "cholesky": "LDLᵀ"}.get(pc, pc),
            "peak_memory_mb": memory, "kb_per_dof": memory * 1024 / solver.dofs,
            "max_deflection": obs["max_deflection"],
            # The channel's membrane bulges out: its largest outward deflection.
            "outward_deflection": obs["max_outward_deflection"],
            "pressure_drop": obs["pressure_drop"]}


def _child(scene_file: Path, overrides: dict, ranks: int) -> dict:
    cmd = ["mpirun", "-n", str(ranks), sys.executable, __file__, "--child", str(scene_file),
           json.dumps(overrides)]
    run = subprocess.run(cmd, capture_output=True, text=True)
    if run.returncode:  # say why (the traceback's last lines), not only that it failed
        sys.exit(f"{' '.join(cmd[-2:])} failed: " + " | ".join(run.stderr.splitlines()[-3:]))
    out = run.stdout
    # The last JSON line (PETSc may print its warnings about unused options after it).
    return json.loads([line for line in out.splitlines() if line.startswith("{")][-1])


def _deflection(row: dict) -> str:
    """The deflection a row reports: into the channel (the plate), or outward (the channel's
    membrane, which the flow's pressure pushes out)."""
    pushed_in = row["overrides"].get("load.external_pressure", 0) > 0
    channel = row["scene"].endswith("channel_3d.toml")
    return "outward_deflection" if channel and not pushed_in else "max_deflection"


def _gap(row: dict, other: dict) -> float:
    """The larger relative difference of the deflection and the pressure drop (if any)."""
    keys = [_deflection(row)] + (["pressure_drop"] if other.get("pressure_drop") else [])
    return max(abs(row[k] / other[k] - 1) for k in keys)


def table(rows: list[dict]) -> str:
    lines = ["| case | ranks | dofs | Newton steps | Krylov its per step (mean, max) | "
             "solve (s) | peak memory (MB) | kB/dof | deflection (µm) | vs 1 rank | vs direct |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        its = r["krylov_per_newton_step"]
        krylov = (f"{sum(its) / len(its):.0f}, {max(its)}" if its and max(its) > 1
                  else f"– ({r.get('factorisation', 'LU')})")
        lines.append(
            f"| {r['case']} | {r['ranks']} | {r['dofs']} | {r['newton_steps']} | {krylov} | "
            f"{r['solve_s']:.1f} | {r['peak_memory_mb']:.0f} | {r['kb_per_dof']:.1f} | "
            f"{r[_deflection(r)] * 1e6:.4f} | {r.get('vs_one_rank', '')} | "
            f"{r.get('vs_direct', '')} |")
    return "\n".join(lines)


def _compare(rows: list[dict]) -> None:
    """Each row against the 1-rank run of its case and the direct run of its mesh."""
    for r in rows:
        one = next((o for o in rows if o["case"] == r["case"] and o["ranks"] == 1), None)
        if one is not None and r["ranks"] > 1:
            r["vs_one_rank"] = f"{abs(r[_deflection(r)] / one[_deflection(r)] - 1):.1e}"
        # Its name with the solver's label (the last part) read as "direct".
        solver = re.search(r"(iterative|low-rank).*$", r["case"])
        direct = next((o for o in rows if solver and o["ranks"] == 1
                       and o["case"] == r["case"][:solver.start()] + "direct"), None)
        if direct is not None:
            r["vs_direct"] = f"{_gap(r, direct):.1e}"


def main(out: str = "results/scaling_3d", docs: str | None = None, quick: bool = False,
         largest: bool = True, only: str | None = None) -> dict:
    """Run the cases (with `only`, those whose name contains it, the others kept from the
    last scaling_3d.json in `out`)."""
    cases = QUICK if quick else CASES + ([LARGEST] if largest else [])
    out_dir = Path(out)
    kept = {}
    if only:
        previous = json.loads((out_dir / "scaling_3d.json").read_text())["cases"]
        kept = {(r["case"], r["ranks"]): r for r in previous}
    rows = []
    for name, scene_file, overrides, ranks in cases:
        if only and only not in name:
            if (name, ranks) in kept:
                rows.append(kept[(name, ranks)])
            continue
        r = {"case": name, "scene": str(scene_file.relative_to(ROOT)), "overrides": overrides,
             **_child(scene_file, overrides, ranks)}
        rows.append(r)
        print(f"  {name:40s} n={ranks} {r['dofs']:7d} dofs  solve {r['solve_s']:7.1f} s  "
              f"{r['peak_memory_mb']:6.0f} MB", flush=True)
    _compare(rows)
    text = table(rows)
    print(text)
    out_dir.mkdir(parents=True, exist_ok=True)
    result = {"cases": rows}
    (out_dir / "scaling_3d.json").write_text(json.dumps(result, indent=2) + "\n")
    if docs:
        from fsi.report.scripts import replace_generated

        replace_generated(Path(docs), "scaling", text)
    return result


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--out", default="results/scaling_3d")
    p.add_argument("--docs", default=None)
    p.add_argument("--quick", action="store_true")
    p.add_argument("--no-largest", action="store_true")
    p.add_argument("--only", help="rerun the cases whose name contains this; keep the others "
                                  "from the last scaling_3d.json in --out")
    p.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    a = p.parse_args()
    if a.child:
        from mpi4py import MPI

        result = measure(Path(a.child[0]), json.loads(a.child[1]))
        if MPI.COMM_WORLD.rank == 0:
            print(json.dumps(result))
    else:
        main(a.out, a.docs, a.quick, not a.no_largest, a.only)
