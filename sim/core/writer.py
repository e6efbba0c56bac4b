"""Write the source of a model's simulation kernel: its own functions, then the integrator template.

The model's part is written from its :class:`~sim.core.structure.Structure`:

* ``deriv(x, g, r, vcmd, P, dx, aux)``: the right-hand side, with every state and
  input a scalar local and every non-zero of the structural product a term of the
  code (``dx[13] = G[4] * q3 + G[5] * v3 + ...``) whose value is read from the
  plant's arrays; each force element calls its kind's law (:mod:`sim.force_elements`);
* ``tops``: the top points of the force elements (for the laws and the records);
* ``stroke_accel``: the MR elements' stroke acceleration (the sub-step rule);
* ``energies``: kinetic and stored energy (kernels with energy accounting).

Then come the constants the template reads (sizes, offsets, which elements are MR,
tires or struts) and the template itself (:mod:`sim.core.template`).  The text is
deterministic: the same structure always gives the same bytes.
"""

from __future__ import annotations

from pathlib import Path

from ..force_elements import ROW_LENGTH
from ..mr_damper import DAMPER_LENGTH, ETA
from .structure import MR_KINDS, STRUT_KINDS, Pattern, Structure

TEMPLATE = Path(__file__).with_name("template.py")
#: The law each element kind calls, and whether it has an MR valve (Bouc-Wen states).
LAWS = {"tire": ("tire_law", False), "oleo": ("oleo_law", False), "mr_damper": ("mr_damper_law", True),
        "mr_strut": ("mr_strut_law", True)}

HEADER = '''"""Simulation kernel of model "{model}" (written by mrgear.sim.core.writer; do not edit).

Generated module: SHA-256 {module_sha256}
mrgear.sim code:  SHA-256 {code_digest}
Energy accounting: {energy}
"""

import numpy as np
from numba import njit

from mrgear.sim.controllers.dispatch import LAW_WORK, control
from mrgear.sim.core.integrator import (CAUSE_NONFINITE_RATE, CAUSE_SUBSTEP_CAP, FASTMATH, LEAF, LEGACY_STIFFNESS_PER_STEP,
                                        MAX_GROWTH_PER_STEP, MAX_STIFFNESS_PER_STEP, MAX_SUBSTEPS,
                                        MAX_UNCAPTURED_PER_STEP, STATUS_OK, SWITCH_CUT_MIN, etd_coefficients,
                                        hermite)
from mrgear.sim.force_elements import (C_MAX, CONTACT_AUTO, CONTACT_OFF, CONTACT_ON, mr_damper_law, mr_strut_law,
                                       oleo_law, tire_law)
from mrgear.sim.mr_damper import ETA, bouc_wen_dzdz, dzdz_at, step_rates_at, z_saturation
'''


def _sum(terms: list[str]) -> str:
    return " + ".join(terms) if terms else "0.0"


def _products(pattern: Pattern, array: str, offset: int, row_of, col_name) -> dict[int, list[str]]:
    """``{row: [f"{array}[k] * {col}", ...]}`` for every non-zero, in pattern (row-major) order."""
    out: dict[int, list[str]] = {}
    for k, (r, c) in enumerate(zip(pattern.rows, pattern.cols)):
        name = col_name(c)
        value = f"{array}[{offset + k}]"
        out.setdefault(row_of(r), []).append(value if name is None else f"{value} * {name}")
    return out


class _Names:
    """Local names of the generated code for one structure."""

    def __init__(self, st: Structure):
        self.st = st

    def g_column(self, c: int) -> str | None:
        st = self.st
        if c < st.n:
            return f"q{c}"
        if c < 2 * st.n:
            return f"v{c - st.n}"
        if c < st.col_ground:
            return f"F{c - st.col_force}"
        if c < st.col_ground_rate:
            return f"g{c - st.col_ground}"
        if c < st.col_gravity:
            return f"gv{c - st.col_ground_rate}"
        if c == st.col_gravity:
            return None  # times 1
        if c == st.col_lift:
            return "lift"
        if c < st.col_held_rate:
            return f"h{c - st.col_held}"
        return f"hv{c - st.col_held_rate}"


