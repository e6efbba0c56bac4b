"""`mrgear validate`: a gear model's drops beside published drop-test measurements.

A *drops file* (TOML; the shipped one is ``scenarios/tm_x_3561_drops.toml``, NASA
TM X-3561's level drops) names a drop model and its parameter file, a constant lift
force (a drop rig's lift device, e.g. a crushing honeycomb), the drops (impact
velocity, measured peak stroke, an optional bound on the peak acceleration of a
mass) and every value the source does not give (``[[assumed]]``: a parameter key
and its physical range).  :func:`run_validation` runs

1. the drops on the simulation core (:func:`sim.drop.run_drops`), each compared up
   to the first time the mass reverses (a lift device that crushes unloads then; the
   model's lift does not);
2. the same drops on the reference solver (:mod:`sim.reference`, scipy Radau on the
   numpy element laws), point by point;
3. every assumed value at both ends of its range (the sensitivity table);

and writes ``validation.csv`` (peak stroke beside the measured, deviation, peak
acceleration against its bound, the reference's values, energy balance),
``sensitivity.csv``, figures with their CSVs and ``summary.md``.  A value marked
``fitted = true`` is reported as fitted, beside its range.

Keys of ``[[assumed]]``: ``<group>.<parameter>`` (a structural value, e.g.
``rig.m1``), ``element.<name>.<key>`` or ``element.<name>.<table>.<key>`` (a force
element's, sim.force_elements); each varied value is validated as the parameter file's.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from mrgear.sim import drop as D
from mrgear.sim.errors import MrgearError
from mrgear.sim.force_elements import ElementParameterError, element_params
from mrgear.sim.model import load_generated
from mrgear.sim.parameters import ParameterError, load_parameters
from mrgear.sim.road import SCENARIOS_DIR
from mrgear.sim.tomlfile import control_character, read_toml

from .output import (atomic_output_dir, display_path, markdown_code, markdown_table, markdown_text, write_csv,
                     write_json)

#: the shipped drops file
DEFAULT_DROPS = SCENARIOS_DIR / "tm_x_3561_drops.toml"
G0 = 9.80665  # m/s^2: the g in which accelerations are reported


#: s: the step of the validation drops, finer than sim.drop.DEFAULT_DT: the TM gear's energy balance closes
#: within 1e-4 at 50 us (1.7e-4 at 0.5 ms, across the tire curve's kinks and the friction's tanh)
VALIDATION_DT = 5e-5


class ValidationError(MrgearError, ValueError):
    """A drops file is malformed, or a varied value is not valid; the message names file, key and value."""


@dataclass(frozen=True)
class MeasuredDrop:
    """One measured drop: impact velocity (m/s), peak stroke (m), bound on the mass's peak |acceleration| (g)."""

    sink: float
    stroke: float
    acceleration_bound_g: float | None = None


@dataclass(frozen=True)
class Assumed:
    """A value the source does not give: its parameter key, physical range, reason, and whether it was fitted."""

    key: str
    low: float
    high: float
    why: str
    fitted: bool = False


@dataclass(frozen=True)
class DropsFile:
    """A drops file, read and checked (see the module docstring)."""

    source: str
    title: str
    model: str
    params: Path
    strut: str
    mass: str
    lift_force: float          # N
    duration: float            # s
    stroke_tolerance: float    # relative
    reference_tolerance: float  # relative
    drops: tuple[MeasuredDrop, ...]
    assumed: tuple[Assumed, ...]


@dataclass(frozen=True)
class Outcome:
    """One simulated drop, compared up to ``t_end`` (the mass's first reversal, else the run's end)."""

    sink: float
    stroke: float              # m, peak strut compression
    t_stroke: float            # s
    acceleration_g: float      # peak |acceleration| of the mass, g
    t_end: float               # s
    energy_balance: float      # relative
    t: np.ndarray
    compression: np.ndarray    # m, over the window
    acceleration: np.ndarray   # m/s^2, over the window


# ------------------------------------------------------------------ reading

def _number(source: str, where: str, key: str, value, positive: bool = True) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value) or (
            positive and not value > 0):
        raise ValidationError(f"{source}: [{where}] {key} = {value!r}: must be a finite number"
                              f"{' > 0' if positive else ''}")
    return float(value)


