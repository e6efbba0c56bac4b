"""Wheel spin-up and spring-back: the drag a landing puts on a gear while its wheels come up to speed.

At touchdown the wheel does not turn and the aircraft moves forward at the
landing speed ``V``: the tread skids, the ground drags it aft and spins the
wheel up.  The drag deflects the gear aft on its fore-aft compliance; once the
wheel rolls the drag collapses and the gear springs forward (spring-back).
CS/FAR 25.473(c)(2) asks the landing-load analysis to account for both; NACA TN
3217 (Flügge and Coale, 1954) treats the same physics.  The model here is our
derivation (TN 3217's own equations were not at hand), per gear, with SI units:

    slip velocity      v_s = (V - x') - omega r                     m/s, forward +
    slip ratio         S   = v_s / V
    ground drag        D   = mu F_v(t) tanh(S / S_ref)              N, aft +
    wheel              I omega' = r D
    fore-aft axle      m x'' = D - k x - c x',  c = 2 zeta sqrt(k m)
    load on the gear   F_x = k x + c x'                             N, aft +

``x`` is the axle's aft deflection from its unloaded place, ``omega`` the
wheel's spin (forward rolling +), ``I`` the rolling assembly's polar inertia,
``r`` its rolling radius (constant: the loaded radius), ``mu`` the tire-runway
friction (need not exceed 0.8 by 25.473(e)) and ``S_ref`` the slip ratio at
which the friction reaches 76 % (tanh 1) of ``mu``: below it the contact rolls
with little slip, above it it skids.  The smooth law needs no switch between
skidding and rolling; it is stiff for small ``S_ref``, so the integration is
scipy's LSODA (stiff BDF where needed), checked against Radau.

The model is **decoupled**, as TN 3217's preliminary study is: the vertical
reaction ``F_v(t)`` is a given history (a drop's, :mod:`sim.drop`), ``V`` is
constant during the impact, and the drag does not act back on the strut (no
binding friction).  It is a post-process of a drop, not part of the simulation
core.

Closed forms (the checks of ``tests/landing_loads_test.py``): with a rigid gear
and a constant ``F_v`` the wheel spins up at the constant rate ``mu F_v r / I``
while it skids, so it reaches the ground speed after ``I V / (mu F_v r^2)`` with
a drag of ``mu F_v`` until then; :func:`rigid_spin_up_time` is the same with the
tanh law integrated exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import MrgearError

__all__ = ["SpinUpError", "SpinUpGear", "SpinUpResult", "spin_up", "rigid_spin_up_time"]

#: relative and absolute tolerances of the integration (states in rad/s, m, m/s)
RTOL = 1e-8
ATOL = 1e-10
#: scipy's integrator: LSODA switches to its stiff (BDF) method where the slip law is stiff; 8 times faster than
#: Radau here, with which it agrees within 2e-7 of the drag peak (tests/landing_loads_test.py)
METHOD = "LSODA"
#: the longest step, in samples of the vertical history (the kinks of its linear interpolation)
MAX_STEP_SAMPLES = 4


class SpinUpError(MrgearError, ValueError):
    """A spin-up model has a non-physical value or its integration failed; the message says which and where."""


@dataclass(frozen=True)
class SpinUpGear:
    """One gear's wheels and fore-aft compliance (all its wheels lumped into one).

    Attributes
    ----------
    wheel_inertia : float
        Polar moment of inertia of the gear's rolling assemblies (wheels, tires, brake rotors), kg m^2, > 0.
    rolling_radius : float
        Rolling radius of the loaded tire, m, > 0.
    fore_aft_mass : float
        Effective fore-aft mass at the axle, kg, > 0.
    fore_aft_stiffness : float
        Fore-aft stiffness of the gear at the axle, N/m, > 0; ``math.inf`` is a rigid gear.
    fore_aft_damping_ratio : float
        Damping ratio of the fore-aft mode (without the wheel's inertia), -, >= 0.
    friction : float
        Tire-runway friction coefficient of full skidding, -, in (0, 1.5].
    slip_ref : float
        Slip ratio at which the friction reaches tanh(1) = 76 % of ``friction``, -, in (0, 1].
    """

    wheel_inertia: float
    rolling_radius: float
    fore_aft_mass: float
    fore_aft_stiffness: float
    fore_aft_damping_ratio: float
    friction: float
    slip_ref: float

    def __post_init__(self):
        for name in ("wheel_inertia", "rolling_radius", "fore_aft_mass", "fore_aft_stiffness"):
            value = getattr(self, name)
            finite = math.isfinite(value) or (name == "fore_aft_stiffness" and value == math.inf)
            if not (finite and value > 0):
                raise SpinUpError(f"{name} = {value!r}: must be a positive finite number"
                                  + (" (or inf: a rigid gear)" if name == "fore_aft_stiffness" else ""))
        if not (math.isfinite(self.fore_aft_damping_ratio) and self.fore_aft_damping_ratio >= 0):
            raise SpinUpError(f"fore_aft_damping_ratio = {self.fore_aft_damping_ratio!r}: must be >= 0")
        if not (math.isfinite(self.friction) and 0 < self.friction <= 1.5):
            raise SpinUpError(f"friction = {self.friction!r}: must be in (0, 1.5]")
        if not (math.isfinite(self.slip_ref) and 0 < self.slip_ref <= 1):
            raise SpinUpError(f"slip_ref = {self.slip_ref!r}: must be in (0, 1]")

    @property
    def flexible(self) -> bool:
        """False for a rigid gear (``fore_aft_stiffness`` infinite: the drag on the gear is the ground's)."""
        return math.isfinite(self.fore_aft_stiffness)

    @property
    def damping(self) -> float:
        """Fore-aft damping, N s/m."""
        return 2.0 * self.fore_aft_damping_ratio * math.sqrt(self.fore_aft_stiffness * self.fore_aft_mass)

    @property
    def spring_back_hz(self) -> float:
        """Hz: the fore-aft frequency once the wheel rolls (its inertia adds I/r^2 to the axle's mass)."""
        mass = self.fore_aft_mass + self.wheel_inertia / self.rolling_radius ** 2
        return math.sqrt(self.fore_aft_stiffness / mass) / (2 * math.pi)


@dataclass
class SpinUpResult:
    """One gear's spin-up and spring-back over a drop.

    Attributes
    ----------
    t : ndarray
        Time, s (the vertical history's samples).
    drag : ndarray
        Fore-aft load the gear puts on the airframe, N, aft +.
    ground_drag : ndarray
        Friction force of the ground on the tires, N, aft +.
    omega : ndarray
        Wheel spin, rad/s.
    slip : ndarray
        Slip ratio, -.
    spin_up_time : float or None
        When the slip ratio first fell to ``slip_ref`` (the wheel rolls), s from the start; None: not in the run.
    peak_aft : float
        Largest aft load on the gear (the spin-up drag peak), N.
    peak_aft_time : float
        Its time, s.
    spring_back : float
        Largest forward load on the gear (the spring-back peak), N, >= 0.
    spring_back_time : float
        Its time, s.
    """

    t: np.ndarray
    drag: np.ndarray
    ground_drag: np.ndarray
    omega: np.ndarray
    slip: np.ndarray
    spin_up_time: float | None
    peak_aft: float
    peak_aft_time: float
    spring_back: float
    spring_back_time: float


def spin_up(gear: SpinUpGear, speed: float, t: np.ndarray, vertical: np.ndarray,
            prerotation: float = 0.0) -> SpinUpResult:
    """Integrate one gear's wheel and fore-aft axle through a landing.

    Parameters
    ----------
    gear : SpinUpGear
        The gear's wheels and fore-aft compliance.
    speed : float
        Landing (ground) speed, m/s, > 0; constant during the impact.
    t : ndarray
        Sample times of the vertical reaction, s, increasing.
    vertical : ndarray
        The gear's vertical ground reaction at ``t``, N, >= 0 (linear between samples).
    prerotation : float
        Wheel spin at touchdown, rad/s, >= 0 and below the rolling spin ``speed / rolling_radius``.

    Returns
    -------
    SpinUpResult
        The drag history, its aft (spin-up) and forward (spring-back) peaks, the spin-up time.

    Examples
    --------
    >>> import numpy as np
    >>> gear = SpinUpGear(5.0, 0.35, 150.0, 2e6, 0.05, 0.8, 0.1)
    >>> t = np.linspace(0.0, 0.3, 601)
    >>> run = spin_up(gear, 80.0, t, np.minimum(t / 0.05, 1.0) * 2e5)
    >>> round(run.spin_up_time, 4), round(run.peak_aft / 1e3)
    (0.0201, 83)
    """
    from scipy.integrate import solve_ivp

    t = np.asarray(t, float)
    vertical = np.asarray(vertical, float)
    if not (math.isfinite(speed) and speed > 0):
        raise SpinUpError(f"landing speed {speed!r} m/s: must be a positive finite number")
    if t.ndim != 1 or len(t) < 2 or t.shape != vertical.shape or not np.all(np.diff(t) > 0):
        raise SpinUpError("the vertical history needs at least two samples at increasing times, one force each")
    if not (np.all(np.isfinite(vertical)) and np.all(vertical >= 0)):
        raise SpinUpError("the vertical reaction must be finite and >= 0 N at every sample")
    rolling = speed / gear.rolling_radius
    if not (math.isfinite(prerotation) and 0 <= prerotation < rolling):
        raise SpinUpError(f"prerotation {prerotation!r} rad/s: must be in [0, {rolling:.4g}) (the rolling spin)")
    inertia, r, m, k = gear.wheel_inertia, gear.rolling_radius, gear.fore_aft_mass, gear.fore_aft_stiffness
    c, mu, s_ref = (gear.damping if gear.flexible else 0.0), gear.friction, gear.slip_ref
    flexible = gear.flexible

    def ground(time, omega, v):
        """Drag of the ground on the tires (N, aft +), its slope in the slip ratio (N) and the slip ratio."""
        slip = (speed - v - omega * r) / speed
        load = mu * float(np.interp(time, t, vertical))
        th = math.tanh(slip / s_ref)
        return load * th, load * (1.0 - th * th) / s_ref, slip

    def rates(time, y):
        drag, _, _ = ground(time, y[0], y[2] if flexible else 0.0)
        if not flexible:
            return [r * drag / inertia]
        return [r * drag / inertia, y[2], (drag - k * y[1] - c * y[2]) / m]

    def jacobian(time, y):
        _, slope, _ = ground(time, y[0], y[2] if flexible else 0.0)
        d_omega, d_v = -slope * r / speed, -slope / speed  # dD/d omega, dD/dv
        if not flexible:
            return [[r * d_omega / inertia]]
        return [[r * d_omega / inertia, 0.0, r * d_v / inertia], [0.0, 0.0, 1.0], [d_omega / m, -k / m, (d_v - c) / m]]

    # before the first contact nothing moves: start there (one sample early); the vertical history is
    # linear between its samples, so a step spans at most MAX_STEP_SAMPLES of them
    first = max(int(np.argmax(vertical > 0)) - 1, 0) if np.any(vertical > 0) else len(t) - 1
    start = [prerotation, 0.0, 0.0] if flexible else [prerotation]
    y = np.tile(np.array(start, float)[:, None], (1, len(t)))
    if first < len(t) - 1:
        sol = solve_ivp(rates, (t[first], t[-1]), start, method=METHOD, t_eval=t[first:], jac=jacobian,
                        max_step=MAX_STEP_SAMPLES * float(np.min(np.diff(t))), rtol=RTOL, atol=ATOL)
        if not sol.success or sol.y.shape[1] != len(t) - first or not np.all(np.isfinite(sol.y)):
            raise SpinUpError(f"the spin-up integration failed at t = {sol.t[-1]:.6g} s: {sol.message}")
        y[:, first:] = sol.y
    omega = y[0]
    x, v = (y[1], y[2]) if flexible else (np.zeros(len(t)), np.zeros(len(t)))
    ground_drag, _, slip = np.array([ground(time, w, u) for time, w, u in zip(t, omega, v)]).T
    drag = k * x + c * v if flexible else ground_drag
    aft, fwd = int(np.argmax(drag)), int(np.argmin(drag))
    return SpinUpResult(t, drag, ground_drag, omega, slip, _first_below(t, slip, s_ref),
                        float(max(drag[aft], 0.0)), float(t[aft]), float(max(-drag[fwd], 0.0)), float(t[fwd]))


def _first_below(t: np.ndarray, slip: np.ndarray, level: float) -> float | None:
    """When ``slip`` first falls through ``level`` (linear between samples), s; None if it never does."""
    below = np.nonzero(slip <= level)[0]
    if not len(below):
        return None
    j = int(below[0])
    if j == 0:
        return float(t[0])
    return float(t[j - 1] + (t[j] - t[j - 1]) * (slip[j - 1] - level) / (slip[j - 1] - slip[j]))


def rigid_spin_up_time(gear: SpinUpGear, speed: float, vertical: float) -> float:
    """Spin-up time of a rigid gear under a constant vertical load, the tanh friction law integrated exactly.

    With ``T = I V / (mu F r^2)`` the slip ratio obeys ``S' = -tanh(S / S_ref) / T``, so it falls from 1
    to ``S_ref`` in ``T S_ref ln(sinh(1 / S_ref) / sinh(1))``; for a small ``S_ref`` that tends to ``T``,
    the spin-up time of a constant drag ``mu F``.

    Parameters
    ----------
    gear : SpinUpGear
        The gear (its fore-aft values are not used).
    speed : float
        Landing speed, m/s, > 0.
    vertical : float
        Constant vertical reaction, N, > 0.

    Returns
    -------
    float
        s from touchdown until the slip ratio is ``slip_ref``.

    Examples
    --------
    >>> gear = SpinUpGear(5.0, 0.35, 150.0, 2e6, 0.05, 0.8, 0.01)
    >>> round(rigid_spin_up_time(gear, 80.0, 2e5), 5)
    0.02024
    """
    T = gear.wheel_inertia * speed / (gear.friction * vertical * gear.rolling_radius ** 2)
    s = gear.slip_ref
    # ln(sinh(1/s)) without overflow: 1/s + ln(1 - exp(-2/s)) - ln 2
    log_sinh = 1.0 / s + math.log1p(-math.exp(-2.0 / s)) - math.log(2.0)
    return T * s * (log_sinh - math.log(math.sinh(1.0)))
