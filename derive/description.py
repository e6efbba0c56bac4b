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
import tomllib
from dataclasses import dataclass
from pathlib import Path

import sympy as sp
from sympy.parsing.sympy_parser import parse_expr

MODELS_DIR = Path(__file__).parent / "models"

#: Parameter kinds and what a valid value of each is (checked by sim.parameters).
PARAMETER_KINDS = ("mass", "inertia", "stiffness", "damping", "length")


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


@dataclass(frozen=True)
class Input:
    name: str
    label: str
    latex: str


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
    ``bottom`` and -F on ``top`` (SPEC §3).
    """

    name: str
    top: str
    bottom: str
    label: str
    latex: str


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


def _require(table: dict, key: str, where: str):
    if key not in table:
        raise ModelDescriptionError(f"{where}: missing key '{key}'")
    return table[key]


def _check_keys(table: dict, allowed: set[str], where: str) -> None:
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise ModelDescriptionError(f"{where}: unknown key(s) {unknown}; allowed: {sorted(allowed)}")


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
        raise ModelDescriptionError(f"no model description '{name_or_path}' (shipped: {shipped})")
    raw_bytes = path.read_bytes()
    try:
        raw = tomllib.loads(raw_bytes.decode())
    except tomllib.TOMLDecodeError as err:
        raise ModelDescriptionError(f"{path}: not valid TOML: {err}") from None
    where = str(path)
    _check_keys(raw, {"model", "parameter", "coordinate", "input", "point", "spring", "damper", "force"}, where)
    head = _require(raw, "model", where)

    parameters = tuple(
        Parameter(
            name=p["name"], group=p["group"], kind=p["kind"], unit=p["unit"],
            latex=p.get("latex", p["name"]), description=p.get("description", ""),
        )
        for p in raw.get("parameter", [])
    )
    for p in parameters:
        if p.kind not in PARAMETER_KINDS:
            raise ModelDescriptionError(f"{where}: parameter '{p.name}' has unknown kind '{p.kind}'")
    coordinates = tuple(
        Coordinate(c["name"], c["inertia"], c.get("label", c["name"]), c.get("unit", "m"), c.get("latex", c["name"]))
        for c in _require(raw, "coordinate", where)
    )
    inputs = tuple(Input(i["name"], i.get("label", i["name"]), i.get("latex", i["name"])) for i in raw.get("input", []))

    names = [p.name for p in parameters] + [c.name for c in coordinates] + [i.name for i in inputs]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise ModelDescriptionError(f"{where}: names used twice: {duplicates}")
    parameter_names = {p.name for p in parameters}
    for c in coordinates:
        if c.inertia not in parameter_names:
            raise ModelDescriptionError(f"{where}: coordinate '{c.name}' has undeclared inertia '{c.inertia}'")

    # Points may use coordinates and parameters, nothing else.
    local = {n: sp.Symbol(n, real=True) for n in [p.name for p in parameters] + [c.name for c in coordinates]}
    points = []
    for pt in raw.get("point", []):
        try:
            expr = parse_expr(pt["expr"], local_dict=local, evaluate=True)
        except Exception as err:  # sympy raises many kinds; the message is what matters
            raise ModelDescriptionError(f"{where}: point '{pt['name']}': cannot parse '{pt['expr']}': {err}") from None
        stray = sorted(str(s) for s in expr.free_symbols if str(s) not in local)
        if stray:
            raise ModelDescriptionError(f"{where}: point '{pt['name']}' uses undeclared names {stray}")
        points.append(Point(pt["name"], expr, pt.get("label", pt["name"])))
    endpoints = {c.name for c in coordinates} | {i.name for i in inputs} | {p.name for p in points}

    def elements(kind: str, coefficient_key: str) -> tuple[Element, ...]:
        out = []
        for el in raw.get(kind, []):
            ends = tuple(el["between"])
            coef = el[coefficient_key]
            if coef not in parameter_names:
                raise ModelDescriptionError(f"{where}: {kind} '{el['name']}' uses undeclared '{coef}'")
            if len(ends) != 2 or any(e not in endpoints for e in ends):
                raise ModelDescriptionError(f"{where}: {kind} '{el['name']}' joins unknown endpoints {ends}")
            out.append(Element(el["name"], coef, ends))
        return tuple(out)

    forces = tuple(
        ForceElement(f["name"], f["top"], f["bottom"], f.get("label", f["name"]), f.get("latex", f["name"]))
        for f in raw.get("force", [])
    )
    for f in forces:
        if f.top not in endpoints or f.bottom not in endpoints:
            raise ModelDescriptionError(f"{where}: force '{f.name}' joins unknown endpoints")

    return ModelDescription(
        name=_require(head, "name", where),
        title=head.get("title", ""),
        parameters=parameters,
        coordinates=coordinates,
        inputs=inputs,
        points=tuple(points),
        springs=elements("spring", "stiffness"),
        dampers=elements("damper", "damping"),
        forces=forces,
        source=path,
        source_sha256=hashlib.sha256(raw_bytes).hexdigest(),
    )


def shipped_models() -> list[str]:
    """Names of the model descriptions in ``derive/models``."""
    return sorted(p.stem for p in MODELS_DIR.glob("*.toml"))
