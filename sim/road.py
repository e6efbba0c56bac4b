"""Runway inputs: what each tire's ground point does in time.

A runway is one :class:`TireProfile` per runway input of the model; a profile
is a sum of components, each with an analytic displacement and velocity:

* :class:`Sine`: ``amp sin(2 pi f (t - onset))`` for ``t >= onset``, 0 before
  (the default scenario of SPEC §4);
* :class:`Bump`: a 1-cosine bump of given height and duration.

Scenarios live in TOML files (``scenarios/paper.toml``) and are validated on
load like the parameters.  The compiled kernel never calls these: it gets the
profiles sampled on its own time grid (:meth:`Runway.sample`), exact at
every Runge-Kutta stage time.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from .errors import MrgearError

SCENARIOS_DIR = Path(__file__).resolve().parent.parent / "scenarios"


class ScenarioError(MrgearError, ValueError):
    """A scenario file is malformed; the message names file, key and value."""


@dataclass(frozen=True)
class Sine:
    """``amplitude sin(2 pi frequency (t - onset))`` for t >= onset, else 0 (SPEC §4).

    amplitude in m, frequency in Hz, onset in s; ``cycles`` limits the
    duration (None: forever).
    """

    amplitude: float
    frequency: float
    onset: float = 0.0
    cycles: float | None = None

    def _active(self, t):
        tau = t - self.onset
        on = tau >= 0
        if self.cycles is not None:
            on &= tau <= self.cycles / self.frequency
        return tau, on

    def displacement(self, t: np.ndarray) -> np.ndarray:
        tau, on = self._active(t)
        return np.where(on, self.amplitude * np.sin(2 * np.pi * self.frequency * tau), 0.0)

    def velocity(self, t: np.ndarray) -> np.ndarray:
        tau, on = self._active(t)
        w = 2 * np.pi * self.frequency
        return np.where(on, self.amplitude * w * np.cos(w * tau), 0.0)

    def breakpoints(self) -> list[float]:
        ends = [self.onset]
        if self.cycles is not None:
            ends.append(self.onset + self.cycles / self.frequency)
        return ends


@dataclass(frozen=True)
class Bump:
    """1-cosine bump: ``h/2 (1 - cos(2 pi (t - onset)/duration))`` on [onset, onset + duration]."""

    height: float
    duration: float
    onset: float = 0.0

    def displacement(self, t):
        tau = t - self.onset
        on = (tau >= 0) & (tau <= self.duration)
        return np.where(on, 0.5 * self.height * (1 - np.cos(2 * np.pi * tau / self.duration)), 0.0)

    def velocity(self, t):
        tau = t - self.onset
        on = (tau >= 0) & (tau <= self.duration)
        return np.where(on, 0.5 * self.height * 2 * np.pi / self.duration * np.sin(2 * np.pi * tau / self.duration), 0.0)

    def breakpoints(self):
        return [self.onset, self.onset + self.duration]


@dataclass(frozen=True)
class TireProfile:
    components: tuple = ()

    def displacement(self, t):
        t = np.asarray(t, dtype=float)
        return sum((c.displacement(t) for c in self.components), np.zeros_like(t))

    def velocity(self, t):
        t = np.asarray(t, dtype=float)
        return sum((c.velocity(t) for c in self.components), np.zeros_like(t))


@dataclass(frozen=True)
class Runway:
    """Per-tire ground profiles, in the model's input order."""

    tires: tuple[TireProfile, ...]

    def displacement(self, t) -> np.ndarray:
        """Ground displacements, shape (len(t), tires), m."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return np.stack([p.displacement(t) for p in self.tires], axis=-1)

    def velocity(self, t) -> np.ndarray:
        """Ground velocities, shape (len(t), tires), m/s."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return np.stack([p.velocity(t) for p in self.tires], axis=-1)

    def sample(self, dt: float, n_steps: int) -> tuple[np.ndarray, np.ndarray]:
        """Profiles at t = j dt/2, j = 0..2 n_steps: every RK4 stage time of a step dt.

        Cached (read-only arrays): a sweep over controllers or parameters on one
        runway samples it once.
        """
        return _sampled(self, float(dt), int(n_steps))

    def breakpoints(self) -> list[float]:
        return sorted({b for p in self.tires for c in p.components for b in c.breakpoints()})


@lru_cache(maxsize=16)
def _sampled(runway: Runway, dt: float, n_steps: int) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(2 * n_steps + 1) * (0.5 * dt)
    xg, xgd = runway.displacement(t), runway.velocity(t)
    xg.setflags(write=False)
    xgd.setflags(write=False)
    return xg, xgd


@dataclass(frozen=True)
class Scenario:
    """A taxi run: runway, duration and where it came from."""

    name: str
    runway: Runway
    duration: float
    taxi_speed: float
    source: str = ""
    notes: dict = field(default_factory=dict)


