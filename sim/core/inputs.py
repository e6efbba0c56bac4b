"""The prescribed channels of a run on the kernel's half-step grid: runway inputs, lift, held attitude.

Channel c of a run is a function of time with a rate: the runway displacement of
input c (its rate is the runway velocity) for ``c < ng``, then the lift factor, then
the reference attitude of an attitude hold (:mod:`sim.attitude`) where the model has one.
They are sampled at every Runge-Kutta stage time ``t = j dt/2``.

**Breakpoints.**  Where a channel or its rate jumps (a sine that starts at an
onset, the end of a finite sine, a step), a step that straddles or ends at the
jump would see the wrong side of it and the integrator would drop to first order.
So a step that contains a breakpoint is split there into intervals: each
interval's stages see the channel's values on its own side (its start the right
limit, its end the left limit).  A breakpoint on a grid node splits nothing but
makes the step that ends there see the left limit.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Protocol, Sequence

import numpy as np

from .kernel import Inputs, no_breakpoints

#: Breakpoints closer than this fraction of a step to a grid node are taken to be on it.
NODE_TOLERANCE = 1e-9


class Channels(Protocol):
    """What a run's prescribed inputs provide (a runway and a lift schedule together)."""

    def values(self, t: np.ndarray, side: int) -> tuple[np.ndarray, np.ndarray]:
        """Values and rates (len(t), channels) at t; ``side`` -1: left limits, +1: right limits."""

    def breakpoints(self) -> list[float]:
        """Times (s) at which a value or rate may jump."""


@dataclass(frozen=True)
class RunwayAndLift:
    """A runway's inputs (sim.road: displacement and velocity per input), a lift factor schedule and the
    held reference attitudes.

    ``lift(t)`` returns the lift factor and its rate; ``lift_breaks`` where either jumps;
    ``held``: one sim.attitude.AttitudeSchedule per held reference of the model.
    """

    runway: object                 # sim.road.Runway or SpatialRunway (None: a flat, still ground)
    inputs: int                    # ng
    lift: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
    lift_breaks: tuple[float, ...] = ()
    held: tuple = ()

    def values(self, t: np.ndarray, side: int) -> tuple[np.ndarray, np.ndarray]:
        t = np.atleast_1d(np.asarray(t, float))
        if self.runway is None or self.inputs == 0:
            xg = np.zeros((len(t), self.inputs))
            xgd = np.zeros((len(t), self.inputs))
        else:
            xg = self.runway.displacement(t, side) if side < 0 else self.runway.displacement(t)
            xgd = self.runway.velocity(t, side) if side < 0 else self.runway.velocity(t)
        lift, lift_rate = self.lift(t)
        held = [schedule.values(t, side) for schedule in self.held]
        return (np.column_stack([xg, lift] + [r for r, _ in held]),
                np.column_stack([xgd, lift_rate] + [rate for _, rate in held]))

    def breakpoints(self) -> list[float]:
        runway = [] if self.runway is None else list(self.runway.breakpoints())
        held = [b for schedule in self.held for b in schedule.breakpoints()]
        return sorted(set(runway) | set(self.lift_breaks) | set(held))


def constant_lift(factor: float) -> Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """A lift factor that does not change."""
    return lambda t: (np.full(len(t), float(factor)), np.zeros(len(t)))


def lift_following_speed(factor: float, speed: float, acceleration: float
                         ) -> Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """A lift factor proportional to the square of the speed ``V(t) = speed + acceleration t`` (m/s, m/s^2):
    ``factor`` at t = 0, ``factor (V(t) / speed)^2`` after (lift follows the dynamic pressure)."""
    if not speed > 0:
        raise ValueError(f"speed {speed!r}: lift that follows the speed needs a positive speed at t = 0")

    def lift(t):
        v = np.maximum(speed + acceleration * np.asarray(t, float), 0.0)
        return factor * (v / speed) ** 2, np.where(v > 0, 2.0 * factor * v * acceleration / speed ** 2, 0.0)

    return lift