def _keys(source: str, where: str, table, required: set[str], optional: set[str]) -> dict:
    if not isinstance(table, dict):
        raise ValidationError(f"{source}: [{where}] must be a table")
    missing = sorted(required - set(table))
    if missing:
        raise ValidationError(f"{source}: [{where}] missing key(s) {missing}")
    unknown = sorted(set(table) - required - optional)
    if unknown:
        raise ValidationError(f"{source}: [{where}] unknown key(s) {unknown}; expected {sorted(required | optional)}")
    return table


def _text(source: str, where: str, key: str, value) -> str:
    if not isinstance(value, str) or not value.strip():
        raise ValidationError(f"{source}: [{where}] {key} = {value!r}: must be a non-empty string")
    bad = control_character(value) or ("$" if "$" in value else None)  # figures read $...$ as mathematics
    if bad is not None:
        raise ValidationError(f"{source}: [{where}] {key} = {value!r}: holds {bad!r}; one line of text without $")
    return value


def load_drops(path: str | Path | None = None) -> DropsFile:
    """Read and check a drops file (default: the shipped TM X-3561 drops)."""
    path = Path(path) if path is not None else DEFAULT_DROPS
    source = str(path)
    if not path.is_file():
        raise ValidationError(f"{source}: drops file not found")
    raw = read_toml(path, ValidationError)
    missing = sorted({"validation", "drop", "assumed"} - set(raw))
    unknown = sorted(set(raw) - {"validation", "drop", "assumed"})
    if missing or unknown:
        raise ValidationError(f"{source}: " + (f"missing table(s) {missing}" if missing else
                                               f"unknown table(s) {unknown}; expected [validation], [[drop]], "
                                               "[[assumed]]"))
    head = _keys(source, "validation", raw["validation"], {"title", "model", "params", "strut", "mass", "lift_force_N",
                                                           "duration_s", "stroke_tolerance", "reference_tolerance"},
                 set())
    text = {k: _text(source, "validation", k, head[k]) for k in ("title", "model", "params", "strut", "mass")}
    number = {k: _number(source, "validation", k, head[k], positive=k != "lift_force_N")
              for k in ("lift_force_N", "duration_s", "stroke_tolerance", "reference_tolerance")}
    if number["lift_force_N"] < 0:
        raise ValidationError(f"{source}: [validation] lift_force_N = {head['lift_force_N']!r}: must be >= 0")
    drops, assumed = [], []
    for k, table in enumerate(_list(source, "drop", raw["drop"])):
        where = f"drop {k + 1}"
        _keys(source, where, table, {"sink_m_s", "stroke_m"}, {"acceleration_bound_g"})
        bound = table.get("acceleration_bound_g")
        drops.append(MeasuredDrop(_number(source, where, "sink_m_s", table["sink_m_s"]),
                                  _number(source, where, "stroke_m", table["stroke_m"]),
                                  None if bound is None else _number(source, where, "acceleration_bound_g", bound)))
    for k, table in enumerate(_list(source, "assumed", raw["assumed"])):
        where = f"assumed {k + 1}"
        _keys(source, where, table, {"key", "range", "why"}, {"fitted"})
        span = table["range"]
        if not isinstance(span, list) or len(span) != 2:
            raise ValidationError(f"{source}: [{where}] range = {span!r}: must be [low, high]")
        low, high = (_number(source, where, "range", v, positive=False) for v in span)
        if not low < high:
            raise ValidationError(f"{source}: [{where}] range = {span!r}: low must be below high")
        fitted = table.get("fitted", False)
        if not isinstance(fitted, bool):
            raise ValidationError(f"{source}: [{where}] fitted = {fitted!r}: must be true or false")
        assumed.append(Assumed(_text(source, where, "key", table["key"]), low, high,
                               _text(source, where, "why", table["why"]), fitted))
    params = (path.parent / text["params"]).resolve()
    return DropsFile(source, text["title"], text["model"], params, text["strut"], text["mass"], number["lift_force_N"],
                     number["duration_s"], number["stroke_tolerance"], number["reference_tolerance"], tuple(drops),
                     tuple(assumed))


def _list(source: str, name: str, value) -> list:
    if not isinstance(value, list) or not value:
        raise ValidationError(f"{source}: [[{name}]] must be one or more tables")
    return value


# ------------------------------------------------------------------ parameter sets