def paper_runway(a: float, b: float, speed: float = 10.0, amplitude: float = 0.005,
                 frequency: float = 2.0, front_onset: float = 0.5, rear_offset: float = 0.25) -> tuple[Runway, dict]:
    """SPEC §4: sine onsets from taxi speed and wheelbase, a rear left/right offset.

    front t1 = front_onset; rear-left t2 = t1 + (a + b)/speed; rear-right t3 = t2 + rear_offset.
    """
    t1 = front_onset
    t2 = t1 + (a + b) / speed
    t3 = t2 + rear_offset
    tires = tuple(TireProfile((Sine(amplitude, frequency, onset),)) for onset in (t1, t2, t3))
    return Runway(tires), {"onsets_s": [t1, t2, t3]}


# ------------------------------------------------------------------ scenario files

def _num(source, where, key, table, positive=False, nonnegative=False, default=None):
    if key not in table:
        if default is not None:
            return default
        raise ScenarioError(f"{source}: [{where}] missing key '{key}'")
    v = table[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ScenarioError(f"{source}: [{where}] {key} = {v!r}: not a finite number")
    if positive and not v > 0:
        raise ScenarioError(f"{source}: [{where}] {key} = {v!r}: must be positive")
    if nonnegative and v < 0:
        raise ScenarioError(f"{source}: [{where}] {key} = {v!r}: must not be negative")
    return float(v)


def _only(source, where, table, allowed):
    unknown = sorted(set(table) - set(allowed))
    if unknown:
        raise ScenarioError(f"{source}: [{where}] unknown key(s) {unknown}; allowed {sorted(allowed)}")


def _component(source, where, c):
    kind = c.get("type")
    if kind == "sine":
        _only(source, where, c, {"type", "amplitude", "frequency", "onset", "cycles"})
        cycles = c.get("cycles")
        return Sine(_num(source, where, "amplitude", c), _num(source, where, "frequency", c, positive=True),
                    _num(source, where, "onset", c, nonnegative=True, default=0.0),
                    None if cycles is None else _num(source, where, "cycles", c, positive=True))
    if kind == "bump":
        _only(source, where, c, {"type", "height", "duration", "onset"})
        return Bump(_num(source, where, "height", c), _num(source, where, "duration", c, positive=True),
                    _num(source, where, "onset", c, nonnegative=True, default=0.0))
    raise ScenarioError(f"{source}: [{where}] type = {kind!r}: unknown component type (known: sine, bump)")


def load_scenario(path: str | Path | None, geometry: dict[str, float], n_inputs: int) -> Scenario:
    """Read a scenario TOML file.

    Parameters
    ----------
    path : file, or None for ``scenarios/paper.toml``
    geometry : the model's parameter values (the "paper" runway uses a and b)
    n_inputs : number of runway inputs of the model
    """
    path = Path(path) if path is not None else SCENARIOS_DIR / "paper.toml"
    source = str(path)
    if not path.is_file():
        raise ScenarioError(f"{source}: scenario file not found")
    try:
        raw = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError(f"{source}: not valid TOML: {err}") from None
    _only(source, "top level", raw, {"scenario", "runway", "tire"})
    head = raw.get("scenario", {})
    _only(source, "scenario", head, {"name", "duration", "taxi_speed", "description"})
    duration = _num(source, "scenario", "duration", head, positive=True)
    speed = _num(source, "scenario", "taxi_speed", head, positive=True)
    name = head.get("name", path.stem)
    if "runway" in raw and "tire" in raw:
        raise ScenarioError(f"{source}: give either [runway] or [[tire]] tables, not both")
    if "runway" in raw:
        rw = raw["runway"]
        if rw.get("type") != "paper":
            raise ScenarioError(f"{source}: [runway] type = {rw.get('type')!r}: unknown (known: paper)")
        _only(source, "runway", rw, {"type", "amplitude", "frequency", "front_onset", "rear_offset"})
        if n_inputs != 3 or not {"a", "b"} <= set(geometry):
            raise ScenarioError(f"{source}: the 'paper' runway needs a 3-tire model with geometry a, b")
        runway, notes = paper_runway(
            geometry["a"], geometry["b"], speed,
            _num(source, "runway", "amplitude", rw), _num(source, "runway", "frequency", rw, positive=True),
            _num(source, "runway", "front_onset", rw, nonnegative=True),
            _num(source, "runway", "rear_offset", rw, nonnegative=True),
        )
    else:
        tires = raw.get("tire", [])
        if len(tires) != n_inputs:
            raise ScenarioError(f"{source}: {len(tires)} [[tire]] tables for a model with {n_inputs} runway inputs")
        profiles = []
        for i, tire in enumerate(tires):
            _only(source, f"tire {i + 1}", tire, {"components"})
            profiles.append(TireProfile(tuple(_component(source, f"tire {i + 1}", c) for c in tire.get("components", []))))
        runway, notes = Runway(tuple(profiles)), {}
    return Scenario(name, runway, duration, speed, source, notes)
