"""Taxi runs: a model on a runway under a voltage law, on the generated simulation core.

:func:`simulate` runs one case on the compiled core (default) or on the scipy
reference solver (:mod:`sim.reference`); :func:`simulate_batch` runs many
parameter sets, law parameters or runways in one call, in parallel over the
cores, and returns their metrics.  Results are sampled at ``record_rate``
(1 kHz) and hold every signal of :func:`sim.records.signal_names`.

A model without gravity starts at rest at zero (its static equilibrium,
paper.md §4).  A model with gravity starts from its static equilibrium under
weight less lift (:mod:`sim.equilibrium`), unless the caller gives a state.
"""

from __future__ import annotations

import logging
from functools import lru_cache
from typing import Sequence

import numpy as np

from .attitude import AttitudeSchedule
from .controllers import Controller, FuzzyController, Passive, param_length
from .controllers.fuzzy import size_from
from .core import kernel as core
from .core.inputs import inputs_for
from .equilibrium import EquilibriumError, at_rest
from .errors import MrgearError
from .parameters import ModelParameters
from .records import BatchResult, SimulationResult, require_memory, require_steps, signal_names
from .road import Scenario

logger = logging.getLogger(__name__)

#: s: the default step where the runway allows it, chosen by accuracy (the rule: every output's RMS within
#: 1e-3 of Radau).  The Bouc-Wen z equation (down to -8000 1/s) is integrated exponentially (sim.core,
#: ETD-RK4) and steps are cut at every law switch, so the step is set by the ground input and the
#: sampled laws (1 kHz): on the paper's 8 s run every output's RMS agrees with Radau (rtol 1e-9) within
#: 1.7e-6 passive and 2.9e-5 at a constant 2 V (1.4e-7 and 1.6e-6 at 5e-4 s).  :func:`default_dt` halves
#: it for a runway with faster content.
DEFAULT_DT = 1e-3
DEFAULT_RECORD_RATE = 1000.0  # Hz (paper.md §4)
#: steps per cycle of the fastest ground input below which a run is refused (aliasing, RK4 accuracy)
MIN_STEPS_PER_CYCLE = 8  # the ground is sampled at every half step, so 16 samples per cycle


class SimulationDiverged(MrgearError, FloatingPointError):
    """A run produced a non-finite state."""


def highest_frequency(scenarios: Sequence[Scenario]) -> float:
    """The fastest content of these scenarios' runways, Hz (0 for smooth ones)."""
    return max((s.runway.max_frequency() for s in scenarios), default=0.0)


def default_dt(scenarios: Sequence[Scenario]) -> float:
    """The default step for these runways: DEFAULT_DT, halved until the fastest ground input has
    MIN_STEPS_PER_CYCLE steps per cycle (a step that still divides the 1 ms record and control periods)."""
    f = highest_frequency(scenarios)
    dt = DEFAULT_DT
    while f * dt * MIN_STEPS_PER_CYCLE > 1 and dt > 1e-6:
        dt *= 0.5
    return dt


def _check_resolved(scenarios, dt: float) -> None:
    """Refuse a step that cannot follow the runways' fastest content (MIN_STEPS_PER_CYCLE per cycle)."""
    f = highest_frequency(scenarios)
    if f * dt * MIN_STEPS_PER_CYCLE > 1:
        raise MrgearError(f"the runway has content up to {f:g} Hz, which a step of dt = {dt:g} s cannot follow "
                          f"(fewer than {MIN_STEPS_PER_CYCLE} steps per cycle): use --dt "
                          f"{1 / (f * MIN_STEPS_PER_CYCLE):.2g} or less (or, for an ISO 8608 runway, a lower n_max)")


def _check_memory(what: str, runways: int, n_steps: int, channels: int, recorded_values: float) -> None:
    """Refuse a run whose input grids (``runways`` of them) and recorded values would not fit in memory."""
    n_bytes = 8.0 * (runways * (2 * n_steps + 1) * 2 * channels + recorded_values)
    require_memory(n_bytes, what, "shorten the scenario's duration or use fewer runs")