def with_value(params, key: str, value: float, where: str = "--drops"):
    """``params`` with the parameter ``key`` (see the module docstring) set to ``value``, validated like the file."""
    parts = key.split(".")
    if parts[0] != "element":
        if len(parts) != 2 or parts[1] not in params.values:
            raise ValidationError(f"{where}: key {key!r}: no structural parameter of that name in '{params.model}' "
                                  f"(known: {sorted(params.values)})")
        try:
            return params.with_values(**{parts[1]: value})
        except ParameterError as err:
            raise ValidationError(str(err)) from None
    if len(parts) not in (3, 4) or parts[1] not in params.elements:
        raise ValidationError(f"{where}: key {key!r}: not element.<name>.<key> or element.<name>.<table>.<key> of "
                              f"an element of '{params.model}' ({sorted(params.elements)})")
    name = parts[1]
    raw = read_toml(Path(params.source), ParameterError)["element"][name]
    table = copy.deepcopy(raw)
    inner = table
    for part in parts[2:-1]:
        inner = inner.setdefault(part, {})
        if not isinstance(inner, dict):
            raise ValidationError(f"{where}: key {key!r}: {part!r} is not a table")
    inner[parts[-1]] = value
    kinds = dict(zip(load_generated(params.model).FORCES, load_generated(params.model).FORCE_KINDS))

    def no_valve(group, _table):
        raise ValidationError(f"{where}: key {key!r}: an MR valve's values cannot be varied here ({group})")

    try:
        element = element_params(f"{params.source} with {key} = {value!r}", name, kinds[name], table, no_valve)
    except ElementParameterError as err:
        raise ValidationError(str(err)) from None
    return replace(params, elements=params.elements | {name: element})


def nominal_value(params, key: str):
    """The value ``key`` has in ``params``' file (None: not set, the law's default)."""
    parts = key.split(".")
    if parts[0] != "element":
        return params.values.get(parts[-1])
    table = read_toml(Path(params.source), ParameterError)["element"].get(parts[1], {})
    for part in parts[2:]:
        if not isinstance(table, dict) or part not in table:
            return None
        table = table[part]
    return table


def with_lift_force(params, force: float):
    """``params`` with its lift factor set so that the lift is ``force`` N (sim.drop: lift = L x weight)."""
    drop = D.setup(params)
    return D.setup(params, lift=force / drop.weight)


# ------------------------------------------------------------------ runs

def run_set(spec: DropsFile, params, dt: float = VALIDATION_DT) -> list[Outcome]:
    """Every drop of ``spec`` on the simulation core with ``params``, compared up to the mass's first reversal."""
    drop = with_lift_force(params, spec.lift_force)
    _check_names(spec, drop)
    results = D.run_drops(drop, [D.DropCase(d.sink) for d in spec.drops], [D.law("passive", drop)],
                          duration=spec.duration, dt=dt)
    return [_outcome(spec, r.t, r[f"compression_{spec.strut}"], r[spec.mass], r[f"{spec.mass}_vel"],
                     r[f"{spec.mass}_acc"], r.case.sink, r.summary()["energy_balance_rel_err"]) for r in results]


def _check_names(spec: DropsFile, drop) -> None:
    if spec.strut not in drop.forces:
        raise ValidationError(f"{spec.source}: [validation] strut = {spec.strut!r}: not a force element of "
                              f"'{drop.name}' ({list(drop.forces)})")
    if spec.mass not in drop.coordinates:
        raise ValidationError(f"{spec.source}: [validation] mass = {spec.mass!r}: not a coordinate of "
                              f"'{drop.name}' ({list(drop.coordinates)})")


def _outcome(spec, t, compression, position, velocity, acceleration, sink, balance) -> Outcome:
    reversed_ = np.nonzero(velocity * velocity[0] < 0)[0] if velocity[0] != 0 else np.zeros(0, int)
    end = int(reversed_[0]) if reversed_.size else len(t) - 1
    window = slice(0, end + 1)
    c, a = compression[window], acceleration[window]
    k = int(np.argmax(c))
    return Outcome(sink, float(c[k]), float(t[k]), float(np.max(np.abs(a)) / G0), float(t[end]), float(balance),
                   t[window], c, a)


