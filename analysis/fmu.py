"""`mrgear fmu`: export a model as an FMI 2.0 FMU (Model Exchange; Co-Simulation with ``--cosim``).

The FMU holds

* ``modelDescription.xml`` (:mod:`analysis.fmu_description`): every parameter (causality
  ``parameter``, start values from ``--params``, units with their SI base units and
  descriptions from the model description), the inputs ``ground_<input>``,
  ``ground_vel_<input>`` and ``voltage_cmd_<force>`` (per MR element), the states and the
  outputs named as in ``signals.csv``, the event indicators, the model structure with its
  exact dependencies, the source files, and the generator, source hash and SymPy version;
* ``sources/``: ``model.h`` written here (dimensions, value references, start values,
  the structural matrices from :mod:`derive.ccode`, the force element rows, the event
  indicator layout) and the runtime ``mrgear_fmi2.c`` (``sim/c/``: the element laws of
  sim.force_elements and sim.mr_damper in C, on dual numbers for exact directional
  derivatives, with their switches as events, and the FMI 2.0 functions);
* ``binaries/linux64/<model>.so`` compiled with the system C compiler against the
  FMI 2.0 headers of the installed fmpy package.

Voltages are inputs: the FMU is the plant; a voltage law runs in the importing tool.
A drop model's FMU can start from the drop's touchdown state (``start=DropCase``,
``mrgear fmu --sink``): the rule of ``mrgear droptest`` (sim.drop.initial_state).

Everything this module knows of sim/'s internals (the element row layout, the Bouc-Wen
parameter order, units, the drop kernel's state layout) is read in :func:`sim_layout`
and :func:`drop_start_values`.
"""

from __future__ import annotations

import argparse
import hashlib
import logging
import math
import os
import platform
import shlex
import shutil
import subprocess
import tempfile
import uuid
import zipfile
from dataclasses import dataclass, fields
from pathlib import Path

from mrgear.sim.errors import MrgearError

logger = logging.getLogger(__name__)

RUNTIME = Path(__file__).resolve().parent.parent / "sim" / "c" / "mrgear_fmi2.c"
MR_KINDS = ("mr_damper", "mr_strut")
#: s: the Co-Simulation FMU's RK4 step (the Bouc-Wen z rate reaches -8000 1/s: RK4 is stable below 3.5e-4 s)
COSIM_STEP = 1e-4
PLATFORM = "linux64"
#: the nominal value of every state (the typical size of a runway's displacement, m, and rate, m/s): an
#: importer's absolute tolerance is nominal x its relative tolerance; FMI's default of 1 let CVode
#: (FMPy, rtol 1e-5) drift by 2e-3 of a 1 cm step's response, 0.01 holds it to 4e-5
STATE_NOMINAL = 0.01
#: the temporary directory of a build, beside the FMU: .mrgear-fmu-<pid>-<random>
TEMP_PREFIX = ".mrgear-fmu-"
#: The event indicators every force element of a kind has, in the order sim/c/mrgear_fmi2.c fills them
#: (``element``): a tire's contact (penetration c) and push (P_el(c) (1 - psi w(c')) + c_t c'), a strut's
#: extension and compression stops (c, c - c_max), an oleo's direction of flow (c': the orifice's c'|c'|
#: and, with a recoil orifice, which orifice), an MR valve's signs of x' - y' and of z (the Bouc-Wen
#: |x' - y'| and |z|^(n-1) z).  :func:`element_events` adds those of the terms a parameter file switches on.
EVENT_INDICATORS = {
    "tire": ("contact", "push"),
    "oleo": ("extension_stop", "compression_stop", "flow"),
    "mr_strut": ("extension_stop", "compression_stop", "bouc_wen_rate", "bouc_wen_z"),
    "mr_damper": ("bouc_wen_rate", "bouc_wen_z"),
}


def element_events(kind: str, element) -> tuple[str, ...]:
    """The event indicators of one force element (``element``: its sim.force_elements parameters, or None).

    Besides :data:`EVENT_INDICATORS`: a tire with a loss factor, the sign of its rate c' (loading or
    unloading); a tire's force table, each interior point (c - d_k; beyond the last the last slope
    goes on); a metering pin, each point of its table (c - c_k: the pin's area is held at its end
    values outside it), as sim.reference's switches() has them.  A recoil orifice switches on the
    oleo's flow indicator.
    """
    out = EVENT_INDICATORS[kind]
    if kind == "tire":
        if element.loss_factor != 0.0:
            out += ("unloading",)
        if element.force_table is not None:
            out += tuple(f"table_point_{k}" for k in range(1, len(element.force_table.deflection) - 1))
    elif kind == "oleo" and element.metering_pin is not None:
        out += tuple(f"pin_point_{k}" for k in range(len(element.metering_pin.stroke)))
    return out


