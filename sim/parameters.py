"""Parameter files: TOML, one table per group, validated on load.

A missing key, an unknown key, a non-number, or a mass, inertia, stiffness or
damping that is not positive stops with :class:`ParameterError` naming the
file, the key and the value.  Nothing is silently defaulted.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import MrgearError

from .model import NumericModel, load_generated, numeric_model
from .mr_damper import DAMPER_KEYS, MRDamperParams
from .tomlfile import number, read_toml_digest

PARAMS_DIR = Path(__file__).resolve().parent.parent / "params"


class ParameterError(MrgearError, ValueError):
    """A parameter file is malformed; the message names file, key and value."""


_DAMPER_SIGN_FREE = {"x0"}          # any finite value
_DAMPER_NONNEGATIVE = {"c0b", "c1b", "alpha_b"}  # voltage sensitivities may be zero


@dataclass(frozen=True)
class ModelParameters:
    """Everything numeric about one model: structural values, damper, scaling, element tables.

    ``damper`` is the [mr_damper] table (None when the model has no ``mr_damper``
    element); ``force_scaling`` has one factor per force element (1 for the
    touchdown kinds); ``elements`` maps each touchdown element to its
    parameters (:mod:`sim.force_elements`), and each ``mr_damper`` element that
    has its own ``[element.<name>]`` Bouc-Wen table to that table
    (:class:`~sim.mr_damper.MRDamperParams`; the others use ``damper``).
    ``sha256`` is the hash of the file's bytes as they were read.
    """

    model: str
    source: str
    values: dict[str, float]
    damper: MRDamperParams | None
    force_scaling: np.ndarray
    elements: dict = field(default_factory=dict)
    sha256: str = ""
    #: the numeric model of these values, kept with the generated module it came from (see :meth:`numeric`)
    _numeric: dict = field(default_factory=dict, init=False, compare=False, repr=False)

    def element_rows(self) -> np.ndarray:
        """One compiled parameter row per force element, model order (sim.force_elements)."""
        from .force_elements import ROW_LENGTH, element_row

        module = load_generated(self.model)
        return np.array([element_row(kind, self.elements.get(name), scale, self.damper_of(name))
                         for name, kind, scale in zip(module.FORCES, module.FORCE_KINDS, self.force_scaling)]
                        ).reshape(len(module.FORCES), ROW_LENGTH)

    def damper_of(self, name: str) -> MRDamperParams | None:
        """The Bouc-Wen table of MR element ``name``: its own, an MR strut's valve, or [mr_damper]."""
        own = self.elements.get(name)
        if isinstance(own, MRDamperParams):
            return own
        valve = getattr(own, "valve", None)
        return valve if valve is not None else self.damper

    def numeric(self) -> NumericModel:
        """The generated matrices at these values (sim.model.NumericModel); evaluated once per generated module.

        The arrays are read-only: the model is shared by everyone who asks for it.
        """
        module = load_generated(self.model)
        cached = self._numeric.get("model")
        if cached is None or cached[0] is not module:
            model = numeric_model(self.model, self.values)
            for value in vars(model).values():
                if isinstance(value, np.ndarray):
                    value.setflags(write=False)
            self._numeric["model"] = cached = (module, model)
        return cached[1]

    def memo(self, key, build):
        """``build()``, computed once for these values and the generated module they are evaluated with.

        For what depends only on them (a kernel's plant values, for one): the result is shared, so callers
        must not change it.  A new generated module (``mrgear derive``) computes it again.
        """
        model = self.numeric()
        hit = self._numeric.get(key)
        if hit is None or hit[0] is not model:
            hit = self._numeric[key] = (model, build())
        return hit[1]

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
        return ModelParameters(self.model, self.source, values, self.damper, self.force_scaling, self.elements,
                               self.sha256)


def _number(source: str, group: str, key: str, value) -> float:
    return number(source, group, key, value, ParameterError)


