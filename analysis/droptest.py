"""`mrgear droptest` and `mrgear touchdown`: drop tests of a gear and the aircraft's touchdown.

``droptest`` drops a rig (``droprig``, ``droprig_mr`` or any drop model) at each
sink speed with each law and writes, per case, the time histories
(``histories/<law>_<sink>.csv``), the load-stroke curves (``load_stroke.png``
and ``.csv``: the figure drop-test engineers read first), time histories
(``time_histories.png`` and ``.csv``) and ``summary.csv``/``summary.md``
(sim.drop.SUMMARY_COLUMNS).  ``--tune`` first tunes the force-tracking law by
PSO and writes ``gains.toml``.

``touchdown`` lands a whole aircraft model at a sink speed and attitude and
writes per gear the peak loads and strokes, the body's pitch and roll and each
occupant's peak acceleration and ISO 2631-1 Wk-weighted RMS.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from mrgear.sim.force_elements import C_MAX
from mrgear.sim.drop import DEFAULT_DT, SUMMARY_COLUMNS, DropCase, law, nose_up_pitch, roll_angle, run_drops, setup
from mrgear.sim.gains import Gains, render_gains

from .comfort import comfort
from .output import atomic_output_dir, display_path, markdown_code, markdown_table, write_csv, write_json
from .plotting import plt, save

logger = logging.getLogger(__name__)


def _history(result) -> tuple[list[str], np.ndarray]:
    drop = result.drop
    names = ["t_s"]
    cols = [result.t]
    mr = set(drop.forces[i] for i in drop.mr)
    for f in drop.forces:
        names += [f"compression_{f}_m", f"push_{f}_N"]
        cols += [result[f"compression_{f}"], result[f"push_{f}"]]
        if f in mr:
            names.append(f"voltage_{f}_V")
            cols.append(result[f"voltage_{f}"])
    names += ["tire_force_total_N", "load_factor", "energy_kinetic_J", "energy_stored_J", "energy_dissipated_J",
              "work_external_J", "energy_balance_J"]
    cols += [result.tire_force(), result.tire_force() / drop.weight, result["energy_kinetic"], result["energy_stored"],
             result["energy_dissipated"], result["work_external"], result.energy_balance()]
    for c in drop.coordinates:
        names += [c, f"{c}_vel", f"{c}_acc"]
        cols += [result[c], result[f"{c}_vel"], result[f"{c}_acc"]]
    return names, np.column_stack(cols)


def _styles(results) -> list[dict]:
    """A colour per law and a line style per sink speed, so both read at a glance."""
    laws = list(dict.fromkeys(r.law for r in results))
    sinks = list(dict.fromkeys(r.case.sink for r in results))
    dashes = ["-", "--", ":", "-."]
    return [dict(color=f"C{laws.index(r.law) % 10}", linestyle=dashes[sinks.index(r.case.sink) % 4],
                 label=f"{r.law}, {r.case.sink:g} m/s") for r in results]


def _figures(results, tmp: Path, title: str) -> None:
    drop = results[0].drop
    styles = _styles(results)
    fig, ax = plt.subplots(figsize=(7.5, 5))
    curve_cols, curve_names = [], []
    for r, style in zip(results, styles):
        i = r.strut()
        f = drop.forces[i]
        c, push = r[f"compression_{f}"], r[f"push_{f}"]
        end = int(np.argmax(c)) + 1  # the compression stroke
        ax.plot(c[:end] * 1e3, push[:end] / 1e3, **style)
        curve_cols += [c[:end], push[:end]]
        curve_names += [f"compression_m_{r.law}_{r.case.sink:g}", f"push_N_{r.law}_{r.case.sink:g}"]
    ax.set_xlabel("strut stroke [mm]")
    ax.set_ylabel("strut force [kN]")
    ax.set_title(f"{title}: load-stroke (compression)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, tmp / "load_stroke.png")
    length = max(len(col) for col in curve_cols)
    padded = [np.concatenate([col, np.full(length - len(col), np.nan)]) for col in curve_cols]
    write_csv(tmp / "load_stroke.csv", curve_names, [["" if np.isnan(v) else v for v in row]
                                                    for row in np.column_stack(padded)])

    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    names, cols = ["t_s"], [results[0].t]  # every drop shares the time grid
    for r, style in zip(results, styles):
        f = drop.forces[r.strut()]
        case = f"{r.law}_{r.case.sink:g}"
        for ax, name, values in ((axes[0, 0], f"stroke_mm_{case}", r[f"compression_{f}"] * 1e3),
                                 (axes[0, 1], f"strut_force_kN_{case}", r[f"push_{f}"] / 1e3),
                                 (axes[1, 0], f"tire_force_kN_{case}", r.tire_force() / 1e3),
                                 (axes[1, 1], f"load_factor_{case}", r.tire_force() / drop.weight)):
            ax.plot(r.t, values, **style)
            names.append(name)
            cols.append(values)
    write_csv(tmp / "time_histories.csv", names, np.column_stack(cols))
    for ax, ylabel in zip(axes.flat, ("strut stroke [mm]", "strut force [kN]", "tire force (all tires) [kN]",
                                      "load factor (ground force / weight) [-]")):
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"{title}: time histories")
    save(fig, tmp / "time_histories.png")


def run_droptest(params, out: Path, sinks: list[float], laws: list[str], gains: Gains | None = None,
                 lift: float | None = None, duration: float = 1.0, dt: float = DEFAULT_DT,
                 tune: dict | None = None, clearance: float = 0.0) -> list[dict]:
    """Drop ``params``' model at every sink speed with every law; write the outputs; return the summary rows."""
    drop = setup(params, lift)
    tuned = None
    if tune is not None:
        tuned, gains = _tune(drop, sinks, tune)
    built = [law(name, drop, gains) for name in laws]
    results = run_drops(drop, [DropCase(s, clearance=clearance) for s in sinks], built, duration=duration, dt=dt)
    return write_droptest(out, params, results, sinks, lift=lift, duration=duration, tuned=tuned, tune=tune)


