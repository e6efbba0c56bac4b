"""A kernel's first compile on two cores (sim.core.ahead): every function compiled once, the same records."""

import json
import os
import subprocess
import sys
import types

import pytest

from mrgear.sim.core import ahead

# Run in a new process with empty caches: load the kernel (which compiles ahead), note what is compiled,
# run, and print what each compiled function's dispatcher holds and a digest of the records.
PROBE = r"""
import hashlib, json, logging, sys
from numba.core.registry import CPUDispatcher
from mrgear.sim.core import ahead, kernel as K
from mrgear.sim.core.structure import structure
import mrgear

logging.basicConfig(level=logging.DEBUG, format="%(name)s: %(message)s")
model, energy, broken = sys.argv[1], sys.argv[2] == "1", sys.argv[3] == "1"
if broken:  # a helper that fails at once
    ahead._helper_command = lambda path: [sys.executable, "-c", "raise SystemExit('no helper today')"]
st = structure(model)
module = K.load_kernel(st, energy)
signatures = module.ahead_signatures()
before = {name: len(getattr(module, name).signatures) for name in signatures}
if energy:
    data = mrgear.load_model(model).drop(sink=3.05, controllers=["skyhook"])[0].data
else:
    data = mrgear.load_model(model).simulate(controller="fuzzy").data
after = {name: len(getattr(module, name).signatures) for name in signatures}
hits = {name: sum(getattr(module, name).stats.cache_hits.values()) for name in signatures}
compiled = sorted(name for name, f in vars(module).items()  # every compiled function the kernel's run called
                  if isinstance(f, CPUDispatcher) and f.signatures and name != "run")
print(json.dumps({"before": before, "after": after, "cache_hits": hits, "compiled": compiled,
                  "records": hashlib.sha256(data.tobytes()).hexdigest()}))
"""


def _probe(tmp_path, model: str, energy: bool, helper: bool, broken: bool = False) -> dict:
    env = dict(os.environ, MRGEAR_CACHE_DIR=str(tmp_path / "cache"), NUMBA_CACHE_DIR=str(tmp_path / "numba"),
               MRGEAR_COMPILE_HELPER="1" if helper else "0")
    done = subprocess.run([sys.executable, "-c", PROBE, model, "1" if energy else "0", "1" if broken else "0"],
                          env=env, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-2000:]
    result = json.loads(done.stdout.strip().splitlines()[-1])
    result["log"] = done.stderr
    return result


@pytest.mark.slow
@pytest.mark.subprocess
@pytest.mark.skipif(ahead._cores() < 2, reason="the helper runs on machines with two cores or more")
@pytest.mark.parametrize("model, energy", [("quarter_car", False), ("droprig_mr", True)])
def test_a_first_compile_on_two_cores_compiles_each_function_once(tmp_path, model, energy):
    """Each function run() calls is compiled ahead with the argument types run() passes (none again inside
    run()'s compile), the helper's part by the helper process (loaded here from numba's cache), and the
    records are bit for bit those of a compile in one process."""
    on = _probe(tmp_path / "on", model, energy, helper=True)
    names = set(on["before"])
    helper_part = set(ahead.HELPER_FUNCTIONS)
    assert set(on["compiled"]) <= names, "a function run() calls is missing from ahead_signatures()"
    assert on["before"] == {n: 0 if n in helper_part else 1 for n in names}, on["log"][-2000:]
    assert on["after"] == {n: 1 for n in names}, on["log"][-2000:]
    assert on["cache_hits"] == {n: 1 if n in helper_part else 0 for n in names}, on["log"][-2000:]
    off = _probe(tmp_path / "off", model, energy, helper=False)
    assert off["before"] == {n: 0 for n in names}
    assert off["after"] == {n: 1 for n in names}
    assert off["cache_hits"] == {n: 0 for n in names}
    assert on["records"] == off["records"]


@pytest.mark.slow
@pytest.mark.subprocess
@pytest.mark.skipif(ahead._cores() < 2, reason="the helper runs on machines with two cores or more")
def test_a_helper_that_fails_changes_nothing_but_the_time(tmp_path):
    """The helper's part is compiled by run()'s compile instead: no error, the same records, and the
    failure in the debug log with the helper's own last line."""
    broken = _probe(tmp_path / "broken", "quarter_car", False, helper=True, broken=True)
    names = set(broken["before"])
    helper_part = set(ahead.HELPER_FUNCTIONS)
    assert broken["before"] == {n: 0 if n in helper_part else 1 for n in names}
    assert broken["after"] == {n: 1 for n in names}
    assert broken["cache_hits"] == {n: 0 for n in names}
    assert "kernel compile helper failed (no helper today)" in broken["log"]
    off = _probe(tmp_path / "off", "quarter_car", False, helper=False)
    assert broken["records"] == off["records"]


def test_the_helper_is_used_only_for_a_run_that_needs_compiling(monkeypatch):
    """Nothing is started for a kernel whose run is compiled, whose cache cannot be read the way this numba
    keeps it, under NUMBA_DISABLE_JIT (run a plain function), or when MRGEAR_COMPILE_HELPER=0."""
    started = []
    monkeypatch.setattr(ahead, "_start_helper", lambda path: started.append(path))
    monkeypatch.setattr(ahead, "_cores", lambda: 2)
    compiled = types.SimpleNamespace(run=types.SimpleNamespace(overloads={"sig": object()}))
    no_cache = types.SimpleNamespace(run=types.SimpleNamespace(overloads={}))  # e.g. a NullCache
    assert not ahead.needs_compile(compiled)
    assert not ahead.needs_compile(no_cache)
    assert not ahead.needs_compile(types.SimpleNamespace(run=lambda *args: None))  # NUMBA_DISABLE_JIT
    assert not ahead.compile_ahead(compiled, "kernel.py")
    assert not ahead.compile_ahead(no_cache, "kernel.py")
    cold = types.SimpleNamespace(
        run=types.SimpleNamespace(overloads={}, _cache=types.SimpleNamespace(
            _cache_file=types.SimpleNamespace(_load_index=dict))),
        ahead_signatures=lambda: {})
    assert ahead.needs_compile(cold)
    monkeypatch.setenv("MRGEAR_COMPILE_HELPER", "0")
    assert not ahead.compile_ahead(cold, "kernel.py")
    assert started == []
    monkeypatch.setenv("MRGEAR_COMPILE_HELPER", "1")
    assert ahead.compile_ahead(cold, "kernel.py")  # its helper "started" (None here: nothing to wait for)
    assert started == ["kernel.py"]
    monkeypatch.setattr(ahead, "_cores", lambda: 1)
    assert not ahead.compile_ahead(cold, "kernel.py")
