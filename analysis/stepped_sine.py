"""Stepped-sine response of the full nonlinear model (batch API).

Each frequency is one run: every selected tire follows ``X sin(2 pi f t)``
from t = 0; after the transient, amplitude and phase of each output are
fitted by least squares (``a sin + b cos + c``) over whole cycles at the end
of the run.  The response is the phasor ``(a + i b) / X`` per unit ground
amplitude, so it lies on the same axes as the linear views.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from tqdm.auto import tqdm

from mrgear.sim.controllers import ConstantVoltage
from mrgear.sim.errors import MrgearError
from mrgear.sim.parameters import ModelParameters
from mrgear.sim.road import Runway, Scenario, Sine, TireProfile
from mrgear.sim.simulate import simulate_batch

RECORD_RATE = 250.0  # Hz: 12 samples per cycle at 20 Hz, plenty for a 3-term fit


@dataclass
class SteppedSine:
    freqs_hz: np.ndarray
    names: list[str]
    response: np.ndarray   # complex, (signals, frequencies), per unit ground amplitude
    settling: np.ndarray   # |H(last window) - H(window before)| / |H(last window)|, (signals, frequencies)
    amplitude: float
    voltage: float
    tires: str

    def __getitem__(self, name: str) -> np.ndarray:
        return self.response[self.names.index(name)]


def tire_weights(model, tires: str) -> np.ndarray:
    """'all' -> every tire in phase; a runway input, or a force element (the input under its gear) -> that tire alone."""
    if tires == "all":
        return np.ones(len(model.inputs))
    under = {f: i for f, i in zip(model.forces, model.force_inputs) if i is not None}
    key = under.get(tires, tires)
    if key not in model.inputs:
        choices = ["all", *under, *model.inputs]
        raise MrgearError(f"unknown tire selection '{tires}' for model '{model.name}' (one of: {', '.join(choices)})")
    return np.array([1.0 if i == key else 0.0 for i in model.inputs])


def fit_phasors(t: np.ndarray, data: np.ndarray, freq_hz: float, window_s: float, back: int = 0) -> np.ndarray:
    """Least-squares phasor a + i b of every column over whole cycles within ``window_s``.

    ``back = 0``: the last window; ``back = 1``: the window before it (to measure settling).
    """
    cycles = max(1, int(np.floor(window_s * freq_hz)))
    end = t[-1] - back * cycles / freq_hz
    start = end - cycles / freq_hz
    sel = (t >= start - 1e-9) & (t <= end + 1e-9)
    w = 2 * np.pi * freq_hz
    basis = np.column_stack([np.sin(w * t[sel]), np.cos(w * t[sel]), np.ones(sel.sum())])
    coef, *_ = np.linalg.lstsq(basis, data[sel], rcond=None)
    return coef[0] + 1j * coef[1]


def run(params: ModelParameters, freqs_hz, amplitude: float = 0.005, voltage: float = 0.0, tires: str = "all",
        duration: float = 60.0, window_s: float = 8.0, chunk: int = 16, progress: bool = True) -> SteppedSine:
    model = params.numeric()
    weights = tire_weights(model, tires)
    freqs_hz = np.asarray(freqs_hz, float)
    scenarios = [
        Scenario(f"sine {f:.3g} Hz", Runway(tuple(TireProfile((Sine(amplitude * w_i, f, 0.0),) if w_i else ())
                                                 for w_i in weights)), duration, 0.0)
        for f in freqs_hz
    ]
    law = ConstantVoltage(voltage=voltage)
    cols, settle = [], []
    names = None
    for start in tqdm(range(0, len(freqs_hz), chunk), desc=f"stepped sine {voltage:g} V", disable=None if progress else True, leave=False):
        part = scenarios[start:start + chunk]
        batch = simulate_batch([params], part, law, record=True, record_rate=RECORD_RATE)
        names = batch.names
        for b, f in enumerate(freqs_hz[start:start + chunk]):
            last = fit_phasors(batch.t, batch.data[b], f, window_s)
            before = fit_phasors(batch.t, batch.data[b], f, window_s, back=1)
            cols.append(last / amplitude)
            with np.errstate(invalid="ignore", divide="ignore"):
                settle.append(np.where(np.abs(last) > 0, np.abs(last - before) / np.abs(last), 0.0))
    return SteppedSine(freqs_hz, names, np.array(cols).T, np.array(settle).T, amplitude, voltage, tires)