def tune_drops(params, sinks: list[float], tune: dict, lift: float | None = None):
    """Force-tracking gains tuned by PSO on drops at ``sinks`` (m/s): ``(tuning, Gains)`` (sim.drop_tuning).

    ``tune``: ``{"particles", "iterations", "seed"}``.
    """
    tuned, gains = _tune(setup(params, lift), sinks, tune)
    logger.debug("force-tracking tuned at sinks %s m/s: J = %.4f", sinks, tuned.fitness)
    return tuned, gains


def write_droptest(out: Path, params, results, sinks: list[float], lift: float | None = None, duration: float = 1.0,
                   tuned=None, tune: dict | None = None) -> list[dict]:
    """Write the drops ``results`` (sim.drop.DropResult, sink-major) at ``sinks`` (m/s) into ``out``; return their
    summary rows.  ``tuned`` and ``tune``: the tuning that gave the force-tracking gains (written as ``gains.toml``).
    """
    rows = [r.summary() for r in results]
    with atomic_output_dir(out) as tmp:
        (tmp / "histories").mkdir()
        for r in results:
            names, data = _history(r)
            write_csv(tmp / "histories" / f"{r.law.replace(':', '_')}_{r.case.sink:g}.csv", names, data)
        write_csv(tmp / "summary.csv", SUMMARY_COLUMNS, [[row[k] for k in SUMMARY_COLUMNS] for row in rows])
        _figures(results, tmp, params.model)
        text = [f"# Drop test of {markdown_code(params.model)}", "",
                f"Parameters: {markdown_code(display_path(params.source))}; lift factor "
                f"{'from the parameter file' if lift is None else lift}; {duration:g} s per drop.", "",
                "![load-stroke](load_stroke.png)", "", "![time histories](time_histories.png)", "",
                markdown_table(SUMMARY_COLUMNS, [[_short(row[k]) for k in SUMMARY_COLUMNS] for row in rows])]
        if tuned is not None:
            _write_gains(tmp / "gains.toml", tuned, params.model, "droptest", tune, f"at sinks {sinks} m/s")
            text += ["", f"Force-tracking gains tuned by PSO: J = {tuned.fitness:.4f} (`gains.toml`)."]
        (tmp / "summary.md").write_text("\n".join(text) + "\n")
        write_json(tmp / "summary.json", rows)
    return rows


