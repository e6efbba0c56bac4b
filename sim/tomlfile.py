"""Reading a user's TOML file: one message for a file that is not UTF-8 or not TOML."""

from __future__ import annotations

import hashlib
import math
import tomllib
import unicodedata
from pathlib import Path


def read_toml(path: Path, error: type[Exception]) -> dict:
    """The tables of ``path``; a non-UTF-8 or malformed file raises ``error`` naming the file."""
    return read_toml_digest(path, error)[0]


def read_toml_digest(path: Path, error: type[Exception]) -> tuple[dict, str]:
    """The tables of ``path`` and the SHA-256 of the bytes they were read from (one read)."""
    data = Path(path).read_bytes()
    try:
        return tomllib.loads(data.decode("utf-8")), hashlib.sha256(data).hexdigest()
    except UnicodeDecodeError as err:
        raise error(f"{path}: not UTF-8 text (byte {err.start})") from None
    except tomllib.TOMLDecodeError as err:
        raise error(f"{path}: not valid TOML: {err}") from None


def number(source: str, where: str, key: str, value, error: type[Exception]) -> float:
    """``value`` of ``[where] key`` in file ``source`` as a float; not a finite number raises ``error`` naming them."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise error(f"{source}: [{where}] {key} = {value!r}: not a number")
    if not math.isfinite(value):
        raise error(f"{source}: [{where}] {key} = {value!r}: not finite")
    return float(value)


def control_character(text: str) -> str | None:
    """The first character of ``text`` that breaks or hides a line (controls, line separators), or None.

    The rule a model description's strings follow too (``derive/escaping.py``): a
    file's text reaches figures, Markdown and the comments of files mrgear writes.
    """
    for ch in text:
        if unicodedata.category(ch) in ("Cc", "Cs", "Zl", "Zp") or ch in _BIDI_CONTROLS:
            return ch
    return None


_BIDI_CONTROLS = set("\u200e\u200f\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069\ufeff")