def run_reference(spec: DropsFile, params, outcomes: list[Outcome]) -> list[Outcome]:
    """The same drops on the reference solver (scipy Radau, rtol 1e-10), at the core's record times."""
    from mrgear.sim.reference import integrate, outputs  # scipy: imported when a reference runs

    drop = with_lift_force(params, spec.lift_force)
    out = []
    for measured, fast in zip(spec.drops, outcomes):
        case = D.DropCase(measured.sink)
        x0 = D.initial_state(drop, case)[:drop.structure.state_size(False)]
        t_eval = np.arange(int(round(spec.duration * D.DEFAULT_RECORD_RATE)) + 1) / D.DEFAULT_RECORD_RATE
        run = integrate(drop.params, x0, spec.duration, None, 0.0, drop.model.lift_factor, t_eval=t_eval)
        names, _, data = outputs(drop.params, run, None, 0.0, drop.model.lift_factor)
        col = {n: data[:, k] for k, n in enumerate(names)}
        out.append(_outcome(spec, run.t, -col[f"stroke_{spec.strut}"], col[spec.mass], col[f"{spec.mass}_vel"],
                            col[f"{spec.mass}_acc"], measured.sink, float("nan")))
    return out


def compare_reference(fast: Outcome, ref: Outcome) -> dict[str, float]:
    """Relative differences: peak stroke, peak acceleration, and the largest point-by-point stroke difference."""
    n = min(len(fast.compression), len(ref.compression))
    return {"stroke": abs(fast.stroke - ref.stroke) / ref.stroke,
            "acceleration": abs(fast.acceleration_g - ref.acceleration_g) / ref.acceleration_g,
            "pointwise": float(np.max(np.abs(fast.compression[:n] - ref.compression[:n])) / ref.stroke)}


# ------------------------------------------------------------------ the command

VALIDATION_COLUMNS = ("sink_m_s", "stroke_measured_m", "stroke_m", "deviation", "within_tolerance", "t_stroke_s",
                      "acceleration_peak_g", "acceleration_bound_g", "within_bound", "stroke_reference_m",
                      "acceleration_reference_g", "reference_stroke_rel_diff", "reference_pointwise_rel_diff",
                      "reference_acceleration_rel_diff", "reference_agrees", "window_end_s", "energy_balance_rel_err")


@dataclass
class Validation:
    """What ``mrgear validate`` computes (:func:`compute_validation`), before :func:`write_validation` writes it."""

    spec: DropsFile
    params: object
    nominal: list
    references: list
    rows: list
    sweep: list
    reference: bool
    sensitivity: bool


def compute_validation(spec: DropsFile, reference: bool = True, sensitivity: bool = True,
                       dt: float = VALIDATION_DT) -> Validation:
    """Run ``spec``'s drops, the reference solver's and the sensitivity sweep over the assumed values."""
    try:
        params = load_parameters(spec.params, spec.model)
    except ParameterError as err:
        raise ValidationError(str(err)) from None
    for a in spec.assumed:  # every key names a parameter, and both ends of its range are valid values
        with_value(params, a.key, a.low, spec.source), with_value(params, a.key, a.high, spec.source)
    nominal = run_set(spec, params, dt)
    refs = run_reference(spec, params, nominal) if reference else [None] * len(nominal)
    rows = [_row(spec, m, o, r) for m, o, r in zip(spec.drops, nominal, refs)]
    sweep = _sensitivity(spec, params, dt) if sensitivity else []
    return Validation(spec, params, nominal, refs, rows, sweep, reference, sensitivity)


def write_validation(result: Validation, out: Path) -> dict:
    """``out/``: ``validation.csv``, ``sensitivity.csv``, the figures with their CSVs and the summaries, atomically."""
    spec, params, nominal, refs, rows, sweep = (result.spec, result.params, result.nominal, result.references,
                                                result.rows, result.sweep)
    with atomic_output_dir(out) as tmp:
        write_csv(tmp / "validation.csv", VALIDATION_COLUMNS, [[row[k] for k in VALIDATION_COLUMNS] for row in rows])
        header, table = _sensitivity_table(spec, params, nominal, sweep)
        write_csv(tmp / "sensitivity.csv", header, table)
        _figures(spec, nominal, refs, sweep, tmp)
        (tmp / "summary.md").write_text(_summary(spec, params, rows, header, table, result.reference,
                                                 result.sensitivity))
        write_json(tmp / "summary.json", {"drops": rows, "sensitivity": [dict(zip(header, r)) for r in table]})
    return {"rows": rows, "sensitivity": sweep}


