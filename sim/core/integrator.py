"""The pieces of the kernels' integrator that do not depend on the model.

* :func:`etd_coefficients`: the weights of ETD-RK4 (Cox & Matthews 2002) for a
  scalar ``zdot = lam z + N`` over a step ``h``, by their Taylor series where
  the closed forms lose digits to cancellation;
* :func:`hermite`: the prescribed inputs at any time inside an interval from
  their values and rates at its start, middle and end (two cubic Hermite
  segments), for sub-steps.

Compiled into every generated kernel (:mod:`sim.core.template`), as functions of their own
(numba's inlining would copy them into the kernel at a large cost in compile time; they
cannot raise, so a call costs no reference counting); not cached on their own.
"""

from __future__ import annotations

from math import factorial

import numpy as np
from numba import njit

#: No fast-math anywhere in the kernels: reassociation and fused multiply-add let LLVM round
#: differently depending on what it inlined where, and freshly compiled code then differed
#: from cache-loaded code by 1e-11 (so a Dask worker differed from the local process).
#: Strict IEEE order makes a run bit-for-bit reproducible.
FASTMATH = False

#: How every compiled function the step loop calls is compiled (the loop itself, ``run``, allocates its
#: work arrays and keeps numba's reference counting): strict arithmetic, no GIL, and no reference
#: counting.  These functions allocate nothing, so they need none; with it, each array argument that a
#: branch of the function uses costs two atomic updates per call (numba prunes them only where the code
#: does not branch), which took 58 % of a drop's time and 11 % of a taxi run's.
LEAF = {"nogil": True, "fastmath": FASTMATH, "error_model": "numpy", "_nrt": False}


def etd_series(terms: int = 14) -> np.ndarray:
    """Taylor coefficients (rows: phi1, f1/h, f2/h, f3/h) in powers of w, highest first (Horner)."""
    phi1 = [1.0 / factorial(k + 1) for k in range(terms)]  # in powers of w/2
    f1 = [4 / factorial(m) - 3 / factorial(m - 1) + 1 / factorial(m - 2) for m in range(3, 3 + terms)]
    f2 = [-2 / factorial(m) + 1 / factorial(m - 1) for m in range(3, 3 + terms)]
    f3 = [4 / factorial(m) - 1 / factorial(m - 1) for m in range(3, 3 + terms)]
    return np.array([phi1[::-1], f1[::-1], f2[::-1], f3[::-1]])


ETD_SERIES = etd_series()
#: |w| below this: the series (truncation error < 0.5^14/17! ~ 1e-19)
ETD_SERIES_RADIUS = 0.5


@njit(**LEAF)
def etd_coefficients(lam, h, out, i):
    """ETD-RK4 weights for zdot = lam z + N over a step h (Cox & Matthews 2002).

    out[i] = [e^(w/2), (e^(w/2) - 1)/lam, f1, f2, f3] with w = lam h, where
    z1 = e^w z0 + f1 N1 + 2 f2 (N2 + N3) + f3 N4.  For small |w| the closed forms
    lose digits to cancellation, so their Taylor series are used instead (all
    tend to RK4's weights h/2, h/6, h/6, h/6 as w -> 0).
    """
    wv = lam * h
    out[i, 0] = np.exp(0.5 * wv)
    if abs(wv) < ETD_SERIES_RADIUS:
        # the four Horner chains in one loop: each step of one waits for the last, so interleaving
        # them lets the processor run four at once (this loop is a third of a run's time otherwise)
        half = 0.5 * wv
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        a3 = 0.0
        for k in range(ETD_SERIES.shape[1]):
            a0 = a0 * half + ETD_SERIES[0, k]
            a1 = a1 * wv + ETD_SERIES[1, k]
            a2 = a2 * wv + ETD_SERIES[2, k]
            a3 = a3 * wv + ETD_SERIES[3, k]
        out[i, 1] = 0.5 * h * a0
        out[i, 2] = h * a1
        out[i, 3] = h * a2
        out[i, 4] = h * a3
    else:
        ew = out[i, 0] * out[i, 0]
        w3 = wv * wv * wv
        out[i, 1] = (out[i, 0] - 1.0) / lam
        out[i, 2] = h * (-4.0 - wv + ew * (4.0 - 3.0 * wv + wv * wv)) / w3
        out[i, 3] = h * (2.0 + wv + ew * (-2.0 + wv)) / w3
        out[i, 4] = h * (-4.0 - 3.0 * wv - wv * wv + ew * (4.0 - wv)) / w3


@njit(**LEAF)
def hermite(va, ra, vb, rb, vc, rc, frac, length, out, out_rate):
    """Inputs at ``frac`` (0..1) of an interval of ``length`` s, from start (a), middle (b) and end (c).

    ``v*``: values, ``r*``: their rates; two cubic Hermite segments, [a, b] and [b, c].
    The rate out is the derivative of the value polynomial.
    """
    hh = 0.5 * length
    pos = 2.0 * frac
    second = min(int(pos), 1)
    tau = pos - second
    t2 = tau * tau
    t3 = t2 * tau
    h00 = 2 * t3 - 3 * t2 + 1
    h10 = t3 - 2 * t2 + tau
    h01 = -2 * t3 + 3 * t2
    h11 = t3 - t2
    for i in range(out.shape[0]):
        if second == 0:
            p0, m0, p1, m1 = va[i], ra[i], vb[i], rb[i]
        else:
            p0, m0, p1, m1 = vb[i], rb[i], vc[i], rc[i]
        out[i] = h00 * p0 + h10 * hh * m0 + h01 * p1 + h11 * hh * m1
        out_rate[i] = ((6 * t2 - 6 * tau) * (p0 - p1) / hh + (3 * t2 - 4 * tau + 1) * m0
                       + (3 * t2 - 2 * tau) * m1)


# ---- what a run returns, and the limits of a step

#: Status of a run: OK, or the step at which it stopped with the index of the state that is
#: not finite, or one of these causes in place of the index.
STATUS_OK = -1
CAUSE_SUBSTEP_CAP = -2     # keeping the accuracy would need more than MAX_SUBSTEPS sub-steps
CAUSE_NONFINITE_RATE = -3  # a rate (Bouc-Wen growth or stiffness) is not a finite number

#: Sub-stepping: a step is split so that the growth rate of a reversing Bouc-Wen z (the growth
#: of sim.mr_damper.bouc_wen_step_rates) stays below this many e-folds per (sub)step,
MAX_GROWTH_PER_STEP = 1.0
#: ... and so that |d(zdot)/dz| h stays below this: ETD makes z's own rate exact, but z's
#: coupling to the stroke velocity is explicit and goes unstable beyond it,
MAX_STIFFNESS_PER_STEP = 10.0
#: ... and so that the stiffness z develops *within* the step beyond what the step-start
#: linearisation captured (z crossing zero at a high |r| saturates within one step) stays
#: inside RK4's stability interval (2.78).
MAX_UNCAPTURED_PER_STEP = 2.0
#: Sub-steps per step beyond which a run stops as diverged (never a frozen state).
MAX_SUBSTEPS = 512
#: A switch of an element law (a sign change of its switch function) within a step makes the step be
#: integrated again, cut at the crossing, unless the crossing is this close to the step's ends.
SWITCH_CUT_MIN = 1e-3
#: The rule of the drop kernel this core replaced: RK4 on z, |d(zdot)/dz| h <= 2 (transition only).
LEGACY_STIFFNESS_PER_STEP = 2.0
