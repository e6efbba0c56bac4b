"""The attitude a pilot holds through a landing: the reference of a model's attitude hold.

A model with an ``[attitude_hold]`` table has a torsional spring and damper from a
rotation (its pitch, say) to a prescribed reference attitude ``r(t)``: the elevator
moment ``k (r - q) + c (r' - q')`` of a pilot or a flight-control law that holds the
attitude.  This module prescribes ``r(t)``:

* the touchdown attitude is held until ``derotation_time``;
* then the reference moves toward ``level`` at ``rate`` (the nose is lowered at a
  stated rate);
* and stays there.

Without a derotation time the touchdown attitude is held for the whole run; a ride
run (no touchdown) holds ``level``.  The reference and its rate are the kernel's
prescribed channels (:mod:`sim.core.inputs`); where the rate jumps (the derotation's
start and end) is a breakpoint of the run.

Examples
--------
>>> import numpy as np
>>> hold = AttitudeSchedule(start=-0.1, derotation_time=0.5, rate=0.05)
>>> r, rate = hold.values(np.array([0.0, 1.0, 3.0]))
>>> [round(float(v), 3) for v in r], [round(float(v), 3) for v in rate]
([-0.1, -0.075, 0.0], [0.0, 0.05, 0.0])
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import MrgearError

#: rad/s: the default rate at which the nose is lowered after the derotation time (2 deg/s)
DEFAULT_DEROTATION_RATE = float(np.radians(2.0))


class AttitudeError(MrgearError, ValueError):
    """An attitude schedule that cannot be followed; the message says why."""


@dataclass(frozen=True)
class AttitudeSchedule:
    """A held reference attitude over time.

    Attributes
    ----------
    start : float
        Reference at t = 0, rad (the coordinate's value at touchdown, its own sign convention).
    derotation_time : float or None
        s: when the reference starts to move toward ``level`` (None: never; ``start`` is held).
    rate : float
        rad/s, > 0: how fast the reference moves toward ``level``.
    level : float
        rad: where the reference ends (the level attitude, 0 for the descriptions' geometry).
    """

    start: float
    derotation_time: float | None = None
    rate: float = DEFAULT_DEROTATION_RATE
    level: float = 0.0

    def __post_init__(self):
        for name in ("start", "level"):
            value = getattr(self, name)
            if not np.isfinite(value):
                raise AttitudeError(f"attitude hold {name} = {value!r}: must be a finite angle, rad")
        if self.derotation_time is not None and not (np.isfinite(self.derotation_time) and self.derotation_time >= 0):
            raise AttitudeError(f"derotation time = {self.derotation_time!r}: must be a finite time >= 0 s")
        if not (np.isfinite(self.rate) and self.rate > 0):
            raise AttitudeError(f"derotation rate = {self.rate!r}: must be a positive finite rate, rad/s")

    @property
    def end_time(self) -> float | None:
        """s: when the reference reaches ``level`` (None: it never moves)."""
        if self.derotation_time is None:
            return None
        return self.derotation_time + abs(self.level - self.start) / self.rate

    def values(self, t: np.ndarray, side: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """Reference (rad) and its rate (rad/s) at times ``t`` (s); ``side`` -1: left limits of the rate."""
        t = np.atleast_1d(np.asarray(t, float))
        if self.derotation_time is None or self.start == self.level:
            return np.full(t.shape, float(self.start)), np.zeros(t.shape)
        t0, t1 = self.derotation_time, self.end_time
        direction = np.sign(self.level - self.start)
        # on a breakpoint the right side (side > 0) sees the rate after it, the left side the rate before
        moving = ((t >= t0) & (t < t1)) if side > 0 else ((t > t0) & (t <= t1))
        value = np.clip(self.start + direction * self.rate * np.maximum(t - t0, 0.0),
                        min(self.start, self.level), max(self.start, self.level))
        return value, np.where(moving, direction * self.rate, 0.0)

    def breakpoints(self) -> list[float]:
        """s: where the rate jumps."""
        if self.derotation_time is None or self.start == self.level:
            return []
        return sorted({self.derotation_time, self.end_time})


__all__ = ["AttitudeSchedule", "AttitudeError", "DEFAULT_DEROTATION_RATE"]
