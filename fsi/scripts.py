"""For notebooks: find the checkout and load its demo and benchmark scripts as modules."""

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