def run_validation(spec: DropsFile, out: Path, reference: bool = True, sensitivity: bool = True,
                   dt: float = VALIDATION_DT) -> dict:
    """:func:`compute_validation`, then :func:`write_validation` into ``out``."""
    return write_validation(compute_validation(spec, reference, sensitivity, dt), out)


def _row(spec: DropsFile, measured: MeasuredDrop, fast: Outcome, ref: Outcome | None) -> dict:
    deviation = (fast.stroke - measured.stroke) / measured.stroke
    bound = measured.acceleration_bound_g
    row = {"sink_m_s": measured.sink, "stroke_measured_m": measured.stroke, "stroke_m": fast.stroke,
           "deviation": deviation, "within_tolerance": bool(abs(deviation) <= spec.stroke_tolerance),
           "t_stroke_s": fast.t_stroke, "acceleration_peak_g": fast.acceleration_g,
           "acceleration_bound_g": "" if bound is None else bound,
           "within_bound": "" if bound is None else bool(fast.acceleration_g <= bound),
           "window_end_s": fast.t_end, "energy_balance_rel_err": fast.energy_balance}
    if ref is None:
        row |= {k: "" for k in VALIDATION_COLUMNS if k.startswith("reference") or k.endswith("reference_m")
                or k.endswith("reference_g")}
        return row
    diff = compare_reference(fast, ref)
    return row | {"stroke_reference_m": ref.stroke, "acceleration_reference_g": ref.acceleration_g,
                  "reference_stroke_rel_diff": diff["stroke"], "reference_pointwise_rel_diff": diff["pointwise"],
                  "reference_acceleration_rel_diff": diff["acceleration"],
                  "reference_agrees": bool(max(diff.values()) <= spec.reference_tolerance)}


def _sensitivity(spec: DropsFile, params, dt: float) -> list[tuple[Assumed, float, list[Outcome]]]:
    out = []
    for a in spec.assumed:
        for value in (a.low, a.high):
            out.append((a, value, run_set(spec, with_value(params, a.key, value, spec.source), dt)))
    return out


def _sensitivity_table(spec: DropsFile, params, nominal: list[Outcome], sweep) -> tuple[list[str], list[list]]:
    sinks = [f"{d.sink:g}" for d in spec.drops]
    header = ["key", "status", "nominal", "range_low", "range_high", "value"]
    header += [f"stroke_m_{s}" for s in sinks] + [f"deviation_{s}" for s in sinks] + \
        [f"change_from_nominal_{s}" for s in sinks] + [f"acceleration_peak_g_{s}" for s in sinks] + ["why"]
    rows = [["(nominal)", "", "", "", "", ""] + [o.stroke for o in nominal] +
            [(o.stroke - d.stroke) / d.stroke for o, d in zip(nominal, spec.drops)] + [0.0] * len(sinks) +
            [o.acceleration_g for o in nominal] + ["every value as in the parameter file"]]
    for a, value, outcomes in sweep:
        nominal_text = nominal_value(params, a.key)
        rows.append([a.key, "fitted" if a.fitted else "assumed", "not set" if nominal_text is None else nominal_text,
                     a.low, a.high, value] + [o.stroke for o in outcomes] +
                    [(o.stroke - d.stroke) / d.stroke for o, d in zip(outcomes, spec.drops)] +
                    [(o.stroke - n.stroke) / n.stroke for o, n in zip(outcomes, nominal)] +
                    [o.acceleration_g for o in outcomes] + [a.why])
    return header, rows


