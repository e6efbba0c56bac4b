"""Emit generated numeric modules from a derived model.

The output follows ANDES' habits:

* a header naming the generator, the source hash and the SymPy version, and
  saying "do not edit"; it also records the hash of the module's own text, so a
  module edited by hand is refused on load (:func:`mrgear.generated.load`);
* text from the description (its title and file name) is escaped for the
  docstring, every other string is written by ``repr``, and the equations file
  escapes it for Markdown (:mod:`derive.escaping`): a description is data;
* symbols sorted and common subexpressions eliminated so output is
  byte-for-byte deterministic;
* a file is written only when its content changes (:func:`write_if_changed`);
* :func:`stale_models` tells which generated files no longer match their source
  (a test fails on it).

Generated functions take the parameter values at call time as a mapping
``p[name] -> float``, so numeric edits need no regeneration.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import sympy as sp

from .description import ModelDescription, load_model, refuse_shipped_name, shipped_models
from .escaping import markdown_code, markdown_text, python_docstring, visible
from .lagrange import DerivedModel, derive

from mrgear import generated

_GENERATOR_FILES = ("description.py", "expressions.py", "lagrange.py", "codegen.py", "escaping.py")

#: (function name, DerivedModel attribute, docstring) of every emitted matrix.
MATRICES = (
    ("mass_matrix", "mass", "Mass matrix M (n x n)."),
    ("damping_matrix", "damping", "Viscous damping matrix C (n x n), MR dampers excluded."),
    ("stiffness_matrix", "stiffness", "Stiffness matrix K (n x n)."),
    ("force_input_matrix", "force_input", "B_F (n x forces): force element forces -> generalized forces."),
    ("ground_displacement_input_matrix", "ground_displacement_input", "B_g (n x inputs): runway displacement -> generalized forces."),
    ("ground_velocity_input_matrix", "ground_velocity_input", "B_gd (n x inputs): runway velocity -> generalized forces."),
    ("point_displacement_matrix", "point_displacement", "P (points x n): point displacements = P q."),
    ("stroke_matrix", "stroke", "S (forces x n): strokes s = S q (extension positive, paper.md §3)."),
    ("top_point_matrix", "top_point", "A (forces x n): displacement of each force element's top point = A q."),
    ("input_position_matrix", "input_position", "x (inputs x 1): longitudinal position of each runway input, m forward."),
    ("constant_force_matrix", "constant_force", "Q_0 (n x 1): constant generalized forces, gravity and lift (zero without [gravity])."),
    ("stroke_ground_matrix", "stroke_ground", "S_g (forces x inputs): strokes s = S q + S_g x_g (a tire's stroke includes the ground)."),
    ("ground_stiffness_matrix", "ground_stiffness", "K_gg (inputs x inputs): d2V/dx_g2, the springs' ground-ground block (energy balance)."),
    ("ground_damping_matrix", "ground_damping", "C_gg (inputs x inputs): d2D/dx_g'2, the dampers' ground-ground block (energy balance)."),
    ("hold_input_matrix", "hold_input", "B_h (n x held): held reference attitude -> generalized forces (no columns without [attitude_hold])."),
    ("hold_rate_input_matrix", "hold_rate_input", "B_hd (n x held): held reference rate -> generalized forces."),
    ("hold_stiffness_matrix", "hold_stiffness", "K_hh (held x held): d2V/dr2, the hold spring's reference-reference block (energy balance)."),
    ("hold_damping_matrix", "hold_damping", "C_hh (held x held): d2D/dr'2, the hold damper's reference-reference block (energy balance)."),
)


def source_hash(desc: ModelDescription) -> str:
    """SHA-256 over the model description and the generator's own source."""
    h = hashlib.sha256(desc.source.read_bytes())
    for name in _GENERATOR_FILES:
        h.update((Path(__file__).parent / name).read_bytes())
    return h.hexdigest()


def _matrix_function(name: str, doc: str, mat: sp.Matrix) -> str:
    rows, cols = mat.shape
    entries = [(i, j, mat[i, j]) for i in range(rows) for j in range(cols) if mat[i, j] != 0]
    used = sorted({str(s) for _, _, e in entries for s in e.free_symbols})
    # cse with a private prefix so temporaries never collide with parameter names.
    temps, reduced = sp.cse([e for _, _, e in entries], symbols=sp.numbered_symbols("_t"), order="canonical")
    lines = [f"def {name}(p: Mapping[str, float]) -> np.ndarray:", f'    """{doc}"""']
    lines += [f'    {s} = p["{s}"]' for s in used]
    lines += [f"    {sym} = {sp.pycode(expr)}" for sym, expr in temps]
    lines.append(f"    out = np.zeros(({rows}, {cols}))")
    for (i, j, _), expr in zip(entries, reduced):
        lines.append(f"    out[{i}, {j}] = {sp.pycode(expr)}")
    lines.append("    return out")
    return "\n".join(lines) + "\n"


