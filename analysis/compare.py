"""`mrgear compare`: passive, PID and fuzzy on one scenario (the paper's section 4).

Writes Figs 13-19 (displacement and acceleration of bounce, pitch, roll,
pilots and seats), 21-22 (voltages), 23 (damper forces), Figs 9-10 (the
fuzzy controller), a CSV beside every figure, ``metrics.csv`` and a section
that sets our findings beside the paper's claims.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sim.controllers import Controller
from sim.controllers import fuzzy as fz
from sim.controllers.pid import PAPER_VMAX
from sim.parameters import ModelParameters
from sim.road import Scenario
from sim.simulate import SimulationResult, simulate

from .comfort import WK, comfort
from .output import atomic_output_dir, markdown_table, write_csv
from .plotting import plt, save, style_for

#: (figure number, signal, title, displacement unit label, scale to plotted unit)
FIGURES = (
    (13, "x", "Bounce of the fuselage", "displacement [mm]", 1e3, "acceleration [m/s$^2$]"),
    (14, "theta", "Pitch of the fuselage", "pitch angle [mrad]", 1e3, "angular acceleration [rad/s$^2$]"),
    (15, "beta", "Roll of the fuselage", "roll angle [mrad]", 1e3, "angular acceleration [rad/s$^2$]"),
    (16, "xp1", "Pilot 1", "displacement [mm]", 1e3, "acceleration [m/s$^2$]"),
    (17, "xk1", "Seat 1", "displacement [mm]", 1e3, "acceleration [m/s$^2$]"),
    (18, "xp2", "Pilot 2", "displacement [mm]", 1e3, "acceleration [m/s$^2$]"),
    (19, "xk2", "Seat 2", "displacement [mm]", 1e3, "acceleration [m/s$^2$]"),
)
METRIC_SIGNALS = {"bounce": "x", "pitch": "theta", "roll": "beta", "pilot1": "xp1", "pilot2": "xp2",
                  "seat1": "xk1", "seat2": "xk2"}
GEARS = (("front", "front gear"), ("rear_left", "rear-left gear"), ("rear_right", "rear-right gear"))


def run_cases(params: ModelParameters, scenario: Scenario, controllers: list[Controller]) -> dict[str, SimulationResult]:
    return {c.name: simulate(params, scenario, c) for c in controllers}


METRIC_HEADER = ["controller", "signal", "quantity", "rms", "peak", "rms_change_vs_passive_pct",
                 "wk_weighted_rms", "wk_vdv", "wk_crest_factor"]
#: ISO 2631-1 Wk measures apply to the seated people and their seats (vertical acceleration).
COMFORT_SIGNALS = ("pilot1", "pilot2", "seat1", "seat2")


def metrics_rows(results: dict[str, SimulationResult]) -> list[tuple]:
    """Rows of METRIC_HEADER (SI units); the Wk columns are filled for pilots' and seats' accelerations."""
    base = results.get("passive")
    rows = []
    for name, r in results.items():
        m = r.metrics()
        fs = 1.0 / (r.t[1] - r.t[0])
        for label, sig in METRIC_SIGNALS.items():
            for quantity, key in (("displacement", sig), ("acceleration", f"{sig}_acc")):
                change = 100 * (m[key]["rms"] / base.metrics()[key]["rms"] - 1) if base is not None else np.nan
                iso = (np.nan, np.nan, np.nan)
                if quantity == "acceleration" and label in COMFORT_SIGNALS:
                    c = comfort(r[key], fs, WK)
                    iso = (c.weighted_rms, c.vdv, c.crest_factor)
                rows.append((name, label, quantity, m[key]["rms"], m[key]["peak"], change, *iso))
    return rows


def plot_signal_figure(results, number, sig, title, disp_label, scale, acc_label, path_png, path_csv):
    fig, (ax_d, ax_a) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    cols, header = [], ["t_s"]
    for i, (name, r) in enumerate(results.items()):
        st = style_for(name, i)
        ax_d.plot(r.t, r[sig] * scale, **st)
        ax_a.plot(r.t, r[f"{sig}_acc"], **st)
        cols += [r[sig], r[f"{sig}_acc"]]
        unit = "rad" if sig in ("theta", "beta") else "m"
        header += [f"{name}_{sig}_{unit}", f"{name}_{sig}_acc_{unit}_s2"]
    ax_d.set_ylabel(disp_label)
    ax_a.set_ylabel(acc_label)
    ax_a.set_xlabel("time [s]")
    for ax in (ax_d, ax_a):
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    fig.suptitle(f"Fig. {number}. {title}: motion and acceleration")
    save(fig, path_png)
    t = next(iter(results.values())).t
    write_csv(path_csv, header, np.column_stack([t] + cols))


def plot_per_gear(results, names, prefix, ylabel, title, path_png, path_csv, extra=None):
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    cols, header = [], ["t_s"]
    t = None
    for ax, (gear, label) in zip(axes, GEARS):
        for i, name in enumerate(names):
            r = results[name]
            t = r.t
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
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    save(fig, path_png)
    write_csv(path_csv, header, np.column_stack([t] + cols))


def plot_road_profile(scenario: Scenario, labels, path_png, path_csv):
    """Stand-in for the paper's missing Fig. 12: the runway input of each tire (SPEC §4)."""
    t = np.arange(int(round(scenario.duration * 1000)) + 1) / 1000.0
    xg = scenario.runway.displacement(t)
    fig, ax = plt.subplots(figsize=(8, 3.5))
    for i, label in enumerate(labels):
        ax.plot(t, xg[:, i] * 1e3, label=label, lw=1.2, ls=("-", "--", ":")[i % 3])
    ax.set_xlabel("time [s]")
    ax.set_ylabel("runway displacement [mm]")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"Fig. 12. Road profile at each tire (scenario '{scenario.name}', {scenario.taxi_speed:g} m/s)")
    save(fig, path_png)
    write_csv(path_csv, ["t_s"] + [f"xg_{i + 1}_m" for i in range(xg.shape[1])], np.column_stack([t, xg]))


