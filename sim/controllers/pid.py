"""PID with the Heaviside (clipped-optimal) voltage law, SPEC §5 and eqs (7), (8), (20).

Per gear i, at each controller sample:

* error ``e = 0 - z_i`` with ``z_i`` the displacement of the gear's fuselage
  attach point (the damper's top point), m;
* PID of eq. (20): ``U = Kp e + Ki int(e) dt + Kd de_f/dt``, with the
  derivative filtered by a first-order lag of time constant ``derivative_tau``
  (``tau de_f/dt + de_f = de``), so that the 1 kHz sampling noise is not
  differentiated raw;
* desired damper force **f_c = -U**, N.  Sign: the damper force F is positive
  in extension and pulls the fuselage down with -F (SPEC §3).  When the attach
  point is above its set point (e < 0) a restoring action wants the fuselage
  pushed down, i.e. F > 0, so f_c must have the sign of -e: f_c = -U.  With
  Kd only, f_c = Kd dz/dt: the skyhook force.  tests/controllers_test.py proves
  the sign: this law lowers the fuselage bounce against passive;
* voltage of eq. (8): ``v = Vmax/2 (1 + sgn((f_c - f) f))`` with f the
  measured gear force: Vmax when more force of the same sign is wanted, 0 when
  less, Vmax/2 when f = 0 or f = f_c exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..mr_damper import VOLTAGE_MAX
from . import kinds
from .base import Controller, ControllerError, per_gear


@dataclass(frozen=True)
class PIDHeaviside(Controller):
    """Gains per gear as ((Kp, Ki, Kd), ...): Kp in N/m, Ki in N/(m s), Kd in N s/m.

    One row per force element of the model, or a single row for every one; the
    model's own gains (the paper's Table 2 for aircraft10) are in its gains file
    (sim.gains), read by sim.controllers.factory.
    """

    gains: tuple = ()
    vmax: tuple | float = VOLTAGE_MAX
    derivative_tau: float = 0.002  # s: a 80 Hz corner, 4x above the highest mode of aircraft10

    name = "pid"

    def kernel_kind(self) -> int:
        return kinds.PID_HEAVISIDE

    def kernel_params(self, n_forces: int) -> np.ndarray:
        gains = np.asarray(self.gains, dtype=float)
        if gains.ndim == 2 and gains.shape == (1, 3):
            gains = np.repeat(gains, n_forces, axis=0)
        if gains.shape != (n_forces, 3):
            raise ControllerError(f"PID gains: the model has {n_forces} force elements, so it needs {n_forces} "
                                  f"rows of (Kp, Ki, Kd); got shape {gains.shape}")
        vmax = per_gear(self.vmax, n_forces, "PIDHeaviside.vmax")
        p = np.column_stack([gains, vmax]).ravel()
        return np.append(p, self.derivative_tau)


def heaviside_voltage(fc: float, f: float, vmax: float) -> float:
    """Eq. (8) in plain Python (the kernel's law, for tests and documentation)."""
    return 0.5 * vmax * (1.0 + float(np.sign((fc - f) * f)))