def _gravity_literal(desc: ModelDescription) -> dict | None:
    g = desc.gravity
    if g is None:
        return None
    return {"acceleration": g.acceleration, "lift_factor": g.lift_factor, "lift_on": g.lift_on, "on": list(g.on)}


def _hold_literal(desc: ModelDescription) -> dict | None:
    h = desc.attitude_hold
    if h is None:
        return None
    return {"on": h.on, "reference": h.reference, "stiffness": h.stiffness, "damping": h.damping}


def render_module(model: DerivedModel) -> str:
    """The text of ``generated/<model>.py``."""
    desc = model.description
    parameters = sorted(desc.parameters, key=lambda p: p.name)
    body = [_matrix_function(fn, doc, getattr(model, attr)) for fn, attr, doc in MATRICES]
    head = [
        f'"""Numeric model "{desc.name}": {python_docstring(desc.title)}.',
        "",
        "GENERATED FILE - DO NOT EDIT.  Regenerate with `mrgear derive <its source file>`.",
        "Generator:   mrgear derive/codegen.py",
        f"Source:      {python_docstring(desc.source.name)}",
        f"Source hash: {source_hash(desc)}",
        f"SymPy:       {sp.__version__}",
        generated.UNSEALED,
        '"""',
        "",
        *(["import math"] if any("math." in f for f in body) else []),  # SymPy prints sqrt(a) as math.sqrt(a)
        "from collections.abc import Mapping",
        "",
        "import numpy as np",
        "",
        f'MODEL_NAME = "{desc.name}"',
        f'SOURCE_SHA256 = "{source_hash(desc)}"',
        f'SYMPY_VERSION = "{sp.__version__}"',
        f"COORDINATES = {tuple(c.name for c in desc.coordinates)!r}",
        f"COORDINATE_LABELS = {tuple(c.label for c in desc.coordinates)!r}",
        f"COORDINATE_UNITS = {tuple(c.unit for c in desc.coordinates)!r}",
        f"COORDINATE_ROLES = {tuple(c.role for c in desc.coordinates)!r}",
        f"INPUTS = {tuple(i.name for i in desc.inputs)!r}",
        f"INPUT_LABELS = {tuple(i.label for i in desc.inputs)!r}",
        f"INPUT_TRACKS = {tuple(i.track for i in desc.inputs)!r}",
        f"POINTS = {tuple(p.name for p in desc.points)!r}",
        f"FORCES = {tuple(f.name for f in desc.forces)!r}",
        f"FORCE_LABELS = {tuple(f.label for f in desc.forces)!r}",
        f"FORCE_GEARS = {tuple(f.gear for f in desc.forces)!r}",
        f"FORCE_INPUTS = {tuple(f.input for f in desc.forces)!r}",
        f"FORCE_KINDS = {tuple(f.kind for f in desc.forces)!r}",
        "#: [gravity] of the description: parameter names and coordinates (None: no gravity).",
        f"GRAVITY = {_gravity_literal(desc)!r}",
        "#: [attitude_hold] of the description: the held rotation, its reference and parameter names (None: no hold).",
        f"ATTITUDE_HOLD = {_hold_literal(desc)!r}",
        "#: (name, group, kind, unit) of every parameter, sorted by name.",
        "PARAMETERS = (",
        *[f"    {(p.name, p.group, p.kind, p.unit)!r}," for p in parameters],
        ")",
        "",
    ]
    symbolic = ["#: M, C, K as SymPy strings (read them with derive.expressions.parse), for symbolic comparisons.",
                "SYMBOLIC = {"]
    for key in ("mass", "damping", "stiffness"):
        mat = getattr(model, key)
        symbolic.append(f'    "{key}": (')
        symbolic += [f"        {tuple(str(mat[i, j]) for j in range(mat.cols))!r}," for i in range(mat.rows)]
        symbolic.append("    ),")
    symbolic += ["}", "", ""]
    tail = symbolic + [
        "def matrices(p: Mapping[str, float]) -> dict[str, np.ndarray]:",
        '    """All matrices above, keyed by function name without "_matrix"."""',
        "    return {",
        *[f'        "{fn.removesuffix("_matrix")}": {fn}(p),' for fn, _, _ in MATRICES],
        "    }",
        "",
    ]
    return generated.seal("\n".join(head) + "\n\n" + "\n\n".join(body) + "\n\n" + "\n".join(tail))


