"""Reference solver for drops: scipy's Radau (implicit, adaptive) on the same equations.

The right-hand side is written here in plain numpy, separately from the
compiled kernel's, with only the element laws (:func:`sim.force_elements.element_force`)
shared; constant voltages only, as for the ride reference (:mod:`sim.reference`).
It exists to check :mod:`sim.drop_kernel` (tests/touchdown_test.py) and to
time it (``mrgear bench``).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from .drop import DropCase, DropError, DropSetup, initial_state
from .force_elements import KIND, MR_DAMPER, MR_STRUT, VALVE, element_force
from .mr_damper import ETA


def reference_drop(drop: DropSetup, case: DropCase, voltage: float = 0.0, duration: float = 1.0,
                   t_eval: np.ndarray | None = None, rtol: float = 1e-10, atol: float = 1e-12):
    """Integrate one drop at a constant ``voltage`` (V); returns ``(t, q, qd)`` (s, coordinates, rates)."""
    n, nf = drop.n, drop.nf
    Minv = np.linalg.inv(drop.M)
    mr = [drop.rows[i, KIND] in (MR_STRUT, MR_DAMPER) for i in range(nf)]
    eta = np.array([drop.rows[i, VALVE + ETA] if mr[i] else 0.0 for i in range(nf)])
    x0 = initial_state(drop, case)[:2 * n + 3 * nf]

    def rhs(_t, x):
        q, qd = x[:n], x[n:2 * n]
        s, sd = drop.S @ q, drop.S @ qd
        force = np.empty(nf)
        dx = np.empty_like(x)
        for i in range(nf):
            f, yd, zd, *_ = element_force(s[i], sd[i], x[2 * n + i], x[2 * n + nf + i], x[2 * n + 2 * nf + i],
                                          drop.rows[i])
            force[i] = f
            dx[2 * n + i], dx[2 * n + nf + i] = yd, zd
        dx[2 * n + 2 * nf:] = -eta * (x[2 * n + 2 * nf:] - voltage) * np.array(mr)
        dx[:n] = qd
        dx[n:2 * n] = Minv @ (-drop.K @ q - drop.C @ qd + drop.B_F @ force + drop.Q0)
        return dx

    sol = solve_ivp(rhs, (0.0, duration), x0, method="Radau", t_eval=t_eval, rtol=rtol, atol=atol)
    if not sol.success:
        raise DropError(f"reference drop failed ({case.label}): {sol.message}")
    return sol.t, sol.y[:n].T, sol.y[n:2 * n].T
