"""`mrgear bench`: the simulation core's speed and accuracy, every ratio measured in one run.

What it measures, on the model given (``--model``) and a drop model (``--drop-model``):

* the model's derivation: ``mrgear derive`` of its description (a shipped name or
  ``--model FILE.toml``) in a new process, into an empty directory;
* the first command on a fresh machine: ``mrgear simulate`` in a new process with
  an empty kernel cache (generation and compilation included), then the same
  command again with that cache warm (the start-up a user waits for every time),
  beside the floor under it: a new process calling a one-line cached numba function;
* one run of the model's default scenario, passive and with the fuzzy law (the
  ratio of the two), best of ``--repeats``, and its agreement with the scipy
  Radau reference: the largest relative RMS difference over every output;
* a batch of ``--batch-runs`` runs with varied parameters and its parallel
  efficiency on this machine's cores;
* one 1 s drop at 3.05 m/s and its peak stroke beside the Radau reference;
* with ``--tune``: a 30 particles x 50 iterations PSO tuning of the PID gains.

Timings are wall-clock on this machine.  They are measured here, never asserted
in a test: speed is a measurement, not a pass/fail property.
"""

from __future__ import annotations

import logging
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from mrgear.sim.controllers import Passive, build, controlled_forces
from mrgear.sim.parameters import ModelParameters, load_parameters
from mrgear.sim.road import load_scenario
from mrgear.sim.errors import MrgearError
from mrgear.sim.road import SCENARIOS_DIR
from mrgear.sim.simulate import simulate, simulate_batch, sized

from .output import atomic_output_dir, markdown_table, write_json

logger = logging.getLogger(__name__)

__all__ = ["run", "measure", "write", "shown", "varied_parameters", "rms_agreement", "machine"]

def varied_parameters(params, runs: int, spread: float = 0.1, seed: int = 0):
    """``runs`` copies with every mass, inertia and stiffness scaled by U(1 - spread, 1 + spread)."""
    from mrgear.sim.model import load_generated

    kinds = {n: k for n, _, k, _ in load_generated(params.model).PARAMETERS}
    names = sorted(n for n, k in kinds.items() if k in ("mass", "inertia", "stiffness"))
    rng = np.random.default_rng(seed)
    return [params.with_values(**{n: params.values[n] * rng.uniform(1 - spread, 1 + spread) for n in names})
            for _ in range(runs)]


def rms_agreement(fast, reference) -> tuple[float, str]:
    """Largest relative RMS difference over every output (the law's own signals and the ground excluded)."""
    mf, mr = fast.metrics(), reference.metrics()
    worst = (0.0, "")
    for name, m in mr.items():
        if name.startswith(("voltage", "force_desired", "ground")) or m["rms"] == 0:
            continue
        worst = max(worst, (abs(mf[name]["rms"] / m["rms"] - 1), name))
    return worst


def _best_of(fn, repeats: int) -> float:
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _timed_run(argv: list[str], what: str, **kwargs) -> float:
    """Wall time of ``argv`` in a new process (s); a failure is one line: ``what`` and the process's last line."""
    t0 = time.perf_counter()
    done = subprocess.run(argv, capture_output=True, text=True, **kwargs)
    elapsed = time.perf_counter() - t0
    if done.returncode != 0:
        raise MrgearError(f"bench: the timed {what} failed: "
                          + " ".join((done.stderr.strip().splitlines() or ["?"])[-1:]))
    return elapsed


def first_command(params: ModelParameters, scenario_file: Path | None) -> dict:
    """Wall time of ``mrgear simulate`` in a new process: with an empty kernel cache, then with it warm.

    The command a user runs first, over the whole scenario (a shortened run would also have to stop before
    a runway feature, which the scenario check refuses).
    """
    times = {}
    with tempfile.TemporaryDirectory(prefix="mrgear-bench-") as tmp:
        env = dict(os.environ, MRGEAR_CACHE_DIR=str(Path(tmp) / "cache"), NUMBA_CACHE_DIR=str(Path(tmp) / "numba"))
        scenario = scenario_file or SCENARIOS_DIR / "paper.toml"
        argv = [sys.executable, "-m", "mrgear.analysis.cli", "simulate", "--model", params.model,
                "--params", str(params.source), "--scenario", str(scenario)]
        for key in ("cold", "warm"):
            times[f"first_command_{key}_s"] = _timed_run(argv + ["--out", str(Path(tmp) / key)],
                                                         "`mrgear simulate`", env=env)
    times["compile_s"] = times["first_command_cold_s"] - times["first_command_warm_s"]
    return times | numba_start()


#: A one-line cached numba function: what any command that runs compiled code waits for at least.
_FLOOR = "import numba\n\n\n@numba.njit(cache=True)\ndef one(x):\n    return x + 1.0\n"


