"""The force element laws in plain numpy, written apart from the compiled ones (sim.force_elements).

The reference solvers (:mod:`sim.reference`) integrate the models with these, so
that an agreement with the compiled core checks the element laws too, not only
the integrator.  The static laws (the elements at rest) and their tangents are
what the static equilibrium and the linearisation use (:mod:`sim.equilibrium`,
:mod:`sim.linear`).

Every law takes the stroke ``s`` (m, extension positive) and its rate ``sd``
(m/s) and returns the force ``F`` in the equations' convention (+F on the bottom
end, -F on the top: a strut or tire pushing its ends apart has F < 0).  Element
parameters are the dataclasses of :mod:`sim.force_elements` and
:class:`sim.mr_damper.MRDamperParams`.
"""

from __future__ import annotations

import numpy as np

from .force_elements import GasSpringParams, MRStrutParams, OleoParams, TireParams
from .mr_damper import MRDamperParams


def bouc_wen(p: MRDamperParams, x, xd, y, z, u):
    """Eqs (1)-(5), erratum 2.1: rates of y and z and the force (unscaled), vectorised."""
    alpha = p.alpha_a + p.alpha_b * u
    c0 = p.c0a + p.c0b * u
    c1 = p.c1a + p.c1b * u
    yd = (alpha * z + c0 * xd + p.k0 * (x - y)) / (c0 + c1)
    rel = xd - yd
    zd = -p.gamma * np.abs(rel) * np.abs(z) ** (p.n - 1) * z - p.beta * rel * np.abs(z) ** p.n + p.A * rel
    return yd, zd, c1 * yd + p.k1 * (x - p.x0)


def tire_elastic(p: TireParams, d):
    """The tire's loading curve P_el (N) at penetration d >= 0 and its slope (N/m): linear, table or Smiley-Horne."""
    d = np.asarray(d, float)
    if p.force_table is not None:
        x, y = np.asarray(p.force_table.deflection), np.asarray(p.force_table.force)
        slopes = np.diff(y) / np.diff(x)
        k = np.clip(np.searchsorted(x, d, side="right") - 1, 0, len(x) - 2)  # beyond the last point: its last slope
        return y[k] + slopes[k] * (d - x[k]), slopes[k]
    if p.smiley_horne is not None:
        sh = p.smiley_horne
        w, cz = sh.section_width, sh.vertical_force_coefficient
        a = 2.4 * (sh.pressure + 0.08 * sh.rated_pressure) * w * np.sqrt(w * sh.diameter)
        decay = np.exp(-0.6 * d / (w * cz))
        return a * (d / w - cz * (1.0 - decay)), a / w * (1.0 - 0.6 * decay)  # d/dd of cz (1 - decay) is 0.6 decay / w
    return p.stiffness * d, np.full_like(d, p.stiffness)


def tire_energy(p: TireParams, d):
    """Energy (J) stored in the loading curve at penetration d >= 0: its integral from 0 (trapezoids, closed forms)."""
    d = np.asarray(d, float)
    if p.force_table is not None:
        x, y = np.asarray(p.force_table.deflection), np.asarray(p.force_table.force)
        cumulative = np.concatenate([[0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(x))])
        k = np.clip(np.searchsorted(x, d, side="right") - 1, 0, len(x) - 2)
        force, _ = tire_elastic(p, d)
        return cumulative[k] + 0.5 * (y[k] + force) * (d - x[k])
    if p.smiley_horne is not None:
        sh = p.smiley_horne
        w, cz = sh.section_width, sh.vertical_force_coefficient
        a = 2.4 * (sh.pressure + 0.08 * sh.rated_pressure) * w * np.sqrt(w * sh.diameter)
        u = d / w
        return a * w * (u * u / 2.0 - cz * u + cz * cz / 0.6 * (1.0 - np.exp(-0.6 * u / cz)))
    return 0.5 * p.stiffness * d * d


