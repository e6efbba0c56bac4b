"""Passive (V = 0) and passive-on (constant V) laws, SPEC §5."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..mr_damper import VOLTAGE_MAX
from . import kinds
from .base import Controller, per_gear


@dataclass(frozen=True)
class ConstantVoltage(Controller):
    """A constant voltage per gear, V (scalar: every gear)."""

    voltage: float | tuple = 0.0

    @property
    def name(self) -> str:  # type: ignore[override]
        return "passive" if np.all(np.asarray(self.voltage) == 0) else "constant"

    def kernel_kind(self) -> int:
        return kinds.CONSTANT

    def kernel_params(self, n_forces: int) -> np.ndarray:
        return per_gear(self.voltage, n_forces, "ConstantVoltage.voltage")


def Passive(**kw) -> ConstantVoltage:
    """SPEC §5: no voltage on any gear."""
    return ConstantVoltage(voltage=0.0, **kw)


@dataclass(frozen=True)
class PassiveOn(ConstantVoltage):
    """A constant voltage, by default the full 5 V: the stiffest passive damper."""

    voltage: float | tuple = VOLTAGE_MAX

    @property
    def name(self) -> str:  # type: ignore[override]
        return "passive-on"
