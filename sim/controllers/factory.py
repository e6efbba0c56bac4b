"""Controllers by name, sized by the model and set from its gains file.

``build("pid", model, gains)`` is what every command calls: a law gets one
value per force element of *this* model, from the gains file (sim.gains) when
it has a section for the law, else the law's generic defaults.  PID has no
generic default (its gains are in N/m of a particular aircraft), so a model
without PID gains gets an error that says how to make them.
"""

from __future__ import annotations

import math

from ..gains import Gains, LawGains
from ..mr_damper import VOLTAGE_MAX
from .base import Controller, ControllerError
from .constant import ConstantVoltage, Passive, PassiveOn
from .fuzzy import FuzzyController
from .pid import PIDHeaviside
from .semi_active import Groundhook, Hybrid, SkyhookContinuous, SkyhookOnOff, design_lqr

LAWS = ("passive", "constant:V", "pid", "fuzzy", "skyhook", "skyhook-continuous", "groundhook", "hybrid", "lqr",
        "passive-on")


def build(name: str, model, gains: Gains | None = None) -> Controller:
    """The law ``name`` for ``model`` (a sim.model.NumericModel), with its gains from ``gains``."""
    law = gains.get(name) if gains is not None else None
    forces = tuple(model.forces)
    if name == "passive":
        return Passive()
    if name.startswith("constant:"):
        return ConstantVoltage(voltage=_voltage(name))
    if name == "pid":
        if law is None:
            where = gains.source if gains is not None else "no gains file"
            raise ControllerError(
                f"model '{model.name}' has no PID gains ({where}): run `mrgear tune --model {model.name}` and "
                "pass its gains.toml with --gains, or write a [pid] section (sim/gains.py)")
        return PIDHeaviside(gains=tuple(zip(law.column("Kp", forces), law.column("Ki", forces), law.column("Kd", forces))),
                            vmax=law.column("vmax", forces),
                            derivative_tau=law.law_wide.get("derivative_tau", PIDHeaviside.derivative_tau))
    if name == "fuzzy":
        wide = law.law_wide if law else {}
        return FuzzyController(gain_x=wide.get("gain_x", 1.0), gain_v=wide.get("gain_v", 1.0))
    if name in ("skyhook", "skyhook-onoff"):
        return SkyhookOnOff(vmax=_column(law, "vmax", forces, VOLTAGE_MAX))
    if name == "groundhook":
        return Groundhook(vmax=_column(law, "vmax", forces, VOLTAGE_MAX))
    if name == "skyhook-continuous":
        return SkyhookContinuous(gain=_column(law, "gain", forces, SkyhookContinuous.gain),
                                 vmax=_column(law, "vmax", forces, VOLTAGE_MAX))
    if name == "hybrid":
        return Hybrid(alpha=law.law_wide.get("alpha", Hybrid.alpha) if law else Hybrid.alpha,
                      gain=_column(law, "gain", forces, Hybrid.gain), vmax=_column(law, "vmax", forces, VOLTAGE_MAX))
    if name == "passive-on":
        return PassiveOn(voltage=_column(law, "voltage", forces, VOLTAGE_MAX))
    if name == "lqr":
        outputs = law.tables.get("output_scales") if law else None
        weight = law.law_wide.get("force_weight", 1e-7) if law else 1e-7
        return design_lqr(model, outputs or None, force_weight=weight, vmax=_column(law, "vmax", forces, VOLTAGE_MAX))
    raise ControllerError(f"unknown controller '{name}' (known: {', '.join(LAWS)})")


def _column(law: LawGains | None, key: str, forces, default):
    return law.column(key, forces) if law is not None else default


def _voltage(name: str) -> float:
    text = name.split(":", 1)[1]
    try:
        value = float(text)
    except ValueError:
        raise ControllerError(f"controller '{name}': constant:V needs a voltage in V, e.g. constant:1.5") from None
    if not math.isfinite(value) or not 0.0 <= value <= VOLTAGE_MAX:
        raise ControllerError(f"controller '{name}': the voltage must be a number in [0, {VOLTAGE_MAX:g}] V")
    return value
