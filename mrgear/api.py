"""The Python front door: load a model, run it, get results that carry their signals with names and units.

Every argument is checked as the command line checks its options
(:mod:`mrgear.analysis.checks`), so a mistake is one :class:`MrgearError` line
here too.  Nothing is written to disk except by :meth:`Model.fmu`, :func:`derive`
and the entry points of the ``mrgear`` commands that write their directory
(:meth:`Model.modal_report`, :meth:`Model.hysteresis_report`, :meth:`Model.compare`, :meth:`Model.tune_report`, :meth:`Model.freq_report`,
:meth:`Model.sweep`, :meth:`Model.droptest`, :meth:`Model.touchdown_report`, :meth:`Model.landing_loads_report`,
:func:`validate`, :func:`report`, :func:`reproduce`): the commands parse their
options and call this module.  Messages go to :mod:`logging` (loggers
``mrgear.<module>``), never to stdout or stderr.

Examples
--------
>>> import mrgear
>>> model = mrgear.load_model("quarter_car")
>>> model.name, model.coordinates
('quarter_car', ('zs', 'zu'))
>>> model.modes().hz.round(3).tolist()
[1.21, 10.968]
"""

from __future__ import annotations

import dataclasses
import logging
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from mrgear.analysis import checks
from mrgear.sim.errors import MrgearError

__all__ = ["MrgearError", "Model", "load_model", "derive", "derive_check", "configure", "Modes", "FrequencyResponse",
           "HysteresisLoops", "Tuning", "validate", "report", "reproduce"]

logger = logging.getLogger(__name__)

#: The model every command uses when none is named.
DEFAULT_MODEL = "aircraft10"


class DescriptionError(MrgearError, ValueError):
    """A model description (or a generated module) is malformed, as a :class:`MrgearError`."""


def _described(call, *args, **kwargs):
    """``call(*args, **kwargs)`` with a description's or a generated module's error as one MrgearError line."""
    try:
        return call(*args, **kwargs)
    except ValueError as err:  # both errors are ValueErrors; the description's module (SymPy) only when one is raised
        from mrgear.derive.description import ModelDescriptionError
        from mrgear.generated import EditedModuleError

        if isinstance(err, (ModelDescriptionError, EditedModuleError)):
            raise DescriptionError(" ".join(str(err).split())) from None
        raise


def configure(cache_dir: str | Path | None = None, backend: str | None = None) -> None:
    """Set up the process for mrgear explicitly; importing mrgear never does.

    ``mrgear``'s command line calls ``configure(backend="Agg")``: its figures go
    to files.  A notebook needs neither setting.

    Parameters
    ----------
    cache_dir : str or Path, optional
        Directory for the compiled numba kernels (default: ``$MRGEAR_CACHE_DIR``,
        else ``$XDG_CACHE_HOME/mrgear``, else ``~/.cache/mrgear``).  Only mrgear's
        kernels go there; ``NUMBA_CACHE_DIR`` is left alone.
    backend : str, optional
        A matplotlib backend to switch to (``"Agg"`` for files only); None keeps
        the current one.

    Examples
    --------
    >>> import mrgear
    >>> mrgear.configure()          # nothing changes
    """
    if cache_dir is not None:
        from mrgear.sim.core.kernel import set_cache_dir

        set_cache_dir(cache_dir)
    if backend is not None:
        import sys

        if "matplotlib" in sys.modules:
            sys.modules["matplotlib"].use(backend)
        else:  # matplotlib reads it when it is first imported: a command that draws nothing never imports it
            os.environ["MPLBACKEND"] = backend


def derive(model: str | Path, out_dir: str | Path | None = None) -> list[Path]:
    """Derive a model description's equations of motion and write its generated module.

    Only what changed is written: a module that records the description's hash
    is not derived again.  (``mrgear.derive`` is also the subpackage of the
    derivation code; calling it calls this function.)

    Parameters
    ----------
    model : str or Path
        A shipped model name (``derive/models/NAME.toml``) or a description file ``FILE.toml``.
    out_dir : str or Path, optional
        Directory to write to (default: where ``mrgear derive`` writes: the checkout's
        ``generated/``, ``$MRGEAR_GENERATED_DIR``, or the user data directory).

    Returns
    -------
    list of Path
        The files written (empty when the generated module was up to date).

    Raises
    ------
    MrgearError
        A missing or malformed description, named with the file, table and key.

    Examples
    --------
    >>> import mrgear
    >>> mrgear.derive("quarter_car")   # shipped and up to date: nothing written
    []
    """
    from mrgear.derive.codegen import generate

    return _described(generate, model, None if out_dir is None else Path(out_dir))


def derive_check(models: Sequence[str | Path] = ()) -> list[Path]:
    """Check that the generated modules of ``models`` are current, where the commands find them.

    Parameters
    ----------
    models : sequence of str or Path
        Shipped model names or description files (default: every shipped model).

    Returns
    -------
    list of Path
        The directories checked (each module where the commands look for it, else where ``derive``
        would write it).

    Raises
    ------
    MrgearError
        One line naming every stale module and why, with the ``mrgear derive`` command that fixes it.

    Examples
    --------
    >>> import mrgear
    >>> [p.name for p in mrgear.derive_check(["quarter_car"])]
    ['generated']
    """
    from mrgear import generated
    from mrgear.derive.codegen import staleness
    from mrgear.derive.description import load_model as load_description, refuse_shipped_name, shipped_models

    stale, checked = [], []
    for name in list(models) or shipped_models():
        desc = _described(load_description, name)
        _described(refuse_shipped_name, desc)
        found = generated.find(desc.name)
        directory = found.parent if found is not None else generated.output_directory()
        if directory not in checked:
            checked.append(directory)
        reason = staleness(desc, directory)
        if reason is not None:
            stale.append((name, reason))
    if stale:
        again = generated.derive_command(*(str(n) for n, _ in stale) if models else ())
        raise MrgearError(f"generated code is stale: {'; '.join(r for _, r in stale)}: run `{again}`")
    return sorted(checked)


def load_model(name_or_file: str | Path = DEFAULT_MODEL, params: str | Path | None = None,
               gains: str | Path | None = None) -> "Model":
    """Load a derived model with its parameters and controller gains.

    Parameters
    ----------
    name_or_file : str or Path
        A shipped model name (``"aircraft10"``, ``"quarter_car"``, ``"droprig_mr"``,
        ...) or a model description ``FILE.toml`` derived with :func:`derive`.
    params : str or Path, optional
        Parameter TOML file (default: ``params/<model>.toml``).
    gains : str or Path, optional
        Controller gains TOML file (default: ``<params file stem>.gains.toml``
        beside the parameter file, else ``params/<model>.gains.toml``, if either
        exists, else no gains: every law with defaults still runs).

    Returns
    -------
    Model

    Raises
    ------
    MrgearError
        An unknown model, a description edited since it was derived (the message
        names the ``mrgear derive`` to run), a missing or malformed parameter or
        gains file: one line naming the file, key and value.

    Examples
    --------
    >>> import mrgear
    >>> mrgear.load_model("quarter_car").forces
    ('mr',)
    >>> mrgear.load_model("no_such_model")
    Traceback (most recent call last):
    ...
    mrgear.sim.errors.MrgearError: no generated model 'no_such_model': give a shipped model name or a description FILE.toml (derived with `mrgear derive FILE.toml`)
    """
    from mrgear.sim.gains import load_gains
    from mrgear.sim.parameters import load_parameters

    name = _described(checks.resolve_model, name_or_file)
    parameters = _described(load_parameters, params, name)
    numeric = _described(parameters.numeric)
    description = name_or_file if str(name_or_file).endswith(".toml") else None
    return Model(parameters, numeric, load_gains(gains, numeric, parameters.source), description)


