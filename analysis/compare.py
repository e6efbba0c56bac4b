"""`mrgear compare`: several voltage laws on one scenario (the paper's section 4 for aircraft10).

For any model: one figure per shown coordinate (motion and acceleration; the
model's roles decide which, sim.model.Roles), the commanded voltage of every
law but passive, the forces of every force element (passive included), the
runway under every tire and, where the fuzzy law runs, its surface and
memberships in the first MR element's own units, each with a CSV, and
``metrics.csv``.  Where the paper's study applies to the model
(analysis.paper_data), the figures carry the paper's numbers (the study
file's figure names) and a table sets our findings beside the paper's claims
(analysis/paper/claims.toml).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mrgear.sim.atomic import note_command, note_run
from mrgear.sim.controllers import Controller, controlled_forces
from mrgear.sim.controllers import fuzzy as fz
from mrgear.sim.parameters import ModelParameters
from mrgear.sim.road import Scenario
from mrgear.sim.simulate import SimulationResult, simulate, sized

from .comfort import WK, comfort
from .output import atomic_output_dir, markdown_code, markdown_table, write_csv
from .paper_data import Study, generic_figure, study_for
from .plotting import plt, save, style_for

METRIC_HEADER = ["controller", "signal", "label", "quantity", "rms", "peak", "rms_change_vs_passive_pct",
                 "wk_weighted_rms", "wk_vdv", "wk_crest_factor"]


def run_cases(params: ModelParameters, scenario: Scenario, controllers: list[Controller]) -> dict[str, SimulationResult]:
    return {c.name: simulate(params, scenario, c) for c in controllers}


def fuzzy_scales(controller: fz.FuzzyController, mr_forces: list[str]) -> list[tuple[str, float, float, float]]:
    """(element, x_scale [m], v_scale [m/s], vmax [V]) of a sized fuzzy law, one row per MR element."""
    n = len(mr_forces)
    rows = zip(mr_forces, fz.per_gear(controller.x_scale, n, "x_scale"), fz.per_gear(controller.v_scale, n, "v_scale"),
               fz.per_gear(controller.vmax, n, "vmax"))
    return [(f, float(x), float(v), float(u)) for f, x, v, u in rows]


def _change_pct(value: float, passive: float | None) -> float:
    """RMS change vs passive in %, nan (a blank cell) without a passive run or where its RMS is 0."""
    return 100 * (value / passive - 1) if passive else np.nan


def metrics_rows(results: dict[str, SimulationResult], roles) -> list[tuple]:
    """Rows of METRIC_HEADER (SI units) for every shown coordinate; Wk columns for the comfort coordinates."""
    base = results.get("passive")
    base_m = base.metrics() if base is not None else None
    rows = []
    for name, r in results.items():
        m = r.metrics()
        fs = 1.0 / (r.t[1] - r.t[0])
        for sig in roles.shown:
            for quantity, key in (("displacement", sig), ("acceleration", f"{sig}_acc")):
                change = _change_pct(m[key]["rms"], base_m[key]["rms"] if base_m else None)
                iso = (np.nan, np.nan, np.nan)
                if quantity == "acceleration" and sig in roles.comfort:
                    c = comfort(r[key], fs, WK)
                    iso = (c.weighted_rms, c.vdv, c.crest_factor)
                rows.append((name, sig, roles.label(sig), quantity, m[key]["rms"], m[key]["peak"], change, *iso))
    return rows


def _unit_labels(unit: str) -> tuple[str, float, str]:
    """Plot label and scale of a displacement in ``unit`` (m or rad), and the label of its acceleration."""
    if unit == "rad":
        return "angle [mrad]", 1e3, "angular acceleration [rad/s$^2$]"
    if unit == "m":
        return "displacement [mm]", 1e3, "acceleration [m/s$^2$]"
    return f"displacement [{unit}]", 1.0, f"acceleration [{unit}/s$^2$]"


def plot_signal_figure(results, sig, unit, title, path_png, path_csv):
    disp_label, scale, acc_label = _unit_labels(unit)
    fig, (ax_d, ax_a) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    cols, header = [], ["t_s"]
    for i, (name, r) in enumerate(results.items()):
        st = style_for(name, i)
        ax_d.plot(r.t, r[sig] * scale, **st)
        ax_a.plot(r.t, r[f"{sig}_acc"], **st)
        cols += [r[sig], r[f"{sig}_acc"]]
        header += [f"{name}_{sig}_{unit}", f"{name}_{sig}_acc_{unit}_s2"]
    ax_d.set_ylabel(disp_label)
    ax_a.set_ylabel(acc_label)
    ax_a.set_xlabel("time [s]")
    for ax in (ax_d, ax_a):
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    fig.suptitle(f"{title}: motion and acceleration")
    save(fig, path_png)
    t = next(iter(results.values())).t
    write_csv(path_csv, header, np.column_stack([t] + cols))


def plot_per_force(results, names, gears, prefix, ylabel, title, path_png, path_csv, extra=None):
    """One panel per force element ((name, label) in ``gears``), one line per law in ``names``."""
    fig, axes = plt.subplots(len(gears), 1, figsize=(8, 1.2 + 1.9 * len(gears)), sharex=True, squeeze=False)
    cols, header = [], ["t_s"]
    t = next(iter(results.values())).t
    for ax, (gear, label) in zip(axes[:, 0], gears):
        for i, name in enumerate(names):
            r = results[name]
            ax.plot(r.t, r[f"{prefix}_{gear}"], **style_for(name, i))
            cols.append(r[f"{prefix}_{gear}"])
            header.append(f"{name}_{prefix}_{gear}")
            if extra:
                ax.plot(r.t, r[f"{extra}_{gear}"], color="0.6", lw=0.8, label=f"{style_for(name, i)['label']} (filtered u)")
                cols.append(r[f"{extra}_{gear}"])
                header.append(f"{name}_{extra}_{gear}")
        ax.set_ylabel(f"{label}\n{ylabel}")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(title)
    save(fig, path_png)
    write_csv(path_csv, header, np.column_stack([t] + cols))


def plot_road_profile(scenario: Scenario, inputs, labels, title, path_png, path_csv):
    """The runway under every tire (for aircraft10 the figure the paper lacks, paper.md §4)."""
    t = np.arange(int(round(scenario.duration * 1000)) + 1) / 1000.0
    xg = scenario.runway.displacement(t)
    fig, ax = plt.subplots(figsize=(8, 3.5))
    for i, label in enumerate(labels):
        ax.plot(t, xg[:, i] * 1e3, label=label, lw=1.2, ls=("-", "--", ":", "-.")[i % 4])
    ax.set_xlabel("time [s]")
    ax.set_ylabel("runway displacement [mm]")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"{title} (scenario '{scenario.name}', {scenario.taxi_speed:g} m/s)")
    save(fig, path_png)
    write_csv(path_csv, ["t_s"] + [f"{name}_m" for name in inputs], np.column_stack([t, xg]))


def plot_fuzzy_surface(title, path_png, path_csv, scales: tuple[str, float, float, float]):
    """The law's voltage over one element's own universes (``scales``: element, x_scale, v_scale, vmax)."""
    _, x_scale, v_scale, vmax = scales
    xs, vs, U = fz.control_surface()  # on the law's normalised universes, mapped onto the element's below
    xs = xs / fz.X_UNIVERSE[1] * x_scale
    vs = vs / fz.V_UNIVERSE[1] * v_scale
    U = U / fz.U_UNIVERSE[1] * vmax
    X, V = np.meshgrid(xs, vs, indexing="ij")
    fig = plt.figure(figsize=(7, 5))
    ax = fig.add_subplot(projection="3d")
    ax.plot_surface(X, V, U, cmap="viridis", linewidth=0, antialiased=True)
    ax.set_xlabel("displacement x [m]")
    ax.set_ylabel("velocity v [m/s]")
    ax.set_zlabel("voltage u [V]")
    ax.set_title(title)
    save(fig, path_png)
    write_csv(path_csv, ["x_m", "v_m_s", "u_V"], np.column_stack([X.ravel(), V.ravel(), U.ravel()]))


def plot_memberships(title, path_png, path_csv, scales: tuple[str, float, float, float]):
    """The membership functions over one element's own universes (``scales`` as in :func:`plot_fuzzy_surface`)."""
    _, x_scale, v_scale, vmax = scales
    fig, axes = plt.subplots(3, 1, figsize=(7, 7))
    rows = {}
    for ax, (lo, hi), end, sets, label in (
        (axes[0], fz.X_UNIVERSE, x_scale, fz.INPUT_SETS, "displacement x [m]"),
        (axes[1], fz.V_UNIVERSE, v_scale, fz.INPUT_SETS, "velocity v [m/s]"),
        (axes[2], fz.U_UNIVERSE, vmax, fz.OUTPUT_SETS, "voltage u [V]"),
    ):
        grid = np.linspace(lo, hi, 601)
        mu = fz.triangles(grid, lo, hi, len(sets))
        grid = grid / hi * end  # the universe's end is the element's scale
        for name, m in zip(sets, mu):
            ax.plot(grid, m, label=name)
        rows[label] = (grid, mu, sets)
        ax.set_xlabel(label)
        ax.set_ylabel("membership [-]")
        ax.legend(ncol=7, fontsize=8, loc="upper center")
        ax.set_ylim(0, 1.25)
    fig.suptitle(title)
    save(fig, path_png)
    header, cols = [], []
    for label, (grid, mu, sets) in rows.items():
        short = label.split()[0]
        header += [f"{short}_grid"] + [f"{short}_{s}" for s in sets]
        cols += [grid] + list(mu)
    write_csv(path_csv, header, np.column_stack(cols))


