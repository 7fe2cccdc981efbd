"""The `fsi` command line: `fsi run SCENE.toml [--set key=value ...] [--out DIR]`,
`fsi plot DIR`, `fsi scene-keys`, `fsi indent CURVE.csv`, `fsi mesh SCENE.toml --out FILE.msh`.

Bad input ends with one line naming the key and value, exit code 2; a solve that fails says
why, keeps what it computed, and exits with 1."""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from mpi4py import MPI

from fsi import scene as scenes


def _logging(quiet: bool) -> None:
    root = logging.getLogger()
    root.handlers.clear()
    if MPI.COMM_WORLD.rank == 0:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("fsi: %(message)s"))
        root.addHandler(handler)
    else:
        root.addHandler(logging.NullHandler())
    root.setLevel(logging.WARNING if quiet else logging.INFO)


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="fsi", description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="solve a scene and write its results")
    r.add_argument("scene", type=Path, help="scene file (TOML)")
    r.add_argument("--set", dest="overrides", action="append", default=[],
                   metavar="KEY=VALUE", help="override a scene key (repeatable)")
    r.add_argument("--out", type=Path, default=None,
                   help="output folder (default: results/<scene name>)")
    r.add_argument("--resume", type=Path, default=None, metavar="DIR",
                   help="continue the interrupted run of this scene in DIR (implies --out DIR)")
    r.add_argument("--no-fields", action="store_true", help="do not write VTX field files")
    r.add_argument("--render", action="store_true",
                   help="also write pyvista pictures of the deformed mesh (pressure, von Mises)")
    r.add_argument("--quiet", action="store_true", help="only warnings and errors")
    sub.add_parser("scene-keys", help="list every scene key with unit, default and meaning")
    ind = sub.add_parser("indent", help="Young's modulus from a nanoindentation curve "
                         "(Oliver-Pharr, Berkovich tip)")
    ind.add_argument("curve", type=Path, help="CSV with a depth and a load column, units in "
                     "the header, e.g. 'depth (nm),load (uN)'")
    ind.add_argument("--poisson", type=float, default=0.5, help="sample Poisson ratio (0.5)")
    ind.add_argument("--fit-fraction", type=float, default=0.5,
                     help="fit the unloading points above this fraction of P_max (0.5)")
    ind.add_argument("--out", type=Path, default=None,
                     help="JSON result (default: CURVE with .json); a scene can read it "
                     "through wall.youngs_modulus_from")
    me = sub.add_parser("mesh", help="write a scene's mesh (role-named groups) to a "
                        "gmsh file, a start for geometry.device = 'mesh-file'")
    me.add_argument("scene", type=Path, help="scene file (TOML)")
    me.add_argument("--set", dest="overrides", action="append", default=[],
                    metavar="KEY=VALUE", help="override a scene key (repeatable)")
    me.add_argument("--out", type=Path, required=True, help="gmsh file to write (.msh)")
    me.add_argument("--unit", type=float, default=1e-6,
                    help="metres per unit of the file's coordinates (default 1e-6: µm)")
    pl = sub.add_parser("plot", help="redraw a results folder's pictures without solving")
    pl.add_argument("folder", type=Path, help="a folder written by `fsi run`")
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.command == "scene-keys":
        from fsi.devices import DEVICES

        for key, unit, default, doc in scenes.describe_keys():
            print(f"{key:28s} [{unit}] default {default!r}: {doc}")
        for name, device in DEVICES.items():
            keys = ", ".join(f"geometry.{k}" for k in device.geometry_keys) or "no geometry keys"
            print(f"  geometry.device = {name!r}: {device.summary} (reads {keys})")
        return 0
    if args.command == "indent":
        return _indent(args)
    if args.command == "mesh":
        from fsi.devices.export import export_mesh

        _logging(quiet=False)  # a mesh larger than the memory free now is said
        try:
            if not args.unit > 0:
                raise scenes.SceneError(f"--unit {args.unit} must be > 0")
            export_mesh(scenes.load(args.scene, args.overrides), args.out, args.unit)
        except scenes.SceneError as err:
            if MPI.COMM_WORLD.rank == 0:
                print(f"fsi: error: {err}", file=sys.stderr)
            return 2
        if MPI.COMM_WORLD.rank == 0:
            print(f"{args.out} (coordinates in units of {args.unit:g} m: set "
                  f"geometry.mesh_unit = {args.unit:g})")
        return 0
    if args.command == "plot":
        if not (args.folder / "summary.json").exists():
            print(f"fsi: error: '{args.folder}' is not a results folder (no summary.json)",
                  file=sys.stderr)
            return 2
        from fsi.report.plots import plot_results

        if MPI.COMM_WORLD.rank == 0:
            for path in plot_results(args.folder):
                print(path)
        return 0
    _logging(args.quiet)
    log = logging.getLogger("fsi")
    try:
        from fsi.run import RunFailed, load_scene, run  # dolfinx imports: only when solving

        scene = load_scene(args.scene, args.overrides)  # checked against its device too
    except scenes.SceneError as err:
        if MPI.COMM_WORLD.rank == 0:
            print(f"fsi: error: {err}", file=sys.stderr)
        return 2

    if args.resume and args.out and args.out != args.resume:
        print(f"fsi: error: --out '{args.out}' and --resume '{args.resume}' differ",
              file=sys.stderr)
        return 2
    out = args.resume or args.out or Path("results") / args.scene.stem
    try:
        summary = run(scene, out, write_fields=not args.no_fields, render=args.render,
                      resume=args.resume is not None)
    except scenes.SceneError as err:
        if MPI.COMM_WORLD.rank == 0:
            print(f"fsi: error: {err}", file=sys.stderr)
        return 2
    except RunFailed as err:
        if MPI.COMM_WORLD.rank == 0:
            print(f"fsi: error: {err} (results so far in {out})", file=sys.stderr)
        return 1
    from fsi.report.observables import headline

    log.info("%s; %d dofs, %d Newton iterations, %.2f s. Results in %s", headline(summary),
             summary["dofs"], summary["newton_iterations"], summary["wall_time_s"], out)
    return 0


def _indent(args) -> int:
    import json

    from fsi.analysis.indentation import CurveError, oliver_pharr, read_curve

    if not 0 < args.poisson <= 0.5:
        print(f"fsi: error: --poisson {args.poisson} must be in (0, 0.5]", file=sys.stderr)
        return 2
    try:
        result = oliver_pharr(*read_curve(args.curve), poisson_ratio=args.poisson,
                              fit_fraction=args.fit_fraction)
    except CurveError as err:
        print(f"fsi: error: {err}", file=sys.stderr)
        return 2
    out = args.out or args.curve.with_suffix(".json")
    if MPI.COMM_WORLD.rank == 0:
        out.write_text(json.dumps(result.to_dict(), indent=2) + "\n")
        print(f"E = {result.youngs_modulus_Pa / 1e6:.4g} MPa (reduced modulus "
              f"{result.reduced_modulus_Pa / 1e6:.4g} MPa, S = {result.stiffness_N_per_m:.4g} "
              f"N/m, h_c = {result.contact_depth_m * 1e9:.4g} nm, fit exponent "
              f"{result.fit_exponent:.3f} on {result.fit_points} points). Written to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