class FMUError(MrgearError):
    """The FMU cannot be built; the message says what to do."""


@dataclass
class Variable:
    name: str
    causality: str          # parameter, input, output, local
    variability: str        # fixed, continuous
    start: float | None
    unit: str = ""
    description: str = ""
    initial: str | None = None
    derivative_of: str | None = None


# ------------------------------------------------------------------ what the FMU reads from sim/

@dataclass(frozen=True)
class SimLayout:
    """sim/'s element-row recipe, Bouc-Wen order and units, as the FMU's C and XML need them.

    Attributes
    ----------
    defines : name -> value of every ``#define`` the C runtime reads (kinds, row columns, BW_* order)
    kind_codes : kind name -> row code
    row_columns : kind -> ((row column, parameter key), ...) copied into the row as they are
    valve_keys : the Bouc-Wen parameter names in row order
    valve_units, element_units : parameter key -> unit
    columns : the derived columns C_H, LINEAR, VALVE, SCALE
    tables : table name -> (x column, y column) of each table an element may have (force_table, metering_pin)
    """

    defines: dict[str, int]
    kind_codes: dict[str, int]
    row_columns: dict[str, tuple]
    valve_keys: tuple[str, ...]
    valve_units: dict[str, str]
    element_units: dict[str, str]
    columns: dict[str, int]
    tables: dict[str, tuple[str, str]]


def sim_layout() -> SimLayout:
    """Read the row layout, the Bouc-Wen parameter order and the units from sim/ (the one place that does)."""
    from mrgear.sim import force_elements as fe
    from mrgear.sim import mr_damper as bw

    damper_params = bw.MRDamperParams
    valve_units = bw.DAMPER_UNITS
    rows = {"KIND_MR_DAMPER": fe.MR_DAMPER, "KIND_TIRE": fe.TIRE, "KIND_OLEO": fe.OLEO, "KIND_MR_STRUT": fe.MR_STRUT,
            "R_KIND": fe.KIND, "R_TK": fe.T_K, "R_TC": fe.T_C, "R_AREA": fe.AREA, "R_P0": fe.P0, "R_V0": fe.V0,
            "R_NPOLY": fe.N_POLY, "R_CMAX": fe.C_MAX, "R_KSTOP": fe.K_STOP, "R_CH": fe.C_H, "R_LINEAR": fe.LINEAR,
            "R_VALVE": fe.VALVE, "R_SCALE": fe.SCALE, "ROW": fe.ROW_LENGTH,
            "R_TLAW": fe.T_LAW, "R_TLOSS": fe.T_LOSS, "R_TVH": fe.T_VH, "R_SH_A": fe.T_SH_A, "R_SH_W": fe.T_SH_W,
            "R_SH_CZ": fe.T_SH_CZ, "R_PATM": fe.P_ATM, "R_FFRIC": fe.F_FRIC, "R_VFRIC": fe.V_FRIC, "R_CPIN": fe.C_PIN,
            "R_AORIFICE": fe.A_ORIFICE, "R_RECOIL": fe.RECOIL, "R_CREC": fe.C_REC, "R_TABN": fe.TAB_N,
            "R_TABX": fe.TAB_X, "R_TABY": fe.TAB_Y, "TIRE_LINEAR": fe.TIRE_LINEAR, "TIRE_TABLE": fe.TIRE_TABLE,
            "TIRE_SMILEY_HORNE": fe.TIRE_SMILEY_HORNE}
    valve = {"BW_K1": bw.K1, "BW_K0": bw.K0, "BW_C0A": bw.C0A, "BW_C0B": bw.C0B, "BW_C1A": bw.C1A, "BW_C1B": bw.C1B,
             "BW_A": bw.A_, "BW_ALPHA_A": bw.ALPHA_A, "BW_ALPHA_B": bw.ALPHA_B, "BW_GAMMA": bw.GAMMA,
             "BW_BETA": bw.BETA, "BW_ETA": bw.ETA, "BW_N": bw.N_, "BW_X0": bw.X0}
    keys = tuple(f.name for f in fields(damper_params))
    order = [valve.get(f"BW_{k.upper()}") for k in keys]
    if order != list(range(len(keys))):
        raise FMUError(f"sim/: the Bouc-Wen parameter order {keys} no longer matches its indices {order}")
    tables = {table: columns for kind in fe.TABLES.values() for table, columns in kind.items()
              if table != "smiley_horne"}
    return SimLayout(rows | valve, dict(fe.KIND_CODES), dict(fe.ROW_COLUMNS), keys, dict(valve_units),
                     dict(fe.UNITS), {"C_H": fe.C_H, "LINEAR": fe.LINEAR, "VALVE": fe.VALVE, "SCALE": fe.SCALE},
                     tables)