def _check_value(source: str, group: str, key: str, value: float, kind: str) -> None:
    if kind in ("mass", "inertia", "stiffness", "damping", "acceleration") and not value > 0:
        raise ParameterError(f"{source}: [{group}] {key} = {value!r}: a {kind} must be positive")
    if kind in ("length", "ratio") and value < 0:
        raise ParameterError(f"{source}: [{group}] {key} = {value!r}: a {kind} must not be negative")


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
    raw, sha256 = read_toml_digest(path, ParameterError)

    groups: dict[str, list[tuple[str, str]]] = {}
    for name, group, kind, _unit in generated.PARAMETERS:
        groups.setdefault(group, []).append((name, kind))
    kinds = dict(zip(generated.FORCES, generated.FORCE_KINDS))
    dampers = [name for name, kind in kinds.items() if kind == "mr_damper"]
    touchdown = [name for name, kind in kinds.items() if kind != "mr_damper"]
    # [element.<name>]: every touchdown element's table, and an mr_damper's own Bouc-Wen table if it has one
    has_elements = bool(touchdown) or (bool(dampers) and "element" in raw)
    expected_groups = sorted(groups) + (["gear_force_scaling", "mr_damper"] if dampers else []) + (
        ["element"] if has_elements else [])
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

    damper = _damper(source, "mr_damper", raw["mr_damper"]) if dampers else None
    scaling = []
    if dampers:
        _check_keys(source, "gear_force_scaling", raw["gear_force_scaling"], dampers)
    for name in generated.FORCES:
        value = _number(source, "gear_force_scaling", name, raw["gear_force_scaling"][name]) if name in dampers else 1.0
        if not value > 0:
            raise ParameterError(f"{source}: [gear_force_scaling] {name} = {value!r}: must be positive")
        scaling.append(value)
    elements = _elements(source, raw.get("element", {}), {n: kinds[n] for n in touchdown},
                         dampers) if has_elements else {}
    return ModelParameters(model, source, values, damper, np.array(scaling), elements, sha256)


def _damper(source: str, group: str, table, valve: bool = False) -> MRDamperParams:
    """A modified Bouc-Wen table ([mr_damper], or an MR strut's valve, whose k1 may be 0: the gas is its spring)."""
    if not isinstance(table, dict):
        raise ParameterError(f"{source}: [{group}] must be a table")
    damper_keys = list(DAMPER_KEYS)
    _check_keys(source, group, table, damper_keys)
    nonnegative = _DAMPER_NONNEGATIVE | ({"k1"} if valve else set())
    damper_values = {}
    for key in damper_keys:
        value = _number(source, group, key, table[key])
        if key in nonnegative and value < 0:
            raise ParameterError(f"{source}: [{group}] {key} = {value!r}: must not be negative")
        if key not in _DAMPER_SIGN_FREE | nonnegative and not value > 0:
            raise ParameterError(f"{source}: [{group}] {key} = {value!r}: must be positive")
        damper_values[key] = value
    return MRDamperParams(**damper_values)


def _elements(source: str, tables: dict, kinds: dict[str, str], dampers: list[str]) -> dict:
    """The [element.<name>] tables: one per touchdown force element, and optional ones of MR dampers.

    An ``mr_damper`` element's own table is a whole Bouc-Wen table (the keys of
    [mr_damper]); without one the element uses [mr_damper].
    """
    from .force_elements import ElementParameterError, element_params

    missing = sorted(set(kinds) - set(tables))
    if missing:
        raise ParameterError(f"{source}: missing table(s) {[f'element.{n}' for n in missing]} "
                             f"(kinds {[kinds[n] for n in missing]})")
    unknown = sorted(set(tables) - set(kinds) - set(dampers))
    if unknown:
        raise ParameterError(f"{source}: unknown table(s) {[f'element.{n}' for n in unknown]}; the model's force "
                             f"elements with an [element.<name>] table are {sorted(set(kinds) | set(dampers))}")
    out = {name: _damper(source, f"element.{name}", tables[name]) for name in dampers if name in tables}
    try:
        out |= {name: element_params(source, name, kind, tables[name],
                                     lambda group, table: _damper(source, group, table, valve=True))
                for name, kind in kinds.items()}
    except ElementParameterError as err:
        raise ParameterError(str(err)) from None
    return out
