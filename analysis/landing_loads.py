"""`mrgear landing-loads`: the CS/FAR 25 landing conditions of a drop model, per condition, law and gear.

Each condition of a conditions file (:mod:`analysis.landing_conditions`) is a
drop of the model (:func:`sim.drop.run_drops`, every condition and law in one
batch) at the file's sink speed and lift, in the condition's attitude:

* ``level_nose_clear`` (25.479(c)(1)): the pitch at which the nose tires clear
  the ground by the file's ``nose_clearance`` when the main tires touch, found
  from the model's geometry (:func:`nose_clear_pitch`, a root of the tire
  heights of :func:`sim.equilibrium.touchdown_position`);
* ``level_all_gears`` (25.479(c)(2)): the pitch at which the nose and main
  tires touch together (the same root with clearance 0);
* ``tail_down`` (25.481(c)): the file's nose-up angle;
* ``one_gear`` (25.483): no drop.  25.483(a) fixes its reactions as those of
  the level landing on that side under 25.479(d)(1), so each main gear's row is
  its largest level-landing row (a rolled drop would give other reactions than
  the ones the paragraph prescribes; its inertia relief is the airframe's case).

The nose gear is the gear (or gears) whose tires sit furthest forward (the
runway inputs' positions), the main gears are the others: the nose-wheel
arrangement of 25.479(c) and 25.481(c).  A model with one gear position has no
nose gear (its level landing is a plain drop); a condition that needs a pitch
coordinate or a nose gear the model lacks is refused in one line.

Per condition, law and gear: the largest vertical ground reaction (the sum of
the gear's tires), the aft drag of ``drag_ratio`` (25 %) of it where 25.479(d)(1)
applies it (the level conditions and, through 25.483(a), the one-gear
condition; 25.481 prescribes no fraction), the strut's largest stroke and
whether it bottomed, and the gear load factor: the vertical reaction over the
gear's static reaction at rest on the ground under the full weight (1 g, no
lift).  ``spin_up=True`` adds the rational spin-up and spring-back drag of
:mod:`sim.spinup`, driven by the gear's vertical reaction history.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mrgear.sim.drop import MAX_ATTITUDE, DropCase, nose_up_pitch, run_drops, setup
from mrgear.sim.equilibrium import at_rest, touchdown_position
from mrgear.sim.force_elements import C_MAX
from mrgear.sim.model import load_generated
from mrgear.sim.spinup import spin_up

from .landing_conditions import LandingConditions
from .output import atomic_output_dir, display_path, markdown_code, markdown_table, markdown_text, write_csv, write_json
from .plotting import plt, save

logger = logging.getLogger(__name__)

__all__ = ["LOAD_COLUMNS", "GearGroup", "LandingLoads", "gear_groups", "nose_clear_pitch", "landing_loads",
           "write_landing_loads"]

#: conditions to which 25.479(d)(1)'s aft drag applies (25.483(a) carries it to the one-gear landing)
DRAG_RULE = ("level_nose_clear", "level_all_gears", "one_gear")

LOAD_COLUMNS = ("condition", "paragraph", "controller", "gear", "in_condition", "nose_up_deg", "vertical_max_N",
                "vertical_max_t_s", "first_contact_s", "static_reaction_N", "load_factor", "drag_rule_N",
                "stroke_max_m", "stroke_limit_m", "bottomed", "spin_up_drag_N", "spin_up_drag_t_s",
                "spin_up_vertical_N", "spin_up_ratio", "spring_back_N", "spring_back_t_s", "spin_up_time_s", "source")
SIZING_COLUMNS = ("controller", "gear", "vertical_condition", "vertical_max_N", "drag_condition", "drag_N",
                  "drag_from")


@dataclass(frozen=True)
class GearGroup:
    """One gear of a drop model: the force elements sharing its ``gear`` label.

    Attributes
    ----------
    label : str
        The gear label of the model description.
    tires, struts : list of int
        Force element indices of its tires and struts.
    position : float
        Mean position of its tires' runway inputs, m forward.
    nose : bool
        Whether it is a nose gear (its tires furthest forward, with gears behind it).
    """

    label: str
    tires: list[int]
    struts: list[int]
    position: float
    nose: bool


def gear_groups(drop) -> list[GearGroup]:
    """The gears of ``drop`` (sim.drop.DropSetup) with a tire, in model order; the forward-most are nose gears."""
    model = drop.model
    positions = {name: p for name, p in zip(model.inputs, model.input_positions)}
    labels = list(dict.fromkeys(model.force_gears[i] for i in drop.tires))
    found = []
    for label in labels:
        tires = [i for i in drop.tires if model.force_gears[i] == label]
        struts = [i for i in drop.struts if model.force_gears[i] == label]
        found.append((label, tires, struts, float(np.mean([positions[model.force_inputs[i]] for i in tires]))))
    spread = max(p for *_, p in found) - min(p for *_, p in found)
    front = max(p for *_, p in found)
    return [GearGroup(label, tires, struts, p, bool(spread > 1e-9 and p > front - 1e-9)) for label, tires, struts, p
            in found]


def _height_gap(drop, gears: list[GearGroup], pitch: float) -> float:
    """m: how far the nose tires sit above the main tires when the lowest tire touches, at ``pitch`` (rad)."""
    q = touchdown_position(drop.params, drop.model, pitch, 0.0, 0.0)
    heights = drop.S @ q
    nose = min(heights[i] for g in gears if g.nose for i in g.tires)
    mains = min(heights[i] for g in gears if not g.nose for i in g.tires)
    return float(nose - mains)


def nose_clear_pitch(drop, clearance: float) -> float:
    """The pitch coordinate (rad) at which the nose tires clear the ground by ``clearance`` (m) as the mains touch.

    0 is the attitude of every gear touching at once.  The heights are those of
    :func:`sim.equilibrium.touchdown_position` (struts extended, the lowest tire
    on the ground); the root is found by Brent's method within the small-angle
    range of the models (+/- 20 deg).
    """
    from scipy.optimize import brentq

    gears = gear_groups(drop)
    sign = np.sign(nose_up_pitch(drop, 1.0))
    gap = lambda degrees: _height_gap(drop, gears, sign * np.radians(degrees)) - clearance  # noqa: E731
    limit = np.degrees(MAX_ATTITUDE)
    if not gap(-limit) < 0 < gap(limit):
        raise ValueError(f"no attitude within +/-{limit:g} deg gives a nose clearance of {clearance:g} m")
    degrees = brentq(gap, -limit, limit, xtol=1e-12, rtol=1e-14)
    return float(sign * np.radians(degrees))


@dataclass
class LandingLoads:
    """The landing conditions of a model, run: loads per condition, law and gear, and the sizing conditions.

    Attributes
    ----------
    model : str
        The model's name.
    params_source : str
        Its parameter file.
    conditions : LandingConditions
        The conditions file as read.
    laws : list of str
        The touchdown laws run.
    attitudes : dict
        Condition -> attitude at touchdown, degrees nose up (0: the pitch coordinate's zero).
    rows : list of dict
        One per condition x law x gear (:data:`LOAD_COLUMNS`; None where undefined).
    sizing : list of dict
        Per law and gear, the condition of the largest vertical reaction and of the largest drag.
    results : dict
        (condition, law) -> sim.drop.DropResult.
    spin : dict
        (condition, law, gear) -> sim.spinup.SpinUpResult (empty without the spin-up model).
    notes : list of str
        What the reader must know about these numbers.
    tuned : sim.drop_tuning.TouchdownTuning or None
        The force-tracking law's PSO tuning over the conditions, when one was asked for.
    tune_budget : dict or None
        Its PSO budget: particles, iterations, seed.
    """

    model: str
    params_source: str
    conditions: LandingConditions
    laws: list[str]
    attitudes: dict[str, float]
    rows: list[dict]
    sizing: list[dict]
    results: dict = field(repr=False, default_factory=dict)
    spin: dict = field(repr=False, default_factory=dict)
    notes: list[str] = field(default_factory=list)
    tuned: object = field(default=None, repr=False)
    tune_budget: dict | None = None

    def row(self, condition: str, law: str, gear: str) -> dict:
        """The row of one condition, law and gear."""
        return next(r for r in self.rows if (r["condition"], r["controller"], r["gear"]) == (condition, law, gear))


def landing_loads(params, conditions: LandingConditions, laws: list, spin: bool = False, duration: float = 1.0,
                  dt: float | None = None) -> LandingLoads:
    """Run the conditions of ``conditions`` on ``params``' drop model with each law (sim.controllers objects)."""
    from mrgear.sim.drop import DEFAULT_DT

    drop, gears, has_nose, attitudes, cases = condition_cases(params, conditions)
    _check_spin_gears(conditions, gears, drop.name, spin)
    results = run_drops(drop, [c for _, c in cases], laws, duration=duration, dt=dt or DEFAULT_DT)
    static = _static_reactions(params, gears)
    rows, spin_runs, by, cache = [], {}, {}, {}
    for k, (condition, _) in enumerate(cases):
        for m, lw in enumerate(laws):
            result = results[k * len(laws) + m]
            by[(condition.name, lw.name)] = result
            for g in gears:
                row, run = _row(result, condition, lw.name, g, gears, attitudes[condition.name], static[g.label],
                                conditions, spin, cache)
                rows.append(row)
                if run is not None:
                    spin_runs[(condition.name, lw.name, g.label)] = run
    if "one_gear" in conditions.names():
        rows += _one_gear_rows(rows, gears, [lw.name for lw in laws], conditions)
    order = {c.name: i for i, c in enumerate(conditions.conditions)}
    rows.sort(key=lambda r: (order[r["condition"]], [lw.name for lw in laws].index(r["controller"])))
    notes = _notes(conditions, gears, has_nose, spin, drop.model.hold_on)
    return LandingLoads(drop.name, str(params.source), conditions, [lw.name for lw in laws], attitudes, rows,
                        _sizing(rows, gears, [lw.name for lw in laws]), by, spin_runs, notes)


def condition_cases(params, conditions: LandingConditions):
    """The drops of the conditions (one_gear has none of its own): ``(drop, gears, has_nose, attitudes, cases)``
    with ``attitudes`` condition -> degrees nose up and ``cases`` [(condition, sim.drop.DropCase)]."""
    drop = _setup(params, conditions)
    gears = gear_groups(drop)
    has_nose = any(g.nose for g in gears)
    attitudes, cases = {}, []
    for condition in conditions.conditions:
        if condition.name == "one_gear":
            continue
        pitch = _pitch(drop, conditions, condition, has_nose)
        attitudes[condition.name] = _nose_up_degrees(drop, pitch)
        cases.append((condition, DropCase(conditions.sink, pitch=pitch, lift=conditions.lift)))
    return drop, gears, has_nose, attitudes, cases


def tune_on_conditions(params, conditions: LandingConditions, tune: dict, duration: float = 0.8):
    """The force-tracking law tuned by PSO over every condition's drop at once (sim.drop_tuning: efficiency, peak
    strut force and occupant peak acceleration, averaged over the conditions): ``(tuning, Gains)``."""
    from .droptest import _tune

    drop, _, _, _, cases = condition_cases(params, conditions)
    return _tune(drop, [], tune, cases=[case for _, case in cases], duration=duration)


def _setup(params, conditions: LandingConditions):
    gravity = load_generated(params.model).GRAVITY
    if gravity is not None and gravity["lift_factor"] is None and conditions.lift != 0:
        raise conditions.error("regulation", f"lift = {conditions.lift!r}: model '{params.model}' has no lift "
                                             "(its [gravity] table names no lift_factor); use lift = 0")
    return setup(params, None if gravity is None or gravity["lift_factor"] is None else conditions.lift)


def _pitch(drop, conditions: LandingConditions, condition, has_nose: bool) -> float:
    """The pitch coordinate (rad) of a condition, or a one-line refusal naming the file and the table."""
    has_pitch = "pitch" in drop.roles
    if condition.name in ("level_nose_clear", "tail_down") and not has_pitch:
        raise conditions.error(condition.name, f"model '{drop.name}' has no pitch coordinate (role = \"pitch\"): it "
                                               f"cannot land in the attitude of {condition.paragraph}; remove the "
                                               "table (a model without pitch lands level only: [level_all_gears])")
    if condition.name == "level_nose_clear" and not has_nose:
        raise conditions.error(condition.name, f"model '{drop.name}' has no nose gear (all its tires at one fore-aft "
                                               "position): remove the table")
    try:
        if condition.name == "level_nose_clear":
            return nose_clear_pitch(drop, condition.get("nose_clearance"))
        if condition.name == "level_all_gears":
            return nose_clear_pitch(drop, 0.0) if has_pitch and has_nose else 0.0
    except ValueError as err:
        key = "nose_clearance" if condition.name == "level_nose_clear" else "landing_speed"
        raise conditions.error(condition.name, f"{key}: {err}") from None
    return nose_up_pitch(drop, condition.get("nose_up"))


def _nose_up_degrees(drop, pitch: float) -> float:
    if "pitch" not in drop.roles or pitch == 0:
        return 0.0
    return float(np.degrees(pitch) * np.sign(nose_up_pitch(drop, 1.0)))


def _check_spin_gears(conditions: LandingConditions, gears: list[GearGroup], model: str, spin: bool) -> None:
    """Every [spin_up."<gear>"] names a gear of the model; with the spin-up model every gear has one."""
    labels = [g.label for g in gears]
    for gear in conditions.spin_up:
        if gear not in labels:
            raise conditions.error(f'spin_up."{gear}"', f"model '{model}' has no gear '{gear}' (its gears: {labels})")
    missing = [g for g in labels if g not in conditions.spin_up]
    if spin and missing:
        raise conditions.error("spin_up", f"no table for gear(s) {missing} of model '{model}' (the spin-up model "
                                          f"needs [spin_up.\"<gear>\"] for each of {labels})")


def _static_reactions(params, gears: list[GearGroup]) -> dict[str, float | None]:
    """N: each gear's vertical reaction at rest on the ground under the whole weight (1 g, no lift)."""
    gravity = load_generated(params.model).GRAVITY
    still = setup(params, 0.0 if gravity is not None and gravity["lift_factor"] is not None else None)
    forces = at_rest(still.params, still.model).forces
    out = {}
    for g in gears:
        reaction = -float(sum(forces[i] for i in g.tires))  # a tire's static force is negative in compression
        out[g.label] = reaction if reaction > 0 else None
    return out


def _row(result, condition, law: str, gear: GearGroup, gears: list[GearGroup], nose_up: float,
         static: float | None, conditions: LandingConditions, spin: bool, cache: dict):
    drop = result.drop
    vertical = sum(result[f"push_{drop.forces[i]}"] for i in gear.tires)
    peak = int(np.argmax(vertical))
    contacts = [result.tires_off_ground()[drop.forces[i]]["first_contact_s"] for i in gear.tires]
    contacts = [c for c in contacts if c is not None]
    strokes = [float(np.max(result[f"compression_{drop.forces[i]}"])) for i in gear.struts]
    limits = [float(drop.rows[i, C_MAX]) for i in gear.struts]
    in_condition = condition.name == "level_all_gears" or not gear.nose
    v_max = float(vertical[peak])
    row = dict.fromkeys(LOAD_COLUMNS)
    row.update(condition=condition.name, paragraph=condition.paragraph, controller=law, gear=gear.label,
               in_condition=in_condition, nose_up_deg=nose_up, vertical_max_N=v_max,
               vertical_max_t_s=float(result.t[peak]), first_contact_s=min(contacts) if contacts else None,
               static_reaction_N=static, load_factor=v_max / static if static else None,
               drag_rule_N=conditions.drag_ratio * v_max if condition.name in DRAG_RULE else None,
               stroke_max_m=max(strokes) if strokes else None,
               stroke_limit_m=limits[int(np.argmax(strokes))] if strokes else None,
               bottomed=any(s > lim for s, lim in zip(strokes, limits)) if strokes else None, source="drop")
    run = None
    if spin and contacts:
        wheel, _ = conditions.spin_up[gear.label]
        speed, history = condition.get("landing_speed"), np.maximum(vertical, 0.0)
        key = (wheel, speed, history.tobytes())  # symmetric gears see the same history: integrate it once
        if key not in cache:
            cache[key] = spin_up(wheel, speed, result.t, history)
        run = cache[key]
        at = int(np.argmin(np.abs(result.t - run.peak_aft_time)))
        row.update(spin_up_drag_N=run.peak_aft, spin_up_drag_t_s=run.peak_aft_time,
                   spin_up_vertical_N=float(vertical[at]), spin_up_ratio=run.peak_aft / v_max if v_max > 0 else None,
                   spring_back_N=run.spring_back, spring_back_t_s=run.spring_back_time,
                   spin_up_time_s=run.spin_up_time)
    return row, run


def _one_gear_rows(rows: list[dict], gears: list[GearGroup], laws: list[str], conditions) -> list[dict]:
    """25.483(a): each main gear alone takes its level-landing reactions of 25.479(d)(1)."""
    out = []
    condition = next(c for c in conditions.conditions if c.name == "one_gear")
    for law in laws:
        for g in gears:
            level = [r for r in rows if r["condition"].startswith("level_") and r["controller"] == law
                     and r["gear"] == g.label and r["in_condition"]]
            if g.nose or not level:
                continue
            worst = max(level, key=lambda r: r["vertical_max_N"])
            row = dict(worst, condition="one_gear", paragraph=condition.paragraph, source=worst["condition"],
                       drag_rule_N=conditions.drag_ratio * worst["vertical_max_N"])
            out.append(row)
    return out


def _design_drag(row: dict) -> tuple[float, str]:
    rule, spin = row["drag_rule_N"], row["spin_up_drag_N"]
    if spin is not None and (rule is None or spin > rule):
        return spin, "spin-up"
    return (rule, "25 % rule") if rule is not None else (0.0, "")


def _sizing(rows: list[dict], gears: list[GearGroup], laws: list[str]) -> list[dict]:
    """Per law and gear: the condition of the largest vertical reaction and of the largest drag (the larger of
    the 25 % rule and the spin-up peak).  The one-gear rows repeat level rows and are left out."""
    out = []
    for law in laws:
        for g in gears:
            own = [r for r in rows if r["controller"] == law and r["gear"] == g.label and r["in_condition"]
                   and r["condition"] != "one_gear"]
            if not own:
                continue
            vertical = max(own, key=lambda r: r["vertical_max_N"])
            drags = [(_design_drag(r), r["condition"]) for r in own]
            (drag, source), condition = max(drags, key=lambda d: d[0][0])
            out.append(dict(controller=law, gear=g.label, vertical_condition=vertical["condition"],
                            vertical_max_N=vertical["vertical_max_N"], drag_condition=condition if drag > 0 else None,
                            drag_N=drag if drag > 0 else None, drag_from=source or None))
    return out


def _notes(conditions: LandingConditions, gears: list[GearGroup], has_nose: bool, spin: bool,
           hold: str | None = None) -> list[str]:
    control = (f"the pilot's attitude hold on {hold} ([attitude_hold]) holds the touchdown attitude through the "
               "impact" if hold else "with no pitch control: the airframe pitches freely under the gear reactions")
    notes = [f"Sink speed {conditions.sink:g} m/s with lift = {conditions.lift:g} x weight (25.473(a)(2), (b)); "
             f"every condition and law is one drop of the model; {control}."]
    if has_nose:
        nose = ", ".join(g.label for g in gears if g.nose)
        notes.append(f"Nose gear: {nose} (the tires furthest forward); the other gears are main gears. In the "
                     "nose-clear and tail-down conditions only the main gears are the condition's gears; the nose "
                     "gear's later contact (the derotation) is listed with in_condition = False and does not size it.")
    notes.append(f"Drag: {conditions.drag_ratio:g} x the maximum vertical reaction, aft, in the level and one-gear "
                 "conditions (25.479(d)(1), 25.483(a)); 25.481 prescribes no fraction for the tail-down landing. "
                 "The load factor is the gear's maximum vertical reaction over its static reaction at rest under "
                 "the full weight (1 g, no lift).")
    notes.append("One-gear (25.483): no drop; each main gear takes its largest level-landing reaction (25.483(a) "
                 "prescribes exactly that); the unbalanced moment is the airframe's inertia case (25.483(b)).")
    if spin:
        notes.append("Spin-up and spring-back (25.473(c)(2)): sim.spinup per gear, driven by the gear's vertical "
                     "reaction history, decoupled from the drop (the drag does not act back on the strut), at the "
                     "condition's landing speed, constant during the impact. The sizing drag is the larger of the "
                     "rule and the spin-up peak.")
    return notes


# ------------------------------------------------------------------ writing

def write_landing_loads(out: Path, loads: LandingLoads) -> None:
    """Write ``loads`` into ``out``: loads.csv, sizing.csv, summary.md and summary.json, the figure and its CSV,
    each run's gear histories; with a tuning (``loads.tuned``) its gains.toml."""
    from .droptest import _write_gains

    with atomic_output_dir(out) as tmp:
        if loads.tuned is not None:
            _write_gains(tmp / "gains.toml", loads.tuned, loads.model, "landing-loads", loads.tune_budget,
                         f"over the landing conditions of {Path(loads.conditions.source).name}")
        write_csv(tmp / "loads.csv", LOAD_COLUMNS, [[r[k] for k in LOAD_COLUMNS] for r in loads.rows])
        write_csv(tmp / "sizing.csv", SIZING_COLUMNS, [[r[k] for k in SIZING_COLUMNS] for r in loads.sizing])
        _loads_figure(loads, tmp)
        if loads.spin:
            _spin_figure(loads, tmp)
        (tmp / "histories").mkdir()
        for (condition, law), result in loads.results.items():
            names, cols = _history(loads, condition, law, result)
            write_csv(tmp / "histories" / f"{condition}_{law.replace(':', '_')}.csv", names, np.column_stack(cols))
        (tmp / "summary.md").write_text(_summary(loads))
        write_json(tmp / "summary.json", {"conditions_file": loads.conditions.source, "attitudes_deg": loads.attitudes,
                                          "rows": loads.rows, "sizing": loads.sizing, "notes": loads.notes,
                                          "tuned_fitness": None if loads.tuned is None else loads.tuned.fitness})


def _history(loads: LandingLoads, condition: str, law: str, result) -> tuple[list[str], list]:
    drop = result.drop
    names, cols = ["t_s"], [result.t]
    for g in gear_groups(drop):
        key = g.label.replace(" ", "_")
        names.append(f"{key}_vertical_N")
        cols.append(sum(result[f"push_{drop.forces[i]}"] for i in g.tires))
        run = loads.spin.get((condition, law, g.label))
        if run is not None:
            names += [f"{key}_drag_N", f"{key}_ground_drag_N", f"{key}_slip"]
            cols += [run.drag, run.ground_drag, run.slip]
    return names, cols


def _short(value, spec: str = ".4g") -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "yes" if value else "no"
    return format(value, spec) if isinstance(value, float) else str(value)


def _kn(value) -> str:
    return "" if value is None else f"{value / 1e3:.1f}"


def _summary(loads: LandingLoads) -> str:
    c = loads.conditions
    text = [f"# Landing loads of {markdown_code(loads.model)} (CS/FAR 25.473-25.483)", "",
            f"Parameters: {markdown_code(display_path(loads.params_source))}; conditions: "
            f"{markdown_code(display_path(c.source))}; laws: {', '.join(markdown_code(w) for w in loads.laws)}.", "",
            "![landing loads](landing_loads.png)", ""]
    if loads.tuned is not None:
        b = loads.tune_budget
        text += [f"The force-tracking law's gains were tuned by PSO ({b['particles']} x {b['iterations']}, seed "
                 f"{b['seed']}) over every condition's drop at once (efficiency, peak strut force and occupant peak "
                 f"acceleration averaged over them, sim/drop_tuning.py): J = {loads.tuned.fitness:.4f}; "
                 "`gains.toml` holds them.", ""]
    if loads.spin:
        text += ["![spin-up](spin_up.png)", ""]
    text += ["## Conditions", "",
             markdown_table(["condition", "paragraph", "what", "attitude [deg nose up]"],
                            [(x.name, x.paragraph, x.description,
                              f"{loads.attitudes[x.name]:.4g}" if x.name in loads.attitudes else "level")
                             for x in c.conditions]), "",
             "## Loads per condition, law and gear", "",
             "Vertical: the gear's largest ground reaction; drag: aft; n: vertical over the gear's static reaction. "
             "A gear marked `later` touched after the condition's gears (the derotation) and does not size it.", ""]
    header = ["condition", "law", "gear", "vertical [kN]", "drag 25 % [kN]", "stroke [m]", "bottomed", "n [-]"]
    if loads.spin:
        header += ["spin-up drag [kN]", "spin-up / vertical", "spring-back [kN]", "spin-up time [s]"]
    body = []
    for r in loads.rows:
        gear = markdown_text(r["gear"]) + ("" if r["in_condition"] else " (later)")
        condition = r["condition"] + (f" (from {r['source']})" if r["source"] not in ("drop", None) else "")
        line = [condition, markdown_code(r["controller"]), gear, _kn(r["vertical_max_N"]), _kn(r["drag_rule_N"]),
                _short(r["stroke_max_m"], ".3f"), _short(r["bottomed"]), _short(r["load_factor"], ".2f")]
        if loads.spin:
            line += [_kn(r["spin_up_drag_N"]), _short(r["spin_up_ratio"], ".2f"), _kn(r["spring_back_N"]),
                     _short(r["spin_up_time_s"], ".4f")]
        body.append(line)
    text += [markdown_table(header, body), "", "## The condition that sizes each gear", "",
             markdown_table(["law", "gear", "max vertical: condition", "[kN]", "max drag: condition", "[kN]", "from"],
                            [(markdown_code(s["controller"]), markdown_text(s["gear"]), s["vertical_condition"],
                              _kn(s["vertical_max_N"]), s["drag_condition"] or "", _kn(s["drag_N"]),
                              s["drag_from"] or "") for s in loads.sizing]), "",
             "## Values of the conditions file", "",
             markdown_table(["table", "key", "value", "unit", "status"],
                            [(markdown_text(t), k, f"{v:g}", u, s) for t, k, v, u, s in c.assumptions()]), "",
             "## Notes", ""]
    text += [f"* {n}" for n in loads.notes]
    return "\n".join(text) + "\n"


def _loads_figure(loads: LandingLoads, tmp: Path) -> None:
    """Vertical and drag per gear, a bar per condition; a column of panels per law.  The CSV has every bar."""
    conditions = loads.conditions.names()
    gears = list(dict.fromkeys(r["gear"] for r in loads.rows))
    laws = loads.laws
    fig, axes = plt.subplots(2, len(laws), figsize=(3.2 + 3.3 * len(laws), 7), squeeze=False, sharey="row")
    width = 0.8 / len(conditions)
    csv_rows = []
    for col, law in enumerate(laws):
        for k, condition in enumerate(conditions):
            for j, gear in enumerate(gears):
                match = [r for r in loads.rows if (r["condition"], r["controller"], r["gear"]) == (condition, law, gear)]
                if not match:
                    continue
                r = match[0]
                x = j + (k - (len(conditions) - 1) / 2) * width
                style = dict(color=f"C{k % 10}", alpha=1.0 if r["in_condition"] else 0.35,
                             hatch=None if r["in_condition"] else "//", edgecolor="0.2", linewidth=0.5)
                axes[0, col].bar(x, r["vertical_max_N"] / 1e3, width, label=condition if j == 0 else None, **style)
                if r["drag_rule_N"] is not None:
                    axes[1, col].bar(x, r["drag_rule_N"] / 1e3, width, **style)
                if r["spin_up_drag_N"] is not None:
                    axes[1, col].plot(x, r["spin_up_drag_N"] / 1e3, marker="D", color="k", markersize=5, linestyle="")
                csv_rows.append([law, condition, gear, r["in_condition"], r["vertical_max_N"] / 1e3,
                                 None if r["drag_rule_N"] is None else r["drag_rule_N"] / 1e3,
                                 None if r["spin_up_drag_N"] is None else r["spin_up_drag_N"] / 1e3])
        for row in (0, 1):
            ax = axes[row, col]
            ax.set_xticks(range(len(gears)), gears, fontsize=8)
            ax.grid(alpha=0.3, axis="y")
        axes[0, col].set_title(law, fontsize=10)
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    axes[0, 0].set_ylabel("max vertical ground reaction [kN]")
    axes[1, 0].set_ylabel("aft drag [kN]")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    handles += [Patch(facecolor="0.7", edgecolor="0.2"), Patch(facecolor="0.9", edgecolor="0.2", hatch="//")]
    labels += [f"bar: drag {loads.conditions.drag_ratio:g} x vertical", "hatched: touched after the condition's gears"]
    if loads.spin:
        handles.append(Line2D([], [], marker="D", color="k", linestyle=""))
        labels.append("spin-up drag peak")
    fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 4), fontsize=8, frameon=False)
    fig.suptitle(f"{loads.model}: landing loads per gear, condition and law")
    fig.subplots_adjust(bottom=0.16)
    save(fig, tmp / "landing_loads.png")
    write_csv(tmp / "landing_loads.csv", ["controller", "condition", "gear", "in_condition", "vertical_max_kN",
                                          "drag_rule_kN", "spin_up_drag_kN"], csv_rows)