@dataclass(frozen=True)
class Modes:
    """Undamped and damped modes of a model.

    Attributes
    ----------
    omega : ndarray
        Undamped natural frequencies, rad/s, ascending.
    shapes : ndarray
        Mass-normalised mode shapes, one column per mode (``phi^T M phi = I``).
    labels : list of str
        The coordinates holding most of each mode's kinetic energy.
    coordinates : tuple of str
        The rows of ``shapes``.
    poles : ndarray
        Poles of the linear model with each MR damper as a viscous element, 1/s.
    damped_omega : ndarray
        Natural frequency of each pole, rad/s.
    zeta : ndarray
        Damping ratio of each pole, -.
    """

    omega: np.ndarray
    shapes: np.ndarray
    labels: list[str]
    coordinates: tuple[str, ...]
    poles: np.ndarray
    damped_omega: np.ndarray
    zeta: np.ndarray

    @property
    def hz(self) -> np.ndarray:
        """Undamped natural frequencies, Hz."""
        return self.omega / (2 * math.pi)


@dataclass(frozen=True)
class FrequencyResponse:
    """Frequency responses of a linear view of the model to ground displacement.

    Attributes
    ----------
    freqs_hz : ndarray
        Frequencies, Hz.
    outputs : list of str
        Output names: each coordinate, its rate ``<q>_vel``, then the accelerations ``<q>_acc`` the view has.
    units : list of str
        Unit of each output per metre of ground input (``"m/m"``, ``"rad/m"``, ``"m/s^2/m"``).
    H : ndarray
        Complex response, outputs x frequencies.
    view : str
        ``"structural"`` or ``"small-signal"``.
    voltage : float
        MR voltage, V.
    tires : str
        Which tires the ground moves (``"all"`` in phase, or one input or force element).
    """

    freqs_hz: np.ndarray
    outputs: list[str]
    units: list[str]
    H: np.ndarray
    view: str
    voltage: float
    tires: str

    def __getitem__(self, output: str) -> np.ndarray:
        """The complex response of ``output`` at every frequency."""
        if output not in self.outputs:
            raise KeyError(f"no output '{output}'; outputs: {', '.join(self.outputs)}")
        return self.H[self.outputs.index(output)]

    def magnitude(self, output: str) -> np.ndarray:
        """The magnitude ``|H|`` of one output at every frequency.

        Parameters
        ----------
        output : str
            An output name (one of ``outputs``).

        Returns
        -------
        ndarray
            The magnitude, in the output's unit per metre of ground input.
        """
        return np.abs(self[output])

    def to_dataframe(self):
        """Magnitude and phase (deg) of every output, indexed by frequency (Hz); needs pandas."""
        pd = _pandas()
        columns = {}
        for name in self.outputs:
            columns[f"{name}_magnitude"] = np.abs(self[name])
            columns[f"{name}_phase_deg"] = np.degrees(np.angle(self[name]))
        return pd.DataFrame(columns, index=pd.Index(self.freqs_hz, name="frequency_hz"))


@dataclass(frozen=True)
class HysteresisLoops:
    """The damper alone under a sinusoidal stroke: the last cycle at each voltage.

    Attributes
    ----------
    freq_hz : float
        Stroke frequency, Hz.
    amp_m : float
        Stroke amplitude, m.
    loops : dict
        Voltage (V) -> ``(stroke m, velocity m/s, force N)`` arrays over the last cycle.
    peaks : list of dict
        Per voltage: ``voltage_V``, ``f_max_N``, ``f_min_N``, ``energy_per_cycle_J``.
    """

    freq_hz: float
    amp_m: float
    loops: dict
    peaks: list[dict]


@dataclass(frozen=True)
class Tuning:
    """Gains of a law tuned by particle swarm optimisation.

    Attributes
    ----------
    law : str
        The law tuned.
    gains : LawGains
        The best gains, as a gains file holds them (``mrgear.sim.gains.render_gains`` writes one).
    names : list of str
        The name of each tuned value.
    best : ndarray
        The best values, in the order of ``names``.
    fitness : float
        The fitness J of the best gains, - (passive = 1; lower is better).
    history : ndarray
        Best fitness after each iteration, -.
    evaluations : int
        Runs evaluated.
    """

    law: str
    gains: object
    names: list[str]
    best: np.ndarray
    fitness: float
    history: np.ndarray
    evaluations: int


def _pandas():
    try:
        import pandas as pd
    except ImportError:
        raise MrgearError("to_dataframe needs pandas: pip install pandas") from None
    return pd