def plot_fuzzy_surface(path_png, path_csv):
    xs, vs, U = fz.control_surface()
    X, V = np.meshgrid(xs, vs, indexing="ij")
    fig = plt.figure(figsize=(7, 5))
    ax = fig.add_subplot(projection="3d")
    ax.plot_surface(X, V, U, cmap="viridis", linewidth=0, antialiased=True)
    ax.set_xlabel("displacement x [m]")
    ax.set_ylabel("velocity v [m/s]")
    ax.set_zlabel("voltage u [V]")
    ax.set_title("Fig. 9. Surface of the fuzzy logic controller")
    save(fig, path_png)
    write_csv(path_csv, ["x_m", "v_m_s", "u_V"], np.column_stack([X.ravel(), V.ravel(), U.ravel()]))


def plot_memberships(path_png, path_csv):
    fig, axes = plt.subplots(3, 1, figsize=(7, 7))
    rows = {}
    for ax, (lo, hi), sets, label in (
        (axes[0], fz.X_UNIVERSE, fz.INPUT_SETS, "displacement x [m]"),
        (axes[1], fz.V_UNIVERSE, fz.INPUT_SETS, "velocity v [m/s]"),
        (axes[2], fz.U_UNIVERSE, fz.OUTPUT_SETS, "voltage u [V]"),
    ):
        grid = np.linspace(lo, hi, 601)
        mu = fz.triangles(grid, lo, hi, len(sets))
        for name, m in zip(sets, mu):
            ax.plot(grid, m, label=name)
        rows[label] = (grid, mu, sets)
        ax.set_xlabel(label)
        ax.set_ylabel("membership [-]")
        ax.legend(ncol=7, fontsize=8, loc="upper center")
        ax.set_ylim(0, 1.25)
    fig.suptitle("Fig. 10. Membership functions of the inputs and the output")
    save(fig, path_png)
    header, cols = [], []
    for label, (grid, mu, sets) in rows.items():
        short = label.split()[0]
        header += [f"{short}_grid"] + [f"{short}_{s}" for s in sets]
        cols += [grid] + list(mu)
    write_csv(path_csv, header, np.column_stack(cols))


def _range(r, gear):
    f = r[f"force_{gear}"]
    return float(f.min()), float(f.max())