def tire(p: TireParams, s, sd):
    """P = max(0, P_el(d) (1 - psi w(d')) + c d') while the penetration d = -s > 0 (or d = 0 with d' > 0), else 0;
    F = -P.

    w = tanh^2(d' / v_h) while unloading (d' < 0), 0 while loading (sim.force_elements).
    """
    d, dd = -np.asarray(s, float), -np.asarray(sd, float)
    elastic, _ = tire_elastic(p, np.maximum(d, 0.0))
    unloading = np.where(dd < 0, np.tanh(dd / p.hysteresis_velocity) ** 2, 0.0)
    touching = (d > 0) | ((d == 0) & (dd > 0))  # at d = 0 moving in: the right limit, as sim.force_elements
    push = np.where(touching, np.maximum(0.0, elastic * (1.0 - p.loss_factor * unloading) + p.damping * dd), 0.0)
    return -push


def gas_force(p: GasSpringParams, c):
    """The gas spring's push (N) at compression c (m): p0 A (V0 / (V0 - A c))^n - p_atm A, or its tangent at c = 0."""
    c = np.asarray(c, float)
    absolute = p.gas_pressure * p.piston_area
    outside = p.atmospheric_pressure * p.piston_area
    if p.gas_law == "linear":
        return absolute * (1.0 + p.polytropic_index * p.piston_area * c / p.gas_volume) - outside
    return absolute * (p.gas_volume / (p.gas_volume - p.piston_area * c)) ** p.polytropic_index - outside


def gas_stiffness(p: GasSpringParams, c):
    """d(gas push)/dc, N/m."""
    c = np.asarray(c, float)
    absolute = p.gas_pressure * p.piston_area
    if p.gas_law == "linear":
        return np.full_like(c, absolute * p.polytropic_index * p.piston_area / p.gas_volume)
    volume = p.gas_volume - p.piston_area * c
    return p.polytropic_index * p.piston_area * absolute * (p.gas_volume / volume) ** p.polytropic_index / volume


def gas_energy(p: GasSpringParams, c):
    """Energy (J) stored in the gas spring from full extension: the integral of gas_force from 0 to c."""
    c = np.asarray(c, float)
    absolute = p.gas_pressure * p.piston_area
    outside = p.atmospheric_pressure * p.piston_area * c
    if p.gas_law == "linear":
        return absolute * c + 0.5 * absolute * p.polytropic_index * p.piston_area / p.gas_volume * c * c - outside
    volume = p.gas_volume - p.piston_area * c
    n = p.polytropic_index
    if n == 1.0:
        return p.gas_pressure * p.gas_volume * np.log(p.gas_volume / volume) - outside
    return p.gas_pressure * p.gas_volume ** n * (volume ** (1 - n) - p.gas_volume ** (1 - n)) / (n - 1) - outside


def stop_force(p: GasSpringParams, c):
    """The end stops' push (N): k_stop beyond full compression and beyond full extension."""
    c = np.asarray(c, float)
    return np.where(c > p.stroke_max, p.stop_stiffness * (c - p.stroke_max), np.where(c < 0, p.stop_stiffness * c, 0.0))


def stop_stiffness(p: GasSpringParams, c):
    c = np.asarray(c, float)
    return np.where((c > p.stroke_max) | (c < 0), p.stop_stiffness, 0.0)


def friction(p: GasSpringParams, cd):
    """Seal and bearing friction F_fric tanh(c' / v_f), N."""
    return p.friction_force * np.tanh(np.asarray(cd, float) / p.friction_velocity)


def orifice_coefficients(p: OleoParams, c):
    """The orifice law's coefficients (N s^2/m^2) at compression c: (compression, recoil).

    Compression: rho A_h^3 / (2 Cd^2 A_n^2) with the net area A_n = Ao - A_pin(c) (np.interp holds the
    pin's end values beyond its table); recoil: its own orifice's, else the compression one's.
    """
    c = np.asarray(c, float)
    pin = 0.0 if p.metering_pin is None else np.interp(c, p.metering_pin.stroke, p.metering_pin.pin_area)
    a_h = p.piston_area if p.hydraulic_area is None else p.hydraulic_area
    compression = p.oil_density * a_h ** 3 / (2.0 * p.discharge_coefficient ** 2 * (p.orifice_area - pin) ** 2)
    if p.recoil_orifice_area is None:
        return compression, compression
    a_r = a_h if p.recoil_area is None else p.recoil_area
    cd_r = p.discharge_coefficient if p.recoil_discharge_coefficient is None else p.recoil_discharge_coefficient
    return compression, np.full_like(c, p.oil_density * a_r ** 3 / (2.0 * cd_r ** 2 * p.recoil_orifice_area ** 2))