def numba_start() -> dict:
    """Wall time of a new process that imports numba and calls a one-line function from numba's warm cache.

    The floor under the warm first command: Python, numpy and numba imported, numba's registries (scipy's
    BLAS among them) loaded to install a cached function.
    """
    with tempfile.TemporaryDirectory(prefix="mrgear-bench-numba-") as tmp:
        (Path(tmp) / "floor.py").write_text(_FLOOR)
        argv = [sys.executable, "-c", "import floor; floor.one(1.0)"]
        env = dict(os.environ, NUMBA_CACHE_DIR=str(Path(tmp) / "numba"), PYTHONPATH=tmp)
        _timed_run(argv, "numba start-up", env=env, cwd=tmp)  # fills the cache
        best = min(_timed_run(argv, "numba start-up", env=env, cwd=tmp) for _ in range(2))
    return {"numba_start_s": best}


def derivation(description: str | Path) -> dict:
    """Wall time of ``mrgear derive`` of ``description`` (a shipped model's name or a FILE.toml) in a new process,
    into an empty directory (SymPy's energies, Lagrange's equation, code generation)."""
    with tempfile.TemporaryDirectory(prefix="mrgear-bench-derive-") as tmp:
        argv = [sys.executable, "-m", "mrgear.analysis.cli", "--generated", tmp, "derive", str(description)]
        elapsed = _timed_run(argv, "`mrgear derive`")
    return {"derivation_s": elapsed}


def single_runs(params: ModelParameters, scenario, repeats: int, skip_reference: bool) -> dict:
    """One run passive and fuzzy (best of ``repeats``), and the passive run beside Radau."""
    model = params.numeric()
    fast = simulate(params, scenario, Passive())  # compiles (or loads the cache) outside the timing
    out = {"scenario": scenario.name, "duration_s": scenario.duration, "dt_s": fast.meta["dt"],
           "single_run_s": _best_of(lambda: simulate(params, scenario, Passive()), repeats)}
    out["realtime_factor"] = scenario.duration / out["single_run_s"]
    if controlled_forces(model):
        from mrgear.sim.gains import load_gains

        fuzzy = build("fuzzy", model, load_gains(None, model, params.source), params)
        fuzzy = sized(fuzzy, params, scenario)  # sized once here, as simulate() would at every call
        simulate(params, scenario, fuzzy)
        out["fuzzy_run_s"] = _best_of(lambda: simulate(params, scenario, fuzzy), repeats)
        out["fuzzy_over_passive"] = out["fuzzy_run_s"] / out["single_run_s"]
    if not skip_reference:
        t0 = time.perf_counter()
        ref = simulate(params, scenario, Passive(), solver="reference")
        out["reference_run_s"] = time.perf_counter() - t0
        out["speedup"] = out["reference_run_s"] / out["single_run_s"]
        out["rms_max_rel_diff"], out["rms_max_rel_diff_signal"] = rms_agreement(fast, ref)
    return out


def batch(params: ModelParameters, scenario, runs: int, single: float) -> dict:
    """``runs`` runs with varied parameters on every core, and their parallel efficiency."""
    sets = varied_parameters(params, runs)
    simulate_batch(sets[:2], scenario, Passive())  # the batch path's first call outside the timing
    t0 = time.perf_counter()
    simulate_batch(sets, scenario, Passive())
    elapsed = time.perf_counter() - t0
    cores = os.cpu_count() or 1
    return {"batch_runs": runs, "batch_s": elapsed, "runs_per_s": runs / elapsed,
            "batch_parallel_efficiency": (single * runs / elapsed) / cores}


def drop(model: str, repeats: int, skip_reference: bool, params_file: Path | None = None) -> dict:
    """One 1 s drop at 3.05 m/s and 0 V on the core and on the scipy reference (Radau), side by side
    (``params_file``: the drop model's parameters; default its params/<model>.toml)."""
    from mrgear.sim.drop import DropCase, law, run_drops, setup
    from mrgear.sim.reference import reference_drop

    rig = setup(load_parameters(params_file, model))
    case = DropCase(3.05)
    laws = [law("passive", rig)]
    result = run_drops(rig, [case], laws, duration=1.0)[0]  # compile (or load the cache) outside the timing
    out = {"drop_model": model, "drop_run_s": _best_of(lambda: run_drops(rig, [case], laws, duration=1.0), repeats),
           "drop_s_max_m": result.summary()["s_max_m"]}
    if not skip_reference:
        t0 = time.perf_counter()
        _, q, _ = reference_drop(rig, case, voltage=0.0, duration=1.0, t_eval=np.linspace(0.0, 1.0, 100_001))
        out["drop_reference_s"] = time.perf_counter() - t0
        out["drop_speedup"] = out["drop_reference_s"] / out["drop_run_s"]
        compression = -(q @ rig.S[result.strut()])  # c = -s (sim.force_elements)
        out["drop_s_max_diff_m"] = abs(out["drop_s_max_m"] - float(np.max(compression)))
    return out


def tuning(params: ModelParameters, scenario) -> dict:
    """A 30 x 50 PSO tuning of the PID gains (1530 runs)."""
    from mrgear.sim.gains import load_gains
    from mrgear.sim.pso import PSOSettings
    from mrgear.sim.tuning import tune_pid

    from .tune import pid_template

    model = params.numeric()
    template = pid_template(model, load_gains(None, model, params.source))
    t0 = time.perf_counter()
    tune_pid(params, scenario, PSOSettings(particles=30, iterations=50, seed=0), progress=False, with_de=False,
             template=template)
    return {"tune_30x50_s": time.perf_counter() - t0}