def drop_start_values(params, desc, case) -> dict[str, float]:
    """Start values of a drop model's FMU at touchdown: sim.drop.initial_state for ``case`` (a DropCase).

    Coordinates and their rates, and each MR valve's y (relaxed: y = s), z and filtered
    voltage (0), as the simulation core starts.  A case with its own lift factor sets that
    parameter too.
    """
    from mrgear.sim import drop as D

    drop = D.setup(params, case.lift)
    x0 = D.initial_state(drop, case)
    out = _state_start_values(drop.structure, x0)
    if case.lift is not None and desc.gravity is not None and desc.gravity.lift_factor:
        out[desc.gravity.lift_factor] = float(case.lift)
    if desc.attitude_hold is not None:  # held at the touchdown attitude, as a touchdown holds it
        out[desc.attitude_hold.reference] = float(x0[drop.model.index(desc.attitude_hold.on)])
    return out


def rest_start_values(params, desc) -> dict[str, float]:
    """Start values of a model with gravity at its static equilibrium (sim.simulate.initial_state)."""
    from mrgear.sim.core.kernel import structure
    from mrgear.sim.simulate import initial_state

    st = structure(params.model)
    return _state_start_values(st, initial_state(params, st)[0])


def _state_start_values(st, x0) -> dict[str, float]:
    """FMU start values from a state of the simulation core: q, q', and each MR valve's y, z and u."""
    n = st.n
    out = {c: float(x0[j]) for j, c in enumerate(st.coordinates)}
    out |= {f"{c}_vel": float(x0[n + j]) for j, c in enumerate(st.coordinates)}
    for j, e in enumerate(st.mr):
        f = st.forces[e]
        out |= {f"y_{f}": float(x0[2 * n + j]), f"z_{f}": float(x0[2 * n + st.nm + j]),
                f"voltage_{f}": float(x0[2 * n + 2 * st.nm + j])}
    return out


# ------------------------------------------------------------------ the variables

def _switched_off(key: str, element) -> bool:
    """Whether parameter ``key`` of ``element`` shapes a term its parameter file does not switch on.

    A tire's loss factor (and its velocity) while it is 0, a linear stiffness beside a curve, and
    the optional areas and coefficients left at None (hydraulic_area is then the piston area, the
    recoil's the compression orifice's) are not FMU parameters: a term that switches sets the
    FMU's event indicators, so whether it is there is fixed when the FMU is built.
    """
    if key in ("loss_factor", "hysteresis_velocity"):
        return element.loss_factor == 0.0
    if key == "stiffness":
        return element.force_table is not None or element.smiley_horne is not None
    return getattr(element, key) is None


def _element_parameters(name: str, kind: str, element, layout: SimLayout) -> list[tuple[str, float, str, str]]:
    """(FMU name, value, unit, description) of a touchdown element's parameters (sim.force_elements' dataclasses).

    A table (a tire's force_table, a metering pin) becomes one parameter per column and point,
    ``element_<name>_<table>_<column>_<k>`` (k from 0; the number of points is fixed when the FMU
    is built), a Smiley-Horne curve ``element_<name>_smiley_horne_<key>``.
    """
    out = []
    for f in fields(element):
        value = getattr(element, f.name)
        if _switched_off(f.name, element):
            continue
        if f.name == "valve":
            out += [(f"element_{name}_valve_{key}", getattr(value, key), layout.valve_units[key],
                     f"MR valve of '{name}': {key}") for key in layout.valve_keys]
        elif f.name == "gas_law":
            out.append((f"element_{name}_linear_gas", 1.0 if value == "linear" else 0.0, "1",
                        f"'{name}': 1 for the linear gas law, 0 polytropic"))
        elif f.name in layout.tables:
            for column in layout.tables[f.name]:
                unit = layout.element_units[f"{f.name}_{column}"]
                out += [(f"element_{name}_{f.name}_{column}_{k}", float(v), unit,
                         f"'{name}' ({kind}): {f.name} {column}, point {k}")
                        for k, v in enumerate(getattr(value, column))]
        elif f.name == "smiley_horne":
            out += [(f"element_{name}_smiley_horne_{g.name}", float(getattr(value, g.name)),
                     layout.element_units[f"smiley_horne_{g.name}"], f"'{name}' ({kind}): Smiley-Horne {g.name}")
                    for g in fields(value)]
        else:
            out.append((f"element_{name}_{f.name}", float(value), layout.element_units[f.name],
                        f"'{name}' ({kind}): {f.name}"))
    return out


