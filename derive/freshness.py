"""Is a model's generated module current?  Answered from bytes and hashes alone, without SymPy.

Every command that takes ``--model`` asks this before it runs.  The full answer
(:func:`mrgear.derive.codegen.staleness`) parses the description, which imports
SymPy: seconds of start-up for a question that is usually "yes".  A generated
module records the SHA-256 of the description's bytes and of the generator's
own source (``SOURCE_SHA256``), so a match of that hash, of the module's own
seal (``Module hash``) and of the ``[model] name`` means the module was derived
from exactly these bytes by exactly this generator, which validated them then.
Anything else goes the full way, which says what is wrong.

Examples
--------
>>> from mrgear.derive.freshness import current_model_name
>>> current_model_name("quarter_car")
'quarter_car'
"""

from __future__ import annotations

import hashlib
import tomllib
from pathlib import Path

from mrgear import generated

__all__ = ["current_model_name", "source_hash_of"]

DERIVE_DIR = Path(__file__).parent
MODELS_DIR = DERIVE_DIR / "models"
#: The generator's files whose source enters SOURCE_SHA256 (the order of mrgear.derive.codegen's)
GENERATOR_FILES = ("description.py", "expressions.py", "lagrange.py", "codegen.py", "escaping.py")


def source_hash_of(description: Path) -> str:
    """SHA-256 over a description's bytes and the generator's source (what SOURCE_SHA256 records)."""
    h = hashlib.sha256(description.read_bytes())
    for name in GENERATOR_FILES:
        h.update((DERIVE_DIR / name).read_bytes())
    return h.hexdigest()


def current_model_name(text: str | Path) -> str | None:
    """The model name of a shipped name or a description FILE.toml when its generated module (where commands
    look for it) is intact and derived from these very bytes; None when that cannot be told cheaply."""
    path = Path(text) if str(text).endswith(".toml") else MODELS_DIR / f"{text}.toml"
    try:
        raw = path.read_bytes()
        name = tomllib.loads(raw.decode("utf-8"))["model"]["name"]
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError, KeyError, TypeError):
        return None
    if not isinstance(name, str):
        return None
    shipped = MODELS_DIR / f"{name}.toml"
    if shipped.is_file() and shipped.resolve() != path.resolve():
        return None  # a description of one's own with a shipped name: the full check refuses it
    module = generated.find(name)
    if module is None or not (module.parent / f"{name}_equations.md").is_file():
        return None
    text_of_module = module.read_text(encoding="utf-8", errors="replace")
    if not generated.is_intact(text_of_module):
        return None
    if f'SOURCE_SHA256 = "{source_hash_of(path)}"' not in text_of_module:
        return None
    return name