class Model:
    """A derived model with its parameters and gains: the object :func:`load_model` returns.

    Parameters
    ----------
    params : ModelParameters
        Validated parameter values (``mrgear.sim.parameters.load_parameters``).
    numeric : NumericModel
        The numeric matrices of the model at these values.
    gains : Gains
        Controller gains (``mrgear.sim.gains.load_gains``).
    description : str or Path, optional
        The description file the model came from (None for a shipped model).

    Attributes
    ----------
    name : str
        The model's name.
    coordinates : tuple of str
        The generalized coordinates, in the model's order.
    forces : tuple of str
        The force elements (MR dampers, struts, tires).
    """

    def __init__(self, params, numeric, gains, description: str | Path | None = None):
        self.params = params
        self.numeric = numeric
        self.gains = gains
        self.description = description

    def __repr__(self) -> str:
        return f"<mrgear.Model {self.name!r}: {len(self.coordinates)} coordinates, forces {list(self.forces)}>"

    @property
    def name(self) -> str:
        return self.params.model

    @property
    def coordinates(self) -> tuple[str, ...]:
        return tuple(self.numeric.coordinates)

    @property
    def forces(self) -> tuple[str, ...]:
        return tuple(self.numeric.forces)

    # ------------------------------------------------------------------ building blocks

    def scenario(self, scenario=None, duration: float | None = None):
        """A runway scenario for this model.

        Parameters
        ----------
        scenario : str, Path or Scenario, optional
            A shipped scenario name (``"paper"``, ``"bump"``, ``"bump_10cm"``,
            ``"rough_c"``), a scenario TOML file, or a Scenario (default: ``"paper"``).
        duration : float, optional
            Length of the run, s (default: the scenario's).

        Returns
        -------
        Scenario

        Examples
        --------
        >>> import mrgear
        >>> mrgear.load_model("quarter_car").scenario("bump", duration=2.0).duration
        2.0
        """
        from mrgear.sim.road import SCENARIOS_DIR, Scenario, _check_reached, load_scenario

        if isinstance(scenario, Scenario):
            found = scenario
        else:
            path = None if scenario is None else Path(scenario)
            if path is not None and path.suffix != ".toml" and (SCENARIOS_DIR / f"{scenario}.toml").is_file():
                path = SCENARIOS_DIR / f"{scenario}.toml"
            found = load_scenario(path, self.numeric)
        if duration is not None:
            duration = checks.positive(duration, "duration")
            _check_reached(found.source or found.name, found.runway, duration)
            found = dataclasses.replace(found, duration=duration)
        return found

    def controller(self, name):
        """A voltage law for this model, with its gains from the model's gains file.

        Parameters
        ----------
        name : str or Controller
            ``passive``, ``constant:V``, ``pid``, ``fuzzy``, ``skyhook``,
            ``skyhook-continuous``, ``groundhook``, ``hybrid``, ``lqr``,
            ``passive-on``, ``force-tracking``; a Controller is returned as it is.

        Returns
        -------
        Controller

        Examples
        --------
        >>> import mrgear
        >>> mrgear.load_model("quarter_car").controller("constant:2").name
        'constant:2'
        """
        if not isinstance(name, str):
            return name
        return checks.build_controllers([name], self.numeric, self.gains)[0]

    # ------------------------------------------------------------------ ride

    def simulate(self, scenario=None, controller="passive", dt: float | None = None, solver: str = "fast",
                 duration: float | None = None, energy: bool = False):
        """One nonlinear taxi run (what ``mrgear simulate`` computes).

        Parameters
        ----------
        scenario : str, Path or Scenario, optional
            The runway (see :meth:`scenario`; default ``"paper"``).
        controller : str or Controller, optional
            The voltage law (see :meth:`controller`; default ``"passive"``, 0 V).
        dt : float, optional
            Integrator step of the fast solver, s (default: 1e-3, halved until the runway's
            fastest content has 8 steps per cycle, as ``mrgear simulate``; the reference
            solver chooses its own steps and refuses one).
        solver : {"fast", "reference"}
            The compiled kernel, or scipy's ``solve_ivp`` Radau (constant voltages only).
        duration : float, optional
            Length of the run, s (default: the scenario's).
        energy : bool
            Also record the energies, J.

        Returns
        -------
        SimulationResult
            ``result.t`` (s), ``result[name]`` (a signal), ``result.unit(name)``,
            ``result.rms(name)``, ``result.metrics()``, ``result.to_dataframe()``
            (with pandas) and ``result.save(out)`` (``signals.csv``, ``metrics.json``).

        Raises
        ------
        MrgearError
            A bad option, a law the model cannot run, a run that diverges (naming the time).

        Examples
        --------
        >>> import mrgear
        >>> model = mrgear.load_model("quarter_car")
        >>> run = model.simulate("bump", "passive", duration=2.0)
        >>> run.unit("zs_acc"), round(run.rms("zs_acc"), 3)
        ('m/s^2', 1.061)
        >>> model.simulate("bump", dt=-1)
        Traceback (most recent call last):
        ...
        mrgear.sim.errors.MrgearError: dt -1: expected a positive number
        """
        from mrgear.sim.simulate import DEFAULT_DT, MIN_STEPS_PER_CYCLE, default_dt, simulate

        dt = None if dt is None else checks.positive(dt, "dt")
        if solver not in ("fast", "reference"):
            raise MrgearError(f"solver {solver!r}: one of fast, reference")
        law = self.controller(controller)
        found = self.scenario(scenario, duration)
        if dt is None and solver == "fast" and default_dt([found]) < DEFAULT_DT:
            logger.info("step %g s instead of %g s: the runway's fastest content needs %d steps per cycle",
                        default_dt([found]), DEFAULT_DT, MIN_STEPS_PER_CYCLE)
        return simulate(self.params, found, law, dt=dt, solver=solver, energy=energy)

    def tune(self, scenario=None, law: str = "pid", particles: int = 30, iterations: int = 50, seed: int = 0,
             duration: float | None = None, progress: bool = False) -> Tuning:
        """Tune a law's gains by particle swarm optimisation on a scenario (``mrgear tune`` without DE).

        Parameters
        ----------
        scenario : str, Path or Scenario, optional
            The runway (default ``"paper"``).
        law : {"pid", "fuzzy", "skyhook-continuous", "hybrid", "lqr"}
            The law to tune (fuzzy: its universes' scales and output range per MR element, from its sized
            scales).
        particles : int
            Swarm size, at least 2.
        iterations : int
            PSO iterations, at least 1.
        seed : int
            Random seed, >= 0: the same seed gives the same gains.
        duration : float, optional
            Length of each run, s (default: the scenario's).
        progress : bool
            Show a progress bar.

        Returns
        -------
        Tuning

        Examples
        --------
        >>> import mrgear
        >>> model = mrgear.load_model("quarter_car")
        >>> tuned = model.tune("bump", particles=4, iterations=2, duration=2.0)   # a tiny budget: 12 runs
        >>> tuned.names, tuned.evaluations, round(tuned.fitness, 3)
        (['Kp_mr', 'Ki_mr', 'Kd_mr'], 12, 1.798)
        >>> model.tune("bump", particles=1)
        Traceback (most recent call last):
        ...
        mrgear.sim.errors.MrgearError: particles 1: expected a whole number >= 2
        """
        from mrgear.sim.controllers import controlled_forces
        from mrgear.sim.pso import PSOSettings
        from mrgear.sim.simulate import sized
        from mrgear.sim.tuning import pid_box, tune_law, tune_pid

        tunable = ("pid", "fuzzy", "skyhook-continuous", "hybrid", "lqr")
        if law not in tunable:
            raise MrgearError(f"law {law!r}: tunable laws are {', '.join(tunable)}")
        settings = PSOSettings(particles=checks.whole(particles, "particles", 2),
                               iterations=checks.whole(iterations, "iterations", 1),
                               seed=checks.whole(seed, "seed", 0))
        found = self.scenario(scenario, duration)
        forces = controlled_forces(self.numeric)
        if law == "pid":
            from mrgear.analysis.tune import pid_template

            template = pid_template(self.numeric, self.gains)
            result = tune_pid(self.params, found, settings, progress=progress, with_de=False, template=template).pso
            names = pid_box(forces)[2]
        else:
            from mrgear.sim.controllers import build

            template = sized(build(law, self.numeric, self.gains, self.params), self.params, found)
            result = tune_law(self.params, found, template, settings, progress=progress)
            names = template.vector_names(forces)
        gains = template.from_vector(result.best_x).to_gains(forces)
        return Tuning(law, gains, list(names), result.best_x, float(result.best_f), np.asarray(result.history),
                      int(result.evaluations))

    # ------------------------------------------------------------------ linear analysis

    def modes(self, damper_viscous: float | None = None) -> Modes:
        """Natural frequencies, mode shapes and damped modes (what ``mrgear modal`` computes).

        Parameters
        ----------
        damper_viscous : float, optional
            Viscous coefficient of each MR damper for the damped modes, before gear
            force scaling, N s/m, >= 0 (default: ``c0a`` of the parameter file).

        Returns
        -------
        Modes

        Examples
        --------
        >>> import mrgear
        >>> modes = mrgear.load_model("quarter_car").modes()
        >>> modes.labels
        ['body', 'wheel']
        """
        from mrgear.analysis import modal
        from mrgear.sim.linear import linear_view

        checks.viscous(damper_viscous, "damper_viscous")
        view = linear_view(self.params)  # tires and struts at their static state, as `mrgear modal`
        undamped = modal.natural_frequencies(view)
        damped = modal.damped_modes(view, self.params, viscous=damper_viscous)
        return Modes(undamped.omega, undamped.shapes, list(undamped.labels), self.coordinates, damped.poles,
                     damped.omega, damped.zeta)

    def frequency_response(self, voltage: float = 0.0, fmin: float = 0.2, fmax: float = 25.0, points: int = 600,
                           tires: str = "all", view: str = "structural") -> FrequencyResponse:
        """Frequency response of a linear view of the model to ground displacement (as ``mrgear freq`` draws).

        Parameters
        ----------
        voltage : float
            MR voltage, V, in [0, 5].
        fmin, fmax : float
            Frequency band, Hz, 0 < fmin < fmax.
        points : int
            Frequencies, log-spaced.
        tires : str
            ``"all"`` (every tire in phase), a runway input or a force element (the tire under it) alone.
        view : {"structural", "small-signal"}
            Each MR damper as the viscous ``c0(V)`` x scaling, or linearised at rest.

        Returns
        -------
        FrequencyResponse

        Examples
        --------
        >>> import mrgear
        >>> response = mrgear.load_model("quarter_car").frequency_response(fmin=0.5, fmax=5, points=50)
        >>> peak = response.freqs_hz[response.magnitude("zs").argmax()]
        >>> response.units[0], round(float(peak), 2)
        ('m/m', 1.11)
        >>> mrgear.load_model("quarter_car").frequency_response(voltage=7)
        Traceback (most recent call last):
        ...
        mrgear.sim.errors.MrgearError: voltage 7.0: must be in [0, 5] V
        """
        from mrgear.analysis import frequency as fr
        from mrgear.analysis.stepped_sine import tire_weights

        checks.voltage(checks.finite(voltage, "voltage"), "voltage")
        checks.band(fmin, fmax)
        points = checks.whole(points, "points", 2)
        weights = tire_weights(self.numeric, tires)
        model = fr.linear_view(self.params)  # tires and struts at their static state, as `mrgear freq`
        if view == "structural":
            system = fr.linear_system(model, fr.structural_damping(self.params, voltage, model))
        elif view == "small-signal":
            system = fr.linear_system(model, small_signal=self.params, voltage=voltage)
        else:
            raise MrgearError(f"view {view!r}: one of structural, small-signal")
        freqs = np.logspace(np.log10(fmin), np.log10(fmax), points)
        H = fr.response(system, freqs, weights)
        outputs = list(system.output_labels)
        units = [f"{self._unit(o)}/m" for o in outputs]
        return FrequencyResponse(freqs, outputs, units, np.asarray(H), view, float(voltage), tires)

    def _unit(self, output: str) -> str:
        roles = self.numeric.roles
        for suffix, per in (("_acc", "/s^2"), ("_vel", "/s")):
            if output.endswith(suffix):
                return roles.unit(output[:-len(suffix)]) + per
        return roles.unit(output)

    def hysteresis(self, freq: float = 2.0, amp: float = 0.005, voltages: Sequence[float] = (0.0, 2.0, 4.0),
                   cycles: int = 5, x0: float | None = None) -> HysteresisLoops:
        """The model's MR damper alone under a sinusoidal stroke (what ``mrgear hysteresis`` draws).

        Parameters
        ----------
        freq : float
            Stroke frequency, Hz.
        amp : float
            Stroke amplitude, m.
        voltages : sequence of float
            Voltages, V, each in [0, 5].
        cycles : int
            Cycles to run; the last is kept.
        x0 : float, optional
            Accumulator preload, m (default: the parameter file's).

        Returns
        -------
        HysteresisLoops

        Raises
        ------
        MrgearError
            A voltage outside [0, 5] V, a model without an ``[mr_damper]`` table, a
            stroke that needs more than 1e7 steps.

        Examples
        --------
        >>> import mrgear
        >>> loops = mrgear.load_model("aircraft10").hysteresis(voltages=[0, 2], cycles=2)
        >>> [round(p["f_max_N"]) for p in loops.peaks]
        [111, 699]
        >>> mrgear.load_model("aircraft10").hysteresis(voltages=[0, 6])
        Traceback (most recent call last):
        ...
        mrgear.sim.errors.MrgearError: voltages [6.0]: every voltage must be in [0, 5] V (the range every law is clipped to)
        """
        from mrgear.analysis.hysteresis import _response, sine_steps

        checks.has_damper(self.params, "hysteresis()")
        freq = checks.positive(freq, "freq")
        amp = checks.positive(amp, "amp")
        cycles = checks.whole(cycles, "cycles")
        voltages = checks.voltages(voltages)
        damper = self.params.damper
        if x0 is not None:
            damper = dataclasses.replace(damper, x0=checks.finite(x0, "x0"))
        steps = sine_steps(damper, freq, amp, voltages, cycles)
        loops, peaks = {}, []
        for v in voltages:
            r = _response(damper, freq, amp, v, cycles, steps, 1.0)
            s = r.last_cycle()
            loops[v] = (r.stroke[s], r.velocity[s], r.force[s])
            peaks.append(dict(voltage_V=v, f_max_N=float(r.force[s].max()), f_min_N=float(r.force[s].min()),
                              energy_per_cycle_J=r.dissipated_energy()))
        return HysteresisLoops(freq, amp, loops, peaks)

    # ------------------------------------------------------------------ touchdown

    def drop(self, sink: float | Sequence[float] = (3.05, 3.66), controllers: Sequence[str] | None = None,
             lift: float | None = None, clearance: float = 0.0, duration: float = 1.0,
             dt: float | None = None) -> list:
        """Drop tests of a drop model at each sink speed with each touchdown law (``mrgear droptest``).

        Parameters
        ----------
        sink : float or sequence of float
            Sink speeds, m/s, each >= 0.
        controllers : sequence of str, optional
            Touchdown laws: ``passive``, ``constant:V``, ``skyhook``, ``force-tracking``
            (default: passive without MR elements, else passive, constant:5, skyhook, force-tracking).
        lift : float, optional
            Lift factor, lift = ``lift`` x weight, >= 0 (default: the parameter file's).
        clearance : float
            Height of the lowest tire above the ground at t = 0, m, >= 0.
        duration : float
            Length of each drop, s.
        dt : float, optional
            Integrator step, s (default 5e-5).

        Returns
        -------
        list of DropResult
            One per (sink, law), sink-major: ``result[name]``, ``result.unit(name)``,
            ``result.summary()`` (efficiency, load factor, energy balance, ...).

        Examples
        --------
        >>> import mrgear
        >>> rig = mrgear.load_model("droprig")
        >>> [run] = rig.drop(sink=3.05, duration=0.5)
        >>> run.law, round(run.summary()["load_factor"], 2)
        ('passive', 2.23)
        """
        from mrgear.sim import drop as D

        sinks = checks.numbers(sink, "sink")
        for s in sinks:
            checks.nonnegative(s, "sink")
        lift = None if lift is None else checks.nonnegative(lift, "lift")
        clearance = checks.nonnegative(clearance, "clearance")
        duration = checks.positive(duration, "duration")
        dt = D.DEFAULT_DT if dt is None else checks.positive(dt, "dt")
        setup = D.setup(self.params, lift)
        laws = self._drop_laws(setup, controllers)
        cases = [D.DropCase(s, clearance=clearance) for s in sinks]
        return D.run_drops(setup, cases, laws, duration=duration, dt=dt)

    def touchdown(self, sink: float = 3.05, nose_up: float = 6.0, roll: float = 0.0,
                  controllers: Sequence[str] | None = None, lift: float | None = None, clearance: float = 0.0,
                  duration: float = 1.0, scenario=None, derotation_time: float | None = None,
                  derotation_rate: float = 2.0, zero_lift_attitude: float | None = None) -> list:
        """An aircraft drop model's landing impact with each touchdown law (``mrgear touchdown``).

        Parameters
        ----------
        sink : float
            Sink speed, m/s, > 0.
        nose_up : float
            Attitude, degrees nose up (the main gears touch first).
        roll : float
            Roll coordinate at touchdown, degrees, the model's sign convention.
        controllers : sequence of str, optional
            Touchdown laws (see :meth:`drop`).
        lift : float, optional
            Lift factor, >= 0 (default: the parameter file's).
        clearance : float
            Height of the lowest tire above the ground at t = 0, m, >= 0.
        duration : float
            Length of the run, s.
        scenario : str, Path or Scenario, optional
            Its runway lies under the tires: the touchdown followed by the roll-out
            (see :meth:`scenario`; default: a flat, still ground).
        derotation_time : float, optional
            With an attitude hold (``[attitude_hold]``): when the pilot starts to lower the
            nose from the touchdown attitude to level, s (default: the attitude is held).
        derotation_rate : float
            How fast the held attitude then moves, degrees per s (deg / s), > 0.
        zero_lift_attitude : float, optional
            With an attitude hold: the nose-up attitude of zero lift, degrees, below the
            touchdown attitude; the lift then follows the held attitude (it falls as the nose
            comes down, the angle of attack being the attitude on the runway). Default: the
            lift does not follow it.

        Returns
        -------
        list of DropResult
            One per law.

        Examples
        --------
        >>> import mrgear
        >>> aircraft = mrgear.load_model("aircraft10_touchdown")
        >>> [run] = aircraft.touchdown(controllers=["constant:5"], duration=0.4)
        >>> round(run.summary()["load_factor"], 1)
        1.7
        """
        from mrgear.sim import drop as D

        sink = checks.positive(sink, "sink")
        nose_up = checks.finite(nose_up, "nose_up")
        roll = checks.finite(roll, "roll")
        lift = None if lift is None else checks.nonnegative(lift, "lift")
        clearance = checks.nonnegative(clearance, "clearance")
        duration = checks.positive(duration, "duration")
        derotation_time = None if derotation_time is None else checks.nonnegative(derotation_time, "derotation_time")
        derotation_rate = checks.positive(derotation_rate, "derotation_rate")
        setup = D.setup(self.params, lift)
        zero_lift = None if zero_lift_attitude is None else checks.finite(zero_lift_attitude, "zero_lift_attitude")
        for value, name in ((derotation_time, "derotation_time"), (zero_lift, "zero_lift_attitude")):
            if value is not None and setup.model.hold_on is None:
                raise MrgearError(f"{name}: model '{setup.name}' has no attitude hold ([attitude_hold] in its "
                                  "description), so nothing lowers the nose")
        case = D.DropCase(sink, pitch=D.nose_up_pitch(setup, nose_up), roll=D.roll_angle(setup, roll),
                          clearance=clearance, derotation_time=derotation_time,
                          derotation_rate=float(np.radians(derotation_rate)),
                          zero_lift=None if zero_lift is None else float(np.radians(zero_lift)))
        rollout = None if scenario is None else self.scenario(scenario)
        runway = None if rollout is None else rollout.runway
        from mrgear.analysis.droptest import rollout_speed

        lift_speed = None if rollout is None else rollout_speed(rollout)  # the lift follows the speed squared
        return D.run_drops(setup, [case], self._drop_laws(setup, controllers), duration=duration, runway=runway,
                           lift_speed=lift_speed)

    def landing_loads(self, conditions: str | Path | None = None, controllers: Sequence[str] | None = None,
                      spin_up: bool = False, duration: float = 1.0, dt: float | None = None,
                      tune: dict | None = None):
        """The CS/FAR 25 landing conditions of a drop model: loads per condition, law and gear (``mrgear landing-loads``).

        Each condition of the conditions file (level landing with the nose wheel just clear and with every
        gear together, 25.479(c); tail-down, 25.481; one-gear, 25.483) is a drop at the file's sink speed and
        lift; per gear the largest vertical ground reaction, the aft drag of 25 % of it where 25.479(d)(1)
        applies, the strut's stroke and the gear load factor, and the condition that sizes each gear.

        Parameters
        ----------
        conditions : str or Path, optional
            Conditions file (default: ``<params file stem>.landing.toml`` beside the parameter file).
        controllers : sequence of str, optional
            Touchdown laws (see :meth:`drop`).
        spin_up : bool
            Also the rational spin-up and spring-back drag of each gear (sim.spinup), from the file's
            ``[spin_up."<gear>"]`` tables.
        duration : float
            Length of each drop, s.
        dt : float, optional
            Integrator step, s (default 5e-4).
        tune : dict, optional
            ``{"particles", "iterations", "seed"}``: first tune the force-tracking law by PSO over every
            condition's drop at once; the laws then run with the tuned gains (``tuned`` holds them).

        Returns
        -------
        LandingLoads
            ``rows`` (one per condition x law x gear), ``sizing`` (per law and gear), ``attitudes`` (deg
            nose up), the drops (``results``) and spin-up runs (``spin``).

        Examples
        --------
        >>> import mrgear
        >>> jet = mrgear.load_model("aircraft10_touchdown")
        >>> loads = jet.landing_loads(controllers=["passive"], duration=0.5)
        >>> row = loads.row("level_all_gears", "passive", "rear-left gear")
        >>> round(row["vertical_max_N"] / 1e3), round(row["drag_rule_N"] / 1e3)
        (261, 65)
        """
        from mrgear.analysis import landing_conditions, landing_loads
        from mrgear.sim import drop as D

        duration = checks.positive(duration, "duration")
        dt = D.DEFAULT_DT if dt is None else checks.positive(dt, "dt")
        path = landing_conditions.default_conditions_file(self.params.source) if conditions is None else conditions
        if conditions is None and not Path(path).is_file():
            raise landing_conditions.LandingConditionsError(
                f"{path}: conditions file not found (model '{self.name}' ships none): give one with --conditions "
                "FILE (the format: params/aircraft10_touchdown.landing.toml)")
        file = landing_conditions.load_conditions(path)
        setup = D.setup(self.params)
        model, tuned = self, None
        if tune is not None:
            from mrgear.sim.controllers.base import needs_mr

            reason = needs_mr(setup.model)
            if reason:
                raise MrgearError(f"tune: the force-tracking law cannot run on model '{self.name}': {reason}")
            tuned, gains = landing_loads.tune_on_conditions(self.params, file, tune, duration=min(duration, 0.8))
            model = Model(self.params, self.numeric, gains, self.description)
        laws = model._drop_laws(setup, controllers)
        loads = landing_loads.landing_loads(self.params, file, laws, spin=bool(spin_up), duration=duration, dt=dt)
        loads.tuned, loads.tune_budget = tuned, tune
        return loads

    def landing_loads_report(self, out: str | Path, conditions: str | Path | None = None,
                             controllers: Sequence[str] | None = None, spin_up: bool = False, duration: float = 1.0,
                             dt: float | None = None, tune: dict | None = None):
        """The landing conditions of :meth:`landing_loads`, written to ``out/`` (``mrgear landing-loads``).

        Parameters
        ----------
        out : str or Path
            Output directory: ``loads.csv``, ``sizing.csv``, ``summary.md``, the figure and its CSV, histories.
        conditions : str or Path, optional
            Conditions file (default: ``<params file stem>.landing.toml`` beside the parameter file).
        controllers : sequence of str, optional
            Touchdown laws (see :meth:`drop`).
        spin_up : bool
            Also the rational spin-up and spring-back drag of each gear.
        duration : float
            Length of each drop, s.
        dt : float, optional
            Integrator step, s (default 5e-4).
        tune : dict, optional
            ``{"particles", "iterations", "seed"}``: tune the force-tracking law over the conditions first
            (see :meth:`landing_loads`); ``gains.toml`` holds the tuned gains.

        Returns
        -------
        LandingLoads
            What was written (see :meth:`landing_loads`).

        Examples
        --------
        >>> import mrgear
        >>> mrgear.load_model("droprig").landing_loads_report("results/landing", conditions="none.toml")
        Traceback (most recent call last):
        ...
        mrgear.analysis.landing_conditions.LandingConditionsError: none.toml: conditions file not found
        """
        from mrgear.analysis import landing_loads
        from mrgear.sim.atomic import note_run

        loads = self.landing_loads(conditions, controllers, spin_up=spin_up, duration=duration, dt=dt, tune=tune)
        note_run(conditions=loads.conditions.source, conditions_sha256=loads.conditions.sha256)
        landing_loads.write_landing_loads(Path(out), loads)
        return loads

    def _drop_laws(self, setup, controllers):
        from mrgear.sim import drop as D

        names = D.default_laws(setup.model) if controllers is None else (
            [controllers] if isinstance(controllers, str) else list(controllers))
        if not names:
            raise MrgearError("controllers: expected at least one name")
        return checks.distinct_controllers([D.law(name, setup, self.gains) for name in names])

    # ------------------------------------------------------------------ export

    def fmu(self, out: str | Path, cosim: bool = False, sink: float | None = None, nose_up: float = 0.0,
            roll: float = 0.0, lift: float | None = None, clearance: float = 0.0) -> Path:
        """Write an FMI 2.0 FMU of the model (``mrgear fmu``); needs fmpy and a C compiler.

        Parameters
        ----------
        out : str or Path
            The ``.fmu`` file to write (replaced only if mrgear wrote it).
        cosim : bool
            Also a Co-Simulation interface (RK4 inside the FMU).
        sink : float, optional
            Sink speed, m/s, >= 0: a drop model's FMU starts at touchdown (default: at rest).
        nose_up, roll : float
            Attitude at touchdown, degrees (need ``sink``).
        lift : float, optional
            Lift factor, >= 0 (default: the parameter file's).
        clearance : float
            Height of the lowest tire above the ground at t = 0, m (needs ``sink``).

        Returns
        -------
        Path
            The FMU written.

        Examples
        --------
        >>> import mrgear
        >>> mrgear.load_model("quarter_car").fmu("quarter_car.zip")
        Traceback (most recent call last):
        ...
        mrgear.analysis.fmu.FMUError: out 'quarter_car.zip': an FMU file name ends in .fmu
        """
        from types import SimpleNamespace

        from mrgear.analysis.fmu import FMUError, build_fmu, start_case

        if Path(out).suffix != ".fmu":
            raise FMUError(f"out {str(out)!r}: an FMU file name ends in .fmu")
        if sink is None and (nose_up or roll or clearance or lift is not None):
            raise FMUError("nose_up, roll, lift and clearance set the touchdown start: give sink too")
        options = SimpleNamespace(
            sink=None if sink is None else checks.nonnegative(sink, "sink"),
            nose_up=checks.finite(nose_up, "nose_up"), roll=checks.finite(roll, "roll"),
            lift=None if lift is None else checks.nonnegative(lift, "lift"),
            clearance=checks.nonnegative(clearance, "clearance"))
        start = start_case(options, self.params)
        return _described(build_fmu, self.params, Path(out), cosim=cosim, description=self.description, start=start)

    # ------------------------------------------------------------------ the commands' directories
    #
    # What each `mrgear` command writes, as one call: the command parses its
    # options and calls these.  Each writes its directory atomically (a failed
    # run leaves the earlier results as they were) and returns what it printed
    # its lines from.

    def modal_report(self, out: str | Path, damper_viscous: float | None = None) -> dict:
        """Modal analysis written to ``out/``: CSV and Markdown tables and a mode-shape figure (``mrgear modal``).

        Parameters
        ----------
        out : str or Path
            Output directory.
        damper_viscous : float, optional
            Viscous coefficient of each MR damper for the damped modes, before gear
            force scaling, N s/m, >= 0 (default: ``c0a`` of the parameter file).

        Returns
        -------
        dict
            ``omega_rad_s`` and ``labels`` of the undamped modes (what :meth:`modes` gives).

        Examples
        --------
        >>> import mrgear
        >>> mrgear.load_model("quarter_car").modal_report("results/modal", damper_viscous=-1)
        Traceback (most recent call last):
        ...
        mrgear.sim.errors.MrgearError: damper_viscous -1: a viscous coefficient must not be negative
        """
        from mrgear.analysis import modal_report

        checks.viscous(damper_viscous, "damper_viscous")
        return modal_report.run(self.params, Path(out), viscous=damper_viscous)

    def hysteresis_report(self, out: str | Path, freq: float = 2.0, amp: float = 0.005,
                          voltages: Sequence[float] = (0.0, 2.0, 4.0), cycles: int = 5,
                          x0: float | None = None) -> list[dict]:
        """The damper's loops written to ``out/``: figures, their CSVs and ``peaks.csv`` (``mrgear hysteresis``).

        Parameters
        ----------
        out : str or Path
            Output directory.
        freq : float
            Stroke frequency, Hz.
        amp : float
            Stroke amplitude, m.
        voltages : sequence of float
            Voltages, V, each in [0, 5].
        cycles : int
            Cycles to run; the last is reported.
        x0 : float, optional
            Accumulator preload, m (default: the parameter file's).

        Returns
        -------
        list of dict
            Per voltage: ``voltage_V``, ``f_max_N``, ``f_min_N``, ``energy_per_cycle_J`` (as :meth:`hysteresis`).

        Examples
        --------
        >>> import mrgear
        >>> mrgear.load_model("aircraft10").hysteresis_report("results/hysteresis", voltages=[0, 6])
        Traceback (most recent call last):
        ...
        mrgear.sim.errors.MrgearError: voltages [6.0]: every voltage must be in [0, 5] V (the range every law is clipped to)
        """
        from mrgear.analysis import hysteresis

        checks.has_damper(self.params, "hysteresis_report()")
        damper = self.params.damper
        if x0 is not None:
            damper = dataclasses.replace(damper, x0=checks.finite(x0, "x0"))
        voltages = checks.voltages(voltages)
        return hysteresis.run(damper, Path(out), freq, amp, voltages, cycles)

    def compare(self, out: str | Path, scenario=None, controllers: Sequence[str] = ("passive", "pid", "fuzzy")) -> dict:
        """Run several voltage laws on one scenario and write ``out/`` (``mrgear compare``).

        Parameters
        ----------
        out : str or Path
            Output directory: a figure and CSV per shown coordinate, voltages, forces,
            runway, ``metrics.csv`` (and the paper's claims for the paper's model).
        scenario : str, Path or Scenario, optional
            The runway (see :meth:`scenario`; default ``"paper"``).
        controllers : sequence of str
            The laws (see :meth:`controller`), none twice.

        Returns
        -------
        dict
            ``claims`` (the paper's claims checked, empty for another model), ``metrics``
            (the rows of ``metrics.csv``) and ``figures`` (their file stems).

        Examples
        --------
        >>> import mrgear
        >>> mrgear.load_model("quarter_car").compare("results/compare", controllers=["passive", "passive"])
        Traceback (most recent call last):
        ...
        mrgear.sim.errors.MrgearError: controllers named twice: ['passive']
        """
        from mrgear.analysis import compare

        laws = checks.build_controllers(controllers, self.numeric, self.gains)
        return compare.run(self.params, self.scenario(scenario), laws, Path(out))

    def tune_report(self, out: str | Path, scenario=None, law: str = "pid", particles: int = 30,
                    iterations: int = 50, seed: int = 0, with_de: bool = True, progress: bool = False) -> dict:
        """Tune a law's gains by PSO and write ``out/`` with ``gains.toml`` and ``tune.md`` (``mrgear tune``).

        Parameters
        ----------
        out : str or Path
            Output directory.
        scenario : str, Path or Scenario, optional
            The runway (default ``"paper"``).
        law : {"pid", "fuzzy", "skyhook-continuous", "hybrid", "lqr"}
            The law to tune.
        particles, iterations, seed : int
            The swarm's size (>= 2), iterations (>= 1) and random seed (>= 0).
        with_de : bool
            For ``pid``: also the differential-evolution baseline.
        progress : bool
            Show progress bars.

        Returns
        -------
        dict
            The tuning's summary: ``best_fitness``, ``elapsed_s`` and, for ``pid``,
            ``pso_best_fitness``, ``reference_fitness``, ``de_best_fitness``, ``best_by``.

        Examples
        --------
        >>> import mrgear
        >>> mrgear.load_model("quarter_car").tune_report("results/tune", particles=1)
        Traceback (most recent call last):
        ...
        mrgear.sim.errors.MrgearError: particles 1: expected a whole number >= 2
        """
        from mrgear.analysis import tune
        from mrgear.sim.pso import PSOSettings

        settings = PSOSettings(particles=checks.whole(particles, "particles", 2),
                               iterations=checks.whole(iterations, "iterations", 1),
                               seed=checks.whole(seed, "seed", 0))
        found = self.scenario(scenario)
        if law != "pid":
            return tune.run_law(self.params, found, law, settings, Path(out), self.gains, progress=progress)
        return tune.run(self.params, found, settings, Path(out), self.gains, with_de=with_de, progress=progress)

    def freq_report(self, out: str | Path, voltage: float = 0.0, amplitude: float = 0.005, fmin: float = 0.2,
                    fmax: float = 25.0, points: int = 28, tires: str = "all", sine_duration: float = 60.0,
                    outputs: Sequence[str] | None = None, progress: bool = False) -> dict:
        """Linear views against the nonlinear stepped-sine response, written to ``out/`` (``mrgear freq``).

        Parameters
        ----------
        out : str or Path
            Output directory.
        voltage : float
            MR voltage, V, in [0, 5].
        amplitude : float
            Ground amplitude of the stepped sine, m.
        fmin, fmax : float
            Frequency band, Hz, 0 < fmin < fmax.
        points : int
            Stepped-sine frequencies.
        tires : str
            ``"all"``, a runway input or a force element (the tire under it) alone.
        sine_duration : float
            Length of each stepped-sine run, s, at least 3.
        outputs : sequence of str, optional
            The detailed comparisons' outputs: coordinates, and ``<coordinate>_acc`` for an acceleration
            (default: by role, :func:`mrgear.analysis.freq_report.default_outputs`).
        progress : bool
            Show progress bars.

        Returns
        -------
        dict
            The summary; ``amplitude_study`` holds per amplitude (m) the small-signal and
            structural estimates and the stepped sine's position between them.

        Examples
        --------
        >>> import mrgear
        >>> mrgear.load_model("quarter_car").freq_report("results/freq", voltage=7)
        Traceback (most recent call last):
        ...
        mrgear.sim.errors.MrgearError: voltage 7.0: must be in [0, 5] V
        """
        from mrgear.analysis import freq_report
        from mrgear.analysis.stepped_sine import tire_weights

        checks.band(fmin, fmax)
        checks.voltage(checks.finite(voltage, "voltage"), "voltage")
        tire_weights(self.numeric, tires)  # refuse an unknown selection before any work
        return freq_report.run(self.params, Path(out), voltage=voltage, amplitude=amplitude, fmin=fmin, fmax=fmax,
                               sine_points=points, progress=progress, tires=tires, sine_duration=sine_duration,
                               outputs=None if outputs is None else list(outputs))

    def sweep(self, out: str | Path, controllers: Sequence[str] = ("passive", "pid", "fuzzy", "skyhook", "hybrid"),
              speeds: Sequence[float] = (5.0, 10.0, 20.0), runway_classes: Sequence[str] = ("A", "B", "C"),
              seeds: int = 2, vary: Sequence[str] = (), duration: float = 8.0, scheduler: str | None = None,
              progress: bool = False, names: tuple[str, str] = ("speeds", "vary")) -> list[dict]:
        """Ride-comfort sweep: laws x speeds x ISO 8608 runways x realisations, into ``out/`` (``mrgear sweep``).

        Resumable: the runs already in ``out``'s ledger are not run again.

        Parameters
        ----------
        out : str or Path
            Output directory.
        controllers : sequence of str
            The laws, none twice.
        speeds : sequence of float
            Taxi speeds, m/s, each > 0.
        runway_classes : sequence of str
            ISO 8608 classes A-H.
        seeds : int
            Runway realisations per case.
        vary : sequence of str
            Parameter variations ``"NAME=F1,F2"``: also run with NAME multiplied by each factor.
        duration : float
            Length of each run, s.
        scheduler : str, optional
            A Dask scheduler address (default: run locally on all cores).
        progress : bool
            Show a progress bar.
        names : (str, str)
            How the caller spells ``speeds`` and ``vary`` in its error messages.

        Returns
        -------
        list of dict
            One row per run.

        Examples
        --------
        >>> import mrgear
        >>> mrgear.load_model("quarter_car").sweep("results/sweep", controllers=["passive"], speeds=[0])
        Traceback (most recent call last):
        ...
        mrgear.sim.errors.MrgearError: speeds [0.0]: taxi speeds must be positive (m/s)
        """
        from mrgear.analysis import sweep

        controllers = [controllers] if isinstance(controllers, str) else list(controllers)
        checks.build_controllers(controllers, self.numeric, self.gains)  # fail early on a bad name or missing gains
        classes = checks.runway_classes(runway_classes)
        checks.speeds(speeds, names[0])
        variations = checks.variations(self.params, vary, names[1])
        return sweep.run(Path(out), self.params, controllers, speeds, classes, seeds, variations, duration,
                         self.gains, scheduler, progress=progress)

    def droptest(self, out: str | Path, sink: Sequence[float] = (3.05, 3.66), controllers: Sequence[str] | None = None,
                 lift: float | None = None, duration: float = 1.0, dt: float | None = None, tune: dict | None = None,
                 clearance: float = 0.0) -> list[dict]:
        """Drop tests at each sink speed with each law, written to ``out/`` (``mrgear droptest``).

        Parameters
        ----------
        out : str or Path
            Output directory: time histories, load-stroke curves, ``summary.csv``.
        sink : sequence of float
            Sink speeds, m/s, each >= 0.
        controllers : sequence of str, optional
            Touchdown laws (see :meth:`drop`).
        lift : float, optional
            Lift factor, lift = ``lift`` x weight, >= 0 (default: the parameter file's).
        duration : float
            Length of each drop, s.
        dt : float, optional
            Integrator step, s (default 5e-5).
        clearance : float
            Height of the lowest tire above the ground at t = 0, m, >= 0.
        tune : dict, optional
            ``{"particles", "iterations", "seed"}``: first tune the force-tracking law by
            PSO on these sink speeds and write ``gains.toml``.

        Returns
        -------
        list of dict
            The summary row of each drop (sim.drop.SUMMARY_COLUMNS).

        Examples
        --------
        >>> import mrgear
        >>> mrgear.load_model("droprig").droptest("results/droptest", dt=-1)
        Traceback (most recent call last):
        ...
        mrgear.sim.errors.MrgearError: dt -1: expected a positive number
        """
        from mrgear.analysis import droptest
        from mrgear.sim import drop as D

        sinks = [checks.nonnegative(s, "sink") for s in checks.numbers(sink, "sink")]
        lift = None if lift is None else checks.nonnegative(lift, "lift")
        dt = D.DEFAULT_DT if dt is None else checks.positive(dt, "dt")
        tuned, model = None, self
        if tune is not None:  # the drops then run with the tuned force-tracking gains
            tuned, gains = droptest.tune_drops(self.params, sinks, tune, lift)
            model = Model(self.params, self.numeric, gains, self.description)
        results = model.drop(sinks, controllers, lift=lift, clearance=clearance, duration=duration, dt=dt)
        return droptest.write_droptest(Path(out), self.params, results, sinks, lift=lift, duration=duration,
                                       tuned=tuned, tune=tune)

    def touchdown_report(self, out: str | Path, sink: float = 3.05, nose_up: float = 6.0, roll: float = 0.0,
                         controllers: Sequence[str] | None = None, lift: float | None = None, duration: float = 1.0,
                         clearance: float = 0.0, tune: dict | None = None, scenario=None,
                         derotation_time: float | None = None, derotation_rate: float = 2.0,
                         zero_lift_attitude: float | None = None) -> list[dict]:
        """A landing impact with each law, written to ``out/`` (``mrgear touchdown``).

        Parameters
        ----------
        out : str or Path
            Output directory: gear loads, attitude, occupant accelerations, histories.
        sink : float
            Sink speed, m/s, > 0.
        nose_up : float
            Attitude, degrees nose up (the main gears touch first).
        roll : float
            Roll coordinate at touchdown, degrees, the model's sign convention.
        controllers : sequence of str, optional
            Touchdown laws (see :meth:`drop`).
        lift : float, optional
            Lift factor, >= 0 (default: the parameter file's).
        duration : float
            Length of the run, s.
        clearance : float
            Height of the lowest tire above the ground at t = 0, m, >= 0.
        tune : dict, optional
            ``{"particles", "iterations", "seed"}``: first tune the force-tracking law on this touchdown.
        scenario : str, Path or Scenario, optional
            Its runway lies under the tires: the touchdown followed by the roll-out (default: flat ground).
        derotation_time : float, optional
            With an attitude hold: when the nose starts to come down, s (default: held).
        derotation_rate : float
            How fast the held attitude then moves to level, degrees per s (deg / s), > 0.
        zero_lift_attitude : float, optional
            With an attitude hold: the nose-up attitude of zero lift, degrees; the lift then
            follows the held attitude (see :meth:`touchdown`).

        Returns
        -------
        list of dict
            One summary row per law.

        Examples
        --------
        >>> import mrgear
        >>> mrgear.load_model("aircraft10_touchdown").touchdown_report("results/touchdown", sink=0)
        Traceback (most recent call last):
        ...
        mrgear.sim.errors.MrgearError: sink 0: expected a positive number
        """
        from mrgear.analysis import droptest

        sink = checks.positive(sink, "sink")
        nose_up = checks.finite(nose_up, "nose_up")
        roll = checks.finite(roll, "roll")
        lift = None if lift is None else checks.nonnegative(lift, "lift")
        duration = checks.positive(duration, "duration")
        clearance = checks.nonnegative(clearance, "clearance")
        tuned, model = None, self
        if tune is not None:  # the landings then run with the tuned force-tracking gains
            tuned, gains = droptest.tune_touchdown(self.params, sink, nose_up, roll, tune, lift, clearance, duration)
            model = Model(self.params, self.numeric, gains, self.description)
        results = model.touchdown(sink, nose_up, roll, controllers, lift=lift, clearance=clearance, duration=duration,
                                  scenario=scenario, derotation_time=derotation_time, derotation_rate=derotation_rate,
                                  zero_lift_attitude=zero_lift_attitude)
        return droptest.write_touchdown(Path(out), self.params, results, sink, nose_up, roll, tuned=tuned, tune=tune,
                                        scenario=None if scenario is None else self.scenario(scenario))

    def bench(self, batch_runs: int = 200, repeats: int = 20, skip_reference: bool = False, tune: bool = False,
              drop_model: str | None = "droprig_mr", first: bool = True, scenario: str | Path | None = None,
              drop_params: str | Path | None = None) -> dict:
        """Time the simulation core and its agreement with scipy Radau (what ``mrgear bench`` measures).

        Nothing is written; ``mrgear.analysis.bench.write(results, out)`` writes ``bench.md`` and ``bench.json``.

        Parameters
        ----------
        batch_runs : int
            Runs in the parallel batch.
        repeats : int
            Repeats of the single run; the best is kept.
        skip_reference : bool
            Skip the scipy reference run.
        tune : bool
            Also time a 30 x 50 PSO tuning of the PID gains.
        drop_model : str, optional
            The drop model of the timed 1 s drop (None: no drop).
        first : bool
            Time ``mrgear derive`` of the model's description and ``mrgear simulate`` in new processes, with
            an empty and a warm kernel cache.
        scenario : str or Path, optional
            Scenario TOML (default: scenarios/paper.toml).
        drop_params : str or Path, optional
            Parameter file of the drop model (default: its params/<name>.toml).

        Returns
        -------
        dict
            Every measurement, its unit in its name (``..._s``, ``..._rel``).

        Examples
        --------
        >>> import mrgear
        >>> mrgear.load_model("quarter_car").bench(repeats=0)
        Traceback (most recent call last):
        ...
        mrgear.sim.errors.MrgearError: repeats 0: expected a whole number >= 1
        """
        from mrgear.analysis import bench

        batch_runs = checks.whole(batch_runs, "batch_runs")
        repeats = checks.whole(repeats, "repeats")
        return bench.measure(self.params, batch_runs=batch_runs, repeats=repeats, skip_reference=skip_reference,
                             tune=tune, drop_model=drop_model, first=first,
                             scenario_file=None if scenario is None else Path(scenario), description=self.description,
                             drop_params=None if drop_params is None else Path(drop_params))


