"""Constant voltages: passive (V = 0), ``constant:V`` and passive-on (a constant per element), paper.md §5.

Parameters (per MR element i): ``p[i]`` = its voltage, V.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..mr_damper import VOLTAGE_MAX
from .base import SAMPLE_OPTIONS, Controller, ControllerError, LawSpec, column, controlled_forces, needs_mr, per_gear
from .schema import LawGains, LawSchema

KIND = 0


@njit(**SAMPLE_OPTIONS)
def command(p, vcmd):
    for i in range(vcmd.shape[0]):
        vcmd[i] = p[i]


@dataclass(frozen=True)
class ConstantVoltage(Controller):
    """A constant voltage per MR element, V (scalar: every element)."""

    voltage: float | tuple = 0.0

    @property
    def name(self) -> str:  # type: ignore[override]
        if np.ndim(self.voltage) == 0:
            return "passive" if float(self.voltage) == 0 else f"constant:{float(self.voltage):g}"
        return "passive" if np.all(np.asarray(self.voltage) == 0) else "constant"

    def kernel_kind(self) -> int:
        return KIND

    def kernel_params(self, n_mr: int) -> np.ndarray:
        return per_gear(self.voltage, n_mr, "ConstantVoltage.voltage")


def Passive(**kw) -> ConstantVoltage:
    """paper.md §5: no voltage on any element."""
    return ConstantVoltage(voltage=0.0, **kw)


@dataclass(frozen=True)
class PassiveOn(ConstantVoltage):
    """A constant voltage per element, by default the full 5 V: the stiffest passive damper."""

    voltage: float | tuple = VOLTAGE_MAX

    @property
    def name(self) -> str:  # type: ignore[override]
        return "passive-on"


def parse_constant(name: str) -> float:
    """The voltage of a ``constant:V`` law name: the one place that form is read."""
    text = name.split(":", 1)[1]
    try:
        value = float(text)
    except ValueError:
        raise ControllerError(f"controller '{name}': constant:V needs a voltage in V, e.g. constant:1.5") from None
    if not math.isfinite(value) or not 0.0 <= value <= VOLTAGE_MAX:
        raise ControllerError(f"controller '{name}': the voltage must be a number in [0, {VOLTAGE_MAX:g}] V")
    return value


def _constant_needs(model) -> str | None:
    return needs_mr(model)


PASSIVE = LawSpec("passive", KIND, "no voltage on any MR element (0 V)", LawSchema(),
                  lambda n, nm, ng: nm, lambda model, law: Passive(), requires=lambda model: None)
CONSTANT = LawSpec("constant:V", KIND, "a constant voltage V on every MR element, e.g. constant:1.5",
                   LawSchema(), lambda n, nm, ng: nm, lambda model, law: Passive(), requires=_constant_needs)
PASSIVE_ON = LawSpec("passive-on", KIND, "a constant voltage per MR element from the gains file (default 5 V)",
                     LawSchema(per_force=(("voltage", 0.0, VOLTAGE_MAX),)), lambda n, nm, ng: nm,
                     lambda model, law: PassiveOn(voltage=column(law, "voltage", controlled_forces(model),
                                                                 VOLTAGE_MAX)))


def constant_law(name: str) -> ConstantVoltage:
    """The law a ``constant:V`` name stands for."""
    return ConstantVoltage(voltage=parse_constant(name))


__all__ = ["ConstantVoltage", "Passive", "PassiveOn", "parse_constant", "constant_law", "PASSIVE", "CONSTANT",
           "PASSIVE_ON", "LawGains"]
