"""The simulation layer: MR damper, touchdown elements, runways, controllers, compiled kernels, solvers, PSO.

numba caches compiled code on disk keyed by each function's own source file; it does
not see a change in a module that function inlines or whose constants it uses (an
edited ``mr_damper.py`` would leave ``kernel.py``'s cached code stale).  So the cache
lives in a directory named by the hash of this whole package's code,
``$XDG_CACHE_HOME/mrgear/numba/<hash>`` (``~/.cache/...``): any change to ``sim/``
compiles afresh, and unchanged code loads from the cache.  A ``NUMBA_CACHE_DIR`` of
your own is kept as it is.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def code_digest() -> str:
    """SHA-256 over every module of this package (names and contents), in a fixed order."""
    h = hashlib.sha256()
    for path in sorted(_PACKAGE.rglob("*.py")):
        h.update(path.relative_to(_PACKAGE).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def _use_code_keyed_numba_cache() -> None:
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    try:
        base = Path(os.environ.get("XDG_CACHE_HOME", "").strip() or Path.home() / ".cache")
        path = base / "mrgear" / "numba" / code_digest()[:16]
        path.mkdir(parents=True, exist_ok=True)
    except (OSError, RuntimeError):
        return  # no home or not writable: numba's own default (beside the sources) still applies
    os.environ["NUMBA_CACHE_DIR"] = str(path)  # inherited by Dask workers and subprocesses
    if "numba" in sys.modules:  # numba read its configuration already
        sys.modules["numba"].config.CACHE_DIR = str(path)


_use_code_keyed_numba_cache()