def plant_layout(st: Structure) -> dict[str, int]:
    """Where each block of the plant's one array of values starts (sim.core.kernel.Plant).

    Blocks: the non-zeros of G, S, S_g and A_top; the element rows (``ROW_LENGTH``
    each); the MR elements' Bouc-Wen tables (``DAMPER_LENGTH`` each); the non-zeros
    of the energy matrices (``ENERGY_MATRICES``, with energy accounting); the laws'
    top-point references (one per MR element).
    """
    sizes = [("G", st.G.nnz), ("S", st.S.nnz), ("Sg", st.Sg.nnz), ("A", st.A.nnz), ("rows", st.nf * ROW_LENGTH),
             ("bw", st.nm * DAMPER_LENGTH)]
    sizes += [(f"E_{key}", getattr(st, key).nnz) for key in ENERGY_MATRICES]
    sizes.append(("top_ref", st.nm))
    offsets, at = {}, 0
    for key, size in sizes:
        offsets[key] = at
        at += size
    offsets["end"] = at
    return offsets


def _row(layout: dict[str, int], e: int) -> str:
    start = layout["rows"] + e * ROW_LENGTH
    return f"PV[{start}:{start + ROW_LENGTH}]"


def _bw(layout: dict[str, int], j: int) -> str:
    start = layout["bw"] + j * DAMPER_LENGTH
    return f"PV[{start}:{start + DAMPER_LENGTH}]"


#: The matrices whose non-zeros the plant's ``energy`` array holds, in this order.
ENERGY_MATRICES = ("M", "K", "C", "Bg", "Bgd", "Kgg", "Cgg", "Qg", "Ql", "Bh", "Bhd", "Khh", "Chh")


def _deriv(st: Structure, energy: bool) -> list[str]:
    names = _Names(st)
    n, nf, ng, nm = st.n, st.nf, st.ng, st.nm
    lay = plant_layout(st)
    mr_slot = {e: j for j, e in enumerate(st.mr)}
    lines = [
        '@njit(cache=True, **LEAF)',
        "def deriv(x, g, r, vcmd, PV, dx, aux, contact):",
        '    """dx = f(x) with inputs g (values) and r (rates); forces, strokes, rates, valve forces (and stored energies) into aux.',
        "",
        "    contact: per element, how a tire decides it is on the ground (sim.force_elements.CONTACT_*).",
        '    """',
    ]
    lines += [f"    q{i} = x[{i}]" for i in range(n)]
    lines += [f"    v{i} = x[{n + i}]" for i in range(n)]
    lines += [f"    g{j} = g[{j}]" for j in range(ng)]
    lines += [f"    gv{j} = r[{j}]" for j in range(ng)]
    lines.append(f"    lift = g[{st.channel_lift}]")
    lines += [f"    h{j} = g[{st.channel_held + j}]" for j in range(st.nh)]
    lines += [f"    hv{j} = r[{st.channel_held + j}]" for j in range(st.nh)]
    # strokes and their rates
    s_terms = _products(st.S, "PV", lay["S"], lambda r: r, lambda c: f"q{c}")
    sd_terms = _products(st.S, "PV", lay["S"], lambda r: r, lambda c: f"v{c}")
    sg_terms = _products(st.Sg, "PV", lay["Sg"], lambda r: r, lambda c: f"g{c}")
    sgd_terms = _products(st.Sg, "PV", lay["Sg"], lambda r: r, lambda c: f"gv{c}")
    for e in range(nf):
        lines.append(f"    s{e} = {_sum(s_terms.get(e, []) + sg_terms.get(e, []))}")
        lines.append(f"    sd{e} = {_sum(sd_terms.get(e, []) + sgd_terms.get(e, []))}")
    # the element laws
    for e, kind in enumerate(st.kinds):
        law, valve = LAWS[kind]
        if valve:
            j = mr_slot[e]
            y, z, u = 2 * n + j, 2 * n + nm + j, 2 * n + 2 * nm + j
            lines.append(f"    F{e}, yd{j}, zd{j}, fv{j}, st{e}, di{e} = {law}(s{e}, sd{e}, x[{y}], x[{z}], x[{u}], "
                         f"{_row(lay, e)}, {_bw(lay, j)})")
            lines.append(f"    dx[{y}] = yd{j}")
            lines.append(f"    dx[{z}] = zd{j}")
            lines.append(f"    dx[{u}] = -PV[{lay['bw'] + j * DAMPER_LENGTH + ETA}] * (x[{u}] - vcmd[{j}])")
        elif kind == "tire":
            lines.append(f"    F{e}, st{e}, di{e}, ps{e} = {law}(s{e}, sd{e}, {_row(lay, e)}, contact[{e}])")
            lines.append(f"    aux[{_aux_push(st, energy) + e}] = ps{e}")  # its push switch, for switches()
        else:
            lines.append(f"    F{e}, st{e}, di{e} = {law}(s{e}, sd{e}, {_row(lay, e)})")
    # accelerations: the structural product, non-zeros as code
    for i in range(n):
        lines.append(f"    dx[{i}] = v{i}")
    g_terms = _products(st.G, "PV", lay["G"], lambda r: r, names.g_column)
    for i in range(n):
        lines.append(f"    dx[{n + i}] = {_sum(g_terms.get(i, []))}")
    for e in range(nf):
        lines.append(f"    aux[{e}] = F{e}")
        lines.append(f"    aux[{nf + e}] = s{e}")
        lines.append(f"    aux[{2 * nf + e}] = sd{e}")
    for j in range(nm):
        lines.append(f"    aux[{3 * nf + j}] = fv{j}")
    for j, e in enumerate(st.mr):  # the Bouc-Wen relative velocity x' - y': its sign switches the z law
        lines.append(f"    aux[{3 * nf + nm + j}] = sd{e} - yd{j}")
    if energy:
        # each element's stored energy, for the record's energies() at the same state (the laws once a step)
        lines += [f"    aux[{3 * nf + 2 * nm + e}] = st{e}" for e in range(nf)]
        lines += _power(st)
    return lines