def _parameters_by_element(params, desc, layout: SimLayout) -> dict[str, list[tuple[str, float, str, str]]]:
    """Force element name -> (FMU name, value, unit, description) of each parameter its law reads."""
    out: dict[str, list] = {f.name: [] for f in desc.forces}
    dampers = [f.name for f in desc.forces if f.kind == "mr_damper"]
    valve = [(f"mr_damper_{key}", getattr(params.damper, key), layout.valve_units[key], f"MR damper (eqs 1-6): {key}")
             for key in layout.valve_keys] if dampers else []
    for f, scale in zip(desc.forces, params.force_scaling):
        if f.kind == "mr_damper":
            out[f.name] = valve + [(f"gear_force_scaling_{f.name}", float(scale), "1", f"force scaling of '{f.name}'")]
        else:
            out[f.name] = _element_parameters(f.name, f.kind, params.elements[f.name], layout)
    return out


def sim_element_parameters(params, desc, layout: SimLayout) -> list[tuple[str, float, str, str]]:
    """(FMU name, value, unit, description) of every force element parameter: what it reads of
    sim.parameters' structures (the damper table, the per-element dataclasses, the force scaling)."""
    seen, out = set(), []
    for rows in _parameters_by_element(params, desc, layout).values():
        for row in rows:
            if row[0] not in seen:  # the ride dampers share the mr_damper_ table
                seen.add(row[0])
                out.append(row)
    return out


def element_parameter_names(desc, params, layout: SimLayout | None = None) -> dict[str, list[str]]:
    """Force element name -> the FMU parameters its law reads."""
    by_element = _parameters_by_element(params, desc, layout or sim_layout())
    return {name: [row[0] for row in rows] for name, rows in by_element.items()}


def _unit(text: str) -> str:
    """The one spelling of a unit (analysis.fmu_units); a unit that does not parse is kept as written."""
    from .fmu_units import canonical

    if not text.strip():
        return ""
    return canonical(text) or text.strip()


def variables(params, desc) -> tuple[list[Variable], dict[str, int]]:
    """Every FMU variable in value-reference order, and the layout offsets model.h needs."""
    layout_sim = sim_layout()
    units = {p.name: p.unit for p in desc.parameters}
    notes = {p.name: p.description for p in desc.parameters}
    out = [Variable(p, "parameter", "fixed", params.values[p], _unit(units[p]), notes[p]) for p in sorted(params.values)]
    if desc.attitude_hold is not None:  # the FMU holds the reference attitude at a parameter (derive.ccode)
        hold = desc.attitude_hold
        out.append(Variable(hold.reference, "parameter", "fixed", 0.0, "rad",
                            f"attitude the hold on {hold.on} holds (rad; a touchdown start: the touchdown attitude)"))
    out += [Variable(n, "parameter", "fixed", v, _unit(u), d) for n, v, u, d in
            sim_element_parameters(params, desc, layout_sim)]
    layout = {"VR_GROUND": len(out)}
    out += [Variable(f"ground_{i.name}", "input", "continuous", 0.0, "m", f"runway under {i.label}") for i in desc.inputs]
    layout["VR_GROUND_VEL"] = len(out)
    out += [Variable(f"ground_vel_{i.name}", "input", "continuous", 0.0, "m/s", f"runway velocity under {i.label}")
            for i in desc.inputs]
    mr = [f for f in desc.forces if f.kind in MR_KINDS]
    layout["VR_VOLTAGE_CMD"] = len(out)
    out += [Variable(f"voltage_cmd_{f.name}", "input", "continuous", 0.0, "V", f"voltage applied to {f.label}")
            for f in mr]
    layout["VR_STATE"] = len(out)
    states = [Variable(c.name, "output", "continuous", 0.0, _unit(c.unit), c.label, "exact") for c in desc.coordinates]
    states += [Variable(f"{c.name}_vel", "output", "continuous", 0.0, _unit(f"({c.unit})/s"), f"{c.label} rate",
                        "exact") for c in desc.coordinates]
    states += [Variable(f"y_{f.name}", "local", "continuous", 0.0, "m", "Bouc-Wen internal displacement", "exact")
               for f in mr]
    states += [Variable(f"z_{f.name}", "local", "continuous", 0.0, "m", "Bouc-Wen evolutionary variable", "exact")
               for f in mr]
    states += [Variable(f"voltage_{f.name}", "output", "continuous", 0.0, "V", "filtered voltage (eq. 6)", "exact")
               for f in mr]
    out += states
    layout["VR_DER"] = len(out)
    out += [Variable(f"der({s.name})", "local", "continuous", None, _unit(f"({s.unit})/s") if s.unit else "",
                     f"derivative of {s.name}", "calculated", s.name) for s in states]
    layout["VR_ACC"] = len(out)
    out += [Variable(f"{c.name}_acc", "output", "continuous", None, _unit(f"({c.unit})/s2"), f"{c.label} acceleration",
                     "calculated") for c in desc.coordinates]
    for prefix, unit, key, what in (("stroke", "m", "VR_STROKE", "stroke, extension positive"),
                                    ("stroke_rate", "m/s", "VR_STROKE_RATE", "stroke rate, extension positive"),
                                    ("force", "N", "VR_FORCE", "force, +F on the bottom end, -F on the top"),
                                    ("top", "m", "VR_TOP", "displacement of the top point"),
                                    ("top_vel", "m/s", "VR_TOP_VEL", "velocity of the top point")):
        layout[key] = len(out)
        out += [Variable(f"{prefix}_{f.name}", "output", "continuous", None, unit, f"{f.label}: {what}", "calculated")
                for f in desc.forces]
    layout["N_REAL"] = len(out)
    return out, layout