def findings(results: dict[str, SimulationResult]) -> tuple[str, list[dict]]:
    """Our numbers beside each claim of the paper's section 4 and conclusions."""
    rows = metrics_rows(results)
    change = {(c, s, q): ch for c, s, q, _, _, ch, *_ in rows}
    claims = []

    def improves(ctrl, sig, q):
        return change.get((ctrl, sig, q), np.nan) < 0

    def add(claim, ours, agree):
        claims.append({"claim": claim, "ours": ours, "agree": "yes" if agree else "no"})

    def pct(ctrl, sig, q):
        return f"{change[(ctrl, sig, q)]:+.1f} %"

    def force_ranges(label, r, front_limit, rear_limit):
        lo, hi = _range(r, "front")
        add(f"{label} front force within +/-{front_limit} N", f"[{lo:.0f}, {hi:.0f}] N", max(abs(lo), abs(hi)) <= front_limit)
        rear = [_range(r, g) for g in ("rear_left", "rear_right")]
        lo, hi = min(a for a, _ in rear), max(b for _, b in rear)
        add(f"{label} rear forces within +/-{rear_limit} N", f"[{lo:.0f}, {hi:.0f}] N", max(abs(lo), abs(hi)) <= rear_limit)

    if {"fuzzy", "passive"} <= set(results):
        for sig in ("bounce", "pitch", "roll"):
            add(f"Fuzzy reduces {sig} motion", f"RMS {pct('fuzzy', sig, 'displacement')}",
                improves("fuzzy", sig, "displacement"))
        for sig in ("bounce", "roll"):
            add(f"Fuzzy reduces {sig} acceleration", f"RMS {pct('fuzzy', sig, 'acceleration')}",
                improves("fuzzy", sig, "acceleration"))
        add("Fuzzy does *not* reduce pitch acceleration", f"RMS {pct('fuzzy', 'pitch', 'acceleration')}",
            not improves("fuzzy", "pitch", "acceleration"))
        for sig in ("pilot1", "pilot2", "seat1", "seat2"):
            ok = improves("fuzzy", sig, "displacement") and improves("fuzzy", sig, "acceleration")
            add(f"Fuzzy reduces {sig} vibration", f"displacement {pct('fuzzy', sig, 'displacement')}, "
                f"acceleration {pct('fuzzy', sig, 'acceleration')}", ok)
        fz_r = results["fuzzy"]
        vf = fz_r["voltage_cmd_front"].max()
        vr = max(fz_r["voltage_cmd_rear_left"].max(), fz_r["voltage_cmd_rear_right"].max())
        add("Fuzzy peak voltage 0.76 V front", f"{vf:.3f} V", abs(vf - 0.76) < 0.05)
        add("Fuzzy peak voltage 0.65 V rear", f"{vr:.3f} V", abs(vr - 0.65) < 0.05)
        v0 = fz.exact_voltage(0.0, 0.0)
        add("Fuzzy gives a constant voltage with no vibration", f"{float(v0):.4f} V at rest (centroid of ZE = 5/9)",
            abs(fz_r["voltage_cmd_front"][0] - v0) < 1e-9)
        force_ranges("Fuzzy", fz_r, 3000, 1000)
    if {"pid", "passive"} <= set(results):
        for sig in ("bounce", "roll"):
            add(f"PID reduces {sig} motion and acceleration",
                f"{pct('pid', sig, 'displacement')}, {pct('pid', sig, 'acceleration')}",
                improves("pid", sig, "displacement") and improves("pid", sig, "acceleration"))
        add("PID does *not* improve pitch motion or acceleration",
            f"{pct('pid', 'pitch', 'displacement')}, {pct('pid', 'pitch', 'acceleration')}",
            not (improves("pid", "pitch", "displacement") and improves("pid", "pitch", "acceleration")))
        worst = max(abs(change[("pid", s, q)]) for s in ("pilot1", "pilot2", "seat1", "seat2")
                    for q in ("displacement", "acceleration"))
        add("PID is close to passive for seats and pilots", f"largest |RMS change| {worst:.1f} %", worst < 5)
        p = results["pid"]
        force_ranges("PID", p, 1000, 500)
        vmax = dict(zip((g for g, _ in GEARS), PAPER_VMAX))
        levels = {g: set(np.unique(p[f"voltage_cmd_{g}"])) for g, _ in GEARS}
        add("PID voltage takes only 0, Vmax/2, Vmax (Heaviside law)",
            "; ".join(f"{g}: " + ", ".join(f"{v:g}" for v in sorted(vs)) + " V" for g, vs in levels.items()),
            all(vs <= {0.0, vmax[g] / 2, vmax[g]} for g, vs in levels.items()))
    if {"fuzzy", "pid"} <= set(results):
        better = sum(change[("fuzzy", s, q)] < change[("pid", s, q)] for s in METRIC_SIGNALS for q in ("displacement", "acceleration"))
        add("Fuzzy performs better than PID", f"fuzzy has the lower RMS in {better} of {2 * len(METRIC_SIGNALS)} signals",
            better > len(METRIC_SIGNALS))
    agree = sum(c["agree"] == "yes" for c in claims)
    text = (f"{agree} of {len(claims)} of the paper's claims hold in our simulation.\n\n"
            + markdown_table(["paper's claim", "ours", "agrees"], [(c["claim"], c["ours"], c["agree"]) for c in claims]))
    return text, claims