def validate(drops: str | Path | None = None, out: str | Path = "results/validate", reference: bool = True,
             sensitivity: bool = True, dt: float | None = None) -> dict:
    """A gear model's drops beside published drop-test measurements, written to ``out/`` (``mrgear validate``).

    Parameters
    ----------
    drops : str or Path, optional
        A drops file (default: NASA TM X-3561's level drops, ``scenarios/tm_x_3561_drops.toml``).
    out : str or Path
        Output directory: ``validation.csv``, ``sensitivity.csv``, figures, ``summary.md``.
    reference : bool
        Also the reference solver (about 5 s a drop).
    sensitivity : bool
        Also the sweep of every assumed value over its range.
    dt : float, optional
        Integrator step, s (default 5e-5).

    Returns
    -------
    dict
        ``rows``: per drop, the stroke beside the measured one and the peak acceleration.

    Examples
    --------
    >>> import mrgear
    >>> mrgear.validate(dt=0)
    Traceback (most recent call last):
    ...
    mrgear.sim.errors.MrgearError: dt 0: expected a positive number
    """
    from mrgear.analysis import validation

    dt = validation.VALIDATION_DT if dt is None else checks.positive(dt, "dt")
    return validation.validate(drops, Path(out), reference=reference, sensitivity=sensitivity, dt=dt)


def report(results: str | Path = "results") -> Path:
    """Assemble ``results/REPORT.md`` from the results present (``mrgear report``).

    Parameters
    ----------
    results : str or Path
        The results directory; ``REPORT.md`` is written into it (replaced as a whole).

    Returns
    -------
    Path
        The report written.

    Examples
    --------
    >>> import mrgear, tempfile
    >>> mrgear.report(tempfile.mkdtemp()).name      # no results yet: a report that says so
    'REPORT.md'
    """
    from mrgear.analysis import report as assemble

    return assemble.write(results)


def reproduce(out: str | Path = "results", quick: bool = False) -> None:
    """The whole paper reproduction into ``out`` (``mrgear reproduce``, what ``make reproduce`` runs).

    Parameters
    ----------
    out : str or Path
        Results directory.
    quick : bool
        Smaller tuning and sweep budgets (for a fast look).

    Examples
    --------
    >>> import mrgear
    >>> mrgear.reproduce("results", quick=True)     # doctest: +SKIP
    """
    from mrgear.analysis import reproduce as recipe

    recipe.run(Path(out), quick=quick)
