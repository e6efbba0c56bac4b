"""What every controller is: a sampled-data voltage law the compiled kernel can run.

A controller reads the plant's measurements every ``1/sample_rate`` seconds
and holds the commanded voltage in between; the voltage is clipped to
``[0, v_limit]``.  The default rate, 1 kHz, is about 50 times the highest
natural frequency of aircraft10 (21 Hz) and 30 times the MR voltage filter's
corner (eta = 190 1/s, 30 Hz), so the hold adds less than 1 degree of phase at
the modes that matter; it is also the rate at which results are recorded.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import MrgearError
from ..mr_damper import VOLTAGE_MAX

DEFAULT_SAMPLE_RATE = 1000.0  # Hz
DEFAULT_V_LIMIT = VOLTAGE_MAX  # V


class ControllerError(MrgearError, ValueError):
    pass


@dataclass(frozen=True)
class Controller:
    """Base class; subclasses give the kernel kind, parameters and table."""

    sample_rate: float = DEFAULT_SAMPLE_RATE
    v_limit: float = DEFAULT_V_LIMIT

    name = "controller"

    def kernel_kind(self) -> int:
        raise NotImplementedError

    def kernel_params(self, n_forces: int) -> np.ndarray:
        raise NotImplementedError

    def kernel_table(self) -> np.ndarray:
        return np.zeros((2, 2))

    def steps_per_sample(self, dt: float) -> int:
        """Kernel steps per controller sample; the period must be a whole number of steps."""
        if not self.sample_rate > 0:
            raise ControllerError(f"{self.name}: sample_rate = {self.sample_rate}: must be positive")
        ratio = 1.0 / (self.sample_rate * dt)
        steps = int(round(ratio))
        if steps < 1 or abs(ratio - steps) > 1e-9 * ratio:
            raise ControllerError(
                f"{self.name}: sample period 1/{self.sample_rate:g} Hz is not a whole number of steps dt = {dt:g} s")
        return steps


def per_gear(value, n_forces: int, what: str) -> np.ndarray:
    """A scalar or one value per gear, as an array of length n_forces."""
    arr = np.broadcast_to(np.asarray(value, dtype=float), (n_forces,)) if np.ndim(value) == 0 else np.asarray(value, float)
    if arr.shape != (n_forces,):
        raise ControllerError(f"{what}: expected 1 or {n_forces} values, got {np.shape(value)}")
    return np.array(arr)
