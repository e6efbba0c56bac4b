"""Recorded signals: one vocabulary for every load case, the result type, and the memory records need.

Every run (taxi, drop, touchdown) records, at its record rate:

* each coordinate ``q``, its rate ``q_vel`` and acceleration ``q_acc``;
* per force element ``f``: ``stroke_f`` (m, extension positive: top minus bottom),
  ``stroke_rate_f`` (m/s), ``force_f`` (N: the force F of the equations of motion,
  +F on the bottom end and -F on the top end, so a strut or tire *pushing* its
  ends apart has F < 0), ``top_f`` and ``top_vel_f`` (its top point);
* per MR element (one that takes a voltage): ``voltage_cmd_f`` (the law's
  command), ``voltage_f`` (the filtered voltage u of eq. 6), ``force_desired_f``
  (the law's desired force, laws that have one);
* per runway input ``g``: ``ground_g`` and ``ground_vel_g``;
* with energy accounting (drops and touchdowns): ``energy_kinetic``,
  ``energy_stored``, ``energy_dissipated`` and ``work_external`` (J).

The drop-test view of a strut or tire is derived from these, in columns of its
own (:func:`derived_columns`): ``compression_f = -stroke_f`` and
``push_f = -force_f`` (positive in compression and when pushing).
"""

from __future__ import annotations

import functools
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import MrgearError

#: A run may use at most this fraction of the machine's memory for its grids and records.
MEMORY_FRACTION = 0.5
#: The kinds whose compression and push a drop reads (the drop-test view).
TOUCHDOWN_KINDS = ("tire", "oleo", "mr_strut")
MR_KINDS = ("mr_damper", "mr_strut")
ENERGY_SIGNALS = (("energy_kinetic", "J"), ("energy_stored", "J"), ("energy_dissipated", "J"), ("work_external", "J"))


def coordinate_signals(coordinates, units) -> list[tuple[str, str]]:
    """(name, unit) of every coordinate, its rate ``_vel`` and its acceleration ``_acc``, in that order."""
    out = [(q, unit) for q, unit in zip(coordinates, units)]
    out += [(f"{q}_vel", f"{unit}/s") for q, unit in zip(coordinates, units)]
    out += [(f"{q}_acc", f"{unit}/s^2") for q, unit in zip(coordinates, units)]
    return out


def signal_names(model, energy: bool = False) -> list[tuple[str, str]]:
    """(name, unit) of every recorded signal of ``model`` (a sim.model.NumericModel), in the kernels' layout."""
    out = coordinate_signals(model.coordinates, model.coordinate_units)
    for prefix, unit in (("stroke", "m"), ("stroke_rate", "m/s"), ("force", "N"), ("top", "m"), ("top_vel", "m/s")):
        out += [(f"{prefix}_{f}", unit) for f in model.forces]
    mr = [f for f, k in zip(model.forces, model.force_kinds) if k in MR_KINDS]
    for prefix, unit in (("voltage_cmd", "V"), ("voltage", "V"), ("force_desired", "N")):
        out += [(f"{prefix}_{f}", unit) for f in mr]
    out += [(f"ground_{g}", "m") for g in model.inputs]
    out += [(f"ground_vel_{g}", "m/s") for g in model.inputs]
    if energy:
        out += list(ENERGY_SIGNALS)
    return out


def derived_columns(names: list[str], forces, kinds) -> list[tuple[str, str, int]]:
    """The drop-test columns of every tire and strut, as (name, unit, index in ``names`` of the recorded
    signal each negates): ``compression_f`` (m) = -``stroke_f``, ``push_f`` (N) = -``force_f``."""
    out = []
    for f, kind in zip(forces, kinds):
        if kind in TOUCHDOWN_KINDS:
            out += [(f"compression_{f}", "m", names.index(f"stroke_{f}")), (f"push_{f}", "N", names.index(f"force_{f}"))]
    return out