def machine() -> str:
    """This machine in one line: its processor's name (where the system tells it), cores and Python.

    Timings from two days compare only on the same processor: a virtual machine's host can change.
    """
    name = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as info:
            model = next((line.split(":", 1)[1].strip() for line in info if line.startswith("model name")), "")
        name = f"{model} ({platform.machine()})" if model else name
    except OSError:  # no /proc (not Linux): the platform's name
        pass
    return f"{name}, {os.cpu_count()} cores, Python {platform.python_version()}"


def measure(params: ModelParameters, batch_runs: int = 200, repeats: int = 20, skip_reference: bool = False,
            tune: bool = False, drop_model: str | None = "droprig_mr", first: bool = True,
            scenario_file: Path | None = None, description: str | Path | None = None,
            drop_params: Path | None = None) -> dict:
    """Every measurement of this module on ``params``' model, as one dict (names carry their units).

    ``description``: what ``mrgear derive`` is given for the model (its shipped name or its FILE.toml), timed
    with the first command; None: the model's name if it is shipped, else no derivation timing.
    ``drop_params``: the drop model's parameter file (default: params/<drop_model>.toml).
    """
    model = params.numeric()
    scenario = load_scenario(scenario_file, model)
    results = {"model": params.model, "machine": machine()}
    if first:
        if description is None:
            from mrgear.derive.description import MODELS_DIR

            description = params.model if (MODELS_DIR / f"{params.model}.toml").is_file() else None
        if description is not None:
            results |= derivation(description)
        results |= first_command(params, scenario_file)
    results |= single_runs(params, scenario, repeats, skip_reference)
    results |= batch(params, scenario, batch_runs, results["single_run_s"])
    if drop_model:
        results |= drop(drop_model, repeats, skip_reference, drop_params)
    if tune and controlled_forces(model):
        results |= tuning(params, scenario)
    return results


#: (key, what it is, how it is shown) of bench.md, in order
ROWS = [("derivation_s", "`mrgear derive` of the model's description, new process", "{:.1f} s"),
        ("first_command_cold_s", "first `mrgear simulate`, empty cache (compilation included)", "{:.1f} s"),
        ("first_command_warm_s", "the same command, cache warm (start-up + run)", "{:.2f} s"),
        ("compile_s", "generation and compilation (the difference)", "{:.1f} s"),
        ("numba_start_s", "a new process calling a one-line function from numba's cache (the floor)", "{:.2f} s"),
        ("single_run_s", "one run of the scenario, passive", "{:.2f} ms"),
        ("fuzzy_run_s", "the same run, fuzzy law", "{:.2f} ms"),
        ("fuzzy_over_passive", "fuzzy / passive", "{:.2f}"),
        ("reference_run_s", "the same run on scipy Radau", "{:.2f} s"),
        ("speedup", "Radau / core", "{:.0f}x"),
        ("rms_max_rel_diff", "largest relative RMS difference to Radau, every output", "{:.1e}"),
        ("batch_s", "batch of runs with varied parameters", "{:.2f} s"),
        ("batch_parallel_efficiency", "parallel efficiency of the batch", "{:.2f}"),
        ("drop_run_s", "one 1 s drop at 3.05 m/s, passive", "{:.2f} ms"),
        ("drop_speedup", "Radau / core, the drop", "{:.0f}x"),
        ("drop_s_max_diff_m", "peak stroke, |core - Radau|", "{:.1e} m"),
        ("tune_30x50_s", "PSO 30 particles x 50 iterations of the PID gains", "{:.1f} s")]


def shown(key: str, value) -> str:
    """A measurement as bench.md shows it: ``key`` of :data:`ROWS` with its unit (seconds as ms where the row says).

    Examples
    --------
    >>> shown("single_run_s", 0.0123)
    '12.30 ms'
    """
    fmt = next(f for k, _, f in ROWS if k == key)
    return fmt.format(value * 1e3 if fmt.endswith("ms") else value)


def write(results: dict, out: Path) -> Path:
    """``out/bench.json`` (every number) and ``out/bench.md`` (the table a reader wants), atomically."""
    rows = [(what, shown(k, results[k])) for k, what, _ in ROWS if k in results]
    context = (f"Model `{results['model']}` on {results.get('scenario', '?')} "
               f"({results.get('duration_s', 0):g} s at dt = {results.get('dt_s', 0):g} s); "
               f"drop model `{results.get('drop_model', '-')}`; {results['machine']}.")
    with atomic_output_dir(out) as tmp:
        write_json(tmp / "bench.json", results)
        (tmp / "bench.md").write_text("# Speed of the simulation core\n\n" + context + "\n\n" + markdown_table(["quantity", "value"], rows))
    return out


def run(params: ModelParameters, out: Path, **options) -> dict:
    """:func:`measure`, log the table, :func:`write`; returns the measurements."""
    results = measure(params, **options)
    for key, what, _ in ROWS:
        if key in results:
            logger.info(f"{what}: {shown(key, results[key])}")
    write(results, out)
    return results