def _figures(spec: DropsFile, nominal: list[Outcome], refs, sweep, tmp: Path) -> None:
    from .plotting import plt, save

    # stroke time histories beside the measured peaks (and the reference solver's points)
    fig, ax = plt.subplots(figsize=(7.5, 5))
    names, cols = [], []
    for k, (m, o, r) in enumerate(zip(spec.drops, nominal, refs)):
        color = f"C{k}"
        ax.plot(o.t, o.compression * 100, color=color, label=f"mrgear, {m.sink:g} m/s")
        if r is not None:
            ax.plot(r.t[::10], r.compression[::10] * 100, "o", color=color, markersize=3, fillstyle="none",
                    label=f"reference solver, {m.sink:g} m/s")
        ax.axhline(m.stroke * 100, color=color, linestyle=":", label=f"measured peak, {m.sink:g} m/s")
        names += [f"t_s_{m.sink:g}", f"stroke_m_{m.sink:g}", f"stroke_reference_m_{m.sink:g}"]
        cols += [o.t, o.compression, r.compression[:len(o.t)] if r is not None else np.full(len(o.t), np.nan)]
    ax.set_xlabel("time from tire contact [s]")
    ax.set_ylabel("strut stroke [cm]")
    ax.set_title("strut stroke, up to the mass's first reversal", fontsize=10)
    fig.suptitle(spec.title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    save(fig, tmp / "strokes.png")
    length = max(len(c) for c in cols)
    padded = [np.concatenate([c, np.full(length - len(c), np.nan)]) for c in cols]
    write_csv(tmp / "strokes.csv", names, [["" if np.isnan(v) else v for v in row] for row in np.column_stack(padded)])

    # peak stroke against impact velocity: measured, mrgear, tolerance band and the sensitivity's spread
    sinks = np.array([d.sink for d in spec.drops])
    measured = np.array([d.stroke for d in spec.drops])
    ours = np.array([o.stroke for o in nominal])
    low = np.min([ours] + [[o.stroke for o in outs] for _, _, outs in sweep], axis=0)
    high = np.max([ours] + [[o.stroke for o in outs] for _, _, outs in sweep], axis=0)
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    ax.fill_between(sinks, measured * (1 - spec.stroke_tolerance) * 100, measured * (1 + spec.stroke_tolerance) * 100,
                    color="0.85", label=f"measured +- {spec.stroke_tolerance:.0%}")
    ax.plot(sinks, measured * 100, "ks", label="measured")
    ax.errorbar(sinks, ours * 100, yerr=[(ours - low) * 100, (high - ours) * 100], fmt="o-", color="C0", capsize=4,
                label="mrgear (bars: every assumed value over its range)")
    ax.set_xlabel("impact velocity [m/s]")
    ax.set_ylabel("peak strut stroke [cm]")
    ax.set_title("peak stroke")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, tmp / "peak_stroke.png")
    write_csv(tmp / "peak_stroke.csv", ["sink_m_s", "stroke_measured_m", "stroke_m", "stroke_sensitivity_low_m",
                                        "stroke_sensitivity_high_m"], np.column_stack([sinks, measured, ours, low, high]))

    # acceleration of the mass, with the measured bound
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    names, cols = [], []
    for k, (m, o) in enumerate(zip(spec.drops, nominal)):
        ax.plot(o.t, o.acceleration / G0, color=f"C{k}", label=f"mrgear, {m.sink:g} m/s")
        if m.acceleration_bound_g is not None:
            ax.axhline(m.acceleration_bound_g, color=f"C{k}", linestyle=":",
                       label=f"measured bound, {m.sink:g} m/s (|a| <= {m.acceleration_bound_g:g} g)")
        names += [f"t_s_{m.sink:g}", f"acceleration_g_{m.sink:g}"]
        cols += [o.t, o.acceleration / G0]
    ax.set_xlabel("time from tire contact [s]")
    ax.set_ylabel(f"acceleration of {spec.mass} [g] (model's sign: up positive)")
    ax.set_title(f"acceleration of {spec.mass}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    save(fig, tmp / "acceleration.png")
    length = max(len(c) for c in cols)
    padded = [np.concatenate([c, np.full(length - len(c), np.nan)]) for c in cols]
    write_csv(tmp / "acceleration.csv", names,
              [["" if np.isnan(v) else v for v in row] for row in np.column_stack(padded)])

    if sweep:  # tornado: the peak stroke's change at each end of each assumed range
        keys = list(dict.fromkeys(a.key for a, _, _ in sweep))
        fig, axes = plt.subplots(1, len(spec.drops), figsize=(4.2 * len(spec.drops), 0.45 * len(keys) + 1.8),
                                 sharey=True, squeeze=False)
        names = ["key", "end", "value"] + [f"change_from_nominal_{d.sink:g}" for d in spec.drops]
        rows = []
        for j, (d, n) in enumerate(zip(spec.drops, nominal)):
            ax = axes[0, j]
            for a, value, outs in sweep:
                y = keys.index(a.key)
                change = (outs[j].stroke - n.stroke) / n.stroke * 100
                is_low = value == a.low
                ax.barh(y, change, color="C0" if is_low else "C3", alpha=0.8,
                        label=("low end" if is_low else "high end") if y == 0 else None)
            ax.axvline(0, color="k", linewidth=0.8)
            ax.set_xlabel(f"peak stroke change at {d.sink:g} m/s [%]")
            ax.grid(alpha=0.3, axis="x")
        for a, value, outs in sweep:
            rows.append([a.key, "low" if value == a.low else "high", value] +
                        [(o.stroke - n.stroke) / n.stroke for o, n in zip(outs, nominal)])
        axes[0, 0].set_yticks(range(len(keys)), keys, fontsize=7)
        axes[0, 0].legend(fontsize=7)
        fig.suptitle("sensitivity of the peak stroke to every assumed value (over its range)")
        save(fig, tmp / "sensitivity.png")
        write_csv(tmp / "sensitivity_figure.csv", names, rows)


def _fmt(value, digits: int = 4):
    if isinstance(value, bool) or value == "":
        return value
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    return value


def _summary(spec, params, rows, header, table, reference, sensitivity) -> str:
    fitted = [a for a in spec.assumed if a.fitted]
    lines = [f"# {markdown_text(spec.title)}", "",
             f"Model {markdown_code(params.model)}, parameters {markdown_code(display_path(params.source))}, drops "
             f"{markdown_code(display_path(spec.source))}; a constant lift of {spec.lift_force:g} N; each drop is compared up "
             f"to the first time {markdown_code(spec.mass)} reverses (a crushing lift device unloads then; the "
             "model's lift does not).", "",
             "Fitted values: " + (", ".join(f"`{a.key}` (FITTED, range {a.low:g}-{a.high:g})" for a in fitted)
                                  if fitted else "none; every value is the source's or assumed from the "
                                                 "literature (sensitivity below)."), "",
             "![strokes](strokes.png)", "", "![peak stroke](peak_stroke.png)", "", "![acceleration](acceleration.png)",
             "", "## Peak stroke and acceleration beside the measurements", "",
             markdown_table(["impact velocity [m/s]", "measured peak stroke [cm]", "mrgear [cm]", "deviation",
                             f"within {spec.stroke_tolerance:.0%}", f"peak |a| of {spec.mass} [g]", "measured bound [g]",
                             "reference solver [cm]", "reference: largest stroke difference / peak",
                             "energy balance"],
                            [[f"{r['sink_m_s']:.4f}", f"{r['stroke_measured_m'] * 100:.2f}",
                              f"{r['stroke_m'] * 100:.2f}", f"{r['deviation']:+.1%}", r["within_tolerance"],
                              f"{r['acceleration_peak_g']:.3f}", _fmt(r["acceleration_bound_g"]),
                              "" if r["stroke_reference_m"] == "" else f"{r['stroke_reference_m'] * 100:.4f}",
                              _fmt(r["reference_pointwise_rel_diff"], 2), f"{r['energy_balance_rel_err']:.1e}"]
                             for r in rows]),
             "Every column, and the reference's acceleration, in `validation.csv`."]
    if not reference:
        lines += ["", "(reference solver skipped)"]
    if sensitivity:
        lines += ["", "## Sensitivity over every assumed value", "", "![sensitivity](sensitivity.png)", "",
                  markdown_table(header, [[markdown_text(str(v)) if isinstance(v, str) else _fmt(v) for v in r]
                                          for r in table])]
    return "\n".join(lines) + "\n"


def validate(drops: str | Path | None = None, out: str | Path = Path("results/validate"), reference: bool = True,
             sensitivity: bool = True, dt: float = VALIDATION_DT) -> dict:
    """Load a drops file and its model, run :func:`run_validation` into ``out``; return its result.

    The run's metadata (``mrgear.json``) records the parameters' provenance and the drops file.
    """
    from mrgear.sim.atomic import note_run

    from .checks import resolve_model

    spec = load_drops(drops)
    try:
        params = load_parameters(spec.params, resolve_model(spec.model))
    except ParameterError as err:
        raise ValidationError(str(err)) from None
    note_run(**params.provenance(), drops=spec.source)
    return run_validation(spec, Path(out), reference=reference, sensitivity=sensitivity, dt=dt)
