"""Generated numeric model modules: written by :mod:`derive.codegen`, loaded by :mod:`sim.model`.

The modules live in this package's directory, or, when the environment
variable ``MRGEAR_GENERATED_DIR`` names a directory (``mrgear --generated DIR``),
there first: a user's own models are derived and loaded there without
touching the installed package.  Nothing here is generated itself.
"""

from __future__ import annotations

import importlib.util
import os
import re
import sys
from pathlib import Path
from types import ModuleType

ENV = "MRGEAR_GENERATED_DIR"
PACKAGE_DIR = Path(__file__).resolve().parent
_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
_loaded: dict[tuple[str, int, int], ModuleType] = {}


def user_directory() -> Path | None:
    """The directory of ``MRGEAR_GENERATED_DIR``, or None."""
    value = os.environ.get(ENV, "").strip()
    return Path(value).expanduser().resolve() if value else None


def output_directory() -> Path:
    """Where ``mrgear derive`` writes: the user directory if set, else this package."""
    return user_directory() or PACKAGE_DIR


def find(name: str) -> Path | None:
    """The generated module of model ``name``: the user directory first, then this package."""
    if not _NAME.fullmatch(name):
        return None
    for directory in (user_directory(), PACKAGE_DIR):
        if directory is not None and (directory / f"{name}.py").is_file():
            return directory / f"{name}.py"
    return None


def load(name: str) -> ModuleType | None:
    """Import the generated module of ``name`` (reloaded when its file changes), or None if there is none."""
    path = find(name)
    if path is None:
        return None
    stat = path.stat()
    key = (str(path), stat.st_mtime_ns, stat.st_size)
    if key not in _loaded:
        module_name = f"{__name__}.{name}" if path.parent == PACKAGE_DIR else f"mrgear_user_generated.{name}"
        spec = importlib.util.spec_from_file_location(module_name, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        sys.modules[module_name] = module
        _loaded[key] = module
    return _loaded[key]
