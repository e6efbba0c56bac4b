"""Hybrid sky-groundhook: ``min(g |alpha s_sky + (1 - alpha) s_gnd|, Vmax)``.

s_sky = v_b where skyhook is possible, s_gnd = -v_w where groundhook is (0
where not; sim.controllers.skyhook and groundhook for the signs); alpha = 1 is
continuous skyhook, alpha = 0 continuous groundhook.
``p = [alpha] + [g_i (V s/m)] + [Vmax_i]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..mr_damper import VOLTAGE_MAX
from .base import SAMPLE_OPTIONS, M_STROKE_RATE, M_TOP_VEL, Controller, LawSpec, column, controlled_forces, per_gear
from .schema import LawGains, LawSchema
from .skyhook import GAIN_UPPER

KIND = 6


@njit(**SAMPLE_OPTIONS)
def command(p, meas, vcmd):
    nm = vcmd.shape[0]
    alpha = p[0]
    for i in range(nm):
        body = meas[M_TOP_VEL, i]
        rate = meas[M_STROKE_RATE, i]
        wheel = body - rate
        sky = body if body * rate > 0 else 0.0
        gnd = -wheel if -wheel * rate > 0 else 0.0
        vcmd[i] = min(p[1 + i] * abs(alpha * sky + (1.0 - alpha) * gnd), p[1 + nm + i])


@dataclass(frozen=True)
class Hybrid(Controller):
    """alpha = 1 is continuous skyhook, alpha = 0 continuous groundhook."""

    alpha: float = 0.7
    gain: tuple | float = 100.0
    vmax: tuple | float = VOLTAGE_MAX
    name = "hybrid"

    def kernel_kind(self):
        return KIND

    def kernel_params(self, n_mr):
        return np.concatenate([[self.alpha], per_gear(self.gain, n_mr, "gain"), per_gear(self.vmax, n_mr, "vmax")])

    @staticmethod
    def bounds(n_mr):
        return np.zeros(1 + n_mr), np.concatenate([[1.0], np.full(n_mr, GAIN_UPPER)])

    @staticmethod
    def vector_names(forces):
        return ["alpha"] + [f"gain_{f}" for f in forces]

    def vector(self, n_mr):
        return np.concatenate([[self.alpha], per_gear(self.gain, n_mr, "gain")])

    def from_vector(self, v):
        return Hybrid(alpha=float(v[0]), gain=tuple(v[1:]), vmax=self.vmax, sample_rate=self.sample_rate,
                      v_limit=self.v_limit)

    def to_gains(self, forces) -> LawGains:
        n = len(forces)
        return LawGains(self.name, {f: {"gain": float(g), "vmax": float(v)} for f, g, v in
                                    zip(forces, per_gear(self.gain, n, "gain"), per_gear(self.vmax, n, "vmax"))},
                        {"alpha": float(self.alpha)})

    def settings(self, forces) -> dict:
        return {"law": self.name, "alpha": self.alpha, **self.to_gains(forces).per_force}


SPEC = LawSpec("hybrid", KIND, "hybrid sky-groundhook: min(gain |alpha sky + (1 - alpha) ground|, Vmax)",
               LawSchema(per_force=(("gain", 0.0, None), ("vmax", 0.0, VOLTAGE_MAX)), law_wide=(("alpha", 0.0, 1.0),)),
               lambda n, nm, ng: 1 + 2 * nm,
               lambda model, law: Hybrid(alpha=law.law_wide.get("alpha", Hybrid.alpha) if law else Hybrid.alpha,
                                         gain=column(law, "gain", controlled_forces(model), Hybrid.gain),
                                         vmax=column(law, "vmax", controlled_forces(model), VOLTAGE_MAX)),
               tunable=True)
