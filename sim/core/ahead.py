"""A kernel's first compilation on two cores: the voltage laws in a helper process, the model's functions here.

numba compiles one function at a time in a process, and a kernel's first compile (about 20 s on
this class of machine, mostly numba's type inference, in Python) is its ``run`` and the functions
``run`` calls.  Those functions do not depend on one another, so before ``run`` is compiled:

* a helper process (``python -m mrgear.sim.core.ahead KERNEL_FILE``) compiles the kernel's
  ``law_sample`` (every voltage law) and its sub-step rule (``step_need``, ``restart_lams``) into
  numba's cache;
* this process compiles the model's own functions (``deriv``, ``tops``, ... from the kernel's
  ``ahead_signatures()``), then waits for the helper;
* ``run``'s compile then finds each of them compiled, the helper's in the cache.

This happens only when ``run`` has no entry in numba's cache (a first use, or an edit of the model or
of ``sim/``), on a machine with two cores or more, and unless ``MRGEAR_COMPILE_HELPER=0``.  A helper that
cannot start or fails changes nothing but the time: ``run``'s compile then compiles the helper's part itself.
The compiled code is the same either way (the same functions, linked the same way).
"""

from __future__ import annotations

import logging
import os
import subprocess
import sys
from pathlib import Path
from types import ModuleType

logger = logging.getLogger(__name__)

#: The kernel functions the helper process compiles (the rest are compiled by the calling process): the
#: voltage laws and the sub-step rule's two functions, about half of the functions' compile time.
HELPER_FUNCTIONS = ("law_sample", "step_need", "restart_lams")
#: Longest wait for the helper (s): beyond it, it is stopped and ``run``'s compile does its part.
HELPER_TIMEOUT = 300.0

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
    except AttributeError:  # caching disabled (a NullCache), NUMBA_DISABLE_JIT, or another numba's internals
        return False


def _helper_enabled() -> bool:
    return os.environ.get("MRGEAR_COMPILE_HELPER", "1").strip() != "0" and _cores() >= 2


def _start_helper(path: Path) -> subprocess.Popen | None:
    if not sys.executable:  # an embedded interpreter: no Python to start
        return None
    from numba.core import config

    env = dict(os.environ)
    if config.CACHE_DIR:  # where this process's numba caches (set here or by NUMBA_CACHE_DIR): the same
        env["NUMBA_CACHE_DIR"] = str(config.CACHE_DIR)
    try:
        return subprocess.Popen([sys.executable, "-m", "mrgear.sim.core.ahead", str(path)], env=env,
                                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                text=True)
    except OSError as exc:
        logger.debug("kernel compile helper did not start (%s); compiling in this process", exc)
        return None


def _finish_helper(helper: subprocess.Popen) -> None:
    try:
        _, err = helper.communicate(timeout=HELPER_TIMEOUT)
    except subprocess.TimeoutExpired:
        helper.kill()
        helper.communicate()
        logger.debug("kernel compile helper stopped after %.0f s; compiling its part here", HELPER_TIMEOUT)
        return
    if helper.returncode != 0:
        last = (err or "").strip().splitlines()[-1:] or ["?"]
        logger.debug("kernel compile helper failed (%s); compiling its part here", last[0])


def compile_ahead(module: ModuleType, path: Path) -> bool:
    """Compile the functions ``module.run`` calls on two cores, if ``run`` needs compiling; True if it did.

    ``path``: the kernel file ``module`` was loaded from (sim.core.kernel.load_kernel).
    """
    if not (_helper_enabled() and needs_compile(module)):
        return False
    helper = _start_helper(path)
    try:
        for name, signature in module.ahead_signatures().items():
            if helper is None or name not in HELPER_FUNCTIONS:
                getattr(module, name).compile(signature)
        if helper is not None:
            _finish_helper(helper)
    except BaseException:  # an error or an interrupt here: the helper's work is of no use
        if helper is not None and helper.poll() is None:
            helper.kill()
            helper.wait()
        raise
    return True


def _helper(path: str) -> None:
    """The helper process: compile the kernel file's HELPER_FUNCTIONS into numba's cache."""
    from .kernel import import_kernel_file

    module = import_kernel_file(Path(path))
    signatures = module.ahead_signatures()
    for name in HELPER_FUNCTIONS:
        getattr(module, name).compile(signatures[name])


if __name__ == "__main__":
    _helper(sys.argv[1])