def _steps(duration: float, dt: float, record_rate: float) -> tuple[int, int]:
    require_steps(duration / dt, f"a run of {duration:g} s at dt = {dt:g} s", "use a longer --dt")
    n_steps = int(round(duration / dt))
    rec_every = int(round(1.0 / (record_rate * dt)))
    if (abs(n_steps * dt - duration) > 1e-9 * duration or rec_every < 1
            or abs(rec_every * dt * record_rate - 1) > 1e-9 or n_steps % rec_every):
        raise MrgearError(f"duration {duration} s and record period 1/{record_rate} Hz must be whole numbers of "
                          f"dt = {dt} s")
    return n_steps, rec_every


def controller_parameters(controller: Controller, structure, runs: int = 1,
                          controller_params: np.ndarray | None = None) -> np.ndarray:
    """The (runs, k) kernel parameters of a law, checked against the model's size.

    The one place where a law's parameter vector meets a model: a vector sized
    for another model (another number of MR elements) is refused here.
    """
    nm = structure.nm
    if controller_params is None:
        cparams = np.tile(controller.kernel_params(nm), (runs, 1))
    else:
        cparams = np.atleast_2d(np.asarray(controller_params, float))
    expected = param_length(controller.kernel_kind(), structure.n, nm, structure.ng)
    if cparams.shape != (runs, expected):
        raise MrgearError(f"{controller.name}: {cparams.shape[-1]} kernel parameters per run for a model with "
                          f"{nm} MR elements, {structure.n} coordinates and {structure.ng} inputs; the law needs "
                          f"{expected}")
    bad = np.nonzero(~np.all(np.isfinite(cparams), axis=1))[0]
    if bad.size:
        raise MrgearError(f"{controller.name}: the parameters of run {int(bad[0])} are not all finite numbers")
    return np.ascontiguousarray(cparams)


@lru_cache(maxsize=64)
def _inputs(runway, inputs: int, lift: float, dt: float, n_steps: int, split: bool, held: int = 0) -> core.Inputs:
    """A runway's kernel inputs, cached: a sweep over laws or parameters on one runway samples it once.

    A ride run holds every held reference attitude (an attitude hold's) level."""
    sampled = inputs_for(runway, inputs, lift, dt, n_steps, split, held=[AttitudeSchedule(0.0)] * held)
    for array in (sampled.grid, sampled.rate):
        array.setflags(write=False)
    return sampled


