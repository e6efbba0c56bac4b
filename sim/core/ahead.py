"""A kernel's first compilation on two cores: part of it in a helper process, the rest in this one.

numba compiles one function at a time in a process, and a kernel's first compile (about 20 s on
this class of machine, mostly numba's type inference, in Python) is its ``run`` and the functions
``run`` calls.  Those functions do not depend on one another, so before ``run`` is compiled:

* a helper process (``python -m mrgear.sim.core.ahead KERNEL_FILE``) compiles the kernel's
  :data:`HELPER_FUNCTIONS` (the voltage laws' ``law_sample`` and the sub-step rule's ``step_need``
  and ``restart_lams``) into numba's cache;
* this process compiles the kernel's other functions (``deriv``, ``tops``, ...) with the argument
  types ``run`` passes them (the kernel's ``ahead_signatures()``), then waits for the helper;
* ``run``'s compile then finds each of them compiled, the helper's in the cache.

This happens only when ``run`` has no entry in numba's cache (a first use, or an edit of the model or
of ``sim/``), on a machine with two cores or more, outside a Dask worker (whose neighbours compile too)
and a frozen application, and unless ``MRGEAR_COMPILE_HELPER=0``.  It changes nothing but the time: a
helper that cannot start, fails, finds other code than this process's, or takes too long is stopped,
and ``run``'s compile compiles its part itself; a function compiled ahead is the same function
``run``'s compile would have compiled, linked the same way (tests/ahead_test.py: the same records).
"""

from __future__ import annotations

import logging
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from types import ModuleType
from typing import IO, NamedTuple

logger = logging.getLogger(__name__)

#: The kernel functions the helper process compiles (the rest are compiled by the calling process): the
#: voltage laws and the sub-step rule, about half of the functions' compile time.  The two parts may
#: share a cached callee only with the same argument types (numba's cache index is not locked: two
#: processes adding different signatures of one function at once could lose one of them).
HELPER_FUNCTIONS = ("law_sample", "step_need", "restart_lams")
#: How long the helper may take beyond this process's part (s, and at least twice that part's time).
HELPER_GRACE = 30.0

__all__ = ["compile_ahead", "needs_compile", "HELPER_FUNCTIONS"]


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def needs_compile(module: ModuleType) -> bool:
    """Whether ``module.run`` is neither compiled in this process nor in numba's cache (of any signature)."""
    run = module.run
    try:
        return not run.overloads and not run._cache._cache_file._load_index()
    except Exception:  # noqa: BLE001  caching disabled (a NullCache), NUMBA_DISABLE_JIT, an unreadable index,
        return False    # another numba's internals: compile as numba does


def _in_dask_worker() -> bool:
    distributed = sys.modules.get("distributed")  # only if this process already uses Dask
    if distributed is None:
        return False
    try:
        distributed.get_worker()
        return True
    except (AttributeError, ValueError):
        return False


def _helper_enabled() -> bool:
    return (os.environ.get("MRGEAR_COMPILE_HELPER", "1").strip() != "0" and _cores() >= 2
            and bool(sys.executable) and not getattr(sys, "frozen", False) and not _in_dask_worker())


def _helper_command(path: Path) -> list[str]:
    return [sys.executable, "-m", "mrgear.sim.core.ahead", str(path)]


class _Helper(NamedTuple):
    process: subprocess.Popen
    errors: IO[bytes]  # its standard error (a file: a pipe left unread could fill and stop it)


def _start_helper(path: Path) -> _Helper | None:
    from numba.core import config

    # The helper imports the modules this process imports (its sys.path) and caches where it caches.
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    if config.CACHE_DIR:
        env["NUMBA_CACHE_DIR"] = str(config.CACHE_DIR)
    errors = tempfile.TemporaryFile()
    try:
        # stdin stays open while this process waits: the helper stops at its end (this process gone).
        process = subprocess.Popen(_helper_command(path), env=env, stdin=subprocess.PIPE,
                                   stdout=subprocess.DEVNULL, stderr=errors)
    except OSError as exc:
        errors.close()
        logger.debug("kernel compile helper did not start (%s); compiling in this process", exc)
        return None
    return _Helper(process, errors)


def _stop(helper: _Helper) -> None:
    if helper.process.poll() is None:
        helper.process.kill()
        helper.process.wait()
    helper.process.stdin.close()
    helper.errors.close()


def _finish_helper(helper: _Helper, own_part_s: float) -> None:
    """Wait for the helper (at most HELPER_GRACE or twice this process's part); stop it beyond that."""
    limit = max(HELPER_GRACE, 2.0 * own_part_s)
    try:
        code = helper.process.wait(timeout=limit)
    except subprocess.TimeoutExpired:
        logger.debug("kernel compile helper stopped after %.0f s more; compiling its part here", limit)
        return
    if code != 0:
        helper.errors.seek(0)
        last = helper.errors.read().decode(errors="replace").strip().splitlines()[-1:] or ["?"]
        logger.debug("kernel compile helper failed (%s); compiling its part here", last[0])


def compile_ahead(module: ModuleType, path: Path) -> bool:
    """Compile the functions ``module.run`` calls, on two cores, if ``run`` needs compiling.

    ``path``: the kernel file ``module`` was loaded from (sim.core.kernel.load_kernel).  Returns True if it
    compiled ahead (with a helper process or, if none started, alone), False if it left it to ``run``.
    """
    if not (_helper_enabled() and needs_compile(module)):
        return False
    helper = _start_helper(path)
    try:
        t0 = time.perf_counter()
        for name, signature in module.ahead_signatures().items():
            if helper is None or name not in HELPER_FUNCTIONS:
                try:
                    getattr(module, name).compile(signature)
                except Exception as exc:  # noqa: BLE001  run's compile meets (and reports) it with its own types
                    logger.debug("compiling %s ahead failed (%s); left to run's compile", name, exc)
        if helper is not None:
            _finish_helper(helper, time.perf_counter() - t0)
    finally:  # always: its pipe and file closed, and the helper stopped if it still runs (an interrupt)
        if helper is not None:
            _stop(helper)
    return True


def _exit_when_parent_goes() -> None:
    sys.stdin.read()  # returns at the end of the pipe: the parent closed it, or is gone
    os._exit(1)


def _helper(path: str) -> int:
    """The helper process: compile the kernel file's HELPER_FUNCTIONS into numba's cache (0: done)."""
    threading.Thread(target=_exit_when_parent_goes, daemon=True).start()
    from .. import code_digest
    from .kernel import import_kernel_file

    if code_digest() not in Path(path).read_text()[:1000]:  # its header names the code it was written for
        print("mrgear.sim here is not the code the kernel was written for", file=sys.stderr)
        return 3
    module = import_kernel_file(Path(path))
    signatures = module.ahead_signatures()
    for name in HELPER_FUNCTIONS:
        getattr(module, name).compile(signatures[name])
    return 0


if __name__ == "__main__":
    sys.exit(_helper(sys.argv[1]))
