"""Force tracking for touchdown: each MR strut tracks the constant push that stops its share of the mass.

While compressing, element i tracks ``P* = m_i w^2 / (2 (f c_max - c))``, the
constant push that stops the mass ``m_i``, coming down at its top point's speed
``w``, within the fraction ``f`` of the stroke it has left (the optimum
constant-force strategy of Mikulowski & Jankowski, Shock and Vibration 16 (2009)
175), with ``V = gain (P* - P) / 1 kN``; full voltage past ``f c_max`` and in
rebound.  It needs each MR element to have a stroke limit (``mr_strut``).

``p = [Vmax_i] + [m_i (kg)] + [f, gain (V/kN)]``; default ``m_i`` = the weight-carrying
mass over the number of MR elements, ``f`` = 0.9, gain 1 V/kN.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..mr_damper import VOLTAGE_MAX
from .base import (SAMPLE_OPTIONS, M_FORCE, M_STROKE, M_STROKE_MAX, M_STROKE_RATE, M_TOP_VEL, Controller, LawSpec,
                   controlled_forces, needs_mr, per_gear)
from .schema import LawGains, LawSchema

KIND = 8
FRACTION, GAIN = 0.9, 1.0
#: Tuning box of [mass factor (x the default share), stroke fraction, gain (V/kN)].
LOWER = np.array([0.3, 0.5, 0.01])
UPPER = np.array([4.0, 1.0, 5.0])


@njit(**SAMPLE_OPTIONS)
def command(p, meas, vcmd):
    nm = vcmd.shape[0]
    for i in range(nm):
        vmax = p[i]
        c = -meas[M_STROKE, i]
        cd = -meas[M_STROKE_RATE, i]
        sink = max(-meas[M_TOP_VEL, i], 0.0)
        remaining = p[2 * nm] * meas[M_STROKE_MAX, i] - c
        if cd <= 0.0 or remaining <= 0.0:
            v = vmax
        else:
            target = p[nm + i] * sink * sink / (2.0 * remaining)
            v = p[2 * nm + 1] * (target - (-meas[M_FORCE, i])) / 1000.0
        vcmd[i] = min(max(v, 0.0), vmax)


@dataclass(frozen=True)
class ForceTracking(Controller):
    vmax: tuple | float = VOLTAGE_MAX
    mass: tuple | float = 1.0            # kg per MR element
    stroke_fraction: float = FRACTION
    gain: float = GAIN                   # V/kN
    name = "force-tracking"

    def kernel_kind(self):
        return KIND

    def kernel_params(self, n_mr):
        return np.concatenate([per_gear(self.vmax, n_mr, "vmax"), per_gear(self.mass, n_mr, "mass"),
                               [self.stroke_fraction, self.gain]])

    def to_gains(self, forces) -> LawGains:
        n = len(forces)
        return LawGains(self.name, {f: {"mass": float(m), "vmax": float(v)} for f, m, v in
                                    zip(forces, per_gear(self.mass, n, "mass"), per_gear(self.vmax, n, "vmax"))},
                        {"stroke_fraction": float(self.stroke_fraction), "gain": float(self.gain)})

    def settings(self, forces) -> dict:
        return {"law": self.name, "stroke_fraction": self.stroke_fraction, "gain_V_per_kN": self.gain,
                **self.to_gains(forces).per_force}


def default_mass(model) -> float:
    """The weight-carrying mass (kg) over the number of MR elements: each one's share."""
    mass = np.diag(model.M)
    on = [model.index(c) for c in model.gravity_on] or list(range(model.n))
    return float(sum(mass[j] for j in on if model.coordinate_units[j] == "m")) / max(1, len(controlled_forces(model)))


def _build(model, law: LawGains | None) -> ForceTracking:
    forces = controlled_forces(model)
    if law is None:
        return ForceTracking(mass=default_mass(model))
    return ForceTracking(vmax=law.column("vmax", forces), mass=law.column("mass", forces),
                         stroke_fraction=law.law_wide.get("stroke_fraction", FRACTION),
                         gain=law.law_wide.get("gain", GAIN))


def _requires(model) -> str | None:
    reason = needs_mr(model)
    if reason:
        return reason
    plain = [f for f, k in zip(model.forces, model.force_kinds) if k == "mr_damper"]
    if plain:
        return (f"force-tracking tracks a push within a strut's stroke limit: MR element(s) {plain} of model "
                f"'{model.name}' are kind mr_damper, which has no stroke limit (use kind mr_strut)")
    return None


SPEC = LawSpec("force-tracking", KIND, "touchdown: each MR strut tracks the constant push that stops its share of "
               "the mass within the stroke it has left (Mikulowski & Jankowski 2009)",
               LawSchema(per_force=(("mass", 1e-6, None), ("vmax", 0.0, VOLTAGE_MAX)),
                         law_wide=(("stroke_fraction", 0.05, 1.0), ("gain", 0.0, None))),
               lambda n, nm, ng: 2 * nm + 2, _build, requires=_requires, tunable=True)
