"""Parameter files: TOML, one table per group, validated on load.

A missing key, an unknown key, a non-number, or a mass, inertia, stiffness or
damping that is not positive stops with :class:`ParameterError` naming the
file, the key and the value.  Nothing is silently defaulted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from .errors import MrgearError

from .model import NumericModel, load_generated, numeric_model
from .tomlfile import read_toml

PARAMS_DIR = Path(__file__).resolve().parent.parent / "params"


class ParameterError(MrgearError, ValueError):
    """A parameter file is malformed; the message names file, key and value."""


@dataclass(frozen=True)
class MRDamperParams:
    """Modified Bouc-Wen damper of eqs (1)-(6) (SPEC §3), SI units (SPEC §2.7).

    Attributes
    ----------
    k1 : accumulator stiffness, N/m
    k0 : stiffness at high velocity, N/m
    c0a, c0b : viscous damping at high velocity, N s/m and N s/(m V)
    c1a, c1b : dashpot for the low-velocity roll-off, N s/m and N s/(m V)
    A : Bouc-Wen shape parameter, -
    alpha_a, alpha_b : evolutionary coefficient, N/m and N/(m V)
    gamma, beta : Bouc-Wen shape parameters, 1/m^2
    eta : voltage filter rate of eq. (6), 1/s
    n : Bouc-Wen exponent, -
    x0 : accumulator preload displacement, m (SPEC §3: default 0)
    """

    k1: float
    k0: float
    c0a: float
    c0b: float
    c1a: float
    c1b: float
    A: float
    alpha_a: float
    alpha_b: float
    gamma: float
    beta: float
    eta: float
    n: float
    x0: float

    def as_array(self) -> np.ndarray:
        """Values in field order, the layout the compiled kernel expects."""
        return np.array([getattr(self, f.name) for f in fields(self)], dtype=np.float64)

    def viscous(self, voltage: float) -> float:
        """c0(V) = c0a + c0b V, N s/m (eq. 5)."""
        return self.c0a + self.c0b * voltage


_DAMPER_SIGN_FREE = {"x0"}          # any finite value
_DAMPER_NONNEGATIVE = {"c0b", "c1b", "alpha_b"}  # voltage sensitivities may be zero


@dataclass(frozen=True)
class ModelParameters:
    """Everything numeric about one model: structural values, damper, scaling."""

    model: str
    source: str
    values: dict[str, float]
    damper: MRDamperParams
    force_scaling: np.ndarray  # one factor per force element, model order

    def numeric(self) -> NumericModel:
        return numeric_model(self.model, self.values)

    def provenance(self) -> dict[str, str]:
        """Model name, the source hash of its generated code and the parameter file: for result metadata."""
        return {"model": self.model, "model_source_sha256": load_generated(self.model).SOURCE_SHA256,
                "params": self.source}

    def with_values(self, **changes: float) -> "ModelParameters":
        """A copy with some structural values changed (validated like the file)."""
        unknown = sorted(set(changes) - set(self.values))
        if unknown:
            raise ParameterError(f"{self.source}: unknown parameter(s) {unknown}")
        values = dict(self.values) | {k: float(v) for k, v in changes.items()}
        kinds = {name: kind for name, _, kind, _ in load_generated(self.model).PARAMETERS}
        for key, value in changes.items():
            _check_value(self.source, "override", key, value, kinds[key])
        return ModelParameters(self.model, self.source, values, self.damper, self.force_scaling)


def _number(source: str, group: str, key: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f"{source}: [{group}] {key} = {value!r}: not a number")
    if not math.isfinite(value):
        raise ParameterError(f"{source}: [{group}] {key} = {value!r}: not finite")
    return float(value)


def _check_value(source: str, group: str, key: str, value: float, kind: str) -> None:
    if kind in ("mass", "inertia", "stiffness", "damping") and not value > 0:
        raise ParameterError(f"{source}: [{group}] {key} = {value!r}: a {kind} must be positive")
    if kind == "length" and value < 0:
        raise ParameterError(f"{source}: [{group}] {key} = {value!r}: a length must not be negative")


def _check_keys(source: str, group: str, table: dict, expected: list[str]) -> None:
    missing = [k for k in expected if k not in table]
    if missing:
        raise ParameterError(f"{source}: [{group}] missing key(s) {missing}")
    unknown = sorted(set(table) - set(expected))
    if unknown:
        raise ParameterError(f"{source}: [{group}] unknown key(s) {unknown}; expected {sorted(expected)}")


def default_parameter_file(model: str) -> Path:
    return PARAMS_DIR / f"{model}.toml"


def load_parameters(path: str | Path | None = None, model: str = "aircraft10") -> ModelParameters:
    """Read and validate a parameter file for ``model``.

    Parameters
    ----------
    path : str or Path, optional
        TOML file; default ``params/<model>.toml``.
    model : str
        Name of the generated model the file is for.
    """
    generated = load_generated(model)  # an unknown model is the first thing to say
    path = Path(path) if path is not None else default_parameter_file(model)
    source = str(path)
    if not path.is_file():
        raise ParameterError(f"{source}: parameter file not found")
    raw = read_toml(path, ParameterError)

    groups: dict[str, list[tuple[str, str]]] = {}
    for name, group, kind, _unit in generated.PARAMETERS:
        groups.setdefault(group, []).append((name, kind))
    expected_groups = sorted(groups) + ["gear_force_scaling", "mr_damper"]
    for group in expected_groups:
        if group not in raw:
            raise ParameterError(f"{source}: missing table [{group}]")
        if not isinstance(raw[group], dict):
            raise ParameterError(f"{source}: [{group}] must be a table")
    unknown = sorted(set(raw) - set(expected_groups))
    if unknown:
        raise ParameterError(f"{source}: unknown table(s) {unknown}; expected {expected_groups}")

    values: dict[str, float] = {}
    for group, members in groups.items():
        _check_keys(source, group, raw[group], [n for n, _ in members])
        for name, kind in members:
            value = _number(source, group, name, raw[group][name])
            _check_value(source, group, name, value, kind)
            values[name] = value

    damper_keys = [f.name for f in fields(MRDamperParams)]
    _check_keys(source, "mr_damper", raw["mr_damper"], damper_keys)
    damper_values = {}
    for key in damper_keys:
        value = _number(source, "mr_damper", key, raw["mr_damper"][key])
        if key in _DAMPER_NONNEGATIVE and value < 0:
            raise ParameterError(f"{source}: [mr_damper] {key} = {value!r}: must not be negative")
        if key not in _DAMPER_SIGN_FREE | _DAMPER_NONNEGATIVE and not value > 0:
            raise ParameterError(f"{source}: [mr_damper] {key} = {value!r}: must be positive")
        damper_values[key] = value

    forces = list(generated.FORCES)
    _check_keys(source, "gear_force_scaling", raw["gear_force_scaling"], forces)
    scaling = []
    for name in forces:
        value = _number(source, "gear_force_scaling", name, raw["gear_force_scaling"][name])
        if not value > 0:
            raise ParameterError(f"{source}: [gear_force_scaling] {name} = {value!r}: must be positive")
        scaling.append(value)

    return ModelParameters(model, source, values, MRDamperParams(**damper_values), np.array(scaling))
