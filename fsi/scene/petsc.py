"""solver.petsc checked when the scene is read, before anything is built: PETSc's own keys
(letters, digits and '_', no leading '-'), each a string, a number or a boolean; a key whose
value PETSc reads as a number given one; a *_type key one of the types PETSc has.

The type lists are petsc4py's, imported only when a scene has such a key: the import takes
0.26-0.30 s (measured here, against 0.03 s for the whole of fsi.scene), and a solve imports it
anyway. What these checks cannot see (a type PETSc lists but was built without, a value out of
range) PETSc refuses when the solver is set up, named there (fsi.solve.options).
"""

from __future__ import annotations

import math
import re

_KEY = re.compile(r"[A-Za-z0-9_]+")

# Line searches of PETSc 3.22 (petscsnes.h; petsc4py 3.22 has no SNESLineSearch class).
# tests/test_bad_input.py checks that PETSc takes every one.
LINE_SEARCHES = ("basic", "bt", "cp", "l2", "ncglinear", "nleqerr", "none", "shell")

# Keys PETSc reads as numbers end in these; a value may also be a string PETSc reads as one
# ("1e-6", or one of its words: DEFAULT, DECIDE, ...).
REAL_ENDINGS = ("_rtol", "_atol", "_stol", "_divtol")
INTEGER_ENDINGS = ("_max_it", "_max_funcs", "_restart", "_levels", "_coarse_eq_limit")
_MUMPS = re.compile(r"mat_mumps_(i?)cntl_\d+$")  # ICNTL(i) integers, CNTL(i) reals
_WORDS = {"DEFAULT", "DECIDE", "DETERMINE", "CURRENT", "UNLIMITED", "INFINITY", "-INFINITY"}


def _kind(key: str) -> str | None:
    mumps = _MUMPS.search(key)
    if mumps:
        return "an integer" if mumps.group(1) else "a number"
    if key.endswith(INTEGER_ENDINGS):
        return "an integer"
    return "a number" if key.endswith(REAL_ENDINGS) else None


def _reads_as(value, kind: str) -> bool:
    integer = kind == "an integer"
    if isinstance(value, str):
        if value.upper().replace("PETSC_", "") in _WORDS:
            return True
        try:
            int(value) if integer else float(value)
        except ValueError:
            return False
        return True
    return not isinstance(value, bool) and isinstance(value, int if integer else (int, float))


def _names(kind) -> tuple[str, ...]:
    """A petsc4py type class's names (its str attributes), or an integer enum's member names
    lower-cased (how PETSc's options spell them)."""
    members = {k: v for k, v in vars(kind).items() if not k.startswith("_")}
    if all(isinstance(v, int) for v in members.values()):
        return tuple(sorted(k.lower() for k in members))
    return tuple(sorted(v for v in members.values() if isinstance(v, str)))


def type_choices() -> dict[str, tuple[str, tuple[str, ...]]]:
    """key ending -> (what PETSc calls it, its types); a key takes the first ending it has."""
    from petsc4py import PETSc

    return {
        "pc_factor_mat_solver_type": ("solver package (MatSolverType)",
                                      _names(PETSc.Mat.SolverType)),
        "pc_fieldsplit_schur_fact_type": ("Schur factorisation",
                                          _names(PETSc.PC.FieldSplitSchurFactType)),
        "pc_fieldsplit_type": ("field split (PCCompositeType)", _names(PETSc.PC.CompositeType)),
        "snes_linesearch_type": ("SNES line search", LINE_SEARCHES),
        "snes_type": ("SNES", _names(PETSc.SNES.Type)),
        "ksp_type": ("KSP", _names(PETSc.KSP.Type)),
        "pc_type": ("PC", _names(PETSc.PC.Type)),
    }


def _ends(key: str, ending: str) -> bool:
    return key == ending or key.endswith("_" + ending)


def check(table: dict) -> str | None:
    """What is wrong with a solver.petsc table, in words that follow "scene key 'solver.petsc'
    = {...}: "; None if nothing is."""
    for key, value in table.items():
        if key.startswith("-"):
            return f"key {key!r}: give PETSc's key without the leading '-'"
        if not _KEY.fullmatch(key):
            return f"key {key!r}: PETSc's keys are letters, digits and '_'"
        said = f"option {key!r} = {value!r}"
        if isinstance(value, dict):
            return f"{said} is a nested table: an option's value is a string, number or boolean"
        if not isinstance(value, (str, int, float)) or (isinstance(value, float)
                                                         and math.isnan(value)):
            return f"{said}: an option's value is a string, number or boolean"
        kind = _kind(key)
        if kind and not _reads_as(value, kind):
            return f"{said}: PETSc reads it as {kind}"
    typed = [key for key in table if key.endswith("_type")]
    if typed:
        choices = type_choices()
        for key in typed:
            ending = next((e for e in choices if _ends(key, e)), None)
            if ending is None:
                continue  # a type PETSc checks itself at set-up
            what, names = choices[ending]
            value = table[key]
            # Type names are case-sensitive in PETSc; enumerations (the field splits') not.
            if isinstance(value, str) and ending.startswith("pc_fieldsplit"):
                value = value.lower()
            if value not in names:
                return (f"option {key!r} = {table[key]!r} is not a {what} type (PETSc has "
                        f"{', '.join(names)})")
    return None
