"""Recorded signals: their names, the lookup by name, and the memory a run's records need.

Shared by the taxi simulation (:mod:`sim.simulate`) and the drops (:mod:`sim.drop`),
whose results are both tables of signals sampled at a record rate.
"""

from __future__ import annotations

import os

import numpy as np

from .errors import MrgearError

#: A run may use at most this fraction of the machine's memory for its grids and records.
MEMORY_FRACTION = 0.5


def coordinate_signals(coordinates, units) -> list[tuple[str, str]]:
    """(name, unit) of every coordinate, its rate ``_vel`` and its acceleration ``_acc``, in that order."""
    out = [(q, unit) for q, unit in zip(coordinates, units)]
    out += [(f"{q}_vel", f"{unit}/s") for q, unit in zip(coordinates, units)]
    out += [(f"{q}_acc", f"{unit}/s^2") for q, unit in zip(coordinates, units)]
    return out


class SignalTable:
    """``result[name]``: one recorded signal of a result with ``data`` (samples x signals) and ``names``."""

    data: np.ndarray
    names: list[str]

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.data[:, self.names.index(name)]
        except ValueError:
            raise KeyError(f"no signal '{name}'; signals: {', '.join(self.names)}") from None


def require_memory(n_bytes: float, what: str, advice: str) -> None:
    """Refuse work whose arrays (``n_bytes``) would need more than MEMORY_FRACTION of this machine's memory."""
    try:
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return
    if n_bytes > MEMORY_FRACTION * total:
        raise MrgearError(f"{what} needs {n_bytes / 2 ** 30:.1f} GiB of memory, more than half of this machine's "
                          f"{total / 2 ** 30:.1f} GiB: {advice}")
