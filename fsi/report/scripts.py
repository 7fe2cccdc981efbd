"""For notebooks and reports: find the checkout, load its demo and benchmark scripts as
modules, rewrite the generated block of a report, and write its tables."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType


def repository() -> Path:
    """The checkout holding the working directory (a notebook runs from notebooks/ or the root)."""
    here = Path.cwd().resolve()
    return next(p for p in [here, *here.parents] if (p / "pyproject.toml").exists())


def load_script(path: Path) -> ModuleType:
    """Import a script by path (registered under its stem, so its dataclasses work)."""
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[path.stem] = module
    spec.loader.exec_module(module)
    return module


def replace_generated(path: Path, name: str, text: str) -> None:
    """Put text between the file's <!-- name:begin --> and <!-- name:end --> markers (a file
    that does not exist yet is created holding only that block)."""
    begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    path = Path(path)
    doc = path.read_text() if path.exists() else f"{begin}\n{end}\n"
    head, found, rest = doc.partition(begin)
    if not found or end not in rest:
        raise ValueError(f"{path} has no {begin} ... {end} block to replace")
    tail = rest.partition(end)[2]
    path.write_text(f"{head}{begin}\n{text}\n{end}{tail}")


def publish(result: dict, text: str, json_path: Path, docs: Path | None, block: str) -> None:
    """A benchmark's ending: its JSON written, its table printed and, given a docs file, put
    in that file's generated `block`."""
    import json

    Path(json_path).write_text(json.dumps(result, indent=2) + "\n")
    print(text)
    if docs:
        replace_generated(docs, block, text)


def markdown_table(rows: list[dict], columns: list[tuple[str, str]]) -> str:
    """A markdown table of `rows` (dicts): one column per (key, heading); a missing value is
    "-", a float has four significant digits."""
    head = "| " + " | ".join(c for _, c in columns) + " |"
    rule = "|" + "---|" * len(columns)
    body = ["| " + " | ".join(cell(r.get(k)) for k, _ in columns) + " |" for r in rows]
    return "\n".join([head, rule, *body])


def cell(v) -> str:
    """One table cell: "-" for None, yes/no, four significant digits."""
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)