def _figures(results, scenario, model, study: Study | None, tmp: Path, fuzzy: fz.FuzzyController | None) -> list[str]:
    """Write every figure and its CSV; return the file stems in report order."""
    roles = model.roles
    names = list(results)
    gears = list(zip(model.forces, model.force_gears))
    mr = [(f, g) for (f, g), kind in zip(gears, model.force_kinds) if kind in ("mr_damper", "mr_strut")]
    stems = []

    def figure(key, stem, title):
        stem, title = generic_figure(study, key, stem, title)
        stems.append(stem)
        return tmp / f"{stem}.png", tmp / f"{stem}.csv", title

    for sig in roles.shown:
        png, csv, title = figure(sig, f"motion_{sig}", roles.label(sig)[:1].upper() + roles.label(sig)[1:])
        plot_signal_figure(results, sig, roles.unit(sig), title, png, csv)
    for name in names:
        if name != "passive" and mr:
            png, csv, title = figure(f"voltage_{name}", f"voltage_{name}", f"Commanded voltage, {name}")
            plot_per_force(results, [name], mr, "voltage_cmd", "voltage [V]", title, png, csv, extra="voltage")
    png, csv, title = figure("forces", "forces", "Forces of the force elements (F: + pulls the ends together)")
    plot_per_force(results, names, gears, "force", "force [N]", title, png, csv)
    png, csv, title = figure("road", "road_profile", "Runway under each tire")
    plot_road_profile(scenario, model.inputs, model.input_labels, title, png, csv)
    if fuzzy is not None:  # the fuzzy law's surface and memberships in the first MR element's own units
        scales = fuzzy_scales(fuzzy, [f for f, _ in mr])[0]
        where = f"\n({scales[0]}: x_scale {scales[1]:.3g} m, v_scale {scales[2]:.3g} m/s, vmax {scales[3]:g} V)"
        png, csv, title = figure("fuzzy_surface", "fuzzy_surface", "Surface of the fuzzy logic controller")
        plot_fuzzy_surface(title + where, png, csv, scales)
        png, csv, title = figure("fuzzy_memberships", "fuzzy_memberships",
                                 "Membership functions of the inputs and the output")
        plot_memberships(title + where, png, csv, scales)
    return stems


