"""Drops and touchdowns: initial conditions, voltage laws, batched runs and their summary.

A *drop model* has touchdown force elements (tires, oleo or MR struts) and a
``[gravity]`` table (:mod:`sim.force_elements`, :mod:`sim.core`).  A
:class:`DropCase` says how it meets the ground: sink speed, attitude, lift.
:func:`run_drops` integrates every (case, law) pair in one parallel batch and
returns :class:`DropResult` objects whose :meth:`~DropResult.summary` has the
columns drop-test engineers read: peak stroke, strut and tire forces, load
factor, shock-absorber efficiency, energies and their balance, bottoming and
rebound.

Initial state (:func:`initial_state`), from the model description alone:

1. the pitch and roll coordinates (roles) take the attitude;
2. each strut's bottom coordinate is placed so that its top stop balances the
   gas preload, ``c(0) = -p0 A / k_stop`` (struts fully extended);
3. every other coordinate that is not heave, pitch or roll (seats, occupants)
   settles statically on its springs under gravity and lift;
4. all translations shift together so that the lowest tire just touches
   (``clearance`` 0) or clears the ground by ``clearance``;
5. every coordinate that carries weight moves down at the sink speed.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, replace
from functools import cached_property, lru_cache

import numpy as np

from .attitude import DEFAULT_DEROTATION_RATE, AttitudeSchedule
from .controllers import Controller, ControllerError, FuzzyController, build, controlled_forces
from .controllers.base import needs_mr
from .controllers.fuzzy import size_from
from .core import kernel as core
from .core.inputs import inputs_for
from .equilibrium import EquilibriumError, touchdown_position
from .errors import MrgearError
from .force_elements import C_MAX, KIND, MR_STRUT, OLEO, TIRE
from .model import NumericModel, load_generated
from .mr_damper import VOLTAGE_MAX
from .parameters import ModelParameters
from .records import SignalTable, derived_columns, require_memory, require_steps
from .records import signal_names as record_names

logger = logging.getLogger(__name__)

#: s: chosen by accuracy (issue rule: peak stroke within 5e-5 m of Radau).  Measured at 3.05 m/s against
#: sim.reference at rtol 1e-10, worst element: droprig_mr 1.2e-6 m, droprig 3.5e-6 m, aircraft10_touchdown
#: (6 deg nose up) 2.7e-5 m; the energy balance closes within 1e-5.  One control sample (2000 Hz) per step;
#: the stiffest mode (end stops, 645 rad/s on droprig) is resolved 20 times per period; steps that meet a
#: contact or a stop are cut there (sim.core).
DEFAULT_DT = 5e-4
DEFAULT_RECORD_RATE = 2000.0  # Hz
STRUT_KINDS = (OLEO, MR_STRUT)
#: rad: the descriptions are linear in their angles (small-angle forms), so attitudes stay small
MAX_ATTITUDE = np.radians(20.0)
#: omega dt of the stiffest element (end stop or tire) a step may take: RK4 is stable to 2.8, accurate well below
MAX_OMEGA_DT = 1.0


class DropError(MrgearError, ValueError):
    """A drop cannot be set up or did not finish; the message says why."""


@dataclass(frozen=True)
class DropCase:
    """How the model meets the ground.

    Attributes
    ----------
    sink : sink speed, m/s (downward)
    pitch, roll : values of the pitch and roll coordinates at touchdown, rad
        (the model's own sign convention; :func:`nose_up_pitch` finds the sign of "nose up")
    lift : lift factor (lift = lift x weight), or None for the parameter file's value
    clearance : height of the lowest tire above the ground at t = 0, m
    derotation_time : with an attitude hold (``[attitude_hold]``), when the held attitude
        starts to move from the touchdown attitude to level, s (None: held the whole run)
    derotation_rate : how fast the held attitude then moves, rad/s
    zero_lift : with an attitude hold, the nose-up attitude of zero lift, rad: the lift then
        follows the held attitude (it falls as the nose is lowered); None: it does not
    """

    sink: float
    pitch: float = 0.0
    roll: float = 0.0
    lift: float | None = None
    clearance: float = 0.0
    derotation_time: float | None = None
    derotation_rate: float = DEFAULT_DEROTATION_RATE
    zero_lift: float | None = None

    def held(self, drop: "DropSetup", x0: np.ndarray) -> list[AttitudeSchedule]:
        """The schedule of the model's held reference attitude (none without an attitude hold): the attitude
        at touchdown (``x0``), held until the derotation time, then lowered to level."""
        if drop.model.hold_on is None:
            return []
        start = float(x0[drop.model.index(drop.model.hold_on)])
        return [AttitudeSchedule(start, self.derotation_time, self.derotation_rate)]

    @property
    def label(self) -> str:
        parts = [f"{self.sink:g} m/s"]
        if self.pitch:
            parts.append(f"pitch {np.degrees(self.pitch):.3g} deg")
        if self.roll:
            parts.append(f"roll {np.degrees(self.roll):.3g} deg")
        return ", ".join(parts)


@dataclass
class DropSetup:
    """A drop model for one parameter set: its numeric model, structure and element rows."""

    params: ModelParameters
    model: NumericModel
    structure: object      # sim.core.structure.Structure
    rows: np.ndarray       # (nf, ROW_LENGTH) element rows
    g: float               # m/s^2
    weight: float          # N, of everything gravity acts on
    gravity_on: tuple[str, ...]

    name = property(lambda self: self.model.name)
    coordinates = property(lambda self: self.model.coordinates)
    units = property(lambda self: self.model.coordinate_units)
    roles = property(lambda self: self.model.coordinate_roles)
    forces = property(lambda self: self.model.forces)
    labels = property(lambda self: self.model.force_labels)
    force_kinds = property(lambda self: self.model.force_kinds)
    M = property(lambda self: self.model.M)
    K = property(lambda self: self.model.K)
    C = property(lambda self: self.model.C)
    B_F = property(lambda self: self.model.B_F)
    S = property(lambda self: self.model.S)
    A_top = property(lambda self: self.model.A_top)
    Q0 = property(lambda self: self.model.Q0)

    @property
    def n(self) -> int:
        return len(self.coordinates)

    @cached_property
    def stiffest(self) -> float:
        """rad/s: :func:`stiffest_rate` of this setup (computed once: every drop checks its step against it)."""
        return stiffest_rate(self)

    @property
    def nf(self) -> int:
        return len(self.forces)

    @cached_property
    def records(self) -> tuple[list[str], list[tuple[str, str, int]]]:
        """The names the kernel records (sim.records), and the drop-test columns derived from them
        (sim.records.derived_columns); computed once per setup."""
        names = [n for n, _ in record_names(self.model, energy=True)]
        return names, derived_columns(names, self.forces, self.force_kinds)

    @cached_property
    def initial_states(self) -> dict[tuple[float, float, float, float], np.ndarray]:
        """:func:`initial_state` per (sink, pitch, roll, clearance), kept as the drops ask for them."""
        return {}

    @cached_property
    def signals(self) -> list[tuple[str, str]]:
        """:func:`signal_names` of this setup, computed once (callers must not change it)."""
        return signal_names(self)

    def of_kind(self, *codes: int) -> list[int]:
        return [i for i in range(self.nf) if self.rows[i, KIND] in codes]

    @cached_property
    def struts(self) -> tuple[int, ...]:
        return tuple(self.of_kind(*STRUT_KINDS))

    @cached_property
    def tires(self) -> tuple[int, ...]:
        return tuple(self.of_kind(TIRE))

    @property
    def mr(self) -> list[int]:
        """The force elements a voltage law drives (model order)."""
        return list(self.structure.mr)


def setup(params: ModelParameters, lift: float | None = None) -> DropSetup:
    """The kernel's view of ``params``' model, with the lift factor ``lift`` if given."""
    mod = load_generated(params.model)
    gravity = mod.GRAVITY
    if gravity is None or "tire" not in mod.FORCE_KINDS:
        raise DropError(f"model '{params.model}' is not a drop model: it needs a [gravity] table and at least one "
                        "force element of kind = \"tire\" (see derive/models/droprig.toml)")
    if lift is not None:
        if gravity["lift_factor"] is None:
            raise DropError(f"model '{params.model}' has no lift (its [gravity] table names no lift_factor)")
        if not (np.isfinite(lift) and lift >= 0):
            raise DropError(f"lift factor {lift!r}: must be a finite number >= 0")
        params = params.with_values(**{gravity["lift_factor"]: lift})
    model = params.numeric()
    mass = np.diag(model.M)
    on = tuple(gravity["on"])
    g = params.values[gravity["acceleration"]]
    weight = g * sum(mass[model.index(c)] for c in on)
    return DropSetup(params, model, core.structure(params.model), params.element_rows(), float(g), float(weight), on)


def nose_up_pitch(drop: DropSetup, degrees: float) -> float:
    """The pitch coordinate value (rad) of a nose-up attitude of ``degrees``.

    Tires are ordered by their runway inputs' positions (m forward); "nose up"
    is the sign of pitch that leaves the forward-most tire higher than the
    aft-most one once the gear hangs from the airframe (:func:`initial_state`).
    """
    mod = load_generated(drop.name)
    if degrees == 0:
        return 0.0
    if "pitch" not in drop.roles:
        raise DropError(f"model '{drop.name}' has no pitch coordinate (role = \"pitch\"): it cannot land "
                        f"{degrees:g} deg nose up; use --nose-up 0")
    positions = mod.input_position_matrix(drop.params.values)[:, 0]
    inputs = list(mod.INPUTS)
    tire_position = [positions[inputs.index(mod.FORCE_INPUTS[i])] for i in drop.tires]
    forward, aft = drop.tires[int(np.argmax(tire_position))], drop.tires[int(np.argmin(tire_position))]
    q = initial_state(drop, DropCase(0.0, pitch=1e-3))[:drop.n]
    rises = drop.S[forward] @ q > drop.S[aft] @ q
    return float(np.radians(degrees) * (1.0 if rises else -1.0))


def roll_angle(drop: DropSetup, degrees: float) -> float:
    """The roll coordinate value (rad) of ``degrees`` (the model's sign convention); refused without a roll role."""
    if degrees != 0 and "roll" not in drop.roles:
        raise DropError(f"model '{drop.name}' has no roll coordinate (role = \"roll\"): it cannot land rolled "
                        f"{degrees:g} deg; use --roll 0")
    return float(np.radians(degrees))


def initial_state(drop: DropSetup, case: DropCase) -> np.ndarray:
    """The kernel state at touchdown: the position of sim.equilibrium.touchdown_position with every
    weight-carrying coordinate moving down at the sink speed, each MR valve relaxed (y = s, z = 0, u = 0)."""
    key = (case.sink, case.pitch, case.roll, case.clearance)
    if key not in drop.initial_states:
        drop.initial_states[key] = _initial_state(drop, case)
    return drop.initial_states[key].copy()


def _initial_state(drop: DropSetup, case: DropCase) -> np.ndarray:
    n = drop.n
    try:
        q = touchdown_position(drop.params, drop.model, case.pitch, case.roll, case.clearance)
    except EquilibriumError as err:
        raise DropError(str(err)) from None
    translations = [j for j, c in enumerate(drop.coordinates) if c in drop.gravity_on]
    qd = np.zeros(n)
    qd[translations] = -case.sink
    x = np.zeros(drop.structure.state_size(True))
    x[:n], x[n:2 * n] = q, qd
    for j, e in enumerate(drop.structure.mr):  # each MR valve's Bouc-Wen element relaxed: y = s, z = 0
        x[2 * n + j] = drop.S[e] @ q
    return x


#: The touchdown laws a drop runs when none are named: 0 V, full voltage and every semi-active law.
LAWS = ("passive", "constant:5", "skyhook", "force-tracking")
#: Hz: a law's sample rate in a drop (the impact is over in tenths of a second).
CONTROL_RATE = 2000.0


def default_laws(model) -> list[str]:
    """The laws to run on ``model`` (a NumericModel or DropSetup): LAWS with MR elements, else passive alone."""
    return list(LAWS) if controlled_forces(model) else ["passive"]


def law(name: str, drop: DropSetup, gains=None) -> Controller:
    """A voltage law by name for a drop (sim.controllers.build), sampled at CONTROL_RATE."""
    reason = needs_mr(drop.model) if name != "passive" else None
    if reason:
        raise DropError(f"law '{name}' cannot run on model '{drop.name}': {reason}; a passive drop is the only one")
    try:
        built = build(name, drop.model, gains, drop.params)
    except ControllerError as err:
        raise DropError(str(err)) from None
    return replace(built, sample_rate=CONTROL_RATE)


def signal_names(drop: DropSetup) -> list[tuple[str, str]]:
    """(name, unit) of every signal of a drop: the kernel's records (sim.records), then each tire's
    and strut's compression and push."""
    return record_names(drop.model, energy=True) + [(n, u) for n, u, _ in drop.records[1]]


@dataclass
class DropResult(SignalTable):
    """One drop: every signal at the record rate (``result[name]``), and the kernel's per-element summary."""

    drop: DropSetup
    case: DropCase
    law: str
    t: np.ndarray
    data: np.ndarray
    names: list[str]
    units: list[str]
    element_summary: np.ndarray   # (nf, len(sim.core.kernel.SUMMARY_COLUMNS)), kernel convention

    def energy_balance(self) -> np.ndarray:
        """Energy in minus energy accounted for, J, over time (0 for an exact integration)."""
        kinetic, stored = self["energy_kinetic"], self["energy_stored"]
        return (kinetic[0] + self["work_external"]) - (kinetic + (stored - stored[0]) + self["energy_dissipated"])

    def deepest(self, i: int) -> tuple[float, float, float]:
        """Element i's deepest compression (m), its work up to it (J) and its peak push (N), over every step."""
        row = self.element_summary[i]
        return -row[0], row[4], -row[2]

    def strut(self) -> int:
        """The strut that used the largest fraction of its stroke (the one a rig summary reports); on a model
        without struts, the tire compressed the most."""
        struts = self.drop.struts
        if not struts:
            tires = self.drop.tires
            return tires[int(np.argmax([self.deepest(i)[0] for i in tires]))]
        used = [self.deepest(i)[0] / self.drop.rows[i, C_MAX] for i in struts]
        return struts[int(np.argmax(used))]

    def tires_off_ground(self) -> dict[str, dict[str, float]]:
        """Per tire: when it first touched (s; None: never), how long it was off the ground after that (s), and
        how often it left it (over every step of the run)."""
        out = {}
        for i in self.drop.tires:
            row = self.element_summary[i]
            out[self.drop.forces[i]] = {"first_contact_s": None if row[5] < 0 else float(row[5]),
                                        "airborne_s": float(row[6]), "lift_offs": int(row[7])}
        return out

    def tire_force(self) -> np.ndarray:
        """Total push of every tire, N, over time."""
        return sum(self[f"push_{self.drop.forces[i]}"] for i in self.drop.tires)

    def summary(self) -> dict[str, float | str | bool | None]:
        """The summary.csv row of this drop (units in the column names; None: undefined in this drop)."""
        drop, i = self.drop, self.strut()
        strut = drop.forces[i]
        c_max, work, push_max = self.deepest(i)
        compression = self[f"compression_{strut}"]
        peak_at = int(np.argmax(compression))
        kinetic0 = self["energy_kinetic"][0]
        impact = kinetic0 + float(self["work_external"][peak_at])
        airborne = self.tires_off_ground()
        return {
            "controller": self.law,
            "sink_m_s": self.case.sink,
            "s_max_m": float(c_max),
            "strut_force_max_N": float(push_max),
            "tire_force_max_N": float(np.max(self.tire_force())),
            "load_factor": float(np.max(self.tire_force()) / drop.weight),
            # None where a quantity is undefined (a strut that never compressed, no impact energy)
            "efficiency": float(work / (push_max * c_max)) if push_max > 0 and c_max > 0 else None,
            "strut_work_J": float(work),
            "impact_energy_J": impact,
            "energy_balance_rel_err": float(np.max(np.abs(self.energy_balance())) / impact) if impact > 0 else None,
            "bottomed": bool(i in drop.struts and c_max > drop.rows[i, C_MAX]),
            "rebound_velocity_m_s": self.rebound_velocity(peak_at),
            "airborne_max_s": max(v["airborne_s"] for v in airborne.values()),
            "lift_offs": sum(v["lift_offs"] for v in airborne.values()),
            "hold_moment_max_Nm": self.hold_moment_max(),
        }

    def rebound_velocity(self, after: int = 0) -> float:
        """m/s: the highest upward speed of the centre of mass of the weight-carrying coordinates after record
        ``after`` (the deepest compression); 0 when it only moves down."""
        drop = self.drop
        mass = np.diag(drop.M)
        on = [drop.model.index(c) for c in drop.gravity_on]
        com = sum(mass[j] * self[f"{drop.coordinates[j]}_vel"] for j in on) / sum(mass[j] for j in on)
        return float(max(0.0, np.max(com[after:])))

    def hold_moment(self) -> np.ndarray | None:
        """N m over time: the attitude hold's moment ``k (r - q) + c (r' - q')`` on its rotation (None: no hold)."""
        m = self.drop.model
        if m.hold_on is None:
            return None
        j = m.index(m.hold_on)
        schedule = self.case.held(self.drop, np.array([self[c][0] for c in m.coordinates]))[0]
        r, rate = schedule.values(self.t)
        return m.B_h[j, 0] * (r - self[m.hold_on]) + m.B_hd[j, 0] * (rate - self[f"{m.hold_on}_vel"])

    def hold_moment_max(self) -> float | None:
        """N m: the largest magnitude of the attitude hold's moment (None: no hold)."""
        moment = self.hold_moment()
        return None if moment is None else float(np.max(np.abs(moment)))


SUMMARY_COLUMNS = ("controller", "sink_m_s", "s_max_m", "strut_force_max_N", "tire_force_max_N", "load_factor",
                   "efficiency", "strut_work_J", "impact_energy_J", "energy_balance_rel_err", "bottomed",
                   "rebound_velocity_m_s", "airborne_max_s", "lift_offs", "hold_moment_max_Nm")


def run_drops(drop: DropSetup, cases: list[DropCase], laws: list[Controller], duration: float = 1.0,
              dt: float = DEFAULT_DT, record_rate: float = DEFAULT_RECORD_RATE,
              z_exponential: bool = True, runway=None, lift_speed: tuple[float, float] | None = None
              ) -> list[DropResult]:
    """Every (case, law) pair on the simulation core, in parallel; results in (case, law) order.

    ``runway``: the ground under the tires (a sim.road runway, e.g. a scenario's:
    touchdown followed by roll-out); None is a flat, still platform.  Cases with
    their own lift factor are set up again with it.  ``lift_speed`` = (speed at
    touchdown, m/s; acceleration, m/s^2): the lift factor follows the square of
    the speed from its value at touchdown (None: constant).  A run whose state
    stops being finite raises :class:`DropError` naming the time, case, law and
    state.
    """
    for value, what in ((duration, "duration"), (dt, "dt"), (record_rate, "record rate")):
        if not (math.isfinite(value) and value > 0):
            raise DropError(f"{what} = {value!r}: must be a positive finite number")
    if any(not (math.isfinite(c.sink) and c.sink >= 0) for c in cases):
        raise DropError(f"sink speeds {[c.sink for c in cases]}: each must be a finite number >= 0 m/s")
    if logger.isEnabledFor(logging.DEBUG):
        logger.debug("drops of %s: sinks %s m/s x laws %s, %g s at dt %g s", drop.model.name,
                     [c.sink for c in cases], [c.name for c in laws], duration, dt)
    if any(not (math.isfinite(c.clearance) and c.clearance >= 0) for c in cases):
        raise DropError(f"clearances {[c.clearance for c in cases]}: each must be a finite number >= 0 m")
    for c in cases:
        if max(abs(c.pitch), abs(c.roll)) > MAX_ATTITUDE:
            raise DropError(f"attitude {np.degrees(c.pitch):.3g} deg pitch, {np.degrees(c.roll):.3g} deg roll: the model "
                            f"is linear in its angles (small-angle form); keep them within "
                            f"{np.degrees(MAX_ATTITUDE):.0f} deg")
    for c in cases:
        if c.sink == 0 and c.clearance == 0:
            raise DropError("sink 0 m/s from clearance 0 m is no drop (the gear starts at rest on the ground): give "
                            "a sink speed > 0 m/s or a clearance > 0 m")
    _check_step(drop, dt)
    require_steps(duration / dt, f"a drop of {duration:g} s at dt = {dt:g} s", "use a longer --dt")
    n_steps = int(round(duration / dt))
    rec_every = max(1, int(round(1.0 / (record_rate * dt))))
    if n_steps // rec_every < 2:
        raise DropError(f"duration = {duration:g} s is shorter than two record intervals ({rec_every * dt:g} s "
                        f"each at dt = {dt:g} s): a drop needs a longer --duration")
    names = drop.signals
    require_memory(len(cases) * len(laws) * (n_steps // rec_every + 1) * len(names) * 8.0,
                   "recording these drops", "shorten --duration or run fewer cases")
    st = drop.structure
    setups = {c.lift: (drop if c.lift is None else setup(drop.params, c.lift)) for c in cases}
    plants = {lift: core.plant_values(st, this.params) for lift, this in setups.items()}
    pairs = [(k, m) for k in range(len(cases)) for m in range(len(laws))]
    starts = [initial_state(setups[c.lift], c) for c in cases]
    x0 = np.array([starts[k] for k, _ in pairs])
    # one sampling of the channels per distinct (lift, held attitude) pair of cases
    channels, keys = {}, []
    for k, c in enumerate(cases):
        held = c.held(setups[c.lift], starts[k])
        key = (c.lift, tuple(held), c.zero_lift)
        keys.append(key)
        if key not in channels:
            if c.zero_lift is not None and not held:
                raise DropError(f"zero-lift attitude: model '{drop.name}' has no attitude hold ([attitude_hold]), so "
                                "its lift cannot follow the attitude")
            try:
                channels[key] = _inputs(runway, st.ng, setups[c.lift].model.lift_factor, dt, n_steps, lift_speed,
                                        tuple(held), c.zero_lift)
            except ValueError as err:
                raise DropError(str(err)) from None
    inputs = {k: channels[key] for k, key in enumerate(keys)}
    rates = {law.steps_per_sample(dt) for law in laws}
    if len(rates) != 1:
        raise DropError(f"the laws of one batch of drops must share a sample rate ({sorted(rates)} steps per sample)")
    steps = core.Steps(dt, n_steps, rec_every, rates.pop())
    sized = _sized_laws(drop, cases, laws, steps, plants, inputs, x0, z_exponential)
    kernel_laws = [core.Law(sized[k][m].kernel_kind(), np.ascontiguousarray(sized[k][m].kernel_params(st.nm), float),
                            np.ascontiguousarray(sized[k][m].kernel_table(), float), float(sized[k][m].v_limit))
                   for k, m in pairs]
    base, derived = drop.records
    outputs = core.run_batch(st, [plants[cases[k].lift] for k, _ in pairs], [inputs[k] for k, _ in pairs],
                             steps, kernel_laws, x0, energy=True, record=True, z_exponential=z_exponential,
                             extra_columns=len(derived))
    t = _record_times(n_steps // rec_every + 1, rec_every * dt)
    results = []
    signal_list, unit_list = [n for n, _ in names], [u for _, u in names]  # shared by this call's results
    for (k, m), out in zip(pairs, outputs):
        this = setups[cases[k].lift]
        if not out.ok:
            raise DropError(core.diverged_message(st, True, out.status, dt, f"drop ({cases[k].label}, law "
                                                  f"{laws[m].name})").replace("run diverged", "drop diverged"))
        for j, (_, _, source) in enumerate(derived):  # the drop-test columns, in the kernel's spare ones
            np.negative(out.records[:, source], out=out.records[:, len(base) + j])
        result = DropResult(this, cases[k], laws[m].name, t, out.records, signal_list, unit_list, out.summary)
        _require_contact(result, duration)
        results.append(result)
    return results


@lru_cache(maxsize=16)
def _record_times(samples: int, interval: float) -> np.ndarray:
    """The record's times, s (read-only: every drop of that length shares them)."""
    t = np.arange(samples) * interval
    t.setflags(write=False)
    return t


def _inputs(runway, inputs: int, lift: float, dt: float, n_steps: int, lift_speed, held: tuple,
            zero_lift: float | None) -> core.Inputs:
    """The kernel inputs of a drop (sim.core.inputs.inputs_for); a flat platform's (``runway`` None) are kept,
    since a tuning or a batch of drops asks for the same ones every run."""
    if runway is None:
        return _platform_inputs(inputs, lift, dt, n_steps, lift_speed, held, zero_lift)
    return inputs_for(runway, inputs, lift, dt, n_steps, lift_speed=lift_speed, held=held, zero_lift=zero_lift)


@lru_cache(maxsize=16)
def _platform_inputs(inputs: int, lift: float, dt: float, n_steps: int, lift_speed, held: tuple,
                     zero_lift: float | None) -> core.Inputs:
    """A flat, still platform's kernel inputs.  Shared: the kernel only reads them (and they stay writeable, since
    numba compiles a read-only array as another type)."""
    return inputs_for(None, inputs, lift, dt, n_steps, lift_speed=lift_speed, held=held, zero_lift=zero_lift)


def _require_contact(result: "DropResult", duration: float) -> None:
    """Refuse a drop in which no tire ever touched the ground: its summary would measure nothing."""
    touched = [v["first_contact_s"] for v in result.tires_off_ground().values() if v["first_contact_s"] is not None]
    if not touched:
        case = result.case
        raise DropError(f"no tire touched the ground in {duration:g} s (drop {case.label} from a clearance of "
                        f"{case.clearance:g} m, law {result.law}): lengthen --duration or lower --clearance")


def _sized_laws(drop, cases, laws, steps, plants, inputs, x0, z_exponential) -> dict:
    """Every (case, law) pair's law, a fuzzy law without scales sized from a passive drop of its case."""
    st = drop.structure
    sized = {k: list(laws) for k in range(len(cases))}
    unsized = [m for m, lw in enumerate(laws) if isinstance(lw, FuzzyController) and not lw.sized]
    if not unsized:
        return sized
    passive = core.Law(0, np.zeros(st.nm), np.zeros((2, 2)), VOLTAGE_MAX)
    starts = np.array([x0[k * len(laws)] for k in range(len(cases))])
    runs = core.run_batch(st, [plants[c.lift] for c in cases], [inputs[k] for k in range(len(cases))], steps, [passive],
                          starts, energy=True, record=True, z_exponential=z_exponential)
    names = drop.records[0]
    mr = [drop.forces[e] for e in st.mr]
    for k, out in enumerate(runs):
        if not out.ok:
            raise DropError(core.diverged_message(st, True, out.status, steps.dt, f"passive drop sizing fuzzy "
                                                  f"({cases[k].label})"))
        top = np.array([np.max(np.abs(out.records[:, names.index(f"top_{f}")] - out.records[0, names.index(f"top_{f}")]))
                        for f in mr])
        vel = np.array([np.max(np.abs(out.records[:, names.index(f"top_vel_{f}")])) for f in mr])
        for m in unsized:
            sized[k][m] = size_from(laws[m], top, vel, mr)
    return sized


def stiffest_rate(drop: DropSetup) -> float:
    """rad/s: the highest natural frequency with every end stop and tire spring engaged (the step's limit)."""
    from .force_elements import K_STOP, T_K

    K = drop.K.copy()
    for i in range(drop.nf):
        k = drop.rows[i, K_STOP] if i in drop.struts else (drop.rows[i, T_K] if i in drop.tires else 0.0)
        K += k * np.outer(drop.S[i], drop.S[i])
    return float(np.sqrt(max(np.max(np.real(np.linalg.eigvals(np.linalg.solve(drop.M, K)))), 0.0)))


def _check_step(drop: DropSetup, dt: float) -> None:
    omega = drop.stiffest
    if omega * dt > MAX_OMEGA_DT:
        raise DropError(f"dt = {dt:g} s is too long for the end stops and tires of '{drop.name}' (stiffest mode "
                        f"{omega:.4g} rad/s): use --dt {MAX_OMEGA_DT / omega:.2g} or less")


