"""The layout shows the data flow: scene in -> device -> discretised system -> solve -> report
out. Imports point one way between the rooms of fsi/, no module imports itself in a circle,
forms/ and geometry/ never import fsi, and generic code never tests a device's name."""

import ast
import re
from pathlib import Path

import pytest

from conftest import ROOT

# Which rooms each room may import (besides itself, forms/ and geometry/). "top" is the
# package's own modules that compose every room: fsi/run.py and fsi/cli.py.
ALLOWED = {
    "theory": set(),
    "analysis": set(),
    "scene": set(),
    "fem": {"theory"},
    "devices": {"scene", "fem", "theory"},
    "discretisation": {"scene", "fem", "devices", "theory"},
    "solve": {"scene", "fem", "devices", "discretisation", "theory"},
    "report": {"scene", "fem", "discretisation", "theory"},
    # How good a result is: solves again (estimate, target, fit) and reads the observables.
    "accuracy": {"scene", "fem", "devices", "discretisation", "solve", "report", "theory"},
    # The reduced-order model: lubrication and the wall (cross-sections, a beam), no FSI solve.
    "reduced": {"scene", "fem", "theory", "devices"},
    "top": {"theory", "analysis", "scene", "fem", "devices", "discretisation", "solve",
            "report", "accuracy", "reduced"},
}


def modules(package: str) -> dict[str, Path]:
    base = ROOT / package
    out = {}
    for path in base.rglob("*.py"):
        parts = path.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


FSI = modules("fsi")


def imports_of(path: Path) -> set[str]:
    """Every module a file imports, at the top or inside a function."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            submodules = {f"{node.module}.{a.name}" for a in node.names} & set(FSI)
            # 'from package import module' depends on the module; 'from m import name' on m.
            found |= submodules or {node.module}
            if len(submodules) < len(node.names):
                found.add(node.module)
    return found


def room(module: str) -> str:
    parts = module.split(".")
    if parts[0] != "fsi" or len(parts) == 1:
        return parts[0]
    return parts[1] if len(parts) > 2 or parts[1] in ALLOWED else "top"


GRAPH = {name: {m for m in imports_of(path) if m in FSI and m != name}
         for name, path in FSI.items()}


def test_every_room_is_known():
    assert {room(m) for m in FSI} - {"fsi"} <= set(ALLOWED)


@pytest.mark.parametrize("module", sorted(FSI))
def test_imports_point_one_way_between_rooms(module):
    here = room(module)
    if module == "fsi":
        return
    wrong = sorted(m for m in GRAPH[module]
                   if room(m) != here and room(m) not in ALLOWED[here] and m != "fsi")
    assert not wrong, f"{module} ({here}) imports {wrong}"


def test_no_import_cycle():
    """Depth-first search of the module graph: a back edge is a cycle."""
    state: dict[str, int] = {}

    def visit(node, path):
        state[node] = 1
        for nxt in sorted(GRAPH[node]):
            if state.get(nxt) == 1:
                raise AssertionError("import cycle: " + " -> ".join(path + [nxt]))
            if nxt not in state:
                visit(nxt, path + [nxt])
        state[node] = 2

    for name in sorted(FSI):
        if name not in state:
            visit(name, [name])


@pytest.mark.parametrize("package", ["forms", "geometry"])
def test_forms_and_geometry_never_import_fsi(package):
    for name, path in modules(package).items():
        bad = {m for m in imports_of(path) if m.split(".")[0] in ("fsi", "forms", "geometry")
               and m.split(".")[0] != package}
        assert not bad, f"{name} imports {sorted(bad)}"


def test_forms_are_pure_ufl():
    for name, path in modules("forms").items():
        bad = {m for m in imports_of(path)
               if m.split(".")[0] in ("petsc4py", "mpi4py", "gmsh") or m.startswith("dolfinx")}
        assert not bad, f"{name} imports {sorted(bad)}"


def test_no_device_name_tested_outside_its_module():
    """A device is one module: no generic code compares geometry.device with a name."""
    from fsi.devices import DEVICES

    names = "|".join(re.escape(n) for n in DEVICES)
    pattern = re.compile(rf"""(==|!=|\bin\b)\s*\(?["']({names})["']|["']({names})["']\s*(==|!=)""")
    for name, path in FSI.items():
        if room(name) == "devices":
            continue
        for k, line in enumerate(path.read_text().splitlines(), 1):
            assert not pattern.search(line), f"{path.relative_to(ROOT)}:{k}: {line.strip()}"


def test_every_device_module_is_registered():
    from fsi.devices import DEVICES

    declared = {m for m in FSI if room(m) == "devices"
                and "DEVICE = Device(" in FSI[m].read_text()}
    assert {f"fsi.devices.{d.build.__module__.rsplit('.', 1)[-1]}"
            for d in DEVICES.values()} == declared