def _spin_figure(loads: LandingLoads, tmp: Path) -> None:
    """The spin-up drag history of each gear in each condition, for the first law (its CSV beside it)."""
    law = loads.laws[0]
    conditions = [c for c in loads.conditions.names() if (c, law) in loads.results]
    fig, axes = plt.subplots(1, len(conditions), figsize=(4 + 3.5 * len(conditions), 4.2), squeeze=False,
                             sharey=True)
    names, cols = ["t_s"], [loads.results[(conditions[0], law)].t]
    for ax, condition in zip(axes[0], conditions):
        for j, ((c, w, gear), run) in enumerate((key, run) for key, run in loads.spin.items()
                                                 if key[:2] == (condition, law)):
            ax.plot(run.t, run.drag / 1e3, color=f"C{j % 10}", label=gear)
            names.append(f"{condition}_{gear.replace(' ', '_')}_drag_N")
            cols.append(run.drag)
        ax.axhline(0.0, color="0.5", linewidth=0.6)
        ax.set_title(condition, fontsize=10)
        ax.set_xlabel("time [s]")
        ax.set_xlim(0, min(0.6, float(cols[0][-1])))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[0, 0].set_ylabel("fore-aft load on the gear [kN] (aft +)")
    fig.suptitle(f"{loads.model}: spin-up and spring-back drag, law {law}")
    save(fig, tmp / "spin_up.png")
    write_csv(tmp / "spin_up.csv", names, np.column_stack(cols))
