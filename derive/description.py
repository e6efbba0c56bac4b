"""Model descriptions: a ride model as data.

A model description (``derive/models/<name>.toml``) names its generalized
coordinates with the inertia attached to each, its runway inputs, points of
interest as expressions of the coordinates, linear springs and viscous dampers
between two endpoints, and force elements (the MR dampers) acting between a
``top`` and a ``bottom`` endpoint.  An endpoint is a coordinate, a point or a
runway input.  Nothing here knows about aircraft: :mod:`derive.lagrange` turns
any description into equations of motion.
"""

from __future__ import annotations

import hashlib
import keyword
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

import sympy as sp

from .escaping import control_character, visible
from .expressions import ExpressionError, linear_terms, parse

MODELS_DIR = Path(__file__).parent / "models"

#: Parameter kinds and what a valid value of each is (checked by sim.parameters).
PARAMETER_KINDS = ("mass", "inertia", "stiffness", "damping", "length", "acceleration", "ratio")

#: What a force element is.  ``mr_damper``: the paper's modified Bouc-Wen damper
#: (eqs 1-6, the ride models).  The touchdown kinds are evaluated by the drop
#: core (:mod:`sim.core`) with their parameters in the parameter file's
#: ``[element.<name>]`` table: ``tire`` (a tire that can leave the ground; its
#: ``bottom`` is the runway input), ``oleo`` (polytropic gas spring, quadratic
#: orifice, end stops) and ``mr_strut`` (gas spring and stops with an MR valve).
FORCE_KINDS = ("mr_damper", "tire", "oleo", "mr_strut")
TOUCHDOWN_KINDS = ("tire", "oleo", "mr_strut")


class ModelDescriptionError(ValueError):
    """A model description file is malformed."""


@dataclass(frozen=True)
class Parameter:
    name: str
    group: str
    kind: str
    unit: str
    latex: str
    description: str


@dataclass(frozen=True)
class Coordinate:
    name: str
    inertia: str
    label: str
    unit: str
    latex: str
    role: str = "other"  # one of COORDINATE_ROLES


@dataclass(frozen=True)
class Input:
    """A runway input: the ground under one tire.

    ``position``: longitudinal position of the tire, m forward of the reference
    (an expression in the parameters): a tire further aft meets a runway
    feature later.  ``track``: the runway track it rolls on.
    """

    name: str
    label: str
    latex: str
    position: sp.Expr = sp.Integer(0)
    track: str = "center"


@dataclass(frozen=True)
class Point:
    name: str
    expr: sp.Expr
    label: str


@dataclass(frozen=True)
class Element:
    """A spring (coefficient = stiffness) or viscous damper (coefficient = damping)."""

    name: str
    coefficient: str
    ends: tuple[str, str]


@dataclass(frozen=True)
class ForceElement:
    """An externally computed force between ``top`` and ``bottom``.

    Stroke ``s = top - bottom`` (extension positive); the force acts +F on
    ``bottom`` and -F on ``top`` (paper.md §3).
    """

    name: str
    top: str
    bottom: str
    label: str
    latex: str
    gear: str = ""             # the gear it belongs to (figure labels)
    input: str | None = None   # the runway input under its gear (tire selection, runway delay)
    kind: str = "mr_damper"    # one of FORCE_KINDS


@dataclass(frozen=True)
class Gravity:
    """Weight and lift (``[gravity]``): a potential ``g sum I_c c`` over the vertical
    translations ``on`` (z up), and a lift ``lift_factor g sum I_c`` on ``lift_on``."""

    acceleration: str               # parameter name, m/s^2
    on: tuple[str, ...]             # coordinates that carry weight
    lift_factor: str | None = None  # parameter name (1 = lift equal to weight, CS/FAR 25.473)
    lift_on: str | None = None      # the coordinate the lift acts on


@dataclass(frozen=True)
class AttitudeHold:
    """A pilot's attitude hold (``[attitude_hold]``): a torsional spring ``stiffness``
    (N m/rad) and damper ``damping`` (N m s/rad) between the rotation ``on`` and a
    prescribed reference attitude ``reference`` (rad), the attitude the pilot holds with
    the elevator.  Its potential ``k (q - r)^2 / 2`` and dissipation ``c (q' - r')^2 / 2``
    enter Lagrange's equation like any spring and damper; the simulation prescribes
    ``r(t)`` (hold the touchdown attitude, then lower the nose)."""

    on: str                  # the coordinate held (a rotation, rad)
    stiffness: str           # parameter name, N m/rad
    damping: str             # parameter name, N m s/rad

    @property
    def reference(self) -> str:
        """The name of the prescribed reference attitude (an input of the equations)."""
        return f"{self.on}_held"


