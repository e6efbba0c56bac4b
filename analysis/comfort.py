"""Ride comfort by ISO 2631-1: frequency weightings Wk and Wd, weighted RMS, VDV, crest factor.

The weightings are built from the standard's Annex A filters (f in Hz, Q dimensionless):

* band limiting: 2nd-order Butterworth high-pass at f1 = 0.4 and low-pass at f2 = 100;
* acceleration-velocity transition: ``(1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)``;
* upward step: ``(s^2 + s w5/Q5 + w5^2) / (s^2 + s w6/Q6 + w6^2)``, which rises
  from (f5/f6)^2 ~ 0.5 below f5 to 1 above f6.

Wk (vertical, seated): f3 = f4 = 12.5, Q4 = 0.63, f5 = 2.37, Q5 = 0.91, f6 = 3.35,
Q6 = 0.91.  Wd (horizontal): f3 = f4 = 2.0, Q4 = 0.63, no upward step.
``tests/comfort_test.py`` checks both against the standard's tabulated factors.
Time signals are filtered by the bilinear transform of this analogue chain
(scipy), applied as second-order sections.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal


@dataclass(frozen=True)
class Weighting:
    name: str
    f1: float = 0.4
    f2: float = 100.0
    f3: float = np.inf
    f4: float = np.inf
    q4: float = 0.63
    f5: float = np.inf
    q5: float = 0.91
    f6: float = np.inf
    q6: float = 0.91

    def analog(self) -> tuple[np.ndarray, np.ndarray]:
        """(numerator, denominator) of the analogue weighting in s (rad/s)."""
        w1, w2 = 2 * np.pi * self.f1, 2 * np.pi * self.f2
        num = np.polymul([1.0, 0.0, 0.0], [w2 * w2])                     # high-pass x low-pass
        den = np.polymul([1.0, np.sqrt(2) * w1, w1 * w1], [1.0, np.sqrt(2) * w2, w2 * w2])
        if np.isfinite(self.f4):
            w3, w4 = 2 * np.pi * self.f3, 2 * np.pi * self.f4
            num = np.polymul(num, [1.0 / w3, 1.0] if np.isfinite(w3) else [1.0])
            den = np.polymul(den, [1.0 / w4 ** 2, 1.0 / (self.q4 * w4), 1.0])
        if np.isfinite(self.f5):
            w5, w6 = 2 * np.pi * self.f5, 2 * np.pi * self.f6
            num = np.polymul(num, [1.0, w5 / self.q5, w5 * w5])
            den = np.polymul(den, [1.0, w6 / self.q6, w6 * w6])
        return num, den

    def magnitude(self, freqs_hz) -> np.ndarray:
        num, den = self.analog()
        _, h = signal.freqs(num, den, worN=2 * np.pi * np.asarray(freqs_hz, float))
        return np.abs(h)

    def sos(self, fs: float) -> np.ndarray:
        """Second-order sections of the bilinear transform at sampling rate fs (Hz)."""
        num, den = self.analog()
        b, a = signal.bilinear(num, den, fs)
        return signal.tf2sos(b, a)

    def apply(self, acceleration: np.ndarray, fs: float) -> np.ndarray:
        """Weighted acceleration of a signal sampled at fs (along the last axis)."""
        return signal.sosfilt(self.sos(fs), acceleration, axis=-1)


WK = Weighting("Wk", f3=12.5, f4=12.5, q4=0.63, f5=2.37, q5=0.91, f6=3.35, q6=0.91)
WD = Weighting("Wd", f3=2.0, f4=2.0, q4=0.63)


@dataclass(frozen=True)
class Comfort:
    weighted_rms: float   # m/s^2
    vdv: float            # m/s^1.75, vibration dose value (int a_w^4 dt)^(1/4)
    crest_factor: float   # peak |a_w| / weighted RMS

    def as_dict(self, prefix: str = "") -> dict[str, float]:
        return {f"{prefix}weighted_rms": self.weighted_rms, f"{prefix}vdv": self.vdv,
                f"{prefix}crest_factor": self.crest_factor}


def comfort(acceleration: np.ndarray, fs: float, weighting: Weighting = WK) -> Comfort:
    """ISO 2631-1 measures of one acceleration signal (m/s^2) sampled at fs (Hz)."""
    aw = weighting.apply(np.asarray(acceleration, float), fs)
    rms = float(np.sqrt(np.mean(aw ** 2)))
    vdv = float((np.sum(aw ** 4) / fs) ** 0.25)
    crest = float(np.max(np.abs(aw)) / rms) if rms > 0 else 0.0
    return Comfort(rms, vdv, crest)