def _power(st: Structure) -> list[str]:
    """The rates of the energy states: dissipated power, external power, each element's work."""
    n, nf, nm = st.n, st.nf, st.nm
    lay = plant_layout(st)
    off = {key: lay[f"E_{key}"] for key in ENERGY_MATRICES}
    d0 = 2 * n + 3 * nm
    terms = [f"PV[{off['C'] + k}] * v{r} * v{c}" for k, (r, c) in enumerate(zip(st.C.rows, st.C.cols))]
    terms += [f"-2.0 * PV[{off['Bgd'] + k}] * v{r} * gv{c}" for k, (r, c) in enumerate(zip(st.Bgd.rows, st.Bgd.cols))]
    terms += [f"PV[{off['Cgg'] + k}] * gv{r} * gv{c}" for k, (r, c) in enumerate(zip(st.Cgg.rows, st.Cgg.cols))]
    terms += [f"-2.0 * PV[{off['Bhd'] + k}] * v{r} * hv{c}" for k, (r, c) in enumerate(zip(st.Bhd.rows, st.Bhd.cols))]
    terms += [f"PV[{off['Chh'] + k}] * hv{r} * hv{c}" for k, (r, c) in enumerate(zip(st.Chh.rows, st.Chh.cols))]
    terms += [f"di{e}" for e in range(nf)]
    lines = [f"    dx[{d0}] = {_sum(terms)}"]
    # external power: gravity and lift on the coordinates, and the ground's work on springs,
    # dampers and elements that end on it: (-B_g^T q + K_gg xg - B_gd^T qd + C_gg xg' + S_g^T F) . xg'
    ext = [f"PV[{off['Qg'] + k}] * v{r}" for k, r in enumerate(st.Qg.rows)]
    ext += [f"lift * PV[{off['Ql'] + k}] * v{r}" for k, r in enumerate(st.Ql.rows)]
    ground = _input_forces(st, off, ("Bg", "Kgg", "Bgd", "Cgg"), "g", "gv")
    for k, (r, c) in enumerate(zip(st.Sg.rows, st.Sg.cols)):
        ground.setdefault(c, []).append(f"PV[{lay['Sg'] + k}] * F{r}")
    ext += [f"({_sum(ts)}) * gv{j}" for j, ts in sorted(ground.items())]
    # the held reference does work on the hold's spring and damper in the same way
    held = _input_forces(st, off, ("Bh", "Khh", "Bhd", "Chh"), "h", "hv")
    ext += [f"({_sum(ts)}) * hv{j}" for j, ts in sorted(held.items())]
    lines.append(f"    dx[{d0 + 1}] = {_sum(ext)}")
    for e in range(nf):
        lines.append(f"    dx[{d0 + 2 + e}] = F{e} * sd{e}")
    return lines