def oleo(p: OleoParams, s, sd):
    """Gas spring, stops, the orifices C c'|c'| and friction; F = -P."""
    c, cd = -np.asarray(s, float), -np.asarray(sd, float)
    compression, recoil = orifice_coefficients(p, c)
    hydraulic = np.where(cd >= 0, compression, recoil) * cd * np.abs(cd)
    return -(gas_force(p, c) + stop_force(p, c) + hydraulic + friction(p, cd))


def mr_strut(p: MRStrutParams, s, sd, y, z, u):
    """Gas spring, stops and friction with an MR valve: (F, ydot, zdot)."""
    c = -np.asarray(s, float)
    yd, zd, f = bouc_wen(p.valve, s, sd, y, z, u)
    return -(gas_force(p, c) + stop_force(p, c) + friction(p, -np.asarray(sd, float)) - f), yd, zd


def mr_damper(p: MRDamperParams, scale: float, s, sd, y, z, u):
    """The paper's damper times its gear force scaling: (F, ydot, zdot)."""
    yd, zd, f = bouc_wen(p, s, sd, y, z, u)
    return scale * f, yd, zd


# ------------------------------------------------------------------ at rest

def static_force(kind: str, p, s, scale: float = 1.0, damper: MRDamperParams | None = None):
    """F (N) of an element at rest at stroke s: zero rates (no orifice flow, no friction), a tire on its loading
    curve, an MR valve's Bouc-Wen element relaxed (z = 0, y = s)."""
    s = np.asarray(s, float)
    c = -s
    if kind == "tire":
        return -np.where(c > 0, tire_elastic(p, np.maximum(c, 0.0))[0], 0.0)
    if kind == "oleo":
        return -(gas_force(p, c) + stop_force(p, c))
    if kind == "mr_strut":
        return -(gas_force(p, c) + stop_force(p, c) - p.valve.k1 * (s - p.valve.x0))
    return scale * damper.k1 * (s - damper.x0)


def static_stiffness(kind: str, p, s, scale: float = 1.0, damper: MRDamperParams | None = None):
    """dF/ds (N/m) of an element at rest at stroke s (the tangent the linearisation uses)."""
    s = np.asarray(s, float)
    c = -s
    if kind == "tire":
        return np.where(c > 0, tire_elastic(p, np.maximum(c, 0.0))[1], 0.0)
    if kind == "oleo":
        return gas_stiffness(p, c) + stop_stiffness(p, c)
    if kind == "mr_strut":
        return gas_stiffness(p, c) + stop_stiffness(p, c) + p.valve.k1
    return np.full_like(s, scale * damper.k1)


def static_damping(kind: str, p, s):
    """dF/dsd (N s/m) at rest: a tire in contact damps with c_t (its hysteresis switch is flat at rest); an
    orifice's quadratic law has none at rest; a strut's friction F_fric tanh(c' / v_f) has F_fric / v_f."""
    s = np.asarray(s, float)
    if kind == "tire":
        return np.where(-s > 0, p.damping, 0.0)
    if kind in ("oleo", "mr_strut"):
        return np.full_like(s, p.friction_force / p.friction_velocity)
    return np.zeros_like(s)


def static_energy(kind: str, p, s, scale: float = 1.0, damper: MRDamperParams | None = None):
    """Energy (J) stored in an element at rest at stroke s, from full extension (the equilibrium's potential)."""
    s = np.asarray(s, float)
    c = -s
    if kind == "tire":
        return np.where(c > 0, tire_energy(p, np.maximum(c, 0.0)), 0.0)
    if kind in ("oleo", "mr_strut"):
        over = np.where(c > p.stroke_max, c - p.stroke_max, np.where(c < 0, c, 0.0))
        stored = gas_energy(p, c) + 0.5 * p.stop_stiffness * over * over
        if kind == "mr_strut":
            stored = stored + 0.5 * p.valve.k1 * (s - p.valve.x0) ** 2
        return stored
    return 0.5 * scale * damper.k1 * (s - damper.x0) ** 2
