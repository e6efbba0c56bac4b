"""Generated numeric model modules: written by :mod:`mrgear.derive.codegen`, loaded by :mod:`mrgear.sim.model`.

The shipped modules live in this package's directory.  ``mrgear derive`` writes

1. to ``$MRGEAR_GENERATED_DIR`` (``mrgear --generated DIR``) when it is set;
2. else, in a checkout (an editable install), to this package's directory, the
   committed ``generated/`` folder;
3. else (a wheel install) to the user data directory
   ``$XDG_DATA_HOME/mrgear/generated`` (``~/.local/share/mrgear/generated``),
   never into site-packages.

Modules are searched in that order, the package last.  Nothing here is generated itself.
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


def is_checkout() -> bool:
    """True when this package is the committed ``generated/`` folder of a source checkout."""
    return (PACKAGE_DIR.parent / "pyproject.toml").is_file() and (PACKAGE_DIR.parent / "derive").is_dir()


def data_directory() -> Path:
    """The per-user directory a wheel-installed ``mrgear derive`` writes to."""
    base = os.environ.get("XDG_DATA_HOME", "").strip() or Path.home() / ".local" / "share"
    return Path(base).expanduser().resolve() / "mrgear" / "generated"


def output_directory() -> Path:
    """Where ``mrgear derive`` writes (see the module docstring for the order)."""
    return user_directory() or (PACKAGE_DIR if is_checkout() else data_directory())


def search_path() -> list[Path]:
    """The directories searched for generated modules, first match wins."""
    directories = [user_directory(), None if is_checkout() else data_directory(), PACKAGE_DIR]
    return [d for d in directories if d is not None]


def find(name: str) -> Path | None:
    """The generated module of model ``name``, searched along :func:`search_path`."""
    if not _NAME.fullmatch(name):
        return None
    for directory in search_path():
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
