"""Skyhook laws: the damper pushes the body toward a hook in the sky, where it can (on-off and continuous).

Signs (paper.md §3): the stroke s is extension positive, the damper force F acts
-F on the top (body) and +F on the bottom (wheel); a damper can only produce F
with the sign of the stroke rate ds/dt.  With v_b the top point's velocity,
skyhook wants -c v_b on the body: possible when v_b ds/dt > 0.

* on-off (``skyhook``): Vmax then, else 0.  ``p = [Vmax_i]``.
* continuous (``skyhook-continuous``): ``min(g |v_b|, Vmax)`` then.  ``p = [g_i (V s/m), Vmax_i]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..mr_damper import VOLTAGE_MAX
from .base import SAMPLE_OPTIONS, M_STROKE_RATE, M_TOP_VEL, Controller, LawSpec, column, controlled_forces, per_gear
from .schema import LawGains, LawSchema

ON_OFF = 3
CONTINUOUS = 4
#: Tuning box of the continuous law's gain, V s/m.
GAIN_UPPER = 2000.0
_VMAX = ("vmax", 0.0, VOLTAGE_MAX)


@njit(**SAMPLE_OPTIONS)
def command_on_off(p, meas, vcmd):
    for i in range(vcmd.shape[0]):
        vcmd[i] = p[i] if meas[M_TOP_VEL, i] * meas[M_STROKE_RATE, i] > 0 else 0.0


@njit(**SAMPLE_OPTIONS)
def command_continuous(p, meas, vcmd):
    nm = vcmd.shape[0]
    for i in range(nm):
        on = meas[M_TOP_VEL, i] * meas[M_STROKE_RATE, i] > 0
        vcmd[i] = min(p[i] * abs(meas[M_TOP_VEL, i]), p[nm + i]) if on else 0.0


@dataclass(frozen=True)
class SkyhookOnOff(Controller):
    vmax: tuple | float = VOLTAGE_MAX
    name = "skyhook"

    def kernel_kind(self):
        return ON_OFF

    def kernel_params(self, n_mr):
        return per_gear(self.vmax, n_mr, "SkyhookOnOff.vmax")

    def settings(self, forces) -> dict:
        return {"law": self.name, "vmax": dict(zip(forces, per_gear(self.vmax, len(forces), "vmax").tolist()))}


@dataclass(frozen=True)
class SkyhookContinuous(Controller):
    """v = min(gain |v_body|, Vmax) when skyhook is possible; gain in V s/m."""

    gain: tuple | float = 100.0
    vmax: tuple | float = VOLTAGE_MAX
    name = "skyhook-continuous"

    def kernel_kind(self):
        return CONTINUOUS

    def kernel_params(self, n_mr):
        return np.concatenate([per_gear(self.gain, n_mr, "gain"), per_gear(self.vmax, n_mr, "vmax")])

    @staticmethod
    def bounds(n_mr):
        return np.zeros(n_mr), np.full(n_mr, GAIN_UPPER)

    @staticmethod
    def vector_names(forces):
        return [f"gain_{f}" for f in forces]

    def vector(self, n_mr):
        return per_gear(self.gain, n_mr, "gain")

    def from_vector(self, v):
        return SkyhookContinuous(gain=tuple(v), vmax=self.vmax, sample_rate=self.sample_rate, v_limit=self.v_limit)

    def to_gains(self, forces) -> LawGains:
        n = len(forces)
        return LawGains(self.name, {f: {"gain": float(g), "vmax": float(v)} for f, g, v in
                                    zip(forces, per_gear(self.gain, n, "gain"), per_gear(self.vmax, n, "vmax"))})

    def settings(self, forces) -> dict:
        return {"law": self.name, **self.to_gains(forces).per_force}


ON_OFF_SPEC = LawSpec("skyhook", ON_OFF, "on-off skyhook: Vmax while the top point's velocity and the stroke rate "
                      "agree, else 0", LawSchema(per_force=(_VMAX,)), lambda n, nm, ng: nm,
                      lambda model, law: SkyhookOnOff(vmax=column(law, "vmax", controlled_forces(model), VOLTAGE_MAX)))
CONTINUOUS_SPEC = LawSpec("skyhook-continuous", CONTINUOUS, "continuous skyhook: min(gain |top velocity|, Vmax) "
                          "where skyhook is possible", LawSchema(per_force=(("gain", 0.0, None), _VMAX)),
                          lambda n, nm, ng: 2 * nm,
                          lambda model, law: SkyhookContinuous(
                              gain=column(law, "gain", controlled_forces(model), SkyhookContinuous.gain),
                              vmax=column(law, "vmax", controlled_forces(model), VOLTAGE_MAX)), tunable=True)
