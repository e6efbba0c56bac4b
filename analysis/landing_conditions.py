"""Landing-conditions files: the CS/FAR 25 landing conditions of a model, as data.

A conditions file (TOML; default ``<params file stem>.landing.toml`` beside the
model's parameter file, e.g. ``params/aircraft10_touchdown.landing.toml``) holds
the regulation's numbers in ``[regulation]``, one table per condition to run and,
for ``mrgear landing-loads --spin-up``, one ``[spin_up."<gear>"]`` table per gear
(the gear labels of the model description)::

    [regulation]
    sink = 3.048            # m/s, 10 fps at the design landing weight (25.473(a)(2))
    lift = 1.0              # lift / weight, at most 1 (25.473(b))
    drag_ratio = 0.25       # aft drag / maximum vertical reaction, at least 0.25 (25.479(d)(1))
    friction_max = 0.8      # the friction need not exceed 0.8 (25.473(e))

    [level_nose_clear]      # 25.479(c)(1)
    nose_clearance = { value = 0.01, range = [0.005, 0.05] }   # m, assumed
    landing_speed = { value = 80.0, range = [62.0, 85.0] }     # m/s, assumed

A value is a number (a given value) or an inline table ``{ value = ..., range =
[low, high] }``: an *assumed* value with the range it is uncertain over, which
the outputs list beside it.  Every table and key is checked: an unknown or
missing one, a value of the wrong type, out of range or outside its own stated
range is one line naming the file, the table and the key.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from mrgear.sim.errors import MrgearError
from mrgear.sim.spinup import SpinUpGear
from mrgear.sim.tomlfile import number, read_toml_digest

__all__ = ["LandingConditionsError", "Value", "Condition", "LandingConditions", "CONDITIONS",
           "default_conditions_file", "load_conditions"]


class LandingConditionsError(MrgearError, ValueError):
    """A conditions file is missing or malformed, or asks what the model cannot do; the message names file,
    table and key."""


#: The named conditions: name -> (regulation paragraph, what it is, its keys).
CONDITIONS = {
    "level_nose_clear": ("25.479(c)(1)", "level landing, main wheels touching with the nose wheel just clear",
                         ("nose_clearance", "landing_speed")),
    "level_all_gears": ("25.479(c)(2)", "level landing, every gear touching at once", ("landing_speed",)),
    "tail_down": ("25.481(c)", "tail-down landing, main wheels first at the nose-up angle",
                  ("nose_up", "landing_speed")),
    "one_gear": ("25.483", "one-gear landing: a main gear alone takes its level-landing reactions (25.479(d)(1))",
                 ()),
}

#: key -> (unit, lowest, lowest allowed itself?, highest or None, what the bound means)
_RULES = {
    "sink": ("m/s", 0.0, False, None, ""),
    "lift": ("-", 0.0, True, 1.0, "lift not exceeding weight, 25.473(b)"),
    "drag_ratio": ("-", 0.25, True, 1.0, "at least 25 % of the maximum vertical reaction, 25.479(d)(1)"),
    "friction_max": ("-", 0.0, False, 1.5, ""),
    "nose_clearance": ("m", 0.0, False, 0.5, ""),
    "landing_speed": ("m/s", 0.0, False, None, ""),
    "nose_up": ("deg", 0.0, False, 20.0, "the models are linear in their angles (small-angle form)"),
    "wheel_inertia": ("kg m^2", 0.0, False, None, ""),
    "rolling_radius": ("m", 0.0, False, None, ""),
    "fore_aft_mass": ("kg", 0.0, False, None, ""),
    "fore_aft_stiffness": ("N/m", 0.0, False, None, ""),
    "fore_aft_damping_ratio": ("-", 0.0, True, None, ""),
    "friction": ("-", 0.0, False, None, ""),
    "slip_ref": ("-", 0.0, False, 1.0, ""),
}
REGULATION_KEYS = ("sink", "lift", "drag_ratio", "friction_max")
SPIN_UP_KEYS = ("wheel_inertia", "rolling_radius", "fore_aft_mass", "fore_aft_stiffness", "fore_aft_damping_ratio",
                "friction", "slip_ref")


@dataclass(frozen=True)
class Value:
    """A number of a conditions file.

    Attributes
    ----------
    value : float
        The number, in the key's unit.
    range : tuple of float, optional
        (low, high) for an assumed value, in the same unit; None for a given one.
    """

    value: float
    range: tuple[float, float] | None = None

    @property
    def assumed(self) -> bool:
        return self.range is not None


@dataclass(frozen=True)
class Condition:
    """One named landing condition of a file.

    Attributes
    ----------
    name : str
        A key of :data:`CONDITIONS`.
    values : dict
        Its keys' :class:`Value` (empty for ``one_gear``).
    """

    name: str
    values: dict[str, Value] = field(default_factory=dict)

    @property
    def paragraph(self) -> str:
        return CONDITIONS[self.name][0]

    @property
    def description(self) -> str:
        return CONDITIONS[self.name][1]

    def get(self, key: str) -> float:
        return self.values[key].value


@dataclass(frozen=True)
class LandingConditions:
    """A conditions file, read and checked.

    Attributes
    ----------
    source : str
        The file it was read from.
    sha256 : str
        SHA-256 of its bytes.
    regulation : dict
        ``sink`` (m/s), ``lift`` (-), ``drag_ratio`` (-), ``friction_max`` (-) as :class:`Value`.
    conditions : list of Condition
        The conditions to run, in the file's order.
    spin_up : dict
        Gear label -> (SpinUpGear, dict of its :class:`Value`), for ``--spin-up``.
    """

    source: str
    sha256: str
    regulation: dict[str, Value]
    conditions: list[Condition]
    spin_up: dict[str, tuple[SpinUpGear, dict[str, Value]]]

    @property
    def sink(self) -> float:
        return self.regulation["sink"].value

    @property
    def lift(self) -> float:
        return self.regulation["lift"].value

    @property
    def drag_ratio(self) -> float:
        return self.regulation["drag_ratio"].value

    def names(self) -> list[str]:
        return [c.name for c in self.conditions]

    def assumptions(self) -> list[tuple[str, str, float, str, str]]:
        """(table, key, value, unit, "low-high" or "given") of every number of the file."""
        rows = [("regulation", k, v.value, _RULES[k][0], _range_text(v)) for k, v in self.regulation.items()]
        for c in self.conditions:
            rows += [(c.name, k, v.value, _RULES[k][0], _range_text(v)) for k, v in c.values.items()]
        for gear, (_, values) in self.spin_up.items():
            rows += [(f'spin_up."{gear}"', k, v.value, _RULES[k][0], _range_text(v)) for k, v in values.items()]
        return rows

    def error(self, table: str, message: str) -> LandingConditionsError:
        """An error about ``table`` of this file."""
        return LandingConditionsError(f"{self.source}: [{table}] {message}")


def _range_text(v: Value) -> str:
    return "given" if v.range is None else f"assumed, {v.range[0]:g} to {v.range[1]:g}"


def default_conditions_file(params_source: str | Path) -> Path:
    """The conditions file beside a parameter file: ``<dir>/<stem>.landing.toml``."""
    path = Path(params_source)
    return path.with_name(f"{path.stem}.landing.toml")


def load_conditions(path: str | Path) -> LandingConditions:
    """Read and check a conditions file.

    Parameters
    ----------
    path : str or Path
        The TOML file.

    Returns
    -------
    LandingConditions
        Its regulation numbers, conditions and spin-up gears.

    Examples
    --------
    >>> from mrgear.sim.parameters import PARAMS_DIR
    >>> file = load_conditions(PARAMS_DIR / "aircraft10_touchdown.landing.toml")
    >>> file.sink, file.names()
    (3.048, ['level_nose_clear', 'level_all_gears', 'tail_down', 'one_gear'])
    """
    path = Path(path)
    source = str(path)
    if not path.is_file():
        raise LandingConditionsError(f"{source}: conditions file not found")
    raw, sha256 = read_toml_digest(path, LandingConditionsError)
    known = ("regulation", "spin_up", *CONDITIONS)
    unknown = [k for k in raw if k not in known]
    if unknown:
        raise LandingConditionsError(f"{source}: unknown table(s) {unknown}; expected {list(known)}")
    if "regulation" not in raw:
        raise LandingConditionsError(f"{source}: missing table [regulation] (keys {list(REGULATION_KEYS)})")
    regulation = _table(source, "regulation", raw["regulation"], REGULATION_KEYS)
    conditions = [Condition(name, _table(source, name, raw[name], CONDITIONS[name][2]))
                  for name in raw if name in CONDITIONS]
    if not conditions:
        raise LandingConditionsError(f"{source}: no condition table; give at least one of {list(CONDITIONS)}")
    names = [c.name for c in conditions]
    if "one_gear" in names and not any(n.startswith("level_") for n in names):
        raise LandingConditionsError(f"{source}: [one_gear] takes the reactions of a level landing (25.483(a)): "
                                     "add [level_nose_clear] or [level_all_gears]")
    spin = raw.get("spin_up", {})
    if not isinstance(spin, dict):
        raise LandingConditionsError(f"{source}: spin_up = {spin!r}: expected tables [spin_up.\"<gear>\"]")
    gears = {}
    for gear, table in spin.items():
        where = f'spin_up."{gear}"'
        values = _table(source, where, table, SPIN_UP_KEYS)
        if values["friction"].value > regulation["friction_max"].value:
            raise LandingConditionsError(
                f"{source}: [{where}] friction = {values['friction'].value!r}: above [regulation] friction_max = "
                f"{regulation['friction_max'].value!r} (25.473(e): it need not exceed 0.8)")
        gears[gear] = (SpinUpGear(**{k: v.value for k, v in values.items()}), values)
    return LandingConditions(source, sha256, regulation, conditions, gears)


def _table(source: str, where: str, table, keys) -> dict[str, Value]:
    if not isinstance(table, dict):
        raise LandingConditionsError(f"{source}: {where} = {table!r}: expected a table [{where}]")
    unknown = sorted(set(table) - set(keys))
    if unknown:
        raise LandingConditionsError(f"{source}: [{where}] unknown key(s) {unknown}; expected {list(keys)}")
    missing = [k for k in keys if k not in table]
    if missing:
        raise LandingConditionsError(f"{source}: [{where}] missing key(s) {missing}")
    return {k: _value(source, where, k, table[k]) for k in keys}


def _value(source: str, where: str, key: str, raw) -> Value:
    if isinstance(raw, dict):
        extra = sorted(set(raw) - {"value", "range"})
        if extra or "value" not in raw or "range" not in raw:
            raise LandingConditionsError(f"{source}: [{where}] {key} = {raw!r}: expected a number or "
                                         "{ value = NUMBER, range = [LOW, HIGH] }")
        value, span = _number(source, where, key, raw["value"]), raw["range"]
        if not (isinstance(span, list) and len(span) == 2):
            raise LandingConditionsError(f"{source}: [{where}] {key} range = {span!r}: expected [LOW, HIGH]")
        low, high = (_number(source, where, f"{key} range", s) for s in span)
        if not low <= value <= high:
            raise LandingConditionsError(f"{source}: [{where}] {key} = {value!r}: outside its stated range "
                                         f"[{low!r}, {high!r}]")
        for bound in (low, high):
            _check(source, where, f"{key} range", key, bound)
        out = Value(value, (low, high))
    else:
        out = Value(_number(source, where, key, raw))
    _check(source, where, key, key, out.value)
    return out


def _number(source: str, where: str, key: str, raw) -> float:
    return number(source, where, key, raw, LandingConditionsError)


def _check(source: str, where: str, name: str, key: str, value: float) -> None:
    unit, low, inclusive, high, why = _RULES[key]
    unit_text = "" if unit == "-" else f" {unit}"
    if value < low or (value == low and not inclusive):
        bound = f">= {low:g}" if inclusive else ("positive" if low == 0 else f"> {low:g}")
        raise LandingConditionsError(f"{source}: [{where}] {name} = {value!r}: must be {bound}{unit_text}"
                                     + (f" ({why})" if why else ""))
    if high is not None and value > high:
        raise LandingConditionsError(f"{source}: [{where}] {name} = {value!r}: must be at most {high:g}{unit_text}"
                                     + (f" ({why})" if why else ""))
