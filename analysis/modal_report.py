"""`mrgear modal`: frequency tables, the paper comparison and mode-shape figure."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import sympy as sp

from mrgear.sim.linear import linear_view
from mrgear.sim.model import load_generated
from mrgear.sim.parameters import ModelParameters

from . import modal
from .output import atomic_output_dir, display_path, markdown_code, markdown_table, markdown_text, write_csv
from .paper_data import PrintedModel, real_matrix, study_for
from .plotting import plt, save


def derived_symbolic(model_name: str, key: str) -> sp.Matrix:
    """M, C or K of a generated model as a SymPy matrix."""
    module = load_generated(model_name)
    return real_matrix(module.SYMBOLIC[key], [name for name, *_ in module.PARAMETERS])


def paper_comparison_rows(params: ModelParameters, modes: modal.Modes, printed: PrintedModel):
    """(mode, published, printed-matrix, derived, label), each column sorted ascending."""
    published = np.sort(printed.published_frequencies)
    printed_w = modal.printed_matrix_frequencies(printed, params.values)
    return [
        (i + 1, published[i], printed_w[i], modes.omega[i], modes.labels[i])
        for i in range(len(modes.omega))
    ]


def _fmt_complex(w: complex) -> str:
    return f"{w.real:.4f} {'+' if w.imag >= 0 else '-'} {abs(w.imag):.4f}j" if abs(w.imag) > 1e-9 else f"{w.real:.4f}"


def reference_lengths(model) -> dict[str, float]:
    """For each rotation (unit "rad"): the largest lever arm of a force element on it, m/rad (1 m if none acts).

    A rotation times its reference length is the displacement it gives at its
    farthest force element, so it compares with the translations in metres.
    """
    S = np.abs(np.asarray(model.S, float))
    return {c: (float(S[:, i].max()) if S.size and S[:, i].max() > 0 else 1.0)
            for i, (c, u) in enumerate(zip(model.coordinates, model.coordinate_units)) if u == "rad"}


def plotted_shapes(modes: modal.Modes, model) -> np.ndarray:
    """Each mode shape in metres (rotations times :func:`reference_lengths`), normalised to max |entry| = 1."""
    lengths = reference_lengths(model)
    scale = np.array([lengths.get(c, 1.0) for c in model.coordinates])
    shapes = modes.shapes.astype(float) * scale[:, None]
    return shapes / np.max(np.abs(shapes), axis=0)


def plot_mode_shapes(modes: modal.Modes, model, path: Path) -> np.ndarray:
    """Bar chart of every mode (:func:`plotted_shapes`, rotations hatched); returns the plotted values
    (coordinate x mode)."""
    n = len(modes.omega)
    shown = plotted_shapes(modes, model)
    lengths = reference_lengths(model)
    rotation = [c in lengths for c in model.coordinates]
    cols = min(5, n)
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.0 * rows), sharey=True, squeeze=False)
    for j, ax in enumerate(axes.flat):
        if j >= n:
            ax.axis("off")
            continue
        shape = shown[:, j]
        ax.bar(range(len(shape)), shape, color=["tab:red" if v < 0 else "tab:blue" for v in shape],
               hatch=[("//" if r else "") for r in rotation], edgecolor="k", linewidth=0.3)
        ax.set_xticks(range(len(shape)), model.coordinate_labels, rotation=90, fontsize=7)
        ax.axhline(0, color="k", lw=0.5)
        ax.set_title(f"mode {j + 1}: {modes.omega[j]:.2f} rad/s\n({modes.hz[j]:.2f} Hz) {modes.labels[j]}", fontsize=8)
    axes[0, 0].set_ylabel("normalised amplitude [-]")
    title = "Undamped mode shapes (derived model), normalised to max |entry| = 1"
    if lengths:
        title += ("\nrotations (hatched) as the displacement at their farthest force element: "
                  + ", ".join(f"{c} x {L:.3g} m" for c, L in lengths.items()))
    fig.suptitle(title)
    save(fig, path)
    return shown


@dataclass(frozen=True)
class ModalStudy:
    """What ``mrgear modal`` computes (:func:`compute`), before anything is written (:func:`write`).

    ``model``: the linear view (tires and struts at their static state); ``paper_rows``: (mode, published,
    printed-matrix, derived [rad/s], label) and ``stiffness_rows``: where the printed K differs, both only for
    the paper's study model (else None).
    """

    params: ModelParameters
    model: object
    modes: modal.Modes
    damped: object
    viscous: float | None
    paper_rows: list | None = None
    stiffness_rows: list | None = None

    def summary(self) -> dict:
        """The numbers a caller reads: frequencies (rad/s) and labels, and the paper comparison if any."""
        out = {"omega_rad_s": self.modes.omega.tolist(), "labels": self.modes.labels}
        if self.paper_rows is not None:
            out["paper_comparison"] = [[m, p, [pm.real, pm.imag], d] for m, p, pm, d, _ in self.paper_rows]
            out["stiffness_differences"] = [r[0] for r in self.stiffness_rows]
        return out


def compute(params: ModelParameters, viscous: float | None = None) -> ModalStudy:
    """Undamped and damped modes of ``params``' model (each MR damper viscous at ``viscous`` N s/m, default its
    c0 at 0 V), and for the paper's study model the comparison with the paper's printed matrices."""
    model = linear_view(params)  # tires and struts at their static state under gravity
    modes = modal.natural_frequencies(model)
    damped = modal.damped_modes(model, params, viscous=viscous)
    study = study_for(model)
    if study is None:
        return ModalStudy(params, model, modes, damped, viscous)
    rows = paper_comparison_rows(params, modes, study.printed)
    diffs = modal.stiffness_differences(study.printed, derived_symbolic(params.model, "stiffness"), model.coordinates)
    diff_rows = [(f"K[{d.row + 1},{d.col + 1}]", model.coordinates[d.row], model.coordinates[d.col],
                  str(d.printed), str(sp.factor(d.derived)), d.equation) for d in diffs]
    return ModalStudy(params, model, modes, damped, viscous, rows, diff_rows)


def write(result: ModalStudy, out: Path) -> dict:
    """``out/`` (results/modal): CSV and Markdown tables and the mode-shape figure, atomically; the summary."""
    params, model, modes, damped, viscous = result.params, result.model, result.modes, result.damped, result.viscous
    with atomic_output_dir(out) as tmp:
        write_csv(tmp / "frequencies.csv", ["mode", "omega_rad_s", "freq_hz", "dominant"],
                  [(i + 1, w, w / (2 * np.pi), lab) for i, (w, lab) in enumerate(zip(modes.omega, modes.labels))])
        write_csv(tmp / "mode_shapes.csv", ["coordinate"] + [f"mode{j + 1}" for j in range(model.n)],
                  [(c, *modes.shapes[i]) for i, c in enumerate(model.coordinates)])
        c_note = f"{viscous:g} N s/m" if viscous is not None else "c0(0 V) of each element's Bouc-Wen table"
        write_csv(tmp / "damped_modes.csv", ["pole_real", "pole_imag", "omega_n_rad_s", "zeta"],
                  [(p.real, p.imag, w, z) for p, w, z in zip(damped.poles, damped.omega, damped.zeta)])
        plotted = plot_mode_shapes(modes, model, tmp / "mode_shapes.png")
        write_csv(tmp / "mode_shapes_plotted.csv", ["coordinate", "unit"] + [f"mode{j + 1}" for j in range(model.n)],
                  [(c, u, *plotted[i]) for i, (c, u) in enumerate(zip(model.coordinates, model.coordinate_units))])
        md = [f"# Modal analysis of `{params.model}`", "",
              f"Parameters: {markdown_code(display_path(params.source))}.", "",
              "## Undamped natural frequencies (derived model)", "",
              markdown_table(["mode", "omega [rad/s]", "f [Hz]", "dominant coordinates"],
                             [(i + 1, f"{w:.4f}", f"{w / (2 * np.pi):.4f}", markdown_text(lab))
                              for i, (w, lab) in enumerate(zip(modes.omega, modes.labels))]),
              f"## Damped modes (MR dampers as viscous, c = scaling x {c_note})", "",
              markdown_table(["pole [1/s]", "omega_n [rad/s]", "zeta [-]"],
                             [(_fmt_complex(p), f"{w:.4f}", f"{z:.4f}")
                              for p, w, z in zip(damped.poles, damped.omega, damped.zeta) if p.imag >= 0])]
        if result.paper_rows is not None:
            rows, diff_rows = result.paper_rows, result.stiffness_rows
            write_csv(tmp / "paper_comparison.csv",
                      ["mode", "published_rad_s", "printed_matrix_rad_s", "derived_rad_s", "dominant"], rows)
            md += ["## Paper comparison (paper.md §2.3-2.4)", "",
                   "Columns sorted ascending. *Printed matrix*: eigenvalues of the stiffness matrix exactly "
                   "as the appendix prints it (non-symmetric, so a complex pair appears). *Derived*: "
                   "Lagrange's equation on the energies.", "",
                   markdown_table(["mode", "published [rad/s]", "printed matrix [rad/s]", "derived [rad/s]", "derived mode"],
                                  [(m, f"{p:.4f}", _fmt_complex(pm), f"{d:.4f}", markdown_text(lab))
                                   for m, p, pm, d, lab in rows])]
            write_csv(tmp / "stiffness_differences.csv",
                      ["entry", "row_coordinate", "col_coordinate", "printed", "derived", "equation"], diff_rows)
            md += ["## Where the printed stiffness matrix differs from the derived one", "",
                   "Row i of K is the stiffness part of the equation of motion of coordinate i, so each "
                   "entry traces to one of eqs (10)-(19) (paper.md §2.3).", "",
                   markdown_table(["entry", "row", "column", "printed", "derived", "equation"], diff_rows)]
        lengths = reference_lengths(model)
        md += ["", "![mode shapes](mode_shapes.png)", "",
               "`mode_shapes.csv`: the mass-normalised shapes (phi^T M phi = I, SI units); "
               "`mode_shapes_plotted.csv`: the figure's values, each rotation times its reference length (the "
               "largest lever arm of a force element on it"
               + (": " + ", ".join(f"`{c}` {L:.4g} m" for c, L in lengths.items()) if lengths else "")
               + "), normalised to max |entry| = 1 in every mode.", ""]
        (tmp / "modal.md").write_text("\n".join(md))
    return result.summary()


def run(params: ModelParameters, out: Path, viscous: float | None = None) -> dict:
    """:func:`compute`, then :func:`write` into ``out`` (results/modal); returns the summary."""
    return write(compute(params, viscous), out)
