"""Groundhook: the damper holds the wheel to the ground where it can (on-off).

With v_w = v_b - ds/dt the wheel's velocity (paper.md §3 signs), groundhook wants
-c v_w on the wheel: possible when -v_w ds/dt > 0; Vmax then, else 0.
``p = [Vmax_i]``.
"""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from ..mr_damper import VOLTAGE_MAX
from .base import SAMPLE_OPTIONS, M_STROKE_RATE, M_TOP_VEL, Controller, LawSpec, column, controlled_forces, per_gear
from .schema import LawSchema

KIND = 5


@njit(**SAMPLE_OPTIONS)
def command(p, meas, vcmd):
    for i in range(vcmd.shape[0]):
        wheel = meas[M_TOP_VEL, i] - meas[M_STROKE_RATE, i]
        vcmd[i] = p[i] if -wheel * meas[M_STROKE_RATE, i] > 0 else 0.0


@dataclass(frozen=True)
class Groundhook(Controller):
    vmax: tuple | float = VOLTAGE_MAX
    name = "groundhook"

    def kernel_kind(self):
        return KIND

    def kernel_params(self, n_mr):
        return per_gear(self.vmax, n_mr, "Groundhook.vmax")

    def settings(self, forces) -> dict:
        return {"law": self.name, "vmax": dict(zip(forces, per_gear(self.vmax, len(forces), "vmax").tolist()))}


SPEC = LawSpec("groundhook", KIND, "on-off groundhook: Vmax while the wheel's velocity opposes the stroke rate",
               LawSchema(per_force=(("vmax", 0.0, VOLTAGE_MAX),)), lambda n, nm, ng: nm,
               lambda model, law: Groundhook(vmax=column(law, "vmax", controlled_forces(model), VOLTAGE_MAX)))