def render_equations(model: DerivedModel) -> str:
    """``generated/<model>_equations.md``: one equation per coordinate, in LaTeX."""
    desc = model.description
    names = {sp.Symbol(p.name, real=True): p.latex for p in desc.parameters}
    for c, q, qd, qdd in zip(desc.coordinates, model.q, model.qd, model.qdd):
        names[q] = c.latex
        names[qd] = rf"\dot{{{c.latex}}}"
        names[qdd] = rf"\ddot{{{c.latex}}}"
    for i, g, gd in zip(desc.inputs, model.xg, model.xgd):
        names[g] = i.latex
        names[gd] = rf"\dot{{{i.latex}}}"
    for f, F in zip(desc.forces, model.forces):
        names[F] = f.latex
    if desc.attitude_hold is not None:
        on = next(c for c in desc.coordinates if c.name == desc.attitude_hold.on)
        names[model.held[0]] = rf"{on.latex}^{{ref}}"
        names[model.held_d[0]] = rf"\dot{{{on.latex}}}^{{ref}}"
    lines = [
        f"# Equations of motion of `{desc.name}`",
        "",
        f"{markdown_text(desc.title)}. GENERATED FILE - DO NOT EDIT (`mrgear derive` regenerates it).",
        f"Source hash `{source_hash(desc)}`, SymPy {sp.__version__}.",
        "",
        "Derived by Lagrange's equation from the energies of",
        f"{markdown_code(desc.source.name)}; generalized forces of the force elements by virtual work.",
        "",
    ]
    for c, eq in zip(desc.coordinates, model.equations):
        lhs = sp.collect(eq.lhs, model.qdd + model.qd + model.q)
        lines += [
            f"**{markdown_text(c.label)}** (`{c.name}`)",
            "",
            "$$" + sp.latex(lhs, symbol_names=names) + " = " + sp.latex(eq.rhs, symbol_names=names) + "$$",
            "",
        ]
    return "\n".join(lines)


def write_if_changed(path: Path, text: str) -> bool:
    """Write ``text`` to ``path`` only if it differs; return whether it was written."""
    if path.is_file() and path.read_text() == text:
        return False
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(text)
    tmp.replace(path)  # atomic: a reader never sees half a module
    return True


@dataclass(frozen=True)
class GeneratedFiles:
    module: Path
    equations: Path


def generated_paths(name: str, out_dir: Path | None = None) -> GeneratedFiles:
    out_dir = generated.output_directory() if out_dir is None else Path(out_dir)
    return GeneratedFiles(out_dir / f"{name}.py", out_dir / f"{name}_equations.md")


def staleness(desc: ModelDescription, out_dir: Path | None = None) -> str | None:
    """Why the generated files of ``desc`` in ``out_dir`` are not current (None: they are)."""
    paths = generated_paths(desc.name, out_dir)
    if not (paths.module.is_file() and paths.equations.is_file()):
        return f"{paths.module if not paths.module.is_file() else paths.equations} is missing"
    text = paths.module.read_text(encoding="utf-8", errors="replace")
    if not generated.is_intact(text):
        return f"{paths.module} was edited since it was generated (its text does not match its Module hash)"
    if f'SOURCE_SHA256 = "{source_hash(desc)}"' not in text:
        return f"{visible(str(desc.source))} (or the generator) changed since {paths.module} was derived"
    return None


def is_fresh(desc: ModelDescription, out_dir: Path | None = None) -> bool:
    """Whether the generated files of ``desc`` exist, are as generated, and record its current source hash."""
    return staleness(desc, out_dir) is None


def generate(name_or_path: str | Path, out_dir: Path | None = None) -> list[Path]:
    """Derive a model (a shipped name or a description file) and write what changed; return those paths.

    Nothing is derived when the generated module already records the source hash
    (description and generator): regeneration is then a no-op in milliseconds.
    """
    desc = load_model(name_or_path)
    refuse_shipped_name(desc)
    found = generated.find(desc.name) if out_dir is None else None
    if is_fresh(desc, out_dir) or (found is not None and is_fresh(desc, found.parent)):
        return []
    model = derive(desc)
    paths = generated_paths(desc.name, out_dir)
    paths.module.parent.mkdir(parents=True, exist_ok=True)
    written = []
    if write_if_changed(paths.module, render_module(model)):
        written.append(paths.module)
    if write_if_changed(paths.equations, render_equations(model)):
        written.append(paths.equations)
    return written


def stale_models(out_dir: Path | None = None) -> list[str]:
    """Shipped models whose generated module is missing or records another source hash."""
    out_dir = generated.PACKAGE_DIR if out_dir is None else out_dir
    return [name for name in shipped_models() if not is_fresh(load_model(name), out_dir)]