def _input_forces(st: Structure, off: dict[str, int], keys: tuple[str, str, str, str], value: str, rate: str
                  ) -> dict[int, list[str]]:
    """Per prescribed input j, the terms of the force its springs and dampers take, ``-B^T q + K_jj x - B_d^T qd +
    C_jj x'`` (``keys``: the patterns of B, K_jj, B_d and C_jj; ``value``, ``rate``: the inputs' local names)."""
    b, kk, bd, cc = (getattr(st, key) for key in keys)
    out: dict[int, list[str]] = {}
    for k, (r, c) in enumerate(zip(b.rows, b.cols)):
        out.setdefault(c, []).append(f"-PV[{off[keys[0]] + k}] * q{r}")
    for k, (r, c) in enumerate(zip(kk.rows, kk.cols)):
        out.setdefault(r, []).append(f"PV[{off[keys[1]] + k}] * {value}{c}")
    for k, (r, c) in enumerate(zip(bd.rows, bd.cols)):
        out.setdefault(c, []).append(f"-PV[{off[keys[2]] + k}] * v{r}")
    for k, (r, c) in enumerate(zip(cc.rows, cc.cols)):
        out.setdefault(r, []).append(f"PV[{off[keys[3]] + k}] * {rate}{c}")
    return out


def _tops(st: Structure) -> list[str]:
    lay = plant_layout(st)
    terms = _products(st.A, "PV", lay["A"], lambda r: r, lambda c: f"x[{c}]")
    rates = _products(st.A, "PV", lay["A"], lambda r: r, lambda c: f"x[{st.n + c}]")
    lines = ['@njit(cache=True, **LEAF)',
             "def tops(x, PV, top, top_vel):",
             '    """Displacement (m) and velocity (m/s) of every force element\'s top point."""']
    for e in range(st.nf):
        lines.append(f"    top[{e}] = {_sum(terms.get(e, []))}")
        lines.append(f"    top_vel[{e}] = {_sum(rates.get(e, []))}")
    return lines


def _stroke_accel(st: Structure) -> list[str]:
    terms = _products(st.S, "PV", plant_layout(st)["S"], lambda r: r, lambda c: f"k1[{st.n + c}]")
    lines = ['@njit(cache=True, **LEAF)',
             "def stroke_accel(k1, PV, out):",
             '    """Stroke acceleration (m/s^2) of each MR element from the accelerations in k1 (its structural part)."""']
    for j, e in enumerate(st.mr):
        lines.append(f"    out[{j}] = {_sum(terms.get(e, []))}")
    if not st.mr:
        lines.append("    return")
    return lines


def _energies(st: Structure) -> list[str]:
    """Kinetic energy qd^T M qd / 2 and stored energy (springs and elements) at one state.

    The elements' stored energies are those ``deriv`` left in ``aux`` at the same state (the record
    calls this right after it), so that a step evaluates the element laws once for them.
    """
    n, nf, nm = st.n, st.nf, st.nm
    lay = plant_layout(st)
    off = {key: lay[f"E_{key}"] for key in ENERGY_MATRICES}
    kinetic = [f"PV[{off['M'] + k}] * x[{n + r}] * x[{n + c}]" for k, (r, c) in enumerate(zip(st.M.rows, st.M.cols))]
    stored = [f"PV[{off['K'] + k}] * x[{r}] * x[{c}]" for k, (r, c) in enumerate(zip(st.K.rows, st.K.cols))]
    stored += [f"PV[{off['Kgg'] + k}] * g[{r}] * g[{c}]" for k, (r, c) in enumerate(zip(st.Kgg.rows, st.Kgg.cols))]
    cross = [f"PV[{off['Bg'] + k}] * x[{r}] * g[{c}]" for k, (r, c) in enumerate(zip(st.Bg.rows, st.Bg.cols))]
    hc = st.channel_held
    stored += [f"PV[{off['Khh'] + k}] * g[{hc + r}] * g[{hc + c}]" for k, (r, c) in enumerate(zip(st.Khh.rows, st.Khh.cols))]
    cross += [f"PV[{off['Bh'] + k}] * x[{r}] * g[{hc + c}]" for k, (r, c) in enumerate(zip(st.Bh.rows, st.Bh.cols))]
    lines = ['@njit(cache=True, **LEAF)',
             "def energies(x, g, PV, aux):",
             '    """Kinetic and stored energy (J): T = qd^T M qd / 2, V = q^T K q / 2 - q^T B_g xg + xg^T K_gg xg / 2',
             '    - q^T B_h r + r^T K_hh r / 2 + every element\'s stored energy (from ``deriv`` at this state, in aux)."""',
             f"    kinetic = 0.5 * ({_sum(kinetic)})",
             f"    stored = 0.5 * ({_sum(stored)}) - ({_sum(cross)})"]
    lines += [f"    stored += aux[{3 * nf + 2 * nm + e}]" for e in range(nf)]
    lines.append("    return kinetic, stored")
    return lines