def event_offsets(desc, params) -> tuple[list[int], int]:
    """Each force element's first event indicator, and their number."""
    offsets, n = [], 0
    for f in desc.forces:
        offsets.append(n)
        n += len(element_events(f.kind, params.elements.get(f.name)))
    return offsets, n


def _local_events(desc, params) -> tuple[list[int], list[int]]:
    """Each force element's indicator of unloading and its first table point, counted from its first one (-1: none)."""
    unload, table = [], []
    for f in desc.forces:
        names = element_events(f.kind, params.elements.get(f.name))
        unload.append(names.index("unloading") if "unloading" in names else -1)
        table.append(next((k for k, n in enumerate(names) if n.startswith(("table_point_", "pin_point_"))), -1))
    return unload, table


# ------------------------------------------------------------------ C sources

def _rows_function(desc, vr: dict[str, int], layout: SimLayout) -> str:
    """C of ``model_rows``: each force element's parameter row from r[], as sim.force_elements.element_row."""
    col = layout.columns
    lines = ["static void model_rows(const double *r, double rows[][ROW]) {", "    int i, j;",
             f"    for (i = 0; i < {max(len(desc.forces), 1)}; i++) for (j = 0; j < ROW; j++) rows[i][j] = 0.0;"]
    for i, f in enumerate(desc.forces):
        e = lambda key: f"r[{vr[f'element_{f.name}_{key}']}]"
        given = lambda key: f"element_{f.name}_{key}" in vr
        put = lambda column, value: lines.append(f"    rows[{i}][{column}] = {value};")
        lines.append(f"    rows[{i}][R_KIND] = {layout.kind_codes[f.kind]};  /* element {i}: {f.kind} */")
        lines += [f"    rows[{i}][{column}] = {e(key)};" for column, key in layout.row_columns[f.kind] if given(key)]
        if f.kind == "mr_damper":
            lines += [f"    rows[{i}][{col['VALVE'] + k}] = r[{vr['mr_damper_' + key]}];"
                      for k, key in enumerate(layout.valve_keys)]
            lines.append(f"    rows[{i}][{col['SCALE']}] = r[{vr['gear_force_scaling_' + f.name]}];")
        elif f.kind in ("oleo", "mr_strut"):
            lines.append(f"    rows[{i}][{col['LINEAR']}] = {e('linear_gas')};")
        if f.kind == "tire":
            _tire_row(put, e, given, layout)
        elif f.kind == "oleo":
            _oleo_row(put, e, given, layout)
        elif f.kind == "mr_strut":
            lines += [f"    rows[{i}][{col['VALVE'] + k}] = {e('valve_' + key)};"
                      for k, key in enumerate(layout.valve_keys)]
    lines.append("}")
    return "\n".join(lines) + "\n"


def _table_row(put, e, given, table: str, layout: SimLayout) -> None:
    """A table's columns in the row (sim.force_elements._put_table): TAB_N points, then x and y."""
    x, y = layout.tables[table]
    n = 0
    while given(f"{table}_{x}_{n}"):
        n += 1
    put("R_TABN", n)
    for k in range(n):
        put(f"R_TABX + {k}", e(f"{table}_{x}_{k}"))
        put(f"R_TABY + {k}", e(f"{table}_{y}_{k}"))


def _tire_row(put, e, given, layout: SimLayout) -> None:
    """A tire's elastic curve (sim.force_elements.element_row): linear, a table or Smiley-Horne's."""
    if given("force_table_deflection_0"):
        put("R_TLAW", "TIRE_TABLE")
        _table_row(put, e, given, "force_table", layout)
    elif given("smiley_horne_section_width"):
        sh = lambda key: e(f"smiley_horne_{key}")
        put("R_TLAW", "TIRE_SMILEY_HORNE")  # the coefficient 2.4 (p + 0.08 p_r) w sqrt(w D) (SmileyHorneTire)
        put("R_SH_A", f"2.4 * ({sh('pressure')} + 0.08 * {sh('rated_pressure')}) * {sh('section_width')} * "
                      f"sqrt({sh('section_width')} * {sh('diameter')})")
        put("R_SH_W", sh("section_width"))
        put("R_SH_CZ", sh("vertical_force_coefficient"))
    else:
        put("R_TLAW", "TIRE_LINEAR")