def lift_following_attitude(lift, schedule, zero_lift: float
                            ) -> Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """``lift`` (a lift factor schedule) times the lift coefficient's change with the held attitude.

    With the flight path level on the runway the angle of attack is the attitude, and
    the lift coefficient is proportional to ``a - zero_lift`` (``a``: the nose-up angle,
    rad; ``zero_lift``: the attitude of zero lift, rad nose up, below the touchdown
    attitude).  ``schedule`` (sim.attitude.AttitudeSchedule) gives the held attitude: as
    the pilot lowers the nose, the lift falls by ``(a(t) - zero_lift) / (a(0) - zero_lift)``.
    The nose-up sense is the sign of the schedule's start (a touchdown lands nose up).
    """
    sense = 1.0 if schedule.start >= 0 else -1.0
    span = sense * schedule.start - zero_lift
    if not span > 0:
        raise ValueError(f"zero-lift attitude {np.degrees(zero_lift):.3g} deg: must lie below the touchdown attitude "
                         f"{np.degrees(sense * schedule.start):.3g} deg nose up")

    def follow(t):
        base, base_rate = lift(t)
        r, r_rate = schedule.values(t)
        factor = (sense * r - zero_lift) / span
        return base * factor, base_rate * factor + base * sense * r_rate / span

    return follow


def sample(channels: Channels, dt: float, n_steps: int, split_breakpoints: bool = True) -> Inputs:
    """The kernel's :class:`~sim.core.kernel.Inputs` of ``channels`` over ``n_steps`` steps of ``dt``."""
    t = np.arange(2 * n_steps + 1) * (0.5 * dt)
    grid, rate = channels.values(t, +1)
    grid, rate = np.ascontiguousarray(grid, float), np.ascontiguousarray(rate, float)
    width = grid.shape[1]
    if not split_breakpoints:
        return Inputs(grid, rate, *no_breakpoints(width))
    duration = n_steps * dt
    cuts: dict[int, list[float]] = {}
    for b in channels.breakpoints():
        if not 0.0 < b < duration + 0.5 * dt:
            continue
        position = b / dt
        k = int(np.floor(position))
        frac = position - k
        if frac < NODE_TOLERANCE:        # on node k: the step that ends there (k - 1) sees the left side
            k, frac = k - 1, 1.0
        elif frac > 1.0 - NODE_TOLERANCE:
            frac = 1.0
        if 0 <= k < n_steps:
            cuts.setdefault(k, []).append(frac)
    steps, first, count, spans, vals, rates = [], [], [], [], [], []
    for k in sorted(cuts):
        edges = sorted({0.0, 1.0, *cuts[k]})
        steps.append(k)
        first.append(len(spans))
        count.append(len(edges) - 1)
        for lo, hi in zip(edges[:-1], edges[1:]):
            t0, t1 = (k + lo) * dt, (k + hi) * dt
            right, right_rate = channels.values(np.array([t0, 0.5 * (t0 + t1)]), +1)
            left, left_rate = channels.values(np.array([t1]), -1)
            if lo == 0.0:  # the step's own start: exactly the grid's values
                right[0], right_rate[0] = grid[2 * k], rate[2 * k]
            spans.append((lo, hi))
            vals.append(np.vstack([right, left]))
            rates.append(np.vstack([right_rate, left_rate]))
    if not steps:
        return Inputs(grid, rate, *no_breakpoints(width))
    return Inputs(grid, rate, np.array(steps, np.int64), np.array(first, np.int64), np.array(count, np.int64),
                  np.array(spans, float), np.ascontiguousarray(np.array(vals, float)),
                  np.ascontiguousarray(np.array(rates, float)))


def inputs_for(runway, inputs: int, lift: float, dt: float, n_steps: int,
               split_breakpoints: bool = True, schedule: Sequence | None = None,
               lift_speed: tuple[float, float] | None = None, held: Sequence = (),
               zero_lift: float | None = None) -> Inputs:
    """Shorthand: a runway (or None) and a lift factor, sampled for the kernel; constant, or with ``lift_speed``
    = (speed at t = 0 in m/s, acceleration in m/s^2) following the square of the speed from ``lift`` at t = 0;
    ``held``: the attitude schedule of each held reference (sim.attitude); ``zero_lift`` (rad nose up): the lift
    also follows the first held attitude (:func:`lift_following_attitude`)."""
    schedule_of_lift = constant_lift(lift) if lift_speed is None else lift_following_speed(lift, *lift_speed)
    breaks: tuple[float, ...] = ()
    if zero_lift is not None:
        if not held:
            raise ValueError("a lift that follows the attitude needs an attitude hold ([attitude_hold])")
        schedule_of_lift = lift_following_attitude(schedule_of_lift, held[0], zero_lift)
        breaks = tuple(held[0].breakpoints())
    return sample(RunwayAndLift(runway, inputs, schedule_of_lift, breaks, held=tuple(held)), dt, n_steps,
                  split_breakpoints)