@dataclass(frozen=True)
class ModelDescription:
    name: str
    title: str
    parameters: tuple[Parameter, ...]
    coordinates: tuple[Coordinate, ...]
    inputs: tuple[Input, ...]
    points: tuple[Point, ...]
    springs: tuple[Element, ...]
    dampers: tuple[Element, ...]
    forces: tuple[ForceElement, ...]
    source: Path
    source_sha256: str
    gravity: Gravity | None = None
    attitude_hold: AttitudeHold | None = None


#: What a coordinate is for the analysis (figures, metrics, comfort, tuning); "other" when not said.
COORDINATE_ROLES = ("heave", "pitch", "roll", "occupant", "seat", "unsprung", "other")
#: Which runway track a ground input reads (ISO 8608 runways have a left and a right track).
TRACKS = ("left", "right", "center")
#: Names the generated code uses itself, so a model may not.
RESERVED_NAMES = {"np", "p", "out", "Mapping", "t"}
_IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]*")

#: Keys each table of a description may have: (required, optional).
TABLE_KEYS = {
    "model": ({"name"}, {"title"}),
    "parameter": ({"name", "group", "kind", "unit"}, {"latex", "description"}),
    "coordinate": ({"name", "inertia"}, {"label", "unit", "latex", "role"}),
    "input": ({"name"}, {"label", "latex", "position", "track"}),
    "point": ({"name", "expr"}, {"label"}),
    "spring": ({"name", "stiffness", "between"}, set()),
    "damper": ({"name", "damping", "between"}, set()),
    "force": ({"name", "top", "bottom"}, {"label", "latex", "gear", "input", "kind"}),
    "gravity": ({"acceleration"}, {"lift_factor", "lift_on", "on"}),
    "attitude_hold": ({"on", "stiffness", "damping"}, set()),
}
#: Keys whose value is a list of names rather than a string.
_LIST_KEYS = {"between", "on"}
#: Keys of plain text shown in figures (matplotlib reads ``$...$`` as math, so a ``$`` is refused).
_PLAIN_TEXT_KEYS = {"title", "label", "unit", "gear"}
#: A symbol's LaTeX (``latex``): what a subscripted, accented or Greek symbol needs, and nothing that ends the
#: ``$$`` math of the equations file or starts Markdown or HTML there.
_LATEX = re.compile(r"[A-Za-z0-9\\_^{}'.,:;()\[\]+\-*/|!= ]+")
#: A parameter group is a table name of the parameter file: a bare TOML key.
_GROUP = re.compile(r"[A-Za-z0-9_-]+")
#: The parameter kinds each use of a parameter accepts.
COEFFICIENT_KINDS = {"inertia": ("mass", "inertia"), "stiffness": ("stiffness",), "damping": ("damping",),
                     "acceleration": ("acceleration",), "lift_factor": ("ratio",)}