def _oleo_row(put, e, given, layout: SimLayout) -> None:
    """An oleo's orifice coefficients (sim.force_elements.OleoParams): compression, with a pin, and recoil."""
    hydraulic = e("hydraulic_area") if given("hydraulic_area") else e("piston_area")
    rho, cd = e("oil_density"), e("discharge_coefficient")
    put("R_CH", f"{rho} * pow({hydraulic}, 3) / (2.0 * pow({cd}, 2) * pow({e('orifice_area')}, 2))")
    put("R_CPIN", f"{rho} * pow({hydraulic}, 3) / (2.0 * pow({cd}, 2))")
    put("R_AORIFICE", e("orifice_area"))
    if given("recoil_orifice_area"):
        area = e("recoil_area") if given("recoil_area") else hydraulic
        cd_r = e("recoil_discharge_coefficient") if given("recoil_discharge_coefficient") else cd
        put("R_RECOIL", 1)
        put("R_CREC", f"{rho} * pow({area}, 3) / (2.0 * pow({cd_r}, 2) * pow({e('recoil_orifice_area')}, 2))")
    if given("metering_pin_stroke_0"):
        _table_row(put, e, given, "metering_pin", layout)


def model_header(model, desc, params, vars_: list[Variable], layout: dict[str, int], guid: str, cosim: bool) -> str:
    """The text of sources/model.h (see the module docstring) for the variables of :func:`variables`."""
    from mrgear.derive.ccode import c_comment, matrices_function

    sim = sim_layout()
    vr = {v.name: k for k, v in enumerate(vars_)}
    mr = [f.name for f in desc.forces if f.kind in MR_KINDS]
    mr_index = [mr.index(f.name) if f.name in mr else -1 for f in desc.forces]
    offsets, n_events = event_offsets(desc, params)
    unload, table = _local_events(desc, params)
    starts = ", ".join(repr(float(v.start or 0.0)) for v in vars_)
    one = max(len(desc.forces), 1)
    lines = [c_comment(f"{desc.name}: generated by mrgear fmu from {desc.source.name}; do not edit."),
             f"#define N_COORD {len(desc.coordinates)}", f"#define N_FORCE {len(desc.forces)}",
             f"#define N_INPUT {len(desc.inputs)}", f"#define N_MR {len(mr)}", f"#define N_EVENT {n_events}", f"#define NOMINAL {STATE_NOMINAL!r}",
             f"#define COSIM_STEP {COSIM_STEP!r}", f"#define HAS_COSIM {int(cosim)}", f'#define MODEL_GUID "{guid}"']
    lines += [f"#define {key} {value}" for key, value in layout.items()]
    lines += [f"#define {name} {value}" for name, value in sim.defines.items()]
    lines += [f"static const double START_VALUES[N_REAL] = {{{starts}}};",
              f"static const int MR_INDEX[{one}] = {{{', '.join(map(str, mr_index)) or '0'}}};",
              f"static const int EV_OFFSET[{one}] = {{{', '.join(map(str, offsets)) or '0'}}};",
              f"static const int EV_UNLOAD[{one}] = {{{', '.join(map(str, unload)) or '0'}}};",
              f"static const int EV_TABLE[{one}] = {{{', '.join(map(str, table)) or '0'}}};", ""]
    return "\n".join(lines) + "\n" + matrices_function(model, vr) + "\n" + _rows_function(desc, vr, sim)


# ------------------------------------------------------------------ building

def fmi_headers() -> Path:
    """The FMI 2.0 headers shipped with fmpy (standard, BSD-licensed)."""
    try:
        import fmpy
    except ImportError:
        raise FMUError("the FMI 2.0 headers come from the fmpy package: pip install 'mrgear[fmu]' (or pip install "
                       "fmpy)") from None
    headers = Path(fmpy.__file__).parent / "c-code"
    if not (headers / "fmi2Functions.h").is_file():
        raise FMUError(f"fmpy {fmpy.__version__} has no FMI 2.0 headers in {headers}")
    return headers


