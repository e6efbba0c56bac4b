"""C code of a derived model's structural matrices, for FMUs (``mrgear fmu``).

The same matrices as :mod:`derive.codegen` emits for Python, printed by SymPy's
C printer after one common-subexpression elimination over all of them, as one
function of the parameter values at their value references::

    void model_matrices(const double *r, double *M, double *C, double *K, double *BF,
                        double *BG, double *BGD, double *S, double *SG, double *A, double *Q0)

Arrays are row-major.  Parameters become ``p_<name>`` locals (so a parameter
named like a C keyword or an argument cannot collide); the output is
deterministic (sorted symbols, canonical CSE order).
"""

from __future__ import annotations

import sympy as sp

from .lagrange import DerivedModel

#: (C argument, DerivedModel attribute) in the order of model_matrices' arguments.
MATRIX_ARGUMENTS = (
    ("M", "mass"), ("C", "damping"), ("K", "stiffness"), ("BF", "force_input"),
    ("BG", "ground_displacement_input"), ("BGD", "ground_velocity_input"), ("S", "stroke"),
    ("SG", "stroke_ground"), ("A", "top_point"), ("Q0", "constant_force"),
)


def _matrix(model: DerivedModel, attr: str) -> sp.Matrix:
    """A matrix of the C runtime: the model's, with an attitude hold's reference held at a parameter.

    The FMU holds each held reference attitude (``[attitude_hold]``) constant at a parameter of
    its own name, so its inputs enter the constant generalized forces: ``Q_0 + B_h r``.
    """
    mat = getattr(model, attr)
    if attr == "constant_force" and model.held:
        mat = mat + model.hold_input * sp.Matrix(model.held)
    return mat


def matrices_function(model: DerivedModel, value_reference: dict[str, int]) -> str:
    """The C text of ``model_matrices`` with parameter ``name`` read from ``r[value_reference[name]]``."""
    rename = {sp.Symbol(p.name, real=True): sp.Symbol(f"p_{p.name}", real=True) for p in model.description.parameters}
    rename |= {r: sp.Symbol(f"p_{r.name}", real=True) for r in model.held}
    entries = []
    for arg, attr in MATRIX_ARGUMENTS:
        mat = _matrix(model, attr)
        for i in range(mat.rows):
            for j in range(mat.cols):
                if mat[i, j] != 0:
                    entries.append((arg, i * mat.cols + j, mat[i, j].xreplace(rename)))
    used = sorted({str(s) for _, _, e in entries for s in e.free_symbols})
    temps, reduced = sp.cse([e for _, _, e in entries], symbols=sp.numbered_symbols("t_"), order="canonical")
    args = ", ".join(f"double *{arg}" for arg, _ in MATRIX_ARGUMENTS)
    lines = [f"static void model_matrices(const double *r, {args}) {{", "    int i;"]
    for arg, attr in MATRIX_ARGUMENTS:
        mat = _matrix(model, attr)
        if mat.rows * mat.cols:
            lines.append(f"    for (i = 0; i < {mat.rows * mat.cols}; i++) {arg}[i] = 0.0;")
    lines += [f"    const double {s} = r[{value_reference[s[2:]]}];" for s in used]
    lines += [f"    const double {sym} = {sp.ccode(expr)};" for sym, expr in temps]
    lines += [f"    {arg}[{k}] = {sp.ccode(expr)};" for (arg, k, _), expr in zip(entries, reduced)]
    lines.append("}")
    return "\n".join(lines) + "\n"


def c_comment(text: str) -> str:
    """``/* text */`` with ``text`` made safe for a C comment: printable ASCII only (others as ``\\xNN`` or
    ``\\uNNNN``), ``*/`` broken up, one line.

    Examples
    --------
    >>> c_comment('a */ b')
    '/* a * / b */'
    """
    return "/* " + _printable(text).replace("*/", "* /") + " */"


def c_string(text: str) -> str:
    """``text`` as a C string literal: backslash, quote and every character outside printable ASCII escaped
    (octal escapes for bytes of the UTF-8 encoding, so no escape runs into a following digit), and ``?``
    escaped against trigraphs.

    Examples
    --------
    >>> print(c_string('say "hi"'))
    "say \\"hi\\""
    """
    out = []
    for byte in text.encode("utf-8"):
        ch = chr(byte)
        if ch in '"\\?':
            out.append("\\" + ch)
        elif 0x20 <= byte < 0x7F:
            out.append(ch)
        else:
            out.append(f"\\{byte:03o}")
    return '"' + "".join(out) + '"'


def _printable(text: str) -> str:
    return "".join(ch if 0x20 <= ord(ch) < 0x7F else ("\\n" if ch == "\n" else
                   (f"\\x{ord(ch):02x}" if ord(ch) < 0x100 else f"\\u{ord(ch):04x}")) for ch in text)