class _Reader:
    """Checks the tables of one file, naming file, table, element and key in every message."""

    def __init__(self, path: Path):
        self.where = visible(str(path))

    def fail(self, message: str):
        raise ModelDescriptionError(f"{self.where}: {message}")

    def entries(self, raw: dict, table: str, required: bool = False) -> list[dict]:
        if table not in raw:
            if required:
                self.fail(f"missing [[{table}]] tables")
            return []
        items = raw[table]
        single = table in ("model", "gravity", "attitude_hold")
        if single:
            items = [items]
        if not isinstance(items, list) or not all(isinstance(i, dict) for i in items):
            self.fail(f"[{table}] must be {'a table' if single else 'an array of tables [[' + table + ']]'}")
        need, optional = TABLE_KEYS[table]
        seen = set()
        for number, item in enumerate(items, 1):
            label = f"[{table}]" if single else f"[[{table}]] '{item.get('name', f'#{number}')}'"
            missing = sorted(need - set(item))
            if missing:
                self.fail(f"{label}: missing key(s) {missing}")
            unknown = sorted(set(item) - need - optional)
            if unknown:
                self.fail(f"{label}: unknown key(s) {unknown}; allowed: {sorted(need | optional)}")
            for key, value in item.items():
                if key not in _LIST_KEYS and not isinstance(value, str):
                    self.fail(f"{label}: {key} = {value!r}: must be a string")
                self.text(label, key, value)
            if table in ("gravity", "attitude_hold"):
                continue
            name = item["name"]
            if not _IDENTIFIER.fullmatch(name) or keyword.iskeyword(name) or name in RESERVED_NAMES:
                self.fail(f"{label}: name '{name}' must be a Python-style identifier (letters, digits, _; not "
                          f"starting with a digit or _), not a keyword or one of {sorted(RESERVED_NAMES)}")
            if name in seen:
                self.fail(f"[[{table}]] name '{name}' is used twice")
            seen.add(name)
        return items

    def text(self, label: str, key: str, value) -> None:
        """Refuse a string (or a list's string) that would not stay data in generated code, figures or Markdown."""
        for text in value if isinstance(value, list) else [value]:
            if not isinstance(text, str):
                continue  # a list's shape is checked where it is used
            ch = control_character(text)
            if ch is not None:
                self.fail(f"{label}: {key} = {text!r}: control character {ch!r} (U+{ord(ch):04X}); a description's "
                          "strings are one line of printable text")
            if key in _PLAIN_TEXT_KEYS and "$" in text:
                self.fail(f"{label}: {key} = {text!r}: '$' is not allowed in plain text (figures read $...$ as "
                          "math); write mathematics in the latex key")
            if key == "latex" and not _LATEX.fullmatch(text):
                bad = sorted({ch for ch in text if not _LATEX.fullmatch(ch)})
                self.fail(f"{label}: latex = {text!r}: only letters, digits, spaces and \\ _ ^ {{ }} ' . , : ; ( ) "
                          f"[ ] + - * / | ! = are allowed in a symbol's LaTeX" + (f" (found {bad})" if bad else ""))
            if key == "group" and not _GROUP.fullmatch(text):
                self.fail(f"{label}: group = {text!r}: a group is a table name of the parameter file: letters, "
                          "digits, _ and - only")

    def coefficient(self, where: str, key: str, name: str, parameters: dict) -> None:
        """Refuse a coefficient that is not a declared parameter of the kind its use needs (a stiffness as a mass).

        ``where``: the element as messages name it (``"[[spring]] 'tire':"``, ``"[gravity]"``).
        """
        if name not in parameters:
            self.fail(f"{where} {key} = '{name}' is not a declared parameter")
        kinds = COEFFICIENT_KINDS[key]
        if parameters[name].kind not in kinds:
            self.fail(f"{where} {key} = '{name}' is a parameter of kind '{parameters[name].kind}'; {key} needs "
                      f"kind {' or '.join(repr(k) for k in kinds)}")

    def choice(self, item: dict, table: str, key: str, allowed: tuple[str, ...], default: str) -> str:
        value = item.get(key, default)
        if value not in allowed:
            self.fail(f"[[{table}]] '{item['name']}': {key} = {value!r}: must be one of {list(allowed)}")
        return value

    def expression(self, item: dict, table: str, key: str, names: dict, coordinates: list) -> sp.Expr:
        """A linear expression in ``coordinates`` without constant offset (or any in parameters if none)."""
        label = f"[[{table}]] '{item['name']}'"
        try:
            expr = parse(item[key], names)
        except ExpressionError as err:
            self.fail(f"{label}: {key}: {err}")
        if not coordinates:
            return expr
        nonlinear, constant = linear_terms(expr, coordinates)
        if nonlinear:
            self.fail(f"{label}: {key} = {item[key]!r} is not linear in the coordinates: term {nonlinear[0]} "
                      "(the equations of motion are linear; write a small-angle form)")
        if constant != 0:
            self.fail(f"{label}: {key} = {item[key]!r} has a constant offset {constant}: points are displacements "
                      "from the static equilibrium, so they must vanish when every coordinate is zero")
        return expr