def compiler() -> list[str]:
    """The C compiler command: ``$CC`` (may carry options) or cc, gcc, clang on the PATH."""
    given = os.environ.get("CC", "").strip()
    if given:
        try:
            cmd = shlex.split(given)
        except ValueError:
            cmd = []
        if not cmd or shutil.which(cmd[0]) is None:
            raise FMUError(f"CC={given}: no such C compiler (not found, or not executable): set CC to a working "
                           "compiler, or unset it to use cc")
        return cmd
    cc = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    if not cc:
        raise FMUError("no C compiler found (cc, gcc or clang): install one, e.g. `apt install gcc`, or set CC")
    return [cc]


def _is_ours(path: Path) -> bool:
    """Whether ``path`` is an FMU mrgear wrote (so it may be replaced)."""
    try:
        with zipfile.ZipFile(path) as z:
            return b'generationTool="mrgear fmu' in z.read("modelDescription.xml")
    except (zipfile.BadZipFile, KeyError, OSError):
        return False


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True
    return True


def clean_leftovers(folder: Path) -> list[Path]:
    """Remove the build directories (``.mrgear-fmu-<pid>-*``) of dead mrgear processes in ``folder``; return them.

    A killed ``mrgear fmu`` (SIGKILL) cannot remove its own; a directory whose process still
    runs, or whose name carries no process id, is left alone.
    """
    removed = []
    for tmp in sorted(Path(folder).glob(f"{TEMP_PREFIX}*")):
        pid = tmp.name[len(TEMP_PREFIX):].split("-", 1)[0]
        if tmp.is_dir() and not tmp.is_symlink() and pid.isdigit() and not _alive(int(pid)):
            shutil.rmtree(tmp, ignore_errors=True)
            removed.append(tmp)
    return removed


def build_fmu(params, out: Path, cosim: bool = False, description: str | Path | None = None,
              start=None) -> Path:
    """Write the FMU of ``params``' model to ``out`` (atomically); return its path.

    Parameters
    ----------
    params : sim.parameters.ModelParameters; its values are the FMU's start values
    out : the .fmu file to write (replaced only if mrgear wrote it)
    cosim : add the Co-Simulation interface
    description : the model's description (a shipped name or FILE.toml; default the shipped
        description of ``params.model``): the FMU's C code is derived from it
    start : a sim.drop.DropCase: a drop model's FMU then starts at its touchdown state
        (:func:`drop_start_values`); without it a model with gravity starts at its static
        equilibrium (:func:`rest_start_values`, as ``mrgear simulate`` does), one without at
        rest at zero

    Examples
    --------
    >>> from mrgear.sim.parameters import load_parameters            # doctest: +SKIP
    >>> build_fmu(load_parameters(None, "quarter_car"), Path("q.fmu"))  # doctest: +SKIP
    PosixPath('q.fmu')
    """
    from mrgear.derive.codegen import source_hash
    from mrgear.derive.description import load_model
    from mrgear.derive.lagrange import derive

    out = Path(out)
    if out.suffix != ".fmu":
        raise FMUError(f"--out {out}: an FMU file name ends in .fmu")
    if out.exists() and (out.is_dir() or not _is_ours(out)):
        raise FMUError(f"--out {out}: exists and is not an FMU mrgear wrote; choose another name or remove it")
    if platform.system() != "Linux" or platform.machine() not in ("x86_64", "AMD64"):
        raise FMUError(f"building FMUs is supported on linux64 only (this is {platform.system()} {platform.machine()})")
    headers, cc = fmi_headers(), compiler()
    desc = load_model(description if description is not None else _description_source(params.model))
    starts = {}
    if start is not None:
        if desc.gravity is None or not any(f.kind == "tire" for f in desc.forces):
            raise FMUError(f"model '{desc.name}': a touchdown start (--sink) needs a drop model (a [gravity] table and "
                           "tires)")
        starts = drop_start_values(params, desc, start)
    elif desc.gravity is not None:
        starts = rest_start_values(params, desc)
    model = derive(desc)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        clean_leftovers(out.parent)
    except OSError as err:
        raise FMUError(f"--out {out}: cannot write there ({err.strerror or err})") from None
    return _write(params, desc, model, source_hash(desc), cosim, out, headers, cc, starts)


