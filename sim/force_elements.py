"""Touchdown force elements: tires that leave the ground, oleo-pneumatic and MR struts.

Each element acts between its ``top`` and ``bottom`` endpoints like the paper's
MR damper (stroke ``s = top - bottom``, extension positive; the kernel's force
``F`` acts +F on the bottom and -F on the top, so a strut *pushing* the masses
apart with ``P`` has ``F = -P``; paper.md §3).  With the compression ``c = -s``
(0 at full extension, positive in compression):

* **tire** (``d = c`` is the penetration of the ground)::

      P = max(0, P_el(d) (1 - psi w(d')) + c_t d')   while d > 0,   else 0
      P_el(d) = k_t d                      linear (the default)
              | the [force_table]          piecewise linear, extended beyond its last point with its last slope
              | Smiley-Horne eq. 24        2.4 (p + 0.08 p_r) w sqrt(w D) [d/w - C_z (1 - exp(-0.6 d / (w C_z)))]
      w(d') = tanh^2(d' / v_h) while unloading (d' < 0), 0 while loading

  ``P_el`` is the loading (elastic) curve; ``psi``, the loss factor in [0, 1), is the
  fraction of the loading work a load-unload cycle does not give back: unloading
  follows ``(1 - psi) P_el`` once ``|d'| >> v_h``, so a cycle 0 -> d_max -> 0 returns
  ``(1 - psi)`` of the energy ``E_el(d_max)`` it stored and dissipates ``psi E_el``
  (tests/struts_test.py proves it).  ``tanh^2`` makes the switch between the branches
  smooth (its slope is continuous at d' = 0) over the velocity ``v_h``.  For a one-sided
  cycle the classical structural loss factor (dissipated / (2 pi max stored)) is
  ``psi / (2 pi)``.  Caveat: the law has no memory, so a small reversal around a
  loaded state also switches branch: it damps like a friction of ``psi P_el / 2``.

* **oleo** (oleo-pneumatic strut, after Milwitzky & Cook, NACA Report 1154)::

      P = F_gas + F_stop + F_h + F_f
      F_gas  = p0 A (V0 / (V0 - A c))^n - p_atm A      polytropic gas on the pneumatic area A
      F_stop = k_stop (c - c_max) beyond full compression, k_stop c beyond full extension
      F_h    = C(c, sign c') c' |c'|                     quadratic orifice
               compression: C = rho A_h^3 / (2 Cd^2 A_n(c)^2),  A_n(c) = Ao - A_pin(c) (metering pin)
               recoil:      C = rho A_r^3 / (2 Cd_r^2 A_ro^2) with its own orifice (a check valve closes
                            the compression path), else the compression orifice's
      F_f    = F_fric tanh(c' / v_f)                      seal and bearing friction

  ``A_h`` is the hydraulic area (default ``A``), ``A_pin`` the metering pin's area
  interpolated linearly in its table of compression (held at its end values outside
  it); without a pin ``C_h = rho A_h^3 / (2 Cd^2 Ao^2)`` as before.  The friction is
  the fit (seal) friction of NASA TM X-3561's ACOLAG model smoothed as it is there,
  ``tanh(a U)``; its binding term ``C_f |D| (1 + 2 l_D / l_1)`` needs the drag load D
  at the hub, which an element that sees only its own stroke does not have (no
  shipped model carries drag), so it is not modelled: in a vertical drop D = 0.

* **mr_strut**: the oleo's gas spring, stops and friction in parallel with an MR valve,
  the modified Bouc-Wen damper of eqs (1)-(6) with its voltage filter (its own
  parameter table, :class:`sim.parameters.MRDamperParams`).

Parameter values live in the parameter file's ``[element.<name>]`` table
(:func:`element_params`); the compiled code reads them from one row per element
(:func:`element_row`).  Energies (``stored``, ``dissipated``) are what the drop
kernels' energy balance adds up (:mod:`sim.core`): gas, stops and the tire's elastic
curve store, the orifice, the friction, the tire's damping and hysteresis dissipate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np
from numba import njit

from .errors import MrgearError
from .mr_damper import DAMPER_LENGTH, K0, K1, X0, bouc_wen

# Kind codes in the compiled code (derive.description.FORCE_KINDS order).
MR_DAMPER, TIRE, OLEO, MR_STRUT = 0, 1, 2, 3
KIND_CODES = {"mr_damper": MR_DAMPER, "tire": TIRE, "oleo": OLEO, "mr_strut": MR_STRUT}
# A tire's elastic curve in the compiled code.
TIRE_LINEAR, TIRE_TABLE, TIRE_SMILEY_HORNE = 0, 1, 2
#: points of a table (a tire's force-deflection curve, a metering pin) the compiled row holds
MAX_TABLE_POINTS = 32
#: m/s: the velocities the smoothed switches take when a file gives none (assumed: a small fraction of
#: the strokes' rates in a landing, 0.3-3 m/s; NASA TM X-3561 does not give its tanh constant)
DEFAULT_FRICTION_VELOCITY = 0.01
DEFAULT_HYSTERESIS_VELOCITY = 0.01

# Row layout of one element's parameters in the compiled code.
KIND = 0
T_K, T_C = 1, 2                                      # tire: k_t (for a curve: its largest slope), c_t
T_LAW, T_LOSS, T_VH, T_SH_A, T_SH_W, T_SH_CZ = 3, 4, 5, 6, 7, 8   # curve, psi, v_h, Smiley-Horne
AREA, P0, V0, N_POLY, C_MAX, K_STOP, C_H, LINEAR = 1, 2, 3, 4, 5, 6, 7, 8   # struts
VALVE = 9                                            # DAMPER_LENGTH Bouc-Wen parameters (MRDamperParams order)
SCALE = VALVE + DAMPER_LENGTH                                   # ride MR damper: force scaling
P_ATM = SCALE + 1                                    # struts: atmospheric pressure
F_FRIC, V_FRIC = SCALE + 2, SCALE + 3                # friction force and its velocity
C_PIN, A_ORIFICE = SCALE + 4, SCALE + 5              # rho A_h^3 / (2 Cd^2) and Ao (with a metering pin)
RECOIL, C_REC = SCALE + 6, SCALE + 7                 # 1: recoil through its own orifice, coefficient C_REC
TAB_N = SCALE + 8                                    # points of the table (0: none), then x and y
TAB_X = TAB_N + 1
TAB_Y = TAB_X + MAX_TABLE_POINTS
ROW_LENGTH = TAB_Y + MAX_TABLE_POINTS


class ElementParameterError(MrgearError, ValueError):
    """An [element.<name>] table is malformed; the message names file, element, key and value."""


@dataclass(frozen=True)
class TireForceTable:
    """A tire's loading curve, measured: force (N) at each deflection (m), linear between them.

    The first point is (0, 0); deflection and force increase strictly; beyond the last
    point the curve goes on with its last slope.
    """

    deflection: tuple[float, ...]
    force: tuple[float, ...]


@dataclass(frozen=True)
class SmileyHorneTire:
    """Smiley & Horne (NASA TR R-64, 1960) eq. 24, as quoted in the literature (the primary not read):

    ``P_el = 2.4 (p + 0.08 p_r) w sqrt(w D) [d/w - C_z (1 - exp(-0.6 (d/w) / C_z))]``.

    Attributes
    ----------
    section_width : w, m (maximum width of the undeflected tire)
    diameter : D, m (unloaded outside diameter)
    pressure : p, Pa (inflation pressure)
    rated_pressure : p_r, Pa
    vertical_force_coefficient : C_z, - (0.02 type I, 0.03 types III and VII)
    """

    section_width: float
    diameter: float
    pressure: float
    rated_pressure: float
    vertical_force_coefficient: float

    @property
    def coefficient(self) -> float:
        """2.4 (p + 0.08 p_r) w sqrt(w D), N: the force per unit d/w at large deflection."""
        w = self.section_width
        return 2.4 * (self.pressure + 0.08 * self.rated_pressure) * w * math.sqrt(w * self.diameter)

    @property
    def largest_slope(self) -> float:
        """N/m: the slope the curve tends to at large deflection (its largest)."""
        return self.coefficient / self.section_width


@dataclass(frozen=True)
class TireParams:
    """A tire that can leave the ground.

    Attributes
    ----------
    stiffness : k_t, N/m, of the linear law (0 when a curve is given)
    damping : c_t, N s/m (viscous, on top of the curve)
    loss_factor : psi, -, in [0, 1): the fraction of the loading work a load-unload cycle dissipates
    hysteresis_velocity : v_h, m/s: the rate over which unloading switches to (1 - psi) P_el
    force_table : the measured loading curve, or None
    smiley_horne : the Smiley-Horne curve, or None (at most one of the two)
    """

    stiffness: float = 0.0
    damping: float = 0.0
    loss_factor: float = 0.0
    hysteresis_velocity: float = DEFAULT_HYSTERESIS_VELOCITY
    force_table: TireForceTable | None = None
    smiley_horne: SmileyHorneTire | None = None

    @property
    def largest_slope(self) -> float:
        """N/m: the stiffest the elastic curve gets (what a step must resolve)."""
        if self.force_table is not None:
            d, f = np.asarray(self.force_table.deflection), np.asarray(self.force_table.force)
            return float(np.max(np.diff(f) / np.diff(d)))
        if self.smiley_horne is not None:
            return self.smiley_horne.largest_slope
        return self.stiffness


@dataclass(frozen=True)
class MeteringPin:
    """A metering pin: its cross-section area (m^2) in the orifice at each compression (m), linear between them."""

    stroke: tuple[float, ...]
    pin_area: tuple[float, ...]


@dataclass(frozen=True)
class GasSpringParams:
    """Gas spring, end stops and friction of a strut.

    Attributes
    ----------
    piston_area : A, m^2: the pneumatic area (the gas volume changes by A per metre of stroke)
    gas_pressure : p0, Pa, at full extension (absolute when atmospheric_pressure is given)
    gas_volume : V0, m^3, at full extension
    polytropic_index : n, - (1 isothermal ... 1.4 adiabatic)
    stroke_max : c_max, m (full compression)
    stop_stiffness : k_stop, N/m (both end stops)
    gas_law : "polytropic", or "linear" (the tangent at full extension,
        p0 A (1 + n A c / V0): the closed-form checks use it)
    atmospheric_pressure : p_atm, Pa, outside the strut (0: p0 is a gauge pressure)
    friction_force : F_fric, N, seal and bearing (fit) friction
    friction_velocity : v_f, m/s, of its tanh(c' / v_f)
    """

    piston_area: float
    gas_pressure: float
    gas_volume: float
    polytropic_index: float
    stroke_max: float
    stop_stiffness: float
    gas_law: str = "polytropic"
    atmospheric_pressure: float = 0.0
    friction_force: float = 0.0
    friction_velocity: float = DEFAULT_FRICTION_VELOCITY

    @property
    def preload(self) -> float:
        """(p0 - p_atm) A, N: the gas force at full extension."""
        return (self.gas_pressure - self.atmospheric_pressure) * self.piston_area

    @property
    def initial_compression(self) -> float:
        """c(0) = -(p0 - p_atm) A / k_stop, m: the top stop balancing the gas preload."""
        return -self.preload / self.stop_stiffness

    def static_compression(self, load: float) -> float:
        """The compression (m) at which the gas spring alone carries ``load`` (N)."""
        absolute = self.gas_pressure * self.piston_area
        outside = self.atmospheric_pressure * self.piston_area
        if self.gas_law == "linear":
            return (load - self.preload) * self.gas_volume / (self.polytropic_index * absolute * self.piston_area)
        return self.gas_volume / self.piston_area * (
            1.0 - (absolute / (load + outside)) ** (1.0 / self.polytropic_index))


@dataclass(frozen=True, kw_only=True)
class OleoParams(GasSpringParams):
    """Oleo-pneumatic strut: gas spring, stops, friction, a compression orifice (with a metering pin) and a recoil one.

    Attributes (besides :class:`GasSpringParams`)
    ----------
    oil_density : rho, kg/m^3
    discharge_coefficient : Cd, - (compression orifice)
    orifice_area : Ao, m^2 (the compression orifice, without the pin)
    hydraulic_area : A_h, m^2, the area that pushes oil through the orifice (None: piston_area)
    recoil_orifice_area : A_ro, m^2, the recoil orifice (None: recoil through the compression orifice)
    recoil_area : A_r, m^2, the area that pushes oil through it (None: the hydraulic area)
    recoil_discharge_coefficient : Cd_r, - (None: Cd)
    metering_pin : the pin's area by compression, or None
    """

    oil_density: float
    discharge_coefficient: float
    orifice_area: float
    hydraulic_area: float | None = None
    recoil_orifice_area: float | None = None
    recoil_area: float | None = None
    recoil_discharge_coefficient: float | None = None
    metering_pin: MeteringPin | None = None

    @property
    def hydraulic(self) -> float:
        """A_h, m^2."""
        return self.piston_area if self.hydraulic_area is None else self.hydraulic_area

    @property
    def pin_coefficient(self) -> float:
        """rho A_h^3 / (2 Cd^2), N s^2: the compression coefficient times the net orifice area squared."""
        return self.oil_density * self.hydraulic ** 3 / (2.0 * self.discharge_coefficient ** 2)

    @property
    def orifice_coefficient(self) -> float:
        """C_h = rho A_h^3 / (2 Cd^2 Ao^2), N s^2/m^2: compression without a pin."""
        return self.oil_density * self.hydraulic ** 3 / (
            2.0 * self.discharge_coefficient ** 2 * self.orifice_area ** 2)

    @property
    def recoil_coefficient(self) -> float | None:
        """rho A_r^3 / (2 Cd_r^2 A_ro^2), N s^2/m^2, or None (recoil through the compression orifice)."""
        if self.recoil_orifice_area is None:
            return None
        area = self.hydraulic if self.recoil_area is None else self.recoil_area
        cd = self.discharge_coefficient if self.recoil_discharge_coefficient is None else \
            self.recoil_discharge_coefficient
        return self.oil_density * area ** 3 / (2.0 * cd ** 2 * self.recoil_orifice_area ** 2)


@dataclass(frozen=True, kw_only=True)
class MRStrutParams(GasSpringParams):
    """MR strut: gas spring, stops and friction with an MR valve (``valve``: sim.parameters.MRDamperParams)."""

    valve: object


# ------------------------------------------------------------------ reading [element.<name>]

REQUIRED = "required"


@dataclass(frozen=True)
class _Key:
    """One scalar key: its rule, and the value taken when the file omits it (REQUIRED: it may not; None: no term)."""

    rule: str       # "positive", "nonnegative", "fraction" ([0, 1)), "coefficient" ((0, 1])
    default: object = REQUIRED


_RULES = {"positive": ("> 0", lambda v: v > 0), "nonnegative": (">= 0", lambda v: v >= 0),
          "fraction": ("in [0, 1)", lambda v: 0 <= v < 1), "coefficient": ("in (0, 1]", lambda v: 0 < v <= 1)}
_GAS = {"piston_area": _Key("positive"), "gas_pressure": _Key("positive"), "gas_volume": _Key("positive"),
        "polytropic_index": _Key("positive"), "stroke_max": _Key("positive"), "stop_stiffness": _Key("positive"),
        "atmospheric_pressure": _Key("nonnegative", 0.0), "friction_force": _Key("nonnegative", 0.0),
        "friction_velocity": _Key("positive", DEFAULT_FRICTION_VELOCITY)}
#: every scalar key of each kind: its rule and default
KEYS = {
    "tire": {"stiffness": _Key("positive"), "damping": _Key("nonnegative"), "loss_factor": _Key("fraction", 0.0),
             "hysteresis_velocity": _Key("positive", DEFAULT_HYSTERESIS_VELOCITY)},
    "oleo": _GAS | {"oil_density": _Key("positive"), "discharge_coefficient": _Key("coefficient"),
                    "orifice_area": _Key("positive"), "hydraulic_area": _Key("positive", None),
                    "recoil_orifice_area": _Key("positive", None), "recoil_area": _Key("positive", None),
                    "recoil_discharge_coefficient": _Key("coefficient", None)},
    "mr_strut": dict(_GAS),
}
#: the sub-tables each kind may have: (x column, y column) of a table, or the keys of a curve
TABLES = {"tire": {"force_table": ("deflection", "force"), "smiley_horne": tuple(f.name for f in fields(SmileyHorneTire))},
          "oleo": {"metering_pin": ("stroke", "pin_area")}, "mr_strut": {}}
_CURVES = ("force_table", "smiley_horne")
#: SI unit of every element parameter (the FMU's units, sim.force_elements' docstrings); a table's
#: columns as <table>_<column>
UNITS = {"stiffness": "N/m", "damping": "N.s/m", "piston_area": "m2", "gas_pressure": "Pa", "gas_volume": "m3",
         "polytropic_index": "1", "stroke_max": "m", "stop_stiffness": "N/m", "oil_density": "kg/m3",
         "discharge_coefficient": "1", "orifice_area": "m2", "loss_factor": "1", "hysteresis_velocity": "m/s",
         "atmospheric_pressure": "Pa", "friction_force": "N", "friction_velocity": "m/s", "hydraulic_area": "m2",
         "recoil_orifice_area": "m2", "recoil_area": "m2", "recoil_discharge_coefficient": "1",
         "force_table_deflection": "m", "force_table_force": "N", "metering_pin_stroke": "m",
         "metering_pin_pin_area": "m2", "smiley_horne_section_width": "m", "smiley_horne_diameter": "m",
         "smiley_horne_pressure": "Pa", "smiley_horne_rated_pressure": "Pa",
         "smiley_horne_vertical_force_coefficient": "1"}
#: the keys a file may give, per kind (the README lists them)
SCHEMAS = {kind: {key: UNITS[key] for key in keys} for kind, keys in KEYS.items()}


def _finite(where: str, key: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ElementParameterError(f"{where} {key} = {value!r}: not a finite number")
    return float(value)


def _scalar(where: str, key: str, value, rule: str) -> float:
    value = _finite(where, key, value)
    text, ok = _RULES[rule]
    if not ok(value):
        raise ElementParameterError(f"{where} {key} = {value!r}: must be {text}")
    return value


def _column(where: str, key: str, value) -> tuple[float, ...]:
    if not isinstance(value, list):
        raise ElementParameterError(f"{where} {key} = {value!r}: must be a list of numbers")
    if not 2 <= len(value) <= MAX_TABLE_POINTS:
        raise ElementParameterError(f"{where} {key}: {len(value)} point(s); a table has 2 to {MAX_TABLE_POINTS}")
    return tuple(_finite(where, f"{key}[{k}]", v) for k, v in enumerate(value))


def _increasing(where: str, key: str, values: tuple[float, ...]) -> None:
    for k in range(1, len(values)):
        if not values[k] > values[k - 1]:
            raise ElementParameterError(f"{where} {key}: not increasing at point {k} ({values[k]!r} after "
                                        f"{values[k - 1]!r}); each point must exceed the one before")


def _table(where: str, table, x_key: str, y_key: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    if not isinstance(table, dict):
        raise ElementParameterError(f"{where} must be a table with keys {x_key!r} and {y_key!r}")
    missing = sorted({x_key, y_key} - set(table))
    if missing:
        raise ElementParameterError(f"{where}: missing key(s) {missing}")
    unknown = sorted(set(table) - {x_key, y_key})
    if unknown:
        raise ElementParameterError(f"{where}: unknown key(s) {unknown}; expected {sorted([x_key, y_key])}")
    x, y = _column(where, x_key, table[x_key]), _column(where, y_key, table[y_key])
    if len(x) != len(y):
        raise ElementParameterError(f"{where}: {x_key} has {len(x)} points and {y_key} {len(y)}: one value each")
    _increasing(where, x_key, x)
    return x, y


def _force_table(where: str, table) -> TireForceTable:
    deflection, force = _table(where, table, "deflection", "force")
    if deflection[0] != 0.0 or force[0] != 0.0:
        raise ElementParameterError(f"{where}: the first point is (deflection {deflection[0]!r}, force {force[0]!r}); "
                                    "a tire's curve starts at (0, 0), where it touches the ground")
    _increasing(where, "force", force)
    return TireForceTable(deflection, force)


def _metering_pin(where: str, table, params: dict) -> MeteringPin:
    stroke, pin_area = _table(where, table, "stroke", "pin_area")
    c_max, orifice = params["stroke_max"], params["orifice_area"]
    outside = [s for s in stroke if not 0.0 <= s <= c_max]
    if outside:
        raise ElementParameterError(f"{where} stroke = {list(stroke)!r}: {outside[0]!r} m leaves the stroke range "
                                    f"[0, stroke_max = {c_max!r}] m")
    for k, a in enumerate(pin_area):
        if not 0.0 <= a < orifice:
            raise ElementParameterError(f"{where} pin_area[{k}] = {a!r}: must be in [0, orifice_area = {orifice!r}) m^2 "
                                        "(the oil needs an open area)")
    return MeteringPin(stroke, pin_area)


def _smiley_horne(where: str, table) -> SmileyHorneTire:
    keys = TABLES["tire"]["smiley_horne"]
    if not isinstance(table, dict):
        raise ElementParameterError(f"{where} must be a table with keys {list(keys)}")
    missing = sorted(set(keys) - set(table))
    if missing:
        raise ElementParameterError(f"{where}: missing key(s) {missing}")
    unknown = sorted(set(table) - set(keys))
    if unknown:
        raise ElementParameterError(f"{where}: unknown key(s) {unknown}; expected {sorted(keys)}")
    return SmileyHorneTire(**{key: _scalar(where, key, table[key], "positive") for key in keys})


def element_params(source: str, name: str, kind: str, table, read_valve) -> object:
    """The parameters of force element ``name`` of ``kind`` from its ``[element.<name>]`` table.

    ``read_valve(group, table)`` reads an MR valve table (sim.parameters checks
    it like [mr_damper]).  Every message is one line naming the file, the table and the key.
    """
    where = f"{source}: [element.{name}]"
    if not isinstance(table, dict):
        raise ElementParameterError(f"{where} must be a table")
    keys, tables = KEYS[kind], TABLES[kind]
    curve = [t for t in _CURVES if t in table] if kind == "tire" else []
    if len(curve) > 1:
        raise ElementParameterError(f"{where} (tire): give one elastic curve, [force_table] or [smiley_horne], not both")
    required = {k for k, key in keys.items() if key.default == REQUIRED} | ({"valve"} if kind == "mr_strut" else set())
    if curve:  # a tire with a curve: no linear stiffness, and its viscous damping is optional
        required -= {"stiffness", "damping"}
        if "stiffness" in table:
            raise ElementParameterError(f"{where} (tire): stiffness = {table['stiffness']!r} and a [{curve[0]}] both "
                                        "give the elastic curve; keep one")
    allowed = set(keys) | set(tables)
    if kind != "tire":
        allowed.add("gas_law")
    if kind == "mr_strut":
        allowed.add("valve")
    if curve:
        allowed.discard("stiffness")
    missing = sorted(required - set(table))
    if missing:
        raise ElementParameterError(f"{where} ({kind}): missing key(s) {missing}")
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise ElementParameterError(f"{where} ({kind}): unknown key(s) {unknown}; expected {sorted(allowed)}")
    values = {}
    for key, spec in keys.items():
        if key in table:
            values[key] = _scalar(where, key, table[key], spec.rule)
        elif spec.default != REQUIRED:
            values[key] = spec.default
        elif key in ("stiffness", "damping"):
            values[key] = 0.0  # a tire with a curve
    if kind == "tire":
        if "force_table" in table:
            values["force_table"] = _force_table(f"{source}: [element.{name}.force_table]", table["force_table"])
        if "smiley_horne" in table:
            values["smiley_horne"] = _smiley_horne(f"{source}: [element.{name}.smiley_horne]", table["smiley_horne"])
        return TireParams(**values)
    gas_law = table.get("gas_law", "polytropic")
    if gas_law not in ("polytropic", "linear"):
        raise ElementParameterError(f"{where} gas_law = {gas_law!r}: must be 'polytropic' or 'linear'")
    if not 1.0 <= values["polytropic_index"] <= 5.0 / 3.0:
        raise ElementParameterError(f"{where} polytropic_index = {values['polytropic_index']!r}: must be in "
                                    "[1, 5/3] (isothermal to monatomic adiabatic)")
    swept = values["piston_area"] * values["stroke_max"]
    if values["gas_volume"] <= swept:
        raise ElementParameterError(f"{where} gas_volume = {values['gas_volume']!r} m^3 is not more than the swept "
                                    f"volume piston_area * stroke_max = {swept:.6g} m^3: the gas would vanish")
    if not values["atmospheric_pressure"] < values["gas_pressure"]:
        raise ElementParameterError(f"{where} atmospheric_pressure = {values['atmospheric_pressure']!r} Pa: must be "
                                    f"below gas_pressure = {values['gas_pressure']!r} Pa (a strut charged above the "
                                    "atmosphere; gas_pressure is then absolute)")
    if kind == "oleo":
        if "recoil_orifice_area" not in table:
            for key in ("recoil_area", "recoil_discharge_coefficient"):
                if key in table:
                    raise ElementParameterError(f"{where} {key} = {table[key]!r}: describes a recoil orifice; give "
                                                "its recoil_orifice_area too (without one the recoil flow takes the "
                                                "compression orifice)")
        if "metering_pin" in table:
            values["metering_pin"] = _metering_pin(f"{source}: [element.{name}.metering_pin]", table["metering_pin"],
                                                   values)
        return OleoParams(**values, gas_law=gas_law)
    return MRStrutParams(**values, gas_law=gas_law, valve=read_valve(f"element.{name}.valve", table["valve"]))


# ------------------------------------------------------------------ the compiled row

_GAS_COLUMNS = ((AREA, "piston_area"), (P0, "gas_pressure"), (V0, "gas_volume"), (N_POLY, "polytropic_index"),
                (C_MAX, "stroke_max"), (K_STOP, "stop_stiffness"), (P_ATM, "atmospheric_pressure"),
                (F_FRIC, "friction_force"), (V_FRIC, "friction_velocity"))
#: (row column, parameter) each kind copies into its row as it is; the tire's curve, LINEAR, the
#: orifice coefficients, the tables, the valve and the ride damper's scaling are derived (element_row;
#: analysis.fmu writes the same in C)
ROW_COLUMNS = {"tire": ((T_K, "stiffness"), (T_C, "damping"), (T_LOSS, "loss_factor"), (T_VH, "hysteresis_velocity")),
               "oleo": _GAS_COLUMNS, "mr_strut": _GAS_COLUMNS, "mr_damper": ()}


def _put_table(row: np.ndarray, x, y) -> None:
    row[TAB_N] = len(x)
    row[TAB_X:TAB_X + len(x)] = x
    row[TAB_Y:TAB_Y + len(y)] = y


def element_row(kind: str, params, scaling: float = 1.0, damper=None) -> np.ndarray:
    """The compiled code's parameter row of one element (layout above)."""
    row = np.zeros(ROW_LENGTH)
    row[KIND] = KIND_CODES[kind]
    row[SCALE] = scaling
    for column, key in ROW_COLUMNS[kind]:
        row[column] = getattr(params, key)
    if kind == "tire":
        row[T_K] = params.largest_slope  # a curve's stiffest slope (what the step check reads); k_t if linear
        if params.force_table is not None:
            row[T_LAW] = TIRE_TABLE
            _put_table(row, params.force_table.deflection, params.force_table.force)
        elif params.smiley_horne is not None:
            row[T_LAW] = TIRE_SMILEY_HORNE
            sh = params.smiley_horne
            row[T_SH_A], row[T_SH_W], row[T_SH_CZ] = sh.coefficient, sh.section_width, sh.vertical_force_coefficient
    if kind in ("oleo", "mr_strut"):
        row[LINEAR] = 1.0 if params.gas_law == "linear" else 0.0
        if kind == "oleo":
            row[C_H] = params.orifice_coefficient
            row[C_PIN] = params.pin_coefficient
            row[A_ORIFICE] = params.orifice_area
            if params.recoil_orifice_area is not None:
                row[RECOIL] = 1.0
                row[C_REC] = params.recoil_coefficient
            if params.metering_pin is not None:
                _put_table(row, params.metering_pin.stroke, params.metering_pin.pin_area)
        else:
            row[VALVE:VALVE + DAMPER_LENGTH] = params.valve.as_array()
    if kind == "mr_damper":
        row[VALVE:VALVE + DAMPER_LENGTH] = damper.as_array()
    return row


# The element laws.  Each is compiled into the generated kernels (inline), and called by
# element_force from Python; none is cached on its own (sim.core: the kernels are, in a
# directory keyed by the code of this whole package).  A law's new terms are computed only
# when their parameters are non-zero, so that a row without them gives the bits it gave before.

@njit(inline="always", error_model="numpy")
def table_segment(x, row):
    """The segment k of the row's table whose interval [x_k, x_k+1] holds x (the first or last beyond its ends)."""
    n = int(row[TAB_N])
    k = 0
    while k < n - 2 and x > row[TAB_X + k + 1]:
        k += 1
    return k


@njit(inline="always", error_model="numpy")
def table_line(x, k, row):
    """The value at x of segment k's line, and its slope."""
    x0 = row[TAB_X + k]
    y0 = row[TAB_Y + k]
    slope = (row[TAB_Y + k + 1] - y0) / (row[TAB_X + k + 1] - x0)
    return y0 + slope * (x - x0), slope


@njit(inline="always", error_model="numpy")
def pin_area(c, row):
    """The metering pin's area (m^2) at compression c: linear in its table, held at the end values beyond it."""
    n = int(row[TAB_N])
    if c <= row[TAB_X]:
        return row[TAB_Y]
    if c >= row[TAB_X + n - 1]:
        return row[TAB_Y + n - 1]
    area, _ = table_line(c, table_segment(c, row), row)
    return area


@njit(inline="always", error_model="numpy")
def table_curve(d, row):
    """A tire table's loading force (N) at deflection d >= 0 and its stored energy (J, the area under it)."""
    k = table_segment(d, row)
    force, _ = table_line(d, k, row)
    energy = 0.0
    for j in range(k):
        energy += 0.5 * (row[TAB_Y + j] + row[TAB_Y + j + 1]) * (row[TAB_X + j + 1] - row[TAB_X + j])
    energy += 0.5 * (row[TAB_Y + k] + force) * (d - row[TAB_X + k])
    return force, energy


@njit(inline="always", error_model="numpy")
def smiley_horne(d, row):
    """Smiley-Horne eq. 24 at deflection d >= 0: force (N) and stored energy (J)."""
    a = row[T_SH_A]
    w = row[T_SH_W]
    cz = row[T_SH_CZ]
    x = d / w
    rise = -np.expm1(-0.6 * x / cz)   # 1 - exp(-0.6 x / C_z), without cancellation at small x
    force = a * (x - cz * rise)
    energy = a * w * (0.5 * x * x - cz * x + cz * cz / 0.6 * rise)
    return force, energy


@njit(inline="always", error_model="numpy")
def gas_spring(c, row):
    """Gas force (N) and stored energy (J, from full extension) at compression c (m)."""
    area = row[AREA]
    preload = row[P0] * area
    n = row[N_POLY]
    v0 = row[V0]
    if row[LINEAR] != 0.0:
        k_gas = n * preload * area / v0
        force, energy = preload + k_gas * c, preload * c + 0.5 * k_gas * c * c
    else:
        volume = v0 - area * c
        if volume <= 0.0:
            return np.nan, np.nan  # the gas is gone: the run stops as diverged
        ratio = (v0 / volume) ** n  # p / p0
        force = preload * ratio
        if n == 1.0:
            energy = row[P0] * v0 * np.log(v0 / volume)
        else:  # the work p dV from v0 to volume, (p V - p0 v0) / (n - 1), with the one power the force needs
            energy = row[P0] * (volume * ratio - v0) / (n - 1.0)
    if row[P_ATM] != 0.0:  # the atmosphere on the other side of the piston
        outside = row[P_ATM] * area
        force -= outside
        energy -= outside * c
    return force, energy


@njit(inline="always", error_model="numpy")
def end_stops(c, row):
    """Stop force (N) and stored energy (J) at compression c (m)."""
    k = row[K_STOP]
    if c > row[C_MAX]:
        over = c - row[C_MAX]
        return k * over, 0.5 * k * over * over
    if c < 0.0:
        return k * c, 0.5 * k * c * c
    return 0.0, 0.0


@njit(inline="always", error_model="numpy")
def orifice(c, cd, row):
    """The hydraulic push C c'|c'| (N): compression through the (metered) orifice, recoil through its own."""
    if cd < 0.0 and row[RECOIL] != 0.0:
        coefficient = row[C_REC]
    elif row[TAB_N] != 0.0:
        net = row[A_ORIFICE] - pin_area(c, row)
        coefficient = row[C_PIN] / (net * net)
    else:
        coefficient = row[C_H]
    return coefficient * cd * abs(cd)


@njit(inline="always", error_model="numpy")
def valve_springs(x, xd, y, yd, bw):
    """Energy (J) in an MR valve's springs k0 (x - y) and k1 (x - x0), and its rate (W)."""
    k0 = bw[K0]
    k1 = bw[K1]
    x0 = bw[X0]
    energy = 0.5 * k0 * (x - y) * (x - y) + 0.5 * k1 * (x - x0) * (x - x0)
    return energy, k0 * (x - y) * (xd - yd) + k1 * (x - x0) * xd


# Every law returns (F, stored, dissipating) or, with an MR valve, (F, ydot, zdot, valve, stored,
# dissipating): F (N) in the kernel's convention (+F on bottom, -F on top), the Bouc-Wen
# rates, the valve's own share of F (what a voltage law measures), the energy stored in the
# element's springs (J) and the power it dissipates (W).  An MR valve stores
# k0 (x - y)^2 / 2 + k1 (x - x0)^2 / 2 in its springs and dissipates the rest of its work,
# c1 y'^2 + c0 (x' - y')^2 + alpha z (x' - y') (the last, hysteretic, term is the Bouc-Wen
# element's, which can give back a little).

#: How :func:`tire_law` decides whether the tire is on the ground: by its compression (``CONTACT_AUTO``), or
#: on one side of a touchdown whatever the compression.  A damped tire's push jumps from 0 to c_t d' there;
#: a kernel step cut at the touchdown ends its first piece off the ground and starts the second on it, so
#: that no RK4 stage sees the wrong side (the cut is where the compression, interpolated, crosses zero, and
#: the compression there is a round-off from zero of either sign).
CONTACT_AUTO, CONTACT_OFF, CONTACT_ON = 0, 1, 2


@njit(inline="always", error_model="numpy")
def tire_law(s, sd, row, contact=CONTACT_AUTO):
    """A tire that can leave the ground: P = max(0, P_el(d) (1 - psi w(d')) + c_t d') while d = -s > 0.

    ``contact``: :data:`CONTACT_AUTO` (by d), :data:`CONTACT_OFF` or :data:`CONTACT_ON` (d taken as at least 0).
    Returns ``(F, stored, dissipating, switch)``; ``switch`` (N) is the law's second switch function beside
    the compression: the push before the ground's clip, which changes sign where a compressed tire's push
    reaches zero (its damper would pull) or rises from it, a kink.  Off the ground it continues as
    ``c_t d'``, so that it is continuous where the tire meets or leaves the ground (there the compression
    switches).
    """
    c = -s
    cd = -sd
    if contact == CONTACT_OFF:
        return 0.0, 0.0, 0.0, row[T_C] * cd
    if contact == CONTACT_ON:
        c = max(c, 0.0)
    # off the ground, or just touching and leaving it; just touching and moving in is in contact (the right
    # limit: a run that starts at the moment of touchdown feels the tire's damping from its first step)
    elif c < 0.0 or (c == 0.0 and cd <= 0.0):
        return 0.0, 0.0, 0.0, row[T_C] * cd
    unclipped, elastic, energy = tire_push(c, cd, row)
    push = max(0.0, unclipped)
    return -push, energy, push * cd - elastic * cd, unclipped


@njit(inline="always", error_model="numpy")
def tire_push(c, cd, row):
    """A compressed tire's push before the ground's clip at zero, P_el(d) (1 - psi w(d')) + c_t d' (N), with
    its elastic part (N) and stored energy (J), at compression c >= 0 (m) and its rate cd (m/s)."""
    law = row[T_LAW]
    if law == TIRE_TABLE:
        elastic, energy = table_curve(c, row)
    elif law == TIRE_SMILEY_HORNE:
        elastic, energy = smiley_horne(c, row)
    else:
        elastic = row[T_K] * c
        energy = 0.5 * row[T_K] * c * c
    loaded = elastic
    if cd < 0.0 and row[T_LOSS] != 0.0:  # unloading: (1 - psi) of the loading curve, switched in smoothly
        w = np.tanh(cd / row[T_VH])
        loaded = elastic * (1.0 - row[T_LOSS] * w * w)
    return loaded + row[T_C] * cd, elastic, energy


@njit(inline="always", error_model="numpy")
def strut_friction(cd, row):
    """Seal and bearing friction F_fric tanh(c' / v_f), N (0 at rest)."""
    return row[F_FRIC] * np.tanh(cd / row[V_FRIC])


@njit(inline="always", error_model="numpy")
def oleo_law(s, sd, row):
    """Oleo-pneumatic strut: gas spring, stops, orifices and friction."""
    c = -s
    cd = -sd
    gas, gas_energy = gas_spring(c, row)
    stop, stop_energy = end_stops(c, row)
    hydraulic = orifice(c, cd, row)
    push = gas + stop + hydraulic
    dissipating = hydraulic * cd
    if row[F_FRIC] != 0.0:
        friction = strut_friction(cd, row)
        push += friction
        dissipating += friction * cd
    return -push, gas_energy + stop_energy, dissipating


@njit(inline="always", error_model="numpy")
def mr_damper_law(s, sd, y, z, u, row, bw):
    """The paper's MR damper between linear springs, times its gear force scaling."""
    yd, zd, f = bouc_wen(s, sd, y, z, u, bw)
    scale = row[SCALE]
    force = scale * f
    energy, power = valve_springs(s, sd, y, yd, bw)
    return force, yd, zd, force, scale * energy, scale * (f * sd - power)


@njit(inline="always", error_model="numpy")
def mr_strut_law(s, sd, y, z, u, row, bw):
    """MR strut: the oleo's gas spring, stops and friction with an MR valve in place of the orifice."""
    c = -s
    gas, gas_energy = gas_spring(c, row)
    stop, stop_energy = end_stops(c, row)
    yd, zd, f = bouc_wen(s, sd, y, z, u, bw)
    push = gas + stop - f
    energy, power = valve_springs(s, sd, y, yd, bw)
    dissipating = f * sd - power
    if row[F_FRIC] != 0.0:
        friction = strut_friction(-sd, row)
        push += friction
        dissipating -= friction * sd
    return -push, yd, zd, f, gas_energy + stop_energy + energy, dissipating


@njit(error_model="numpy")
def element_force(s, sd, y, z, u, row):
    """Any element by its row's kind (for Python callers).

    Returns ``(F, ydot, zdot, push, stored, dissipating)``, zeros for the rates of
    elements without an MR valve; the push is P = -F (N).
    """
    kind = row[KIND]
    if kind == TIRE:
        f, stored, diss, _ = tire_law(s, sd, row)
        return f, 0.0, 0.0, -f, stored, diss
    if kind == OLEO:
        f, stored, diss = oleo_law(s, sd, row)
        return f, 0.0, 0.0, -f, stored, diss
    bw = row[VALVE:VALVE + DAMPER_LENGTH]
    if kind == MR_DAMPER:
        f, yd, zd, _, stored, diss = mr_damper_law(s, sd, y, z, u, row, bw)
    else:
        f, yd, zd, _, stored, diss = mr_strut_law(s, sd, y, z, u, row, bw)
    return f, yd, zd, -f, stored, diss
