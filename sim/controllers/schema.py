"""What a law's section of a gains file may hold, and what it held (the data types; sim.gains reads files).

A gains file has one table per law; per-MR-element values sit in a sub-table
named after the element, law-wide values in the law's table itself::

    [pid]
    derivative_tau = 0.002        # s
    [pid.front]
    Kp = 75000.0                  # N/m
    Ki = 0.0                      # N/(m s)
    Kd = 80.0                     # N s/m
    vmax = 0.76                   # V
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class LawSchema:
    """Keys of one law: per MR element and law-wide, each (name, lower bound, upper bound or None)."""

    per_force: tuple[tuple[str, float, float | None], ...] = ()
    law_wide: tuple[tuple[str, float, float | None], ...] = ()
    #: law-wide tables of {coordinate: value} (the LQR output scales)
    per_coordinate: tuple[tuple[str, float, float | None], ...] = ()


@dataclass(frozen=True)
class LawGains:
    """One law's settings: ``per_force[force][key]``, ``law_wide[key]``, ``tables[name][coordinate]``."""

    law: str
    per_force: dict[str, dict[str, float]] = field(default_factory=dict)
    law_wide: dict[str, float] = field(default_factory=dict)
    tables: dict[str, dict[str, float]] = field(default_factory=dict)

    def column(self, key: str, forces: tuple[str, ...]) -> tuple[float, ...]:
        """``key`` of every MR element, in the model's order."""
        return tuple(self.per_force[f][key] for f in forces)
