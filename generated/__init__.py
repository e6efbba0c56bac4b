"""Generated numeric model modules: written by :mod:`mrgear.derive.codegen`, loaded by :mod:`mrgear.sim.model`.

The shipped modules live in this package's directory.  ``mrgear derive`` writes

1. to ``$MRGEAR_GENERATED_DIR`` (``mrgear --generated DIR``) when it is set;
2. else, in a checkout (an editable install), to this package's directory, the
   committed ``generated/`` folder;
3. else (a wheel install) to the user data directory
   ``$XDG_DATA_HOME/mrgear/generated`` (``~/.local/share/mrgear/generated``),
   never into site-packages.

Modules are searched in that order, the package last.  Nothing here is generated itself.

Every module carries in its header the SHA-256 of its own text (``Module hash:``,
computed with those 64 digits as zeros; :func:`module_digest`).  :func:`load`
runs exactly the text it checked, and refuses a module whose text no longer
matches (:class:`EditedModuleError`): a module edited by hand is stale, whatever
source hash it records.  The hash catches edits, not forgeries: it is a check,
not a signature.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import importlib.util
import os
import re
import shlex
import stat
import sys
from pathlib import Path
from types import ModuleType

ENV = "MRGEAR_GENERATED_DIR"
PACKAGE_DIR = Path(__file__).resolve().parent
_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
_loaded: dict[tuple[str, int, int], ModuleType] = {}
#: The header line with the module's own hash; the digits are zeros while the hash is computed.
_MODULE_HASH = re.compile(r"^Module hash: ([0-9a-f]{64})$", re.M)
UNSEALED = "Module hash: " + "0" * 64


class EditedModuleError(ValueError):
    """A generated module whose text does not match the hash in its header (edited by hand, or not ours)."""

    def __init__(self, path: Path, name: str):
        self.path, self.name = path, name
        super().__init__(f"{path}: edited since `mrgear derive` wrote it (its text does not match the Module hash "
                         f"in its header); regenerate it with `{derive_command(_description_of(path, name))}`")


def module_digest(text: str) -> str:
    """SHA-256 of a generated module's text, its ``Module hash:`` digits taken as zeros."""
    return hashlib.sha256(_MODULE_HASH.sub(UNSEALED, text, count=1).encode()).hexdigest()


def seal(text: str) -> str:
    """``text`` (holding the line :data:`UNSEALED`) with its own hash written into that line."""
    if UNSEALED not in text:
        raise ValueError("a generated module needs the line " + UNSEALED)
    return text.replace(UNSEALED, f"Module hash: {module_digest(text)}", 1)


def is_intact(text: str) -> bool:
    """Whether ``text`` records its own hash (nothing changed since :func:`seal`)."""
    found = _MODULE_HASH.search(text)
    return found is not None and found.group(1) == module_digest(text)


def derive_command(*targets: str) -> str:
    """The `mrgear derive` command line that writes ``targets`` where they are looked for (``--generated`` included)."""
    user = user_directory()
    option = f"--generated {shlex.quote(str(user))} " if user is not None else ""
    return f"mrgear {option}derive" + "".join(f" {shlex.quote(str(t))}" for t in targets)


def _description_of(path: Path, name: str) -> str:
    """What to give `mrgear derive` for the module at ``path``: a shipped model's name, else its description file."""
    if (PACKAGE_DIR.parent / "derive" / "models" / f"{name}.toml").is_file():
        return name
    try:
        found = re.search(r"^Source: +(.+)$", path.read_text(errors="replace"), re.M)
    except OSError:
        found = None
    if found is None:
        return f"{name}.toml"
    try:  # the header escapes the name as a docstring does
        return ast.literal_eval(f'"""{found.group(1)}"""')
    except (SyntaxError, ValueError):
        return found.group(1)


def user_directory() -> Path | None:
    """The directory of ``MRGEAR_GENERATED_DIR``, or None."""
    value = os.environ.get(ENV, "").strip()
    return Path(value).expanduser().resolve() if value else None


@functools.cache  # where this package lives does not change while it runs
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
    located = _locate(name)
    return None if located is None else Path(located[0])


def _locate(name: str) -> tuple[str, os.stat_result] | None:
    """:func:`find`'s path (as a string) and its stat (one system call per directory: every run asks)."""
    if not _NAME.fullmatch(name):
        return None
    for directory in search_path():
        path = os.path.join(directory, name + ".py")
        try:
            info = os.stat(path)
        except OSError:
            continue
        if stat.S_ISREG(info.st_mode):
            return path, info
    return None


def load(name: str) -> ModuleType | None:
    """Import the generated module of ``name`` (reloaded when its file changes), or None if there is none.

    Raises
    ------
    EditedModuleError
        If the module's text does not match the hash in its header.
    """
    located = _locate(name)
    if located is None:
        return None
    key = (located[0], located[1].st_mtime_ns, located[1].st_size)
    if key not in _loaded:
        path = Path(located[0])
        text = path.read_text(encoding="utf-8", errors="replace")
        if not is_intact(text):
            raise EditedModuleError(path, name)
        module_name = f"{__name__}.{name}" if path.parent == PACKAGE_DIR else f"mrgear_user_generated.{name}"
        spec = importlib.util.spec_from_loader(module_name, loader=None, origin=str(path))
        module = importlib.util.module_from_spec(spec)
        module.__file__ = str(path)
        exec(compile(text, str(path), "exec"), module.__dict__)  # the text just checked, not a second read
        sys.modules[module_name] = module
        _loaded[key] = module
    return _loaded[key]
