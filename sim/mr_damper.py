"""The modified Bouc-Wen MR damper, paper.md §3.1.

With erratum paper.md §2.1 (eq. 3 reads ``k0 (x - y)``, as eq. 1 implies)::

    ydot = (alpha z + c0 xdot + k0 (x - y)) / (c0 + c1)                       (1), (3)
    zdot = -gamma |xdot - ydot| |z|^(n-1) z - beta (xdot - ydot) |z|^n
           + A (xdot - ydot)                                                   (2)
    F    = c1 ydot + k1 (x - x0)                                               (4)
    alpha = alpha_a + alpha_b u,  c1 = c1a + c1b u,  c0 = c0a + c0b u          (5)
    udot = -eta (u - V)                                                        (6)

``x`` is the damper stroke (extension positive, paper.md §3), ``V`` the applied
voltage.  The functions here are numba-compiled so that the simulation kernel
can call them in its inner loop; :func:`sine_response` drives one damper alone
(paper.md §7).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
from numba import njit


@dataclass(frozen=True)
class MRDamperParams:
    """Modified Bouc-Wen damper of eqs (1)-(6) (paper.md §3), SI units (paper.md §2.7).

    Attributes
    ----------
    k1 : accumulator stiffness, N/m
    k0 : stiffness at high velocity, N/m
    c0a, c0b : viscous damping at high velocity, N s/m and N s/(m V)
    c1a, c1b : dashpot for the low-velocity roll-off, N s/m and N s/(m V)
    A : Bouc-Wen shape parameter, -
    alpha_a, alpha_b : evolutionary coefficient, N/m and N/(m V)
    gamma, beta : Bouc-Wen shape parameters, 1/m^2
    eta : voltage filter rate of eq. (6), 1/s
    n : Bouc-Wen exponent, -
    x0 : accumulator preload displacement, m (paper.md §3: default 0)
    """

    k1: float
    k0: float
    c0a: float
    c0b: float
    c1a: float
    c1b: float
    A: float
    alpha_a: float
    alpha_b: float
    gamma: float
    beta: float
    eta: float
    n: float
    x0: float

    def as_array(self) -> np.ndarray:
        """Values in field order, the layout the compiled code reads (the indices below)."""
        return np.array([getattr(self, f.name) for f in fields(self)], dtype=np.float64)

    def viscous(self, voltage: float) -> float:
        """c0(V) = c0a + c0b V, N s/m (eq. 5)."""
        return self.c0a + self.c0b * voltage


#: The field names in the compiled layout's order; the index of each is its position here.
DAMPER_KEYS = tuple(f.name for f in fields(MRDamperParams))
#: Number of values of one damper in the compiled layout.
DAMPER_LENGTH = len(DAMPER_KEYS)
# Indices into MRDamperParams.as_array(), derived from the fields (never typed).
K1, K0, C0A, C0B, C1A, C1B, A_, ALPHA_A, ALPHA_B, GAMMA, BETA, ETA, N_, X0 = (
    DAMPER_KEYS.index(k) for k in ("k1", "k0", "c0a", "c0b", "c1a", "c1b", "A", "alpha_a", "alpha_b", "gamma",
                                   "beta", "eta", "n", "x0"))

#: SI unit of every MRDamperParams field (the attribute docstring above)
DAMPER_UNITS = {"k1": "N/m", "k0": "N/m", "c0a": "N.s/m", "c0b": "N.s/(m.V)", "c1a": "N.s/m", "c1b": "N.s/(m.V)",
                "A": "1", "alpha_a": "N/m", "alpha_b": "N/(m.V)", "gamma": "1/m2", "beta": "1/m2", "eta": "1/s",
                "n": "1", "x0": "m"}

#: V: the coil's voltage range is [0, VOLTAGE_MAX]; every law's command is clipped to it (paper.md §5)
VOLTAGE_MAX = 5.0


@njit(cache=True, inline="always", error_model="numpy")
def voltage_coefficients(u: float, p: np.ndarray):
    """Eq. (5): alpha (N/m), c0 and c1 (N s/m) at filtered voltage u (V)."""
    return p[ALPHA_A] + p[ALPHA_B] * u, p[C0A] + p[C0B] * u, p[C1A] + p[C1B] * u


@njit(cache=True, error_model="numpy")
def z_saturation(p: np.ndarray) -> float:
    """The value |z| saturates at, (A / (beta + gamma))^(1/n), m."""
    return (p[A_] / (p[BETA] + p[GAMMA])) ** (1.0 / p[N_])


@njit(cache=True, inline="always", error_model="numpy")
def bouc_wen(x: float, xd: float, y: float, z: float, u: float, p: np.ndarray):
    """Rates and force of one damper.

    Parameters
    ----------
    x, xd : stroke, m, and stroke rate, m/s
    y, z : internal displacement, m, and evolutionary variable, m
    u : filtered voltage, V
    p : damper parameters, MRDamperParams.as_array() layout

    Returns
    -------
    ydot : m/s
    zdot : m/s
    force : N (unscaled; the gear multiplies it by its force scaling)
    """
    alpha, c0, c1 = voltage_coefficients(u, p)
    ydot = (alpha * z + c0 * xd + p[K0] * (x - y)) / (c0 + c1)
    rel = xd - ydot
    az = abs(z)
    n = p[N_]
    if n == 2.0:  # the paper's n; avoids pow() in the inner loop
        zn1 = az
        zn = az * az
    else:
        zn1 = az ** (n - 1.0)
        zn = az ** n
    zdot = -p[GAMMA] * abs(rel) * zn1 * z - p[BETA] * rel * zn + p[A_] * rel
    force = c1 * ydot + p[K1] * (x - p[X0])
    return ydot, zdot, force


@njit(cache=True, inline="always", error_model="numpy")
def dzdz_at(rel: float, z: float, u: float, p: np.ndarray) -> float:
    """Partial derivative of zdot with respect to z (1/s) at the relative velocity rel = xd - ydot (m/s).

    Through rel too (ydot depends on z).  Near saturation this is the stiffest eigenvalue of
    the whole model (about -8000 1/s at 0 V); the kernels integrate it exactly (sim.core, ETD-RK4).
    """
    alpha, c0, c1 = voltage_coefficients(u, p)
    drel_dz = -alpha / (c0 + c1)
    az = abs(z)
    n = p[N_]
    sz = 1.0 if z > 0 else (-1.0 if z < 0 else 0.0)
    sr = 1.0 if rel > 0 else (-1.0 if rel < 0 else 0.0)
    # d/dz of |z|^(n-1) z is n |z|^(n-1); of |z|^n it is n |z|^(n-1) sgn z.
    zn1 = az ** (n - 1.0) if n != 2.0 else az
    zn = az * zn1
    direct = -p[GAMMA] * abs(rel) * n * zn1 - p[BETA] * rel * n * zn1 * sz
    via_rel = (-p[GAMMA] * sr * zn1 * z - p[BETA] * zn + p[A_]) * drel_dz
    return direct + via_rel


@njit(cache=True, inline="always", error_model="numpy")
def bouc_wen_dzdz(x: float, xd: float, y: float, z: float, u: float, p: np.ndarray) -> float:
    """:func:`dzdz_at` at a state (x, xd, y, z, u)."""
    ydot, _, _ = bouc_wen(x, xd, y, z, u, p)
    return dzdz_at(xd - ydot, z, u, p)


@njit(cache=True, inline="always", error_model="numpy")
def step_rates_at(rel: float, xdd: float, z: float, u: float, h: float, z_sat: float, p: np.ndarray):
    """What the kernels need to choose and take a step of length h, all in 1/s, at rel = xd - ydot.

    Returns
    -------
    dzdz : d(zdot)/dz now (see :func:`dzdz_at`; ETD integrates it exactly)
    growth : the largest *positive* d(zdot)/dz the step can reach.  While z reverses
        (r = xd - ydot of the sign opposite to z) the z equation grows at
        n |z|^(n-1) |r| (beta - gamma); r reverses only as fast as the stroke
        accelerates, so r is extrapolated to r + xdd h.  A slow reversal (the
        stroke velocity passing through zero) grows little, a fast one a lot.
    bound : |d(zdot)/dz| bound over either sign of r, n |z'|^(n-1) |r| (beta + gamma),
        with z' the largest |z| the step can reach, min(|z| + A |r| h, z_sat): from
        rest a sudden stroke velocity would otherwise read as no stiffness at all
        (z_sat: :func:`z_saturation`, passed in because it is a constant of the damper).
    """
    dzdz = dzdz_at(rel, z, u, p)
    n = p[N_]
    az = abs(z)
    sz = 1.0 if z > 0 else (-1.0 if z < 0 else 0.0)
    zn1 = az if n == 2.0 else az ** (n - 1.0)
    r1 = rel + xdd * h
    opposite = max(0.0, -sz * rel, -sz * r1)
    growth = n * zn1 * opposite * max(p[BETA] - p[GAMMA], 0.0)
    az_reach = max(az, min(az + p[A_] * abs(rel) * h, z_sat))
    zr1 = az_reach if n == 2.0 else az_reach ** (n - 1.0)
    bound = n * zr1 * abs(rel) * (p[BETA] + p[GAMMA])
    return dzdz, growth, bound


@njit(cache=True, inline="always", error_model="numpy")
def bouc_wen_step_rates(x: float, xd: float, xdd: float, y: float, z: float, u: float, h: float,
                        z_sat: float, p: np.ndarray):
    """:func:`step_rates_at` at a state (x, xd, y, z, u)."""
    ydot, _, _ = bouc_wen(x, xd, y, z, u, p)
    return step_rates_at(xd - ydot, xdd, z, u, h, z_sat, p)


@njit(cache=True)
def _sine_kernel(p, amp, omega, voltage, dt, n_steps):
    """RK4 on (y, z, u) under stroke x = amp sin(omega t); returns t, x, xd, F."""
    t_out = np.empty(n_steps + 1)
    x_out = np.empty(n_steps + 1)
    v_out = np.empty(n_steps + 1)
    f_out = np.empty(n_steps + 1)
    y = 0.0
    z = 0.0
    u = 0.0
    eta = p[ETA]
    for k in range(n_steps + 1):
        t = k * dt
        x = amp * np.sin(omega * t)
        xd = amp * omega * np.cos(omega * t)
        _, _, f = bouc_wen(x, xd, y, z, u, p)
        t_out[k] = t
        x_out[k] = x
        v_out[k] = xd
        f_out[k] = f
        if k == n_steps:
            break
        # Classical RK4; the stroke is known analytically at each stage time.
        ky = np.empty(4)
        kz = np.empty(4)
        ku = np.empty(4)
        for s in range(4):
            c = 0.0 if s == 0 else (0.5 if s < 3 else 1.0)
            ts = t + c * dt
            prev = s - 1
            ys = y + (c * dt * ky[prev] if s > 0 else 0.0)
            zs = z + (c * dt * kz[prev] if s > 0 else 0.0)
            us = u + (c * dt * ku[prev] if s > 0 else 0.0)
            xs = amp * np.sin(omega * ts)
            xds = amp * omega * np.cos(omega * ts)
            yd, zd, _ = bouc_wen(xs, xds, ys, zs, us, p)
            ky[s] = yd
            kz[s] = zd
            ku[s] = -eta * (us - voltage)
        y += dt / 6.0 * (ky[0] + 2 * ky[1] + 2 * ky[2] + ky[3])
        z += dt / 6.0 * (kz[0] + 2 * kz[1] + 2 * kz[2] + kz[3])
        u += dt / 6.0 * (ku[0] + 2 * ku[1] + 2 * ku[2] + ku[3])
    return t_out, x_out, v_out, f_out


@dataclass(frozen=True)
class SineResponse:
    """Damper alone under a sinusoidal stroke (arrays over the whole run)."""

    t: np.ndarray          # s
    stroke: np.ndarray     # m
    velocity: np.ndarray   # m/s
    force: np.ndarray      # N
    period_samples: int

    def last_cycle(self) -> slice:
        return slice(len(self.t) - self.period_samples - 1, len(self.t))

    def dissipated_energy(self) -> float:
        """Energy dissipated over the last cycle, J: the loop area of F ds."""
        s = self.last_cycle()
        return float(np.trapezoid(self.force[s] * self.velocity[s], self.t[s]))


def sine_response(damper: MRDamperParams, freq_hz: float, amp_m: float, voltage: float,
                  cycles: int = 5, steps_per_cycle: int = 4000, scaling: float = 1.0) -> SineResponse:
    """Drive one damper with ``x = amp sin(2 pi f t)`` at constant ``voltage``.

    The voltage filter starts from u = 0 (eq. 6), so the first cycle shows the
    transient; :meth:`SineResponse.last_cycle` is the steady loop.
    """
    if freq_hz <= 0 or amp_m <= 0 or cycles < 1:
        raise ValueError(f"need freq > 0, amp > 0, cycles >= 1 (got {freq_hz}, {amp_m}, {cycles})")
    # Plain RK4 here: keep the z equation's rate bound n z_sat (beta + gamma) |xdot| times dt
    # below 1 (z_sat = (A/(beta + gamma))^(1/n)), which at large strokes needs more steps.
    z_sat = z_saturation(damper.as_array())
    rate = damper.n * z_sat ** (damper.n - 1) * (damper.beta + damper.gamma) * 2 * np.pi * freq_hz * amp_m
    steps_per_cycle = max(steps_per_cycle, int(np.ceil(rate / freq_hz)))
    dt = 1.0 / (freq_hz * steps_per_cycle)
    t, x, xd, f = _sine_kernel(damper.as_array(), amp_m, 2 * np.pi * freq_hz, voltage, dt, cycles * steps_per_cycle)
    if not np.all(np.isfinite(f)):
        raise FloatingPointError(f"damper sine response diverged ({freq_hz} Hz, {amp_m} m, {voltage} V)")
    return SineResponse(t, x, xd, f * scaling, steps_per_cycle)