def _tune(drop, sinks: list[float], tune: dict, cases=None, duration: float = 0.6):
    """PSO-tuned force-tracking gains (sim.drop_tuning) and the Gains that carry them."""
    from mrgear.sim.drop_tuning import tune_force_tracking
    from mrgear.sim.pso import PSOSettings

    settings = PSOSettings(particles=tune["particles"], iterations=tune["iterations"], seed=tune["seed"])
    tuned = tune_force_tracking(drop, sinks, settings, duration=duration, cases=cases)
    return tuned, Gains("tuned", tuple(tuned.gains.per_force), {"force-tracking": tuned.gains})


def _write_gains(path: Path, tuned, model: str, command: str, tune: dict, where: str) -> None:
    path.write_text(render_gains(
        tuned.gains, tuple(tuned.gains.per_force),
        f"force-tracking gains of model '{model}' tuned by `mrgear {command} --tune` (PSO {tune['particles']} x "
        f"{tune['iterations']}, seed {tune['seed']}) {where}: J = {tuned.fitness:.4f}.\nUse with --gains FILE."))


def _short(value):
    """A summary value for Markdown: 4 digits, blank where undefined."""
    if value is None or (isinstance(value, float) and not np.isfinite(value)):
        return ""
    return f"{value:.4g}" if isinstance(value, float) else value


def run_touchdown(params, out: Path, sink: float, nose_up_deg: float, roll_deg: float, laws: list[str],
                  gains: Gains | None = None, lift: float | None = None, duration: float = 1.0,
                  clearance: float = 0.0, tune: dict | None = None, scenario=None) -> list[dict]:
    """Land the aircraft model at ``sink`` (m/s), nose up by ``nose_up_deg`` and rolled ``roll_deg`` (the model's
    roll coordinate, degrees); per law write gear loads, attitude and occupant accelerations.  ``tune``
    ({particles, iterations, seed}): first tune the force-tracking law by PSO on this touchdown.
    ``scenario`` (sim.road.Scenario): its runway under the tires, the touchdown followed by the roll-out
    (None: a flat, still ground)."""
    drop = setup(params, lift)
    case = touchdown_case(drop, sink, nose_up_deg, roll_deg, clearance)
    tuned = None
    if tune is not None:
        tuned, gains = _tune(drop, [sink], tune, cases=[case], duration=min(duration, 0.8))
    runway = None if scenario is None else scenario.runway
    lift_speed = None if scenario is None else rollout_speed(scenario)
    results = run_drops(drop, [case], [law(name, drop, gains) for name in laws], duration=duration, runway=runway,
                        lift_speed=lift_speed)
    return write_touchdown(out, params, results, sink, nose_up_deg, roll_deg, tuned=tuned, tune=tune, scenario=scenario)


def touchdown_case(drop, sink: float, nose_up_deg: float, roll_deg: float, clearance: float = 0.0) -> DropCase:
    """The DropCase of a touchdown at ``sink`` (m/s), nose up ``nose_up_deg`` and rolled ``roll_deg`` (degrees)."""
    return DropCase(sink, pitch=nose_up_pitch(drop, nose_up_deg), roll=roll_angle(drop, roll_deg), clearance=clearance)


def tune_touchdown(params, sink: float, nose_up_deg: float, roll_deg: float, tune: dict, lift: float | None = None,
                   clearance: float = 0.0, duration: float = 1.0):
    """Force-tracking gains tuned by PSO on this touchdown (runs of at most 0.8 s): ``(tuning, Gains)``."""
    drop = setup(params, lift)
    case = touchdown_case(drop, sink, nose_up_deg, roll_deg, clearance)
    tuned, gains = _tune(drop, [sink], tune, cases=[case], duration=min(duration, 0.8))
    logger.debug("force-tracking tuned on the touchdown at %g m/s: J = %.4f", sink, tuned.fitness)
    return tuned, gains


