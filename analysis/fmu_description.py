"""modelDescription.xml of an mrgear FMU: variables, units, event indicators and the exact model structure.

:func:`model_description` writes the XML for the variables of :func:`analysis.fmu.variables`.
Every string that comes from a user file (title, labels, units, descriptions, the file
name) goes through ElementTree, which escapes ``& < > "`` and line breaks in attributes,
after :func:`xml_text` has replaced what XML 1.0 cannot hold at all (control characters,
lone surrogates, U+FFFE/U+FFFF) by visible escapes.

:func:`dependencies` declares which known (state, input; in initialisation also
parameter) each unknown (output, derivative, initial unknown) depends on and how, from
the structural zeros of the derived matrices:

* ``der(q) = q'`` and an output that is a state: ``constant`` (factor 1);
* a linear path through the structural matrices (``M^-1 K``, ``M^-1 C``, ``M^-1 B_g``,
  ``M^-1 B_gd``, the stroke and top-point maps ``S``, ``S_g``, ``A``, the voltage filter
  ``-eta (u - V)``): ``fixed`` (the factor depends on fixed parameters only), or
  ``constant`` where the factor is a number;
* through a force element (its stroke, rate and, for an MR element, its y, z and filtered
  voltage): ``dependent``.

The voltage commands reach only the derivatives of the filtered voltages: no output
depends on them directly, so a voltage law closed around the FMU is no algebraic loop.
``M^-1`` couples every pair of coordinates of one connected block of M.
"""

from __future__ import annotations

import re
from xml.etree import ElementTree as ET

import numpy as np
import sympy as sp

#: relative tolerance and output step of <DefaultExperiment> (see the README: settings that work)
DEFAULT_TOLERANCE = 1e-6
DEFAULT_STEP = 1e-3
_XML_BAD = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


def xml_text(text: str) -> str:
    """``text`` without the characters XML 1.0 cannot hold (replaced by ``\\xNN`` / ``\\uNNNN``)."""
    return _XML_BAD.sub(lambda m: f"\\x{ord(m.group()):02x}" if ord(m.group()) < 0x100 else f"\\u{ord(m.group()):04x}",
                        str(text))


def _pattern(mat: sp.Matrix) -> np.ndarray:
    """Structural non-zeros of a symbolic matrix."""
    return np.array([[mat[i, j] != 0 for j in range(mat.cols)] for i in range(mat.rows)], dtype=bool).reshape(
        mat.rows, mat.cols)


def _blocks(mass: sp.Matrix) -> np.ndarray:
    """Pattern of M^-1: coordinates in one connected block of M (generically every entry of the block)."""
    n = mass.rows
    linked = _pattern(mass) | np.eye(n, dtype=bool)
    reach = linked.copy()
    for k in range(n):  # transitive closure (Warshall)
        reach |= reach[:, [k]] & reach[[k], :]
    return reach


def _symbols(*entries) -> set[str]:
    return {str(s) for e in entries for s in sp.sympify(e).free_symbols}


