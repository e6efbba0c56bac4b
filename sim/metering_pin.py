"""Size a metering pin: the orifice area over the stroke that gives a constant strut force in a design drop.

The classic way a passive oleo-pneumatic strut reaches efficiencies of 0.8-0.9 is a pin
whose cross-section closes the orifice as the strut compresses, so that the hydraulic
force grows as the sink speed falls.  For a design drop of a mass ``m`` at sink speed
``v0`` with lift factor ``L``, a strut force held at

    F* = m v0^2 / (2 s_d) + m g (1 - L)

stops the mass in the design stroke ``s_d`` (the tire's share of the energy is left
out, so the strut is sized on the safe side).  The mass then decelerates uniformly,

    v(c)^2 = v0^2 - 2 (F* / m - g (1 - L)) c,

and the orifice passes the oil at the hydraulic force that is left after the gas
spring and friction, ``F_h(c) = F* - F_gas(c) - F_fric``:

    A_net(c) = A_h^(3/2) v(c) sqrt(rho / (2 Cd^2 F_h(c))),

from ``F_h = rho A_h^3 c'^2 / (2 Cd^2 A_net^2)`` (the oleo law of sim.force_elements).
The pin's area is the orifice's less ``A_net``, kept within ``[0, (1 - open) A_o]``
so that some area always stays open.

Examples
--------
>>> from mrgear.sim.force_elements import OleoParams
>>> strut = OleoParams(piston_area=0.0113, gas_pressure=2.5e6, gas_volume=3e-3, polytropic_index=1.1,
...                    stroke_max=0.25, stop_stiffness=5e7, oil_density=850.0, discharge_coefficient=0.7,
...                    orifice_area=4e-4)
>>> pin = design(strut, mass=7000.0, sink=3.05, lift_factor=1.0, g=9.81)
>>> round(pin.force / 1e3, 1), len(pin.stroke)
(153.2, 11)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import MrgearError
from .force_elements import MeteringPin, OleoParams

#: The fraction of the design stroke a pin is sized to use (the rest is the margin to the bottom stop).
DESIGN_STROKE_FRACTION = 0.85
#: The fraction of the orifice a pin always leaves open.
OPEN_FRACTION = 0.05
#: How much of each refinement a drop's new pin takes (the rest is the previous pin's): a full step overshoots.
RELAXATION = 0.5


class PinDesignError(MrgearError, ValueError):
    """A metering pin that cannot be sized as asked; the message says why."""


@dataclass(frozen=True)
class PinDesign:
    """A sized pin: its table (sim.force_elements.MeteringPin), the design force and stroke."""

    stroke: tuple[float, ...]   # m, compression
    pin_area: tuple[float, ...]  # m^2
    force: float                # N, the constant strut force F* it is sized for
    design_stroke: float        # m, s_d

    @property
    def pin(self) -> MeteringPin:
        return MeteringPin(self.stroke, self.pin_area)


def _gas_force(strut: OleoParams, c: np.ndarray) -> np.ndarray:
    from .reference_elements import gas_force

    return np.asarray(gas_force(strut, c), float)


def design(strut: OleoParams, mass: float, sink: float, lift_factor: float, g: float,
           design_stroke: float | None = None, points: int = 11) -> PinDesign:
    """The metering pin of ``strut`` for a drop of ``mass`` (kg) at ``sink`` (m/s) with ``lift_factor``.

    Parameters
    ----------
    strut : OleoParams
        The strut (its gas spring, friction, hydraulic area, orifice area, oil and Cd).
    mass : float
        kg, the mass the strut stops (e.g. the gear's share of the design landing weight).
    sink : float
        m/s, the design sink speed (CS/FAR 25.473: 3.05 m/s).
    lift_factor : float
        Lift over weight during the impact, in [0, 1].
    g : float
        m/s^2.
    design_stroke : float, optional
        m, the stroke the design drop uses (default: ``DESIGN_STROKE_FRACTION`` of ``stroke_max``).
    points : int
        Table points over ``[0, design_stroke]``; beyond it the pin keeps its last area.

    Returns
    -------
    PinDesign
    """
    for value, what in ((mass, "mass"), (sink, "sink"), (g, "g")):
        if not (np.isfinite(value) and value > 0):
            raise PinDesignError(f"pin design: {what} = {value!r}: must be a positive finite number")
    if not 0.0 <= lift_factor <= 1.0:
        raise PinDesignError(f"pin design: lift factor {lift_factor!r}: must be in [0, 1]")
    s_d = DESIGN_STROKE_FRACTION * strut.stroke_max if design_stroke is None else float(design_stroke)
    if not 0.0 < s_d <= strut.stroke_max:
        raise PinDesignError(f"pin design: design stroke {s_d!r} m: must be in (0, stroke_max = {strut.stroke_max}] m")
    net_g = g * (1.0 - lift_factor)
    force = mass * sink ** 2 / (2.0 * s_d) + mass * net_g
    c = np.linspace(0.0, s_d, points)
    speed = np.sqrt(np.maximum(sink ** 2 - 2.0 * (force / mass - net_g) * c, 0.0))
    hydraulic = force - _gas_force(strut, c) - strut.friction_force
    if hydraulic[0] <= 0:
        raise PinDesignError(f"pin design: the gas preload ({_gas_force(strut, np.array(0.0)):.4g} N) exceeds the "
                             f"design force {force:.4g} N: nothing is left for the orifice")
    net = _net_area(strut, c, speed, force)
    if net[0] > strut.orifice_area:
        raise PinDesignError(f"pin design: the orifice ({strut.orifice_area:.4g} m^2) is smaller than the design drop "
                             f"needs at touchdown ({net[0]:.4g} m^2): give a larger orifice_area")
    area = np.clip(strut.orifice_area - net, 0.0, (1.0 - OPEN_FRACTION) * strut.orifice_area)
    return PinDesign(tuple(float(x) for x in c), tuple(float(a) for a in area), float(force), float(s_d))


def _net_area(strut: OleoParams, c: np.ndarray, rate: np.ndarray, force: float) -> np.ndarray:
    """The open orifice area (m^2) that passes the oil at ``rate`` (m/s) with the hydraulic force ``force`` less the
    gas spring and friction at compression ``c``; infinite where the gas spring alone exceeds ``force``."""
    hydraulic = force - _gas_force(strut, c) - strut.friction_force
    with np.errstate(divide="ignore"):
        return np.where(hydraulic > 0, strut.hydraulic ** 1.5 * np.maximum(rate, 0.0) * np.sqrt(
            strut.oil_density / (2.0 * strut.discharge_coefficient ** 2 * np.maximum(hydraulic, 1e-300))), np.inf)


def with_pins(params, pins: dict[str, PinDesign]):
    """``params`` with each named strut's metering pin replaced (sim.parameters.ModelParameters)."""
    from dataclasses import replace

    elements = dict(params.elements)
    for name, pin in pins.items():
        elements[name] = replace(elements[name], metering_pin=pin.pin)
    return replace(params, elements=elements)


def size_in_drops(params, case, iterations: int = 6, points: int = 11) -> dict[str, PinDesign]:
    """A pin for every oleo strut of ``params``' model, refined in drops of the model itself.

    Each strut starts from :func:`design` for the mass its static load stands for
    (its share of the weight at rest without lift) at the case's sink speed.  Then,
    ``iterations`` times, the model drops (``case``: a sim.drop.DropCase) with the
    current pins, and each pin's open area is set again from the compression rate the
    strut really had at each compression (the tire and the airframe take their share,
    so it is not the closed form's) for the force that would absorb the strut's work
    of that drop in the design stroke.

    Parameters
    ----------
    params : sim.parameters.ModelParameters
        A drop model with ``oleo`` struts.
    case : sim.drop.DropCase
        The design drop (CS/FAR 25.473: 3.05 m/s, lift equal to weight).
    iterations : int
        Drops run to refine the pins.
    points : int
        Table points of each pin.

    Returns
    -------
    dict
        ``{strut name: PinDesign}``.
    """
    from . import drop as D
    from .equilibrium import at_rest

    model = params.numeric()
    struts = [model.forces[i] for i in model.of_kind("oleo")]
    if not struts:
        raise PinDesignError(f"model '{params.model}' has no oleo strut to size a metering pin for")
    g = model.gravity_g
    lift = model.lift_factor if case.lift is None else case.lift
    grounded = D.setup(params, 0.0).params if model.lift_factor else params  # the static load without lift
    rest = at_rest(grounded, grounded.numeric())
    pins = {}
    for name in struts:
        share = -float(rest.forces[model.forces.index(name)]) / g  # kg: a strut carrying weight pushes (F < 0)
        pins[name] = design(params.elements[name], share, case.sink, lift, g, points=points)
    best, best_score = dict(pins), -np.inf
    for iteration in range(iterations + 1):
        setup = D.setup(with_pins(params, pins), case.lift)
        [result] = D.run_drops(setup, [case], [D.law("passive", setup)], duration=1.0)
        score = min(_efficiency(result, name) for name in struts)
        if score > best_score:  # the refinement wanders near its optimum: keep the best pins it met
            best, best_score = dict(pins), score
        if iteration == iterations:
            break
        for name in struts:
            pins[name] = _refined(params.elements[name], pins[name], result, name)
    return best


def _efficiency(result, name: str) -> float:
    """Work over (peak push x deepest compression) of strut ``name`` in a drop, to its deepest compression."""
    c, push = result[f"compression_{name}"], result[f"push_{name}"]
    deepest = int(np.argmax(c))
    work = float(np.trapezoid(push[: deepest + 1], c[: deepest + 1]))
    return work / (float(np.max(push)) * float(c[deepest])) if c[deepest] > 0 else 0.0


def _refined(strut: OleoParams, pin: PinDesign, result, name: str) -> PinDesign:
    """``pin`` set again from the compression rate strut ``name`` had in ``result`` at each of its table points, for
    the force that absorbs that drop's strut work in the design stroke (half a step: :data:`RELAXATION`)."""
    c, rate = result[f"compression_{name}"], -result[f"stroke_rate_{name}"]
    deepest = int(np.argmax(c))
    work = float(np.trapezoid(result[f"push_{name}"][: deepest + 1], c[: deepest + 1]))
    stroke = np.asarray(pin.stroke)
    rising = np.maximum.accumulate(c[: deepest + 1])  # the compression on the way down, before its peak
    at = np.interp(stroke, rising, rate[: deepest + 1], right=0.0)
    net = _net_area(strut, stroke, at, work / pin.design_stroke)
    area = np.clip(strut.orifice_area - net, 0.0, (1.0 - OPEN_FRACTION) * strut.orifice_area)
    area = RELAXATION * area + (1.0 - RELAXATION) * np.asarray(pin.pin_area)
    return PinDesign(pin.stroke, tuple(float(a) for a in area), work / pin.design_stroke, pin.design_stroke)


__all__ = ["design", "size_in_drops", "with_pins", "PinDesign", "PinDesignError", "DESIGN_STROKE_FRACTION",
           "OPEN_FRACTION"]