def write_touchdown(out: Path, params, results, sink: float, nose_up_deg: float, roll_deg: float, tuned=None,
                    tune: dict | None = None, scenario=None) -> list[dict]:
    """Write the touchdowns ``results`` (one sim.drop.DropResult per law) into ``out``: per law gear loads,
    attitude and occupant accelerations; return the summary rows.  ``scenario``: the roll-out's, if any."""
    drop = results[0].drop
    roles = dict(zip(drop.coordinates, drop.roles))
    occupants = [c for c, r in roles.items() if r in ("occupant", "seat")]
    angles = [c for c, r in roles.items() if r in ("pitch", "roll")]
    gears, rows = [], []
    for r in results:
        row = {"controller": r.law, "sink_m_s": sink, "nose_up_deg": nose_up_deg}
        for i, f in enumerate(drop.forces):
            row[f"{f}_force_max_N"] = float(np.max(r[f"push_{f}"]))
            row[f"{f}_compression_max_m"] = float(np.max(r[f"compression_{f}"]))
            gears.append((r.law, f, drop.force_kinds[i], row[f"{f}_force_max_N"], row[f"{f}_compression_max_m"],
                          bool(i in drop.struts and row[f"{f}_compression_max_m"] > drop.rows[i, C_MAX])))
        for c in angles:
            row[f"{c}_min_deg"] = float(np.degrees(np.min(r[c])))
            row[f"{c}_max_deg"] = float(np.degrees(np.max(r[c])))
        dt = r.t[1] - r.t[0]
        for c in occupants:
            row[f"{c}_acc_peak_g"] = float(np.max(np.abs(r[f"{c}_acc"])) / drop.g)
            rating = comfort(r[f"{c}_acc"], 1.0 / dt)
            row[f"{c}_wk_rms_m_s2"] = rating.weighted_rms
            row[f"{c}_vdv_m_s1.75"] = rating.vdv
        summary = r.summary()
        row["load_factor"] = summary["load_factor"]
        row["energy_balance_rel_err"] = summary["energy_balance_rel_err"]
        row["rebound_velocity_m_s"] = summary["rebound_velocity_m_s"]
        for tire, off in r.tires_off_ground().items():
            row[f"{tire}_airborne_s"] = off["airborne_s"]
        if summary["hold_moment_max_Nm"] is not None:
            row["hold_moment_max_Nm"] = summary["hold_moment_max_Nm"]
        rows.append(row)
    with atomic_output_dir(out) as tmp:
        keys = list(rows[0])
        write_csv(tmp / "summary.csv", keys, [[row[k] for k in keys] for row in rows])
        write_csv(tmp / "gear_loads.csv", ["controller", "element", "kind", "force_max_N", "compression_max_m",
                                           "bottomed"], gears)
        (tmp / "histories").mkdir()
        for r in results:
            names, data = _history(r)
            write_csv(tmp / "histories" / f"{r.law.replace(':', '_')}.csv", names, data)
        names, cols = _touchdown_figure(results, drop, angles, occupants)
        write_csv(tmp / "touchdown.csv", names, np.column_stack(cols))
        fig = plt.gcf()
        fig.suptitle(f"{params.model}: touchdown at {sink:g} m/s, {nose_up_deg:g} deg nose up")
        save(fig, tmp / "touchdown.png")
        (tmp / "summary.md").write_text(
            f"# Touchdown of {markdown_code(params.model)}\n\n{sink:g} m/s sink, {nose_up_deg:g} deg nose up, roll {roll_deg:g} "
            f"deg{_rollout_text(scenario, drop)}.{_hold_text(results[0])}\n\n![touchdown](touchdown.png)\n\n"
            + markdown_table(["controller", "element", "kind", "F max [N]", "stroke max [m]", "bottomed"],
                             [(g[0], g[1], g[2], f"{g[3]:.4g}", f"{g[4]:.4g}", g[5]) for g in gears]) + "\n"
            # one column per law: the summary has a row per quantity (summary.csv has a row per law)
            + markdown_table(["quantity"] + [row["controller"] for row in rows],
                             [[k] + [_short(row[k]) for row in rows] for k in keys[1:]]))
        write_json(tmp / "summary.json", rows)
        if tuned is not None:
            _write_gains(tmp / "gains.toml", tuned, params.model, "touchdown", tune,
                         f"at {sink:g} m/s, {nose_up_deg:g} deg nose up")
    return rows