def dependencies(model, desc, params, vars_) -> dict[str, tuple[dict[str, str], dict[str, str]]]:
    """Unknown name -> (dependencies in continuous time and at events, dependencies in initialisation).

    Each is known name -> kind (``constant``, ``fixed``, ``dependent``); the second adds the
    parameters (knowns in initialisation, where only ``constant`` and ``dependent`` apply).
    """
    from .fmu import MR_KINDS, element_parameter_names

    coords = [c.name for c in desc.coordinates]
    inputs = [i.name for i in desc.inputs]
    n = len(coords)
    S, SG, A = model.stroke, model.stroke_ground, model.top_point
    K, Cm, BF, BG, BGD, Q0 = (model.stiffness, model.damping, model.force_input, model.ground_displacement_input,
                              model.ground_velocity_input, model.constant_force)
    minv = _blocks(model.mass)
    mr = [f.name for f in desc.forces if f.kind in MR_KINDS]
    element_params = element_parameter_names(desc, params)
    eta = {f: next(p for p in element_params[f] if p.endswith("_eta")) for f in mr}

    def linear(row, names, prefix=""):
        """Known -> kind of a linear map's row: constant for a numeric factor, else fixed."""
        return {prefix + names[j]: ("constant" if row[j].is_number else "fixed")
                for j in range(len(names)) if row[j] != 0}

    def merge(*parts):
        """The union of dependencies; a known reached on two paths takes the less particular kind."""
        out: dict[str, str] = {}
        rank = {"constant": 0, "fixed": 1, "dependent": 2}
        for part in parts:
            for k, v in part.items():
                if k not in out or rank[v] > rank[out[k]]:
                    out[k] = v
        return out

    params_of = _symbols

    force_deps, force_params = {}, {}
    for i, f in enumerate(desc.forces):
        deps = {c: "dependent" for j, c in enumerate(coords) if S[i, j] != 0}
        deps |= {f"{c}_vel": "dependent" for j, c in enumerate(coords) if S[i, j] != 0}
        deps |= {f"ground_{g}": "dependent" for j, g in enumerate(inputs) if SG[i, j] != 0}
        deps |= {f"ground_vel_{g}": "dependent" for j, g in enumerate(inputs) if SG[i, j] != 0}
        if f.name in mr:
            deps |= {f"{p}_{f.name}": "dependent" for p in ("y", "z", "voltage")}
        force_deps[f.name] = deps
        force_params[f.name] = params_of(*S.row(i), *SG.row(i)) | set(element_params[f.name])

    run: dict[str, dict[str, str]] = {}
    init_params: dict[str, set[str]] = {}
    for j, c in enumerate(coords):
        run[f"der({c})"] = {f"{c}_vel": "constant"}
        init_params[f"der({c})"] = set()
        parts, used = [], set()
        for row in np.flatnonzero(minv[j]):
            parts.append({coords[m]: "fixed" for m in range(n) if K[row, m] != 0})
            parts.append({f"{coords[m]}_vel": "fixed" for m in range(n) if Cm[row, m] != 0})
            parts.append({f"ground_{inputs[m]}": "fixed" for m in range(len(inputs)) if BG[row, m] != 0})
            parts.append({f"ground_vel_{inputs[m]}": "fixed" for m in range(len(inputs)) if BGD[row, m] != 0})
            used |= params_of(*model.mass.row(row), *K.row(row), *Cm.row(row), *BG.row(row), *BGD.row(row), Q0[row], *BF.row(row))
            for i, f in enumerate(desc.forces):
                if BF[row, i] != 0:
                    parts.append(force_deps[f.name])
                    used |= force_params[f.name]
        for b in np.flatnonzero(minv[j]):
            used |= params_of(*model.mass.row(b))
        acc = merge(*parts)
        run[f"der({c}_vel)"] = acc
        run[f"{c}_acc"] = acc
        init_params[f"der({c}_vel)"] = init_params[f"{c}_acc"] = used
    for i, f in enumerate(desc.forces):
        if f.name in mr:
            for p in ("y", "z"):
                run[f"der({p}_{f.name})"] = force_deps[f.name]
                init_params[f"der({p}_{f.name})"] = force_params[f.name]
            run[f"der(voltage_{f.name})"] = {f"voltage_{f.name}": "fixed", f"voltage_cmd_{f.name}": "fixed"}
            init_params[f"der(voltage_{f.name})"] = {eta[f.name]}
        run[f"stroke_{f.name}"] = linear(S.row(i), coords) | linear(SG.row(i), inputs, "ground_")
        run[f"stroke_rate_{f.name}"] = (linear(S.row(i), [f"{c}_vel" for c in coords])
                                        | linear(SG.row(i), inputs, "ground_vel_"))
        init_params[f"stroke_{f.name}"] = init_params[f"stroke_rate_{f.name}"] = params_of(*S.row(i), *SG.row(i))
        run[f"force_{f.name}"] = force_deps[f.name]
        init_params[f"force_{f.name}"] = force_params[f.name]
        run[f"top_{f.name}"] = linear(A.row(i), coords)
        run[f"top_vel_{f.name}"] = linear(A.row(i), [f"{c}_vel" for c in coords])
        init_params[f"top_{f.name}"] = init_params[f"top_vel_{f.name}"] = params_of(*A.row(i))
    for v in vars_:  # outputs that are states
        if v.causality == "output" and v.initial == "exact":
            run[v.name] = {v.name: "constant"}
            init_params[v.name] = set()
    parameters = {v.name for v in vars_ if v.causality == "parameter"}
    out = {}
    for name, deps in run.items():
        init = {k: ("constant" if kind == "constant" else "dependent") for k, kind in deps.items()}
        out[name] = (deps, init | {p: "dependent" for p in init_params[name] & parameters})
    return out