def load_model(name_or_path: str | Path) -> ModelDescription:
    """Read and check a model description.

    Parameters
    ----------
    name_or_path : str or Path
        A model name shipped in ``derive/models`` (``"aircraft10"``) or a path
        to a TOML description.
    """
    path = Path(name_or_path)
    if path.suffix != ".toml":
        path = MODELS_DIR / f"{name_or_path}.toml"
    if not path.is_file():
        shipped = sorted(p.stem for p in MODELS_DIR.glob("*.toml"))
        raise ModelDescriptionError(f"no model description {visible(str(name_or_path))!r} (shipped: {shipped})")
    check = _Reader(path)
    if control_character(path.name):
        check.fail("the file name has a control character; it is written into the generated module: rename the file")
    raw_bytes = path.read_bytes()
    try:
        raw = tomllib.loads(raw_bytes.decode("utf-8"))
    except UnicodeDecodeError as err:
        check.fail(f"not UTF-8 text (byte {err.start})")
    except tomllib.TOMLDecodeError as err:
        check.fail(f"not valid TOML: {err}")
    unknown = sorted(set(raw) - set(TABLE_KEYS))
    if unknown:
        check.fail(f"unknown table(s) {unknown}; allowed: {sorted(TABLE_KEYS)}")
    if "model" not in raw:
        check.fail("missing table [model]")
    head = check.entries(raw, "model")[0]

    parameters = tuple(
        Parameter(p["name"], p["group"], p["kind"], p["unit"], p.get("latex", p["name"]), p.get("description", ""))
        for p in check.entries(raw, "parameter"))
    for p in parameters:
        if p.kind not in PARAMETER_KINDS:
            check.fail(f"[[parameter]] '{p.name}': kind = '{p.kind}': must be one of {list(PARAMETER_KINDS)}")
    raw_coordinates = check.entries(raw, "coordinate", required=True)
    coordinates = tuple(
        Coordinate(c["name"], c["inertia"], c.get("label", c["name"]), c.get("unit", "m"), c.get("latex", c["name"]),
                   check.choice(c, "coordinate", "role", COORDINATE_ROLES, "other"))
        for c in raw_coordinates)
    raw_inputs = check.entries(raw, "input")

    names = [p.name for p in parameters] + [c.name for c in coordinates] + [i["name"] for i in raw_inputs]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        check.fail(f"names used twice: {duplicates}")
    parameter_symbols = {p.name: sp.Symbol(p.name, real=True) for p in parameters}
    coordinate_symbols = {c.name: sp.Symbol(c.name, real=True) for c in coordinates}
    declared = {p.name: p for p in parameters}
    for c in coordinates:
        check.coefficient(f"[[coordinate]] '{c.name}':", "inertia", c.inertia, declared)

    # Positions are expressions in the parameters alone; points may use coordinates too.
    inputs = tuple(
        Input(i["name"], i.get("label", i["name"]), i.get("latex", i["name"]),
              check.expression(i | {"position": i.get("position", "0")}, "input", "position", parameter_symbols, []),
              check.choice(i, "input", "track", TRACKS, "center"))
        for i in raw_inputs)
    local = parameter_symbols | coordinate_symbols
    points = tuple(Point(pt["name"], check.expression(pt, "point", "expr", local, list(coordinate_symbols.values())),
                         pt.get("label", pt["name"]))
                   for pt in check.entries(raw, "point"))
    endpoints = {c.name for c in coordinates} | {i.name for i in inputs} | {p.name for p in points}
    if len(endpoints) != len(coordinates) + len(inputs) + len(points):
        check.fail("a point has the name of a coordinate or input")

    def elements(kind: str, coefficient_key: str) -> tuple[Element, ...]:
        out = []
        for el in check.entries(raw, kind):
            label = f"[[{kind}]] '{el['name']}'"
            ends = el["between"]
            if not isinstance(ends, list) or len(ends) != 2 or not all(isinstance(e, str) for e in ends):
                check.fail(f"{label}: between = {ends!r}: must be two endpoint names")
            check.coefficient(f"{label}:", coefficient_key, el[coefficient_key], declared)
            stray = [e for e in ends if e not in endpoints]
            if stray:
                check.fail(f"{label}: unknown endpoint(s) {stray} (coordinates, points or inputs)")
            if ends[0] == ends[1]:
                check.fail(f"{label}: between = {ends!r}: an element from an endpoint to itself never stretches")
            out.append(Element(el["name"], el[coefficient_key], tuple(ends)))
        return tuple(out)

    springs, dampers = elements("spring", "stiffness"), elements("damper", "damping")
    input_names = {i.name for i in inputs}
    forces = []
    for f in check.entries(raw, "force"):
        label = f"[[force]] '{f['name']}'"
        for key in ("top", "bottom"):
            if f[key] not in endpoints:
                check.fail(f"{label}: {key} = '{f[key]}' is not a coordinate, point or input")
        if f["top"] == f["bottom"]:
            check.fail(f"{label}: top = bottom = '{f['top']}': a force element from an endpoint to itself has no stroke")
        ground = f.get("input", _input_under(f["bottom"], springs + dampers, input_names))
        if ground is not None and ground not in input_names:
            check.fail(f"{label}: input = '{ground}' is not a declared [[input]]")
        kind = check.choice(f, "force", "kind", FORCE_KINDS, "mr_damper")
        if kind == "tire":
            if f["bottom"] not in input_names:
                check.fail(f"{label}: a tire's bottom must be a runway [[input]] (the ground), not '{f['bottom']}'")
            ground = f["bottom"]
        elif f["top"] in input_names or f["bottom"] in input_names:
            check.fail(f"{label}: only a kind = \"tire\" element may end on a runway input")
        forces.append(ForceElement(f["name"], f["top"], f["bottom"], f.get("label", f["name"]),
                                   f.get("latex", f["name"]), f.get("gear", f.get("label", f["name"])), ground, kind))
    gravity = _gravity(raw, check, declared, coordinates) if "gravity" in raw else None
    hold = _attitude_hold(raw, check, declared, coordinates, endpoints) if "attitude_hold" in raw else None

    return ModelDescription(
        name=head["name"],
        title=head.get("title", ""),
        parameters=parameters,
        coordinates=coordinates,
        inputs=inputs,
        points=points,
        springs=springs,
        dampers=dampers,
        forces=tuple(forces),
        source=path,
        source_sha256=hashlib.sha256(raw_bytes).hexdigest(),
        gravity=gravity,
        attitude_hold=hold,
    )