def initial_state(params: ModelParameters, structure, energy: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """The state a taxi run starts from, and each MR element's top point there (the laws' reference).

    At rest at zero without gravity (paper.md §4); with gravity at the static
    equilibrium under weight less lift (sim.equilibrium), each MR valve's Bouc-Wen
    element relaxed there (y = s, z = 0) and its voltage filter at 0 V.
    """
    model = params.numeric()
    x0 = np.zeros(structure.state_size(energy))
    if not structure.has_gravity:
        return x0, np.zeros(structure.nm)
    try:
        rest = at_rest(params, model)
    except EquilibriumError as err:
        raise MrgearError(str(err)) from None
    n = structure.n
    x0[:n] = rest.q
    for j, e in enumerate(structure.mr):
        x0[2 * n + j] = rest.strokes[e]  # y = s: the valve's spring k0 (x - y) relaxed
    return x0, (model.A_top @ rest.q)[list(structure.mr)]


def _run(param_sets: Sequence[ModelParameters], scenarios: Sequence[Scenario], road_index: np.ndarray,
         controller: Controller, cparams: np.ndarray, dt: float, record_rate: float, record: bool, energy: bool,
         label: str, split_breakpoints: bool = True):
    """Every run on the core; returns the model, the signal names and the runs' outputs."""
    structure = core.structure(param_sets[0].model)
    model = param_sets[0].numeric()
    n_steps, rec_every = _steps(scenarios[0].duration, dt, record_rate)
    names = signal_names(model, energy)
    nrec = n_steps // rec_every + 1
    runs = len(cparams)
    _check_resolved(scenarios, dt)
    _check_memory(label, len(scenarios), n_steps, structure.channels, runs * nrec * len(names) if record else 0)
    plants, starts = [], []
    for p in param_sets:
        x0, top_ref = initial_state(p, structure, energy)
        plants.append(core.plant_values(structure, p, top_ref))
        starts.append(x0)
    inputs = [_inputs(s.runway, structure.ng, model.lift_factor, dt, n_steps, split_breakpoints, structure.nh)
              for s in scenarios]
    steps = core.Steps(dt, n_steps, rec_every, controller.steps_per_sample(dt))
    table = np.ascontiguousarray(controller.kernel_table(), dtype=float)
    laws = [core.Law(controller.kernel_kind(), cparams[b], table, float(controller.v_limit)) for b in range(runs)]
    pick = lambda seq, b: seq[b] if len(seq) > 1 else seq[0]  # noqa: E731
    outputs = core.run_batch(structure, [pick(plants, b) for b in range(runs)],
                             [inputs[road_index[b]] for b in range(runs)], steps, laws,
                             np.array([pick(starts, b) for b in range(runs)]), energy, record)
    for b, out in enumerate(outputs):
        if not out.ok:
            where = label if runs == 1 else f"batch run {b} ({controller.name})"
            raise SimulationDiverged(core.diverged_message(structure, energy, out.status, dt, where))
    t = np.arange(nrec) * (rec_every * dt)
    return model, names, outputs, t


def sized(controller: Controller, params: ModelParameters, scenario: Scenario, dt: float | None = None) -> Controller:
    """The law ready to run: a fuzzy law without scales gets them from a passive run of the scenario.

    The rule (sim.controllers.fuzzy.SIZING): each MR element's largest top-point
    displacement from its reference and largest top-point velocity in that run.
    """
    if not (isinstance(controller, FuzzyController) and not controller.sized):
        return controller
    model = params.numeric()
    passive = simulate(params, scenario, Passive(), dt=dt)
    mr = [f for f, k in zip(model.forces, model.force_kinds) if k in ("mr_damper", "mr_strut")]
    top = np.array([np.max(np.abs(passive[f"top_{f}"] - passive[f"top_{f}"][0])) for f in mr])
    vel = np.array([np.max(np.abs(passive[f"top_vel_{f}"])) for f in mr])
    return size_from(controller, top, vel, mr)


def _sized_batch(controller, sets, scenarios, road_index, dt, record_rate, structure) -> np.ndarray:
    """The kernel parameters of an unsized fuzzy law for every run, each sized from its own passive run."""
    model = sets[0].numeric()
    passive = simulate_batch(sets, scenarios, Passive(), dt=dt, record_rate=record_rate, record=True,
                             road_index=road_index)
    mr = structure_mr_names(model)
    rows = []
    for b in range(len(passive.data)):
        top = np.array([np.max(np.abs(passive.data[b][:, passive.column(f"top_{f}")]
                                      - passive.data[b][0, passive.column(f"top_{f}")])) for f in mr])
        vel = np.array([np.max(np.abs(passive.data[b][:, passive.column(f"top_vel_{f}")])) for f in mr])
        rows.append(size_from(controller, top, vel, mr).kernel_params(len(mr)))
    return np.array(rows)


def structure_mr_names(model) -> tuple[str, ...]:
    """The MR elements of ``model`` (a NumericModel), model order."""
    return tuple(f for f, k in zip(model.forces, model.force_kinds) if k in ("mr_damper", "mr_strut"))


def simulate(params: ModelParameters, scenario: Scenario, controller: Controller | None = None,
             dt: float | None = None, record_rate: float = DEFAULT_RECORD_RATE, solver: str = "fast",
             energy: bool = False, **reference_options) -> SimulationResult:
    """Simulate one taxi run.

    Parameters
    ----------
    params : model parameters (sim.parameters.load_parameters)
    scenario : runway and duration (sim.road.load_scenario)
    controller : voltage law (default: passive, V = 0)
    dt : fixed step of the compiled core, s (default: :func:`default_dt` of the scenario); the reference solver chooses its own
        steps, so giving one with it is refused
    record_rate : sampling rate of the result, Hz
    solver : "fast" (the compiled core) or "reference" (scipy solve_ivp Radau, sim.reference)
    energy : also record the energies (kinetic, stored, dissipated, external work), J
    """
    controller = controller or Passive()
    if solver == "reference":
        if dt is not None:
            raise MrgearError(f"dt = {dt:g} s is the fast core's fixed step; the reference solver (Radau) chooses "
                              "its own steps from its tolerances: drop --dt or use --solver fast")
        from .reference import simulate_reference
        return simulate_reference(params, scenario, controller, record_rate=record_rate, **reference_options)
    if solver != "fast":
        raise MrgearError(f"unknown solver '{solver}' (fast, reference)")
    if dt is None:
        dt = default_dt([scenario])
    controller = sized(controller, params, scenario, dt)
    logger.debug("simulate %s: %s on %s, %g s at dt %g s", params.model, controller.name, scenario.name,
                 scenario.duration, dt)
    structure = core.structure(params.model)
    cparams = controller_parameters(controller, structure)
    split = reference_options.pop("split_breakpoints", True)
    model, names, outputs, t = _run([params], [scenario], np.zeros(1, np.int64), controller, cparams, dt,
                                    record_rate, True, energy, f"{controller.name} on {scenario.name}", split)
    return SimulationResult(t, outputs[0].records, [n for n, _ in names], [u for _, u in names], controller.name,
                            scenario.name, {"dt": dt, "solver": "fast (generated core, ETD-RK4)",
                                            "law": controller.settings(structure_mr_names(model)),
                                            **controller.provenance(), **params.provenance()},
                            outputs[0].summary, tuple(zip(model.forces, model.force_kinds)))


def simulate_batch(param_sets: Sequence[ModelParameters], scenarios: Sequence[Scenario] | Scenario,
                   controller: Controller | None = None, controller_params: np.ndarray | None = None,
                   dt: float | None = None, record_rate: float = DEFAULT_RECORD_RATE,
                   record: bool = False, road_index: Sequence[int] | None = None,
                   energy: bool = False) -> BatchResult:
    """Run many cases in parallel on the compiled core (all cores).

    Parameters
    ----------
    param_sets : one ModelParameters per run (or a single-element list reused for every run)
    scenarios : one shared scenario, or several (all with the same duration)
    controller : the law (its kind is shared by the batch)
    controller_params : (runs, k) kernel parameters per run (default: the controller's own, for every run)
    road_index : which scenario each run uses (default: run b uses scenario b, or 0 if one)
    record : keep the full signals (memory: runs x samples x signals floats)
    energy : also record the energies
    """
    controller = controller or Passive()
    scenarios = [scenarios] if isinstance(scenarios, Scenario) else list(scenarios)
    dt = default_dt(scenarios) if dt is None else dt
    runs = max(len(param_sets), len(scenarios), 0 if controller_params is None else len(controller_params))
    if road_index is None:
        road_index = np.zeros(runs, np.int64) if len(scenarios) == 1 else np.arange(runs)
    road_index = np.asarray(road_index, np.int64)
    if len(road_index) != runs or road_index.max() >= len(scenarios):
        raise MrgearError("simulate_batch: road_index does not match the scenarios")
    durations = {s.duration for s in scenarios}
    if len(durations) != 1:
        raise MrgearError(f"simulate_batch: scenarios have different durations {sorted(durations)}")
    sets = list(param_sets) if len(param_sets) == runs else list(param_sets) * runs
    if len(sets) != runs:
        raise MrgearError(f"simulate_batch: {len(param_sets)} parameter sets for {runs} runs")
    structure = core.structure(sets[0].model)
    if controller_params is None and isinstance(controller, FuzzyController) and not controller.sized:
        # each run's universes from its own passive run, as simulate() sizes them
        controller_params = _sized_batch(controller, sets, scenarios, road_index, dt, record_rate, structure)
        controller = controller.with_scales(np.ones(structure.nm), np.ones(structure.nm))
    cparams = controller_parameters(controller, structure, runs, controller_params)
    label = f"a batch of {runs} runs of {scenarios[0].duration:g} s at dt = {dt:g} s"
    _, names, outputs, t = _run(sets, scenarios, road_index, controller, cparams, dt, record_rate, record, energy,
                                label)
    rms = np.array([o.rms for o in outputs])
    peak = np.array([o.peak for o in outputs])
    data = np.array([o.records for o in outputs]) if record else None
    summary = np.array([o.summary for o in outputs])
    return BatchResult([n for n, _ in names], rms, peak, data, t if record else None, summary)