def _unit_definitions(root: ET.Element, vars_) -> None:
    from .fmu_units import base_unit

    units = sorted({v.unit for v in vars_ if v.unit})
    node = ET.SubElement(root, "UnitDefinitions")
    for unit in units:
        u = ET.SubElement(node, "Unit", {"name": xml_text(unit)})
        base = base_unit(unit)
        if base is not None:
            factor, exps = base
            attrs = {k: str(v) for k, v in exps.items()}
            if factor != 1.0:
                attrs["factor"] = repr(factor)
            ET.SubElement(u, "BaseUnit", attrs)


def _unknowns(parent: ET.Element, tag: str, names, index: dict[str, int], deps: dict[str, dict[str, str]]) -> None:
    node = ET.SubElement(parent, tag)
    for name in names:
        d = sorted(deps[name].items(), key=lambda kv: index[kv[0]])
        ET.SubElement(node, "Unknown", {"index": str(index[name]),
                                        "dependencies": " ".join(str(index[k]) for k, _ in d),
                                        "dependenciesKind": " ".join(kind for _, kind in d)})


def model_description(desc, model, params, vars_, guid: str, source_hash: str, cosim: bool) -> bytes:
    """The bytes of modelDescription.xml for the variables of :func:`analysis.fmu.variables`."""
    from .fmu import RUNTIME, STATE_NOMINAL, event_offsets

    _, n_events = event_offsets(desc, params)
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "2.0", "modelName": desc.name, "guid": guid,
        "description": xml_text(f"{desc.title} (source {desc.source.name}, hash {source_hash}, SymPy {sp.__version__})"),
        "generationTool": "mrgear fmu (derive/ccode.py, sim/c/mrgear_fmi2.c)",
        "variableNamingConvention": "structured", "numberOfEventIndicators": str(n_events)})
    common = {"modelIdentifier": desc.name, "canGetAndSetFMUstate": "false", "canSerializeFMUstate": "false",
              "providesDirectionalDerivative": "true", "canNotUseMemoryManagementFunctions": "false"}
    me = ET.SubElement(root, "ModelExchange", common | {"completedIntegratorStepNotNeeded": "false"})
    ET.SubElement(ET.SubElement(me, "SourceFiles"), "File", {"name": RUNTIME.name})
    if cosim:
        cs = ET.SubElement(root, "CoSimulation", common | {"canHandleVariableCommunicationStepSize": "true",
                                                           "canInterpolateInputs": "false",
                                                           "maxOutputDerivativeOrder": "0"})
        ET.SubElement(ET.SubElement(cs, "SourceFiles"), "File", {"name": RUNTIME.name})
    _unit_definitions(root, vars_)
    logs = ET.SubElement(root, "LogCategories")
    ET.SubElement(logs, "Category", {"name": "logStatusError", "description": "calls that fail, and why"})
    ET.SubElement(logs, "Category", {"name": "logEvents", "description": "switches of the element laws at events"})
    ET.SubElement(root, "DefaultExperiment", {"startTime": "0.0", "stopTime": "1.0", "tolerance": repr(DEFAULT_TOLERANCE),
                                              "stepSize": repr(DEFAULT_STEP)})
    mv = ET.SubElement(root, "ModelVariables")
    index = {v.name: k + 1 for k, v in enumerate(vars_)}
    for k, v in enumerate(vars_):
        attrs = {"name": v.name, "valueReference": str(k), "causality": v.causality, "variability": v.variability}
        if v.description:
            attrs["description"] = xml_text(v.description)
        if v.initial:
            attrs["initial"] = v.initial
        sv = ET.SubElement(mv, "ScalarVariable", attrs)
        real = {}
        if v.unit:
            real["unit"] = xml_text(v.unit)
        if v.start is not None and v.initial != "calculated":
            real["start"] = repr(float(v.start))
        if v.derivative_of:
            real["derivative"] = str(index[v.derivative_of])
        if v.initial == "exact" and v.causality != "parameter":  # a state
            real["nominal"] = repr(STATE_NOMINAL)
        ET.SubElement(sv, "Real", real)
    deps = dependencies(model, desc, params, vars_)
    ms = ET.SubElement(root, "ModelStructure")
    outputs = [v.name for v in vars_ if v.causality == "output"]
    derivatives = [v.name for v in vars_ if v.derivative_of]
    _unknowns(ms, "Outputs", outputs, index, {k: d[0] for k, d in deps.items()})
    _unknowns(ms, "Derivatives", derivatives, index, {k: d[0] for k, d in deps.items()})
    initial = sorted({v for v in outputs + derivatives if vars_[index[v] - 1].initial == "calculated"}, key=index.get)
    _unknowns(ms, "InitialUnknowns", initial, index, {k: d[1] for k, d in deps.items()})
    ET.indent(root)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8")
