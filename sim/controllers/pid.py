"""PID with the Heaviside (clipped-optimal) voltage law, paper.md §5 and eqs (7), (8), (20).

Per MR element i, at each controller sample:

* error ``e = 0 - z_i`` with ``z_i`` the displacement of the element's top point
  from its reference (the static equilibrium), m;
* PID of eq. (20): ``U = Kp e + Ki int(e) dt + Kd de_f/dt``, with the
  derivative filtered by a first-order lag of time constant ``derivative_tau``
  (``tau de_f/dt + de_f = de``), so that the 1 kHz sampling noise is not
  differentiated raw;
* desired damper force **f_c = -U**, N.  Sign: the damper force F is positive
  in extension and pulls the top point down with -F (paper.md §3).  When the top
  point is above its set point (e < 0) a restoring action wants it pushed down,
  i.e. F > 0, so f_c must have the sign of -e: f_c = -U.  With Kd only, f_c =
  Kd dz/dt: the skyhook force.  tests/controllers_test.py proves the sign: this
  law lowers the body's bounce against passive;
* voltage of eq. (8): ``v = Vmax/2 (1 + sgn((f_c - f) f))`` with f the measured
  valve force: Vmax when more force of the same sign is wanted, 0 when less,
  Vmax/2 when f = 0 or f = f_c exactly.

Parameters: ``p = [Kp_i, Ki_i, Kd_i, Vmax_i for each element i] + [tau]``;
discrete state per element: ``[integral, filtered derivative, previous error]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..mr_damper import VOLTAGE_MAX
from .base import SAMPLE_OPTIONS, M_TOP, M_VALVE, Controller, ControllerError, LawSpec, controlled_forces, per_gear
from .schema import LawGains, LawSchema

KIND = 1
#: Search box per MR element for tuning: Kp [N/m], Ki [N/(m s)], Kd [N s/m]; for the paper's aircraft it holds the paper's gains (paper.md §5.3).
LOWER = (0.0, 0.0, 0.0)
UPPER = (1.0e6, 5.0e3, 1.0e5)


@njit(inline="always")
def heaviside(fc, f, vmax):
    """Eqs (7)-(8): v = Vmax/2 (1 + sgn((f_c - f) f))."""
    arg = (fc - f) * f
    sgn = 1.0 if arg > 0 else (-1.0 if arg < 0 else 0.0)
    return 0.5 * vmax * (1.0 + sgn)


@njit(**SAMPLE_OPTIONS)
def command(p, meas, cstate, ts, vcmd, fc):
    nm = vcmd.shape[0]
    tau = p[4 * nm]
    for i in range(nm):
        e = -meas[M_TOP, i]
        if cstate[3 * i + 2] != cstate[3 * i + 2]:  # first sample: no previous error
            cstate[3 * i + 2] = e
        cstate[3 * i] += e * ts  # integrator (forward Euler at the sample rate)
        # First-order filtered derivative of e, tau de_f/dt + de_f = de/dt (backward Euler).
        cstate[3 * i + 1] = (tau * cstate[3 * i + 1] + (e - cstate[3 * i + 2])) / (tau + ts)
        cstate[3 * i + 2] = e
        f_c = -(p[4 * i] * e + p[4 * i + 1] * cstate[3 * i] + p[4 * i + 2] * cstate[3 * i + 1])
        fc[i] = f_c
        vcmd[i] = heaviside(f_c, meas[M_VALVE, i], p[4 * i + 3])


@dataclass(frozen=True)
class PIDHeaviside(Controller):
    """Gains per MR element as ((Kp, Ki, Kd), ...): Kp in N/m, Ki in N/(m s), Kd in N s/m.

    One row per MR element of the model, or a single row for every one; the
    model's own gains (the paper's for its aircraft, paper.md §5.3) are in its gains
    file (sim.gains).
    """

    gains: tuple = ()
    vmax: tuple | float = VOLTAGE_MAX
    derivative_tau: float = 0.002  # s: an 80 Hz corner, 4x above the paper aircraft's highest mode

    name = "pid"

    def kernel_kind(self) -> int:
        return KIND

    def kernel_params(self, n_mr: int) -> np.ndarray:
        gains = np.asarray(self.gains, dtype=float)
        if gains.ndim == 2 and gains.shape == (1, 3):
            gains = np.repeat(gains, n_mr, axis=0)
        if gains.shape != (n_mr, 3):
            raise ControllerError(f"PID gains: the model has {n_mr} MR elements, so it needs {n_mr} "
                                  f"rows of (Kp, Ki, Kd); got shape {gains.shape}")
        vmax = per_gear(self.vmax, n_mr, "PIDHeaviside.vmax")
        p = np.column_stack([gains, vmax]).ravel()
        return np.append(p, self.derivative_tau)

    # --- tuning: the vector is (Kp, Ki, Kd) of each element in turn
    @staticmethod
    def bounds(n_mr: int) -> tuple[np.ndarray, np.ndarray]:
        return np.array(LOWER * n_mr), np.array(UPPER * n_mr)

    @staticmethod
    def vector_names(forces) -> list[str]:
        return [f"{k}_{f}" for f in forces for k in ("Kp", "Ki", "Kd")]

    def vector(self) -> np.ndarray:
        return np.ravel(np.asarray(self.gains, float))

    def from_vector(self, v) -> "PIDHeaviside":
        rows = np.reshape(np.asarray(v, float), (-1, 3))
        return PIDHeaviside(gains=tuple(map(tuple, rows)), vmax=self.vmax, derivative_tau=self.derivative_tau,
                            sample_rate=self.sample_rate, v_limit=self.v_limit)

    def to_gains(self, forces) -> LawGains:
        rows = np.asarray(self.gains, float).reshape(-1, 3)
        rows = np.repeat(rows, len(forces), axis=0) if len(rows) == 1 else rows
        vmax = per_gear(self.vmax, len(forces), "vmax")
        return LawGains("pid", {f: {"Kp": float(r[0]), "Ki": float(r[1]), "Kd": float(r[2]), "vmax": float(v)}
                                for f, r, v in zip(forces, rows, vmax)}, {"derivative_tau": self.derivative_tau})

    def settings(self, forces) -> dict:
        return {"law": self.name, **{k: v for k, v in self.to_gains(forces).per_force.items()},
                "derivative_tau": self.derivative_tau, "sample_rate_hz": self.sample_rate}


def heaviside_voltage(fc: float, f: float, vmax: float) -> float:
    """Eq. (8) in plain Python (the kernel's law, for tests and documentation)."""
    return 0.5 * vmax * (1.0 + float(np.sign((fc - f) * f)))


def _build(model, law: LawGains | None) -> PIDHeaviside:
    forces = controlled_forces(model)
    if law is None:
        raise ControllerError(
            f"model '{model.name}' has no PID gains: run `mrgear tune --law pid` on it (with the same --model and "
            "--params) and pass its gains.toml with --gains, or write a gains file with a [pid] table (its format: "
            "sim/gains.py)")
    return PIDHeaviside(gains=tuple(zip(law.column("Kp", forces), law.column("Ki", forces), law.column("Kd", forces))),
                        vmax=law.column("vmax", forces),
                        derivative_tau=law.law_wide.get("derivative_tau", PIDHeaviside.derivative_tau))


_VMAX = ("vmax", 0.0, VOLTAGE_MAX)
SPEC = LawSpec("pid", KIND, "PID on each element's top-point displacement with the Heaviside (clipped-optimal) "
               "voltage law of eqs (7)-(8), (20); gains from the gains file (`mrgear tune`)",
               LawSchema(per_force=(("Kp", 0.0, None), ("Ki", 0.0, None), ("Kd", 0.0, None), _VMAX),
                         law_wide=(("derivative_tau", 1e-6, 10.0),)),
               lambda n, nm, ng: 4 * nm + 1, _build, tunable=True)
