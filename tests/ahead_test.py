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
import hashlib, json, sys
from mrgear.sim.core import kernel as K
from mrgear.sim.core.structure import structure
import mrgear

model, energy = sys.argv[1], sys.argv[2] == "1"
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
print(json.dumps({"before": before, "after": after, "cache_hits": hits,
                  "records": hashlib.sha256(data.tobytes()).hexdigest()}))
"""


def _probe(tmp_path, model: str, energy: bool, helper: bool) -> dict:
    env = dict(os.environ, MRGEAR_CACHE_DIR=str(tmp_path / "cache"), NUMBA_CACHE_DIR=str(tmp_path / "numba"),
               MRGEAR_COMPILE_HELPER="1" if helper else "0")
    done = subprocess.run([sys.executable, "-c", PROBE, model, "1" if energy else "0"], env=env,
                          capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.slow
@pytest.mark.subprocess
@pytest.mark.skipif(ahead._cores() < 2, reason="the helper runs on machines with two cores or more")
@pytest.mark.parametrize("model, energy", [("quarter_car", False), ("droprig_mr", True)])
def test_a_first_compile_on_two_cores_compiles_each_function_once(tmp_path, model, energy):
    """Each function run() calls is compiled ahead with the argument types run() passes (none again inside
    run()'s compile), the laws by the helper process (loaded here from numba's cache), and the records are
    bit for bit those of a compile in one process."""
    on = _probe(tmp_path / "on", model, energy, helper=True)
    names = set(on["before"])
    helper_part = set(ahead.HELPER_FUNCTIONS)
    assert on["before"] == {n: 0 if n in helper_part else 1 for n in names}
    assert on["after"] == {n: 1 for n in names}
    assert on["cache_hits"] == {n: 1 if n in helper_part else 0 for n in names}  # the helper's compiles, loaded
    off = _probe(tmp_path / "off", model, energy, helper=False)
    assert off["before"] == {n: 0 for n in names}
    assert off["after"] == {n: 1 for n in names}
    assert off["cache_hits"] == {n: 0 for n in names}
    assert on["records"] == off["records"]


def test_the_helper_is_used_only_for_a_run_that_needs_compiling(monkeypatch):
    """Nothing is started for a kernel whose run is compiled, whose cache cannot be read the way this numba
    keeps it, or when MRGEAR_COMPILE_HELPER=0."""
    started = []
    monkeypatch.setattr(ahead, "_start_helper", lambda path: started.append(path))
    monkeypatch.setattr(ahead, "_cores", lambda: 2)
    compiled = types.SimpleNamespace(run=types.SimpleNamespace(overloads={"sig": object()}))
    no_cache = types.SimpleNamespace(run=types.SimpleNamespace(overloads={}))  # e.g. NUMBA_DISABLE_JIT
    assert not ahead.needs_compile(compiled)
    assert not ahead.needs_compile(no_cache)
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
