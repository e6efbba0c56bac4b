"""Checks of what a caller asks for, shared by the command line and the Python API.

Each check raises :class:`~mrgear.sim.errors.MrgearError` with one line that
names the value.  ``name`` is how the caller spelt it: the command line passes
its option (``"--voltages"``), the library functions and :mod:`mrgear.api`
their parameter (``"voltages"``), so ``mrgear hysteresis --voltages 0,6`` and
``model.hysteresis(voltages=[0, 6])`` give the same message about their own
spelling.
"""

from __future__ import annotations

import math
from numbers import Real
from pathlib import Path

from mrgear.sim.errors import MrgearError


def finite(value, name: str) -> float:
    """``value`` as a finite float, else one line naming ``name``."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise MrgearError(f"{name} {value!r}: expected a number") from None
    if not math.isfinite(number):
        raise MrgearError(f"{name} {value!r}: expected a finite number")
    return number


def positive(value, name: str) -> float:
    number = finite(value, name)
    if not number > 0:
        raise MrgearError(f"{name} {value!r}: expected a positive number")
    return number


def nonnegative(value, name: str) -> float:
    number = finite(value, name)
    if number < 0:
        raise MrgearError(f"{name} {value!r}: expected a number >= 0")
    return number


def whole(value, name: str, lowest: int = 1) -> int:
    """A whole number of at least ``lowest`` (a count, a seed)."""
    if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value) or value != int(value):
        raise MrgearError(f"{name} {value!r}: expected a whole number")
    if int(value) < lowest:
        raise MrgearError(f"{name} {value!r}: expected a whole number >= {lowest}")
    return int(value)


def numbers(values, name: str) -> list[float]:
    """A non-empty list of finite numbers (a single number counts as a list of one)."""
    values = [values] if isinstance(values, Real) else list(values)
    if not values:
        raise MrgearError(f"{name}: expected at least one number")
    return [finite(v, name) for v in values]


def voltage(value: float, name: str = "voltage") -> float:
    """A voltage in [0, VOLTAGE_MAX] V."""
    from mrgear.sim.mr_damper import VOLTAGE_MAX

    if not 0.0 <= value <= VOLTAGE_MAX:
        raise MrgearError(f"{name} {value}: must be in [0, {VOLTAGE_MAX:g}] V")
    return value


def voltages(values, name: str = "voltages") -> list[float]:
    """Every voltage in [0, VOLTAGE_MAX] V, the range every law is clipped to."""
    from mrgear.sim.mr_damper import VOLTAGE_MAX

    values = numbers(values, name)
    bad = [v for v in values if not 0.0 <= v <= VOLTAGE_MAX]
    if bad:
        raise MrgearError(f"{name} {bad}: every voltage must be in [0, {VOLTAGE_MAX:g}] V (the range every law "
                          "is clipped to)")
    return values


def band(fmin: float, fmax: float, names: tuple[str, str] = ("fmin", "fmax")) -> None:
    """A frequency band, Hz: 0 < fmin < fmax."""
    positive(fmin, names[0])
    positive(fmax, names[1])
    if fmin >= fmax:
        raise MrgearError(f"{names[0]} {fmin} must be below {names[1]} {fmax}")


def viscous(value: float | None, name: str = "viscous") -> float | None:
    """A viscous coefficient, N s/m, >= 0 (None: the parameter file's)."""
    if value is not None and not value >= 0:
        raise MrgearError(f"{name} {value}: a viscous coefficient must not be negative")
    return value


def runway_classes(classes) -> list[str]:
    """ISO 8608 classes A-H, upper-cased."""
    from mrgear.sim.road import ISO8608_GD_N0

    classes = [str(c).upper() for c in ([classes] if isinstance(classes, str) else classes)]
    bad = [c for c in classes if c not in ISO8608_GD_N0]
    if bad or not classes:
        raise MrgearError(f"unknown runway class(es) {bad}: ISO 8608 classes are A-H")
    return classes


def speeds(values, name: str = "speeds") -> list[float]:
    """Taxi speeds, m/s, each positive."""
    values = numbers(values, name)
    bad = [v for v in values if not v > 0]
    if bad:
        raise MrgearError(f"{name} {bad}: taxi speeds must be positive (m/s)")
    return values


def variations(params, specs, name: str = "vary") -> list[str]:
    """The sweep's parameter variations (``"NAME=F1,F2"`` each) as ``["", "NAME=F1", ...]``.

    Every factor is tried on ``params`` (a ModelParameters), so one that makes a
    value invalid (``M=0``) is refused here, before any run.
    """
    out = [""]
    for spec in specs:
        key, _, factors = str(spec).partition("=")
        if key not in params.values:
            raise MrgearError(f"{name} {spec}: unknown parameter '{key}'")
        try:
            values = [float(f) for f in factors.split(",")]
        except ValueError:
            raise MrgearError(f"{name} {spec}: factors must be numbers, e.g. M=0.9,1.1") from None
        for f in values:
            params.with_values(**{key: params.values[key] * f})  # refuses a factor that makes it invalid
        out += [f"{key}={f:g}" for f in values]
    return out


def distinct_controllers(built: list) -> list:
    """Built laws, none named twice."""
    seen = [c.name for c in built]
    twice = sorted({n for n in seen if seen.count(n) > 1})
    if twice:
        raise MrgearError(f"controllers named twice: {twice}")
    return built


def build_controllers(names, model, gains) -> list:
    """Each law of ``names`` for ``model`` (sim.controllers.build), none named twice."""
    from mrgear.sim.controllers import build

    names = [names] if isinstance(names, str) else list(names)
    if not names:
        raise MrgearError("controllers: expected at least one name")
    return distinct_controllers([build(name, model, gains) for name in names])


def has_damper(params, what: str) -> None:
    """Refuse a model without an ``[mr_damper]`` table for ``what`` (the damper loops)."""
    if params.damper is None:
        from mrgear.sim.model import load_generated

        kinds = list(load_generated(params.model).FORCE_KINDS)
        raise MrgearError(f"{what} drives the [mr_damper] table of a model's MR dampers; model "
                          f"'{params.model}' has none (its force elements are {kinds})")


def resolve_model(text: str | Path) -> str:
    """The generated model a model name or description file names, refusing a missing or stale one.

    ``FILE.toml``: the description's ``[model] name``; its generated module must
    be as generated and record the file's current hash (else: run `mrgear derive
    FILE.toml`, with ``--generated DIR`` when one is in use).
    """
    from mrgear import generated
    from mrgear.derive.freshness import current_model_name

    text = str(text)
    quick = current_model_name(text)  # the usual case, answered from hashes without importing SymPy
    if quick is not None:
        return quick
    from mrgear.derive.codegen import staleness
    from mrgear.derive.description import MODELS_DIR, load_model, refuse_shipped_name

    path = Path(text)
    is_file = path.suffix == ".toml"
    if not is_file and not (MODELS_DIR / f"{text}.toml").is_file():
        if generated.find(text) is None:
            raise MrgearError(f"no generated model {text!r}: give a shipped model name or a description FILE.toml "
                              "(derived with `mrgear derive FILE.toml`)")
        return text  # a generated module without its description: nothing to compare against
    desc = load_model(path if is_file else text)
    refuse_shipped_name(desc)
    module = generated.find(desc.name)
    again = generated.derive_command(text)
    if module is None:
        raise MrgearError(f"no generated model '{desc.name}' for {desc.source}: run `{again}` first")
    reason = staleness(desc, module.parent)
    if reason is not None:
        raise MrgearError(f"generated code of '{desc.name}' is stale: {reason}; run `{again}`")
    return desc.name