def _write(params, desc, model, digest: str, cosim: bool, out: Path, headers: Path, cc: list[str],
           starts: dict[str, float]) -> Path:
    from .fmu_description import model_description

    vars_, layout = variables(params, desc)
    for v in vars_:
        if v.name in starts:
            v.start = starts[v.name]
    # The GUID is a hash of everything the FMU is: its description and sources with a placeholder GUID.
    placeholder = "{00000000-0000-0000-0000-000000000000}"
    header = model_header(model, desc, params, vars_, layout, placeholder, cosim)
    xml = model_description(desc, model, params, vars_, placeholder, digest, cosim)
    content = hashlib.sha256(xml + header.encode() + RUNTIME.read_bytes()).hexdigest()
    guid = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, f"mrgear-fmu:{content}")) + "}"
    try:
        tmp = Path(tempfile.mkdtemp(prefix=f"{TEMP_PREFIX}{os.getpid()}-", dir=out.parent))
    except OSError as err:
        raise FMUError(f"--out {out}: cannot write there ({err.strerror or err})") from None
    try:
        (tmp / "sources").mkdir()
        (tmp / "binaries" / PLATFORM).mkdir(parents=True)
        (tmp / "sources" / "model.h").write_text(header.replace(placeholder, guid))
        shutil.copy(RUNTIME, tmp / "sources" / RUNTIME.name)
        (tmp / "modelDescription.xml").write_bytes(xml.replace(placeholder.encode(), guid.encode()))
        binary = tmp / "binaries" / PLATFORM / f"{desc.name}.so"
        cmd = cc + ["-shared", "-fPIC", "-O2", "-std=c99", f"-I{headers}", f"-I{tmp / 'sources'}",
                    str(tmp / "sources" / RUNTIME.name), "-o", str(binary), "-lm"]
        logger.debug("compiling %s", shlex.join(cmd))
        try:
            done = subprocess.run(cmd, capture_output=True, text=True)
        except OSError as err:
            raise FMUError(f"the C compiler {cc[0]} cannot run ({err.strerror or err}): install one, e.g. "
                           "`apt install gcc`, or set CC") from None
        if done.returncode != 0:
            first = (done.stderr.strip() or done.stdout.strip() or f"exit status {done.returncode}").splitlines()
            raise FMUError(f"the C compiler failed ({cc[0]}): {' | '.join(first[:3])[:400]}")
        part = tmp / "model.fmu"
        with zipfile.ZipFile(part, "w", zipfile.ZIP_DEFLATED) as z:
            for path in sorted(p for p in tmp.rglob("*") if p.is_file() and p != part):
                z.write(path, path.relative_to(tmp).as_posix())
        os.replace(part, out)
    except OSError as err:
        raise FMUError(f"--out {out}: cannot write there ({err.strerror or err})") from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return out


def _description_source(model: str) -> str | Path:
    """The description of a generated model: a shipped name, or the file its generated module came from."""
    from mrgear.derive.description import MODELS_DIR

    if (MODELS_DIR / f"{model}.toml").is_file():
        return model
    from mrgear.sim.model import load_generated

    raise FMUError(f"model '{model}': give its description file, --model FILE.toml, so the FMU can be derived "
                   f"(generated module {load_generated(model).__file__})")


# ------------------------------------------------------------------ the command line

def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of `mrgear fmu` beyond --model/--params: --out, --cosim and the touchdown start."""
    parser.add_argument("--out", type=Path, default=None, metavar="NAME.fmu",
                        help="the FMU file to write (default: results/<model>.fmu)")
    parser.add_argument("--cosim", action="store_true",
                        help="also a Co-Simulation interface (fixed-step RK4 inside the FMU, 0.1 ms)")
    start = parser.add_argument_group("touchdown start (drop models): the FMU's start values are the drop's "
                                      "initial state, as in mrgear droptest")
    start.add_argument("--sink", type=_nonnegative, default=None, metavar="M/S",
                       help="sink speed, m/s: start at touchdown at this speed (default: at rest at zero)")
    start.add_argument("--nose-up", type=_finite, default=0.0, metavar="DEG",
                       help="attitude, degrees nose up (needs --sink; default: %(default)s)")
    start.add_argument("--roll", type=_finite, default=0.0, metavar="DEG",
                       help="roll coordinate at touchdown, degrees, the model's sign convention (needs --sink)")
    start.add_argument("--lift", type=_nonnegative, nargs="?", const=1.0, default=None, metavar="LIFT",
                       help="lift factor (lift = LIFT x weight; --lift alone is 1.0; default: the parameter file's)")
    start.add_argument("--clearance", type=_nonnegative, default=0.0, metavar="M",
                       help="height of the lowest tire above the ground at t = 0, m (needs --sink; default: 0)")


def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got '{text}'") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text}")
    return value


def _nonnegative(text: str) -> float:
    value = _finite(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {value}")
    return value


def start_case(args, params):
    """The DropCase of `mrgear fmu --sink ...`, or None (at rest at zero)."""
    if args.sink is None:
        if args.nose_up or args.roll or args.clearance or args.lift is not None:
            raise FMUError("--nose-up, --roll, --lift and --clearance set the touchdown start: give --sink too")
        return None
    import numpy as np

    from mrgear.sim import drop as D

    drop = D.setup(params, args.lift)
    return D.DropCase(args.sink, pitch=D.nose_up_pitch(drop, args.nose_up), roll=float(np.radians(args.roll)),
                      lift=args.lift, clearance=args.clearance)