@dataclass
class Comparison:
    """What ``mrgear compare`` computes (:func:`compute`), before anything is written (:func:`write`).

    ``results``: each law's run by name; ``rows``: :data:`METRIC_HEADER` rows (SI units); ``claims`` and
    ``claims_text``: the paper's claims beside this run, only for the paper's study on its scenario.
    """

    params: ModelParameters
    scenario: Scenario
    controllers: list
    results: dict
    rows: list
    claims: list
    claims_text: str

    @property
    def fuzzy(self) -> fz.FuzzyController | None:
        return next((c for c in self.controllers if isinstance(c, fz.FuzzyController)), None)


def compute(params: ModelParameters, scenario: Scenario, controllers: list[Controller]) -> Comparison:
    """Run every law on ``scenario``; its metrics and, for the paper's study, the paper's claims beside them."""
    from .paper_claims import findings

    model = params.numeric()
    study = study_for(model)
    controllers = [sized(c, params, scenario) for c in controllers]  # a fuzzy law's scales, once for the figures too
    results = run_cases(params, scenario, controllers)
    rows = metrics_rows(results, model.roles)
    claims, text = [], ""
    if study is not None and scenario.name == study.scenario:
        text, claims = findings(results, rows, {c.name: c for c in controllers})
        text = ("Our findings beside the paper's section 4 and conclusions, each claim checked by the numbers "
                "of this run (RMS and peak over the whole window, paper.md §4).\n\n" + text)
    return Comparison(params, scenario, controllers, results, rows, claims, text)