def constants(st: Structure, energy: bool, z_exponential: bool = True) -> dict[str, object]:
    """The names the template reads, with their values (sizes, offsets, element sets)."""
    n, nf, nm = st.n, st.nf, st.nm
    nx = st.state_size(energy)
    n_signals = 3 * n + 5 * nf + 3 * nm + 2 * st.ng + (4 if energy else 0)
    lay = plant_layout(st)
    return {
        "OFF_ROWS": lay["rows"], "OFF_BW": lay["bw"], "OFF_TOP_REF": lay["top_ref"], "ROW_LENGTH": ROW_LENGTH,
        "DAMPER_LENGTH": DAMPER_LENGTH,
        "N": n, "NF": nf, "NM": nm, "NG": st.ng, "NCH": st.channels, "NX": nx, "NAUX": _aux_push(st, energy) + nf,
        "AUX_PUSH": _aux_push(st, energy),
        "Y0": 2 * n, "Z0": 2 * n + nm, "U0": 2 * n + 2 * nm, "D0": 2 * n + 3 * nm, "W0": 2 * n + 3 * nm + 2,
        "NSIG": n_signals, "ENERGY": energy, "Z_EXPONENTIAL": z_exponential,
        "MR": st.mr, "TIRES": st.tires, "IS_STRUT": tuple(k in STRUT_KINDS for k in st.kinds),
        "IS_TIRE": tuple(k == "tire" for k in st.kinds),
        "NSW": nm + 2 * len(st.tires) + 2 * len(st.struts),
        "SWITCH_TIRE": _switch_tires(st),
    }


def _aux_push(st: Structure, energy: bool) -> int:
    """Where ``aux`` holds each tire's push switch (sim.force_elements.tire_law), indexed by element: after the
    forces, strokes, rates, valve forces, Bouc-Wen relative velocities and (with energy accounting) stored
    energies."""
    return 3 * st.nf + 2 * st.nm + (st.nf if energy else 0)


def _switch_tires(st: Structure) -> tuple[int, ...]:
    """Per switch function (in sim.core.template.switches' order), the tire whose touchdown it marks, else -1."""
    out = [-1] * st.nm
    for e, kind in enumerate(st.kinds):
        if kind == "tire":
            out += [e, -1]  # its compression (a touchdown when it turns positive), then its push
        elif kind in STRUT_KINDS:
            out += [-1, -1]
    return tuple(out)


def _constant_lines(values: dict[str, object]) -> list[str]:
    lines = []
    for key, value in values.items():
        if isinstance(value, tuple):
            dtype = "np.bool_" if value and isinstance(value[0], bool) else "np.int64"
            lines.append(f"{key} = np.array({list(value)!r}, dtype={dtype})")
        else:
            lines.append(f"{key} = {value!r}")
    return lines


def kernel_source(st: Structure, energy: bool, code_digest: str, z_exponential: bool = True) -> str:
    """The whole text of the kernel file of ``st`` (with or without energy accounting)."""
    assert all(k in LAWS for k in st.kinds), st.kinds
    parts = [HEADER.format(model=st.model, module_sha256=st.module_sha256, code_digest=code_digest,
                           energy="yes" if energy else "no")]
    parts.append("\n".join(_constant_lines(constants(st, energy, z_exponential))) + "\n")
    parts.append("\n".join(_deriv(st, energy)) + "\n")
    parts.append("\n".join(_tops(st)) + "\n")
    parts.append("\n".join(_stroke_accel(st)) + "\n")
    if energy:
        parts.append("\n".join(_energies(st)) + "\n")
    parts.append(TEMPLATE.read_text())
    return "\n\n".join(parts)


__all__ = ["kernel_source", "constants", "plant_layout", "ENERGY_MATRICES", "MR_KINDS"]