def _gravity(raw: dict, check: _Reader, parameters: dict[str, Parameter], coordinates: tuple[Coordinate, ...]) -> Gravity:
    """The [gravity] table: weight on the vertical translations, lift on one coordinate."""
    table = check.entries(raw, "gravity")[0]
    names = [c.name for c in coordinates]
    for key in ("acceleration", "lift_factor"):
        if key in table:
            check.coefficient("[gravity]", key, table[key], parameters)
    on = table.get("on", [c.name for c in coordinates if c.unit == "m"])
    if not isinstance(on, list) or not all(isinstance(c, str) for c in on) or not on:
        check.fail(f"[gravity] on = {on!r}: must be a non-empty list of coordinate names")
    stray = [c for c in on + [table.get("lift_on", names[0])] if c not in names]
    if stray:
        check.fail(f"[gravity] unknown coordinate(s) {stray}")
    if ("lift_factor" in table) != ("lift_on" in table):
        check.fail("[gravity] lift_factor and lift_on go together")
    return Gravity(table["acceleration"], tuple(on), table.get("lift_factor"), table.get("lift_on"))


def _attitude_hold(raw: dict, check: _Reader, parameters: dict[str, Parameter], coordinates: tuple[Coordinate, ...],
                   endpoints: set[str]) -> AttitudeHold:
    """The [attitude_hold] table: a torsional spring and damper from a rotation to its held reference."""
    table = check.entries(raw, "attitude_hold")[0]
    on = table["on"]
    rotations = [c.name for c in coordinates if c.unit == "rad"]
    if not isinstance(on, str) or on not in rotations:
        check.fail(f"[attitude_hold] on = {on!r}: must be a rotation coordinate (unit = \"rad\"); this model's: "
                   f"{rotations}")
    for key in ("stiffness", "damping"):
        check.coefficient("[attitude_hold]", key, table[key], parameters)
    hold = AttitudeHold(on, table["stiffness"], table["damping"])
    if hold.reference in endpoints or hold.reference in parameters:
        check.fail(f"[attitude_hold] the held reference is named '{hold.reference}', which the model already uses")
    return hold


def _input_under(bottom: str, elements, inputs: set[str]) -> str | None:
    """The one runway input joined to ``bottom`` by a spring or damper (the tire), if there is exactly one."""
    found = {end for el in elements if bottom in el.ends for end in el.ends if end in inputs}
    return found.pop() if len(found) == 1 else None


def shipped_models() -> list[str]:
    """Names of the model descriptions in ``derive/models``."""
    return sorted(p.stem for p in MODELS_DIR.glob("*.toml"))


def refuse_shipped_name(desc: ModelDescription) -> None:
    """Refuse a description of one's own whose ``[model] name`` is a shipped model's.

    Its generated module would take the shipped model's place (or be shadowed by
    it), and the shipped model would then read as stale.
    """
    shipped = MODELS_DIR / f"{desc.name}.toml"
    if shipped.is_file() and desc.source.resolve() != shipped.resolve():
        raise ModelDescriptionError(f"{visible(str(desc.source))}: [model] name = '{desc.name}' is the name of a "
                                    "shipped model; give your model a name of its own (its generated module is "
                                    "<name>.py)")
