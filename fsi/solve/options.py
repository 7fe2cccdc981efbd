"""A problem's PETSc options in PETSc's one process-wide database, kept only while needed.

Whatever is left in that database when PETSc finalises and was never read is dumped at exit
("WARNING! There are options you set that were not used!", one "Option left" line each). A
NonlinearProblem puts its options under its own prefix, and they are removed
- after its first solve: by then PETSc has read every one it reads (SNES, KSP and PC set-up,
  MUMPS its ICNTLs at the first factorisation, the field splits their blocks' options at the
  first PCSetUp). Measured with every option deleted and put back after the first solve (which
  resets PETSc's used flags): later solves, the re-setups of GAMG, BoomerAMG, MUMPS and both
  field splits, and arclength continuation's own KSP solves read none of them again
  (membrane-3d and channel-3d iterative, 2D direct and iterative arclength);
- when the problem is destroyed, or garbage-collected without destroy (weakref.finalize; at
  exit Python runs those before PETSc finalises).
Before they go after the first solve, the user's keys PETSc did not read are said in one
warning line: a misspelt key has no effect, and would otherwise vanish without a word.
"""

from __future__ import annotations

import ctypes
import logging
import re
import weakref

from petsc4py import PETSc

from fsi.scene import SceneError

log = logging.getLogger(__name__)


def _used_flag():
    """PETSc's PetscOptionsUsed, which petsc4py does not wrap: looked up through petsc4py's own
    extension module, so it is the PETSc (and the options database) already loaded. None where
    it cannot be found."""
    try:
        used = ctypes.CDLL(PETSc.__file__).PetscOptionsUsed
    except (OSError, AttributeError):
        return None
    used.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.POINTER(ctypes.c_int)]
    used.restype = ctypes.c_int
    return used


_USED = _used_flag()


def was_read(name: str) -> bool | None:
    """Whether PETSc has read the option `name` (full name, no leading '-'); None if unknown."""
    if _USED is None:
        return None
    flag = ctypes.c_int(0)
    if _USED(None, name.encode(), ctypes.byref(flag)) != 0:
        return None
    return bool(flag.value)


_SAID: set = set()  # (label, keys) already warned about


def _remove(names: set) -> None:
    if not PETSc.Sys.isFinalized():
        opts = PETSc.Options()
        for name in names:
            opts.delValue(name)
    names.clear()


class ProblemOptions:
    """The options of one problem under its prefix: set, read-checked once, removed."""

    def __init__(self, owner, prefix: str, user: dict, label: str):
        self.prefix = prefix
        self.user = dict(user)
        self.label = label  # how the user gave `user` (named in the warning)
        self._names: set[str] = set()
        self._remove = weakref.finalize(owner, _remove, self._names)
        self.settled = False

    def set(self, key: str, value) -> None:
        PETSc.Options()[self.prefix + key] = value
        self._names.add(self.prefix + key)

    def drop(self, key: str) -> None:
        PETSc.Options().delValue(self.prefix + key)
        self._names.discard(self.prefix + key)

    def settle(self, comm) -> None:
        """After the first solve: say which of the user's keys PETSc did not read, then remove
        every option (their values live on in the PETSc objects)."""
        if self.settled:
            return
        self.settled = True
        read = {key: was_read(self.prefix + key) for key in self.user}
        unused = tuple(key for key, flag in read.items() if flag is False)
        if unused and comm.rank == 0 and (self.label, unused) not in _SAID:
            _SAID.add((self.label, unused))  # once a run, not once a rebuilt problem
            log.warning("%s: PETSc did not use %s (misspelt, or not an option of this solver): "
                        "no effect", self.label, ", ".join(repr(k) for k in unused))
        # Where PETSc cannot say, the user's keys stay: PETSc's own report at exit names them.
        self._names -= {self.prefix + key for key, flag in read.items() if flag is None}
        self.remove()

    def remove(self) -> None:
        self._remove()


# Lines of PETSc's error text that only say where it happened ("[0] KSPSetUp() at file:line").
_WHERE = re.compile(r"\w+\(\) at \S+:\d+$")


def petsc_message(err: PETSc.Error) -> str:
    """PETSc's own words for an error: the last of the "[rank] ..." entries of its text (with
    their continuation lines) that is not a location ('Unable to find requested KSP type
    bogus'); '' if it has none."""
    entries: list[str] = []
    for line in str(err).splitlines()[1:]:
        if re.match(r"\[\d+\] ", line):
            entries.append(line.split("] ", 1)[1].strip())
        elif entries:
            entries[-1] += " " + line.strip()
    said = [entry for entry in entries if entry and not _WHERE.search(entry)]
    return said[-1] if said else ""


def culprit(user: dict, message: str) -> str:
    """The user's option a PETSc message is about, when exactly one key or value appears in it
    ("option 'ksp_type' = 'bogus': "); '' otherwise."""
    words = {word.lstrip("-") for word in re.findall(r"[\w.+-]+", message)}
    hits = [key for key, value in user.items()
            if str(value) in words or any(w == key or w.endswith("_" + key) for w in words)]
    return f"option {hits[0]!r} = {user[hits[0]]!r}: " if len(hits) == 1 else ""


def refusal(user: dict, err, what: str) -> SceneError:
    """The one line for PETSc failing on the scene's solver.petsc (err a snes.PETScError):
    what failed, the option PETSc's message is about if it can be told, and PETSc's words."""
    return SceneError(f"scene key 'solver.petsc' = {user!r}: {culprit(user, err.said)}{what} "
                      f"({err})")


def jacobian_reuse(petsc: dict, own: int) -> int:
    """`own` (the iterations a scene keeps a Jacobian for), or 1 where the user's own
    snes_lag_jacobian in solver.petsc sets the lag instead."""
    return 1 if "snes_lag_jacobian" in petsc else own