def rms_and_peak(data: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """RMS and peak absolute value of each column of ``data`` (samples x signals).

    Scaled by the peak, so that a finite signal near 1e300 (a law's commanded force) has a finite RMS.
    """
    peak = np.max(np.abs(data), axis=0)
    scale = np.where(peak > 0, peak, 1.0)
    return scale * np.sqrt(np.mean((data / scale) ** 2, axis=0)), peak


class SignalTable:
    """``result[name]``: one recorded signal of a result with ``t`` (s), ``data`` (samples x signals),
    ``names`` and ``units``."""

    t: np.ndarray
    data: np.ndarray
    names: list[str]
    units: list[str]

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.data[:, self.names.index(name)]
        except ValueError:
            raise KeyError(f"no signal '{name}'; signals: {', '.join(self.names)}") from None

    def unit(self, name: str) -> str:
        """The SI unit of signal ``name`` (``"m"``, ``"m/s^2"``, ``"N"``, ``"V"``, ...)."""
        self[name]  # an unknown name: the KeyError that lists the signals
        return self.units[self.names.index(name)]

    def rms(self, name: str) -> float:
        """Root mean square of signal ``name`` over the whole record, in its unit."""
        return float(rms_and_peak(self[name][:, None])[0][0])

    def to_dataframe(self):
        """The record as a pandas DataFrame indexed by time ``t`` (s), one column per signal.

        The units are in ``frame.attrs["units"]`` (a dict name -> unit).  pandas is an
        optional dependency: without it this raises :class:`MrgearError` saying so.
        """
        try:
            import pandas as pd
        except ImportError:
            raise MrgearError("to_dataframe needs pandas: pip install pandas") from None
        frame = pd.DataFrame(self.data, index=pd.Index(self.t, name="t"), columns=list(self.names))
        frame.attrs["units"] = dict(zip(self.names, self.units))
        return frame


@dataclass
class SimulationResult(SignalTable):
    """One run: time and every signal, sampled at the record rate, SI units (``result[name]``: one signal).

    ``summary``: the kernel's per-element summary over every step (sim.core.kernel.SUMMARY_COLUMNS),
    one row per force element of ``elements`` ((name, kind) in model order).
    """

    t: np.ndarray
    data: np.ndarray                 # (samples, signals)
    names: list[str]
    units: list[str]
    controller: str = ""
    scenario: str = ""
    meta: dict = field(default_factory=dict)
    summary: np.ndarray | None = None
    elements: tuple = ()

    def tires_off_ground(self) -> dict[str, dict[str, float]]:
        """Per tire (kind ``tire``): when it first touched (s; None: never), how long it was off the ground
        after that (s) and how often it left it, over every step of the run (crossings interpolated)."""
        out = {}
        if self.summary is None:
            return out
        for row, (name, kind) in zip(self.summary, self.elements):
            if kind == "tire":
                out[name] = {"first_contact_s": None if row[5] < 0 else float(row[5]), "airborne_s": float(row[6]),
                             "lift_offs": int(row[7])}
        return out

    def metrics(self) -> dict[str, dict[str, float]]:
        """RMS and peak absolute value of every signal over the whole window (paper.md §4)."""
        rms, peak = rms_and_peak(self.data)
        return {n: {"rms": float(r), "peak": float(p)} for n, r, p in zip(self.names, rms, peak)}

    def save(self, out: str | Path) -> Path:
        """Write ``out/signals.csv`` (units in the header) and ``out/metrics.json``, atomically."""
        from .atomic import atomic_output_dir

        out = Path(out)
        header = ",".join(["t [s]"] + [f"{n} [{u}]" for n, u in zip(self.names, self.units)])
        meta = {"controller": self.controller, "scenario": self.scenario, **self.meta, "metrics": self.metrics()}
        if self.tires_off_ground():
            meta["tires_off_ground"] = self.tires_off_ground()
        with atomic_output_dir(out) as tmp:
            np.savetxt(tmp / "signals.csv", np.column_stack([self.t, self.data]), delimiter=",",
                       header=header, comments="", fmt="%.9g")
            (tmp / "metrics.json").write_text(json.dumps(meta, indent=2, sort_keys=True, allow_nan=False) + "\n")
        return out


@dataclass
class BatchResult:
    """Metrics of many runs: ``rms[b, s]`` and ``peak[b, s]`` for run b, signal s.

    ``summary[b]``: run b's per-element summary (sim.core.kernel.SUMMARY_COLUMNS).
    """

    names: list[str]
    rms: np.ndarray
    peak: np.ndarray
    data: np.ndarray | None = None  # (runs, samples, signals) when recorded
    t: np.ndarray | None = None
    summary: np.ndarray | None = None

    def column(self, name: str) -> int:
        return self.names.index(name)


#: Most integration steps one run may take (about 10-60 s of compiled core on this class of machine):
#: beyond it a typo in a step (``--dt 1e-9``) would run for hours.
MAX_STEPS_PER_RUN = 5e7


def require_steps(n_steps: float, what: str, advice: str) -> None:
    """Refuse a run of more than MAX_STEPS_PER_RUN integration steps (the time it would need)."""
    if n_steps > MAX_STEPS_PER_RUN:
        raise MrgearError(f"{what} needs {n_steps:.3g} integration steps per run, more than {MAX_STEPS_PER_RUN:.0e} "
                          f"(hours of computing): {advice}")


@functools.cache
def _machine_memory() -> int | None:
    """Bytes of physical memory (None where the system does not say)."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return None


def require_memory(n_bytes: float, what: str, advice: str) -> None:
    """Refuse work whose arrays (``n_bytes``) would need more than MEMORY_FRACTION of this machine's memory."""
    total = _machine_memory()
    if total is None:
        return
    if n_bytes > MEMORY_FRACTION * total:
        raise MrgearError(f"{what} needs {n_bytes / 2 ** 30:.1f} GiB of memory, more than half of this machine's "
                          f"{total / 2 ** 30:.1f} GiB: {advice}")