def rollout_speed(scenario) -> tuple[float, float]:
    """(speed at touchdown, m/s; acceleration, m/s^2) of a roll-out scenario: the lift follows its square."""
    return (float(getattr(scenario.runway, "speed", scenario.taxi_speed)),
            float(getattr(scenario.runway, "acceleration", 0.0)))


def _hold_text(result) -> str:
    """The attitude hold of a touchdown in words (empty without one)."""
    m = result.drop.model
    if m.hold_on is None:
        return ""
    j = m.index(m.hold_on)
    case = result.case
    when = ("held for the whole run" if case.derotation_time is None else
            f"held until {case.derotation_time:g} s, then moved to level at {np.degrees(case.derotation_rate):.3g} deg/s")
    lift = ("" if case.zero_lift is None else
            f" The lift follows the held attitude (zero lift at {np.degrees(case.zero_lift):.3g} deg nose up).")
    return (f" The pilot's attitude hold acts on {markdown_code(m.hold_on)} ({m.B_h[j, 0]:.4g} N m/rad, "
            f"{m.B_hd[j, 0]:.4g} N m s/rad); its reference, the touchdown attitude, is {when}.{lift} "
            "`hold_moment_max_Nm` is the largest moment it needed.")


def _rollout_text(scenario, drop) -> str:
    if scenario is None:
        return ""
    speed, acceleration = rollout_speed(scenario)
    lift = (f"; the lift factor {drop.model.lift_factor:g} at touchdown follows the square of the speed"
            if drop.model.lift_factor else "")
    return (f", then the roll-out on scenario {markdown_code(scenario.name)} from {speed:g} m/s "
            f"({acceleration:+g} m/s^2){lift}")


def _touchdown_figure(results, drop, angles: list[str], occupants: list[str]) -> tuple[list[str], list]:
    """Strut forces, attitude, occupant accelerations and load factor: a colour per law, a line style per
    gear, attitude coordinate or occupant (two legends, so the figure stays readable).  Returns the
    plotted curves as CSV columns (names with their units)."""
    from matplotlib.lines import Line2D

    dashes = ["-", "--", ":", "-."]
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    panels = [(axes[0, 0], "kN", [(drop.labels[i], lambda r, i=i: r[f"push_{drop.forces[i]}"] / 1e3)
                                  for i in drop.struts]),
              (axes[0, 1], "deg", [(c, lambda r, c=c: np.degrees(r[c])) for c in angles]),
              (axes[1, 0], "g", [(c, lambda r, c=c: r[f"{c}_acc"] / drop.g) for c in occupants]),
              (axes[1, 1], "load_factor", [("all tires", lambda r: r.tire_force() / drop.weight)])]
    names, cols = ["t_s"], [results[0].t]
    for ax, unit, curves in panels:
        for k, r in enumerate(results):
            for m, (label, signal) in enumerate(curves):
                values = signal(r)
                ax.plot(r.t, values, color=f"C{k % 10}", linestyle=dashes[m % 4], linewidth=1.2)
                names.append(f"{r.law}_{label.replace(' ', '_')}_{unit}")
                cols.append(values)
        if curves:
            ax.legend([Line2D([], [], color="0.3", linestyle=dashes[m % 4]) for m in range(len(curves))],
                      [name for name, _ in curves], fontsize=7, loc="upper right")
        else:
            ax.text(0.5, 0.5, "none in this model", ha="center", va="center", transform=ax.transAxes)
        ax.grid(alpha=0.3)
    for ax, ylabel in zip(axes.flat, ("strut force [kN]", "attitude [deg]", "occupant acceleration [g]",
                                      "load factor (ground force / weight) [-]")):
        ax.set_ylabel(ylabel)
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    fig.legend([Line2D([], [], color=f"C{k % 10}") for k in range(len(results))], [r.law for r in results],
               loc="lower center", ncol=len(results), fontsize=8, frameon=False, bbox_to_anchor=(0.5, 0.0))
    fig.subplots_adjust(bottom=0.14)
    return names, cols