def run(params: ModelParameters, scenario: Scenario, controllers: list[Controller], out: Path) -> dict:
    results = run_cases(params, scenario, controllers)
    names = list(results)
    with atomic_output_dir(out) as tmp:
        for number, sig, title, dl, scale, al in FIGURES:
            plot_signal_figure(results, number, sig, title, dl, scale, al,
                               tmp / f"fig{number}_{sig}.png", tmp / f"fig{number}_{sig}.csv")
        semi = [n for n in names if n != "passive"]
        if "fuzzy" in results:
            plot_per_gear(results, ["fuzzy"], "voltage_cmd", "voltage [V]", "Fig. 21. Applied voltage, fuzzy logic controller",
                          tmp / "fig21_voltage_fuzzy.png", tmp / "fig21_voltage_fuzzy.csv", extra="voltage")
        if "pid" in results:
            plot_per_gear(results, ["pid"], "voltage_cmd", "voltage [V]", "Fig. 22. Applied voltage, PID + Heaviside",
                          tmp / "fig22_voltage_pid.png", tmp / "fig22_voltage_pid.csv", extra="voltage")
        plot_per_gear(results, semi or names, "force", "force [N]", "Fig. 23. Produced forces by the MR dampers",
                      tmp / "fig23_forces.png", tmp / "fig23_forces.csv")
        plot_fuzzy_surface(tmp / "fig09_fuzzy_surface.png", tmp / "fig09_fuzzy_surface.csv")
        plot_road_profile(scenario, ["front tire", "rear-left tire", "rear-right tire"],
                          tmp / "fig12_road_profile.png", tmp / "fig12_road_profile.csv")
        plot_memberships(tmp / "fig10_memberships.png", tmp / "fig10_memberships.csv")
        rows = metrics_rows(results)
        write_csv(tmp / "metrics.csv", METRIC_HEADER, [["" if isinstance(v, float) and np.isnan(v) else v for v in row]
                                                       for row in rows])
        iso = lambda v, fmt: "" if np.isnan(v) else format(v, fmt)  # noqa: E731
        md_rows = [(c, s, q, f"{r:.4g}", f"{p:.4g}", f"{ch:+.1f}", iso(w, ".4g"), iso(v, ".4g"), iso(cf, ".3g"))
                   for c, s, q, r, p, ch, w, v, cf in rows]
        text, claims = findings(results)
        figures = [f"![Fig. {num}](fig{num}_{sig}.png)" for num, sig, *_ in FIGURES]
        figures += [f"![{name}]({name}.png)" for name in ("fig21_voltage_fuzzy", "fig22_voltage_pid", "fig23_forces")
                    if (tmp / f"{name}.png").is_file()]
        (tmp / "compare.md").write_text(
            f"# Passive, PID and fuzzy on scenario `{scenario.name}`\n\n"
            + "Our findings beside the paper's section 4 and conclusions, each claim checked by the numbers "
            + "of this run (RMS and peak over the whole window, SPEC §4).\n\n" + text
            + "\n## Metrics\n\nSI units (m, rad, m/s^2, rad/s^2); `metrics.csv` has the same.\n\n"
            + markdown_table(["controller", "signal", "quantity", "RMS", "peak", "RMS vs passive [%]",
                              "Wk RMS [m/s^2]", "VDV [m/s^1.75]", "crest factor"], md_rows)
            + "\n## Figures\n\nFuzzy controller: ![Fig. 9](fig09_fuzzy_surface.png) ![Fig. 10](fig10_memberships.png)\n\n"
            + "Runway (the paper's Fig. 12 is missing; SPEC §4): ![Fig. 12](fig12_road_profile.png)\n\n"
            + "\n\n".join(figures) + "\n")
    return {"claims": claims, "metrics": rows}