def write(comparison: Comparison, out: Path) -> dict:
    """``out/``: every figure with its CSV, ``metrics.csv`` and ``compare.md``, atomically; the summary."""
    params, scenario, results, rows = comparison.params, comparison.scenario, comparison.results, comparison.rows
    model = params.numeric()
    # mrgear.json: this model and every law's parameters as used (a caller that is not the CLI noted nothing)
    note_command("compare")
    note_run(**params.provenance(),
             laws={c.name: c.settings(controlled_forces(model)) | c.provenance() for c in comparison.controllers})
    with atomic_output_dir(out) as tmp:
        stems = _figures(results, scenario, model, study_for(model), tmp, comparison.fuzzy)
        write_csv(tmp / "metrics.csv", METRIC_HEADER, [["" if isinstance(v, float) and np.isnan(v) else v for v in row]
                                                       for row in rows])
        fmt = lambda v, spec: "" if np.isnan(v) else format(v, spec)  # noqa: E731
        md_rows = [(c, s, q, f"{r:.4g}", f"{p:.4g}", fmt(ch, "+.1f"), fmt(w, ".4g"), fmt(v, ".4g"), fmt(cf, ".3g"))
                   for c, s, _, q, r, p, ch, w, v, cf in rows]
        (tmp / "compare.md").write_text(
            f"# {', '.join(results)} on scenario {markdown_code(scenario.name)} (model `{model.name}`)\n\n"
            + comparison.claims_text
            + "\n## Metrics\n\nSI units (m, rad, m/s^2, rad/s^2); `metrics.csv` has the same. The change vs passive "
            + "is blank where the passive RMS is 0.\n\n"
            + markdown_table(["controller", "signal", "quantity", "RMS", "peak", "RMS vs passive [%]",
                              "Wk RMS [m/s^2]", "VDV [m/s^1.75]", "crest factor"], md_rows)
            + "\n## Figures\n\n" + "\n\n".join(f"![{stem}]({stem}.png)" for stem in stems) + "\n")
    return {"claims": comparison.claims, "metrics": rows, "figures": stems}


def run(params: ModelParameters, scenario: Scenario, controllers: list[Controller], out: Path) -> dict:
    """:func:`compute`, then :func:`write` into ``out``; returns the claims, metrics rows and figure stems."""
    return write(compute(params, scenario, controllers), out)
