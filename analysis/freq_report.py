"""`mrgear freq`: frequency responses, the linear views against the stepped-sine response, a voltage sweep.

Which outputs are drawn comes from the model's roles (sim.model.Roles): the
frequency-response figure shows every shown coordinate, all tires moving in
phase except for a roll coordinate, which is driven by the left-track tires
alone (a symmetric aircraft does not roll when every tire moves together);
the detailed comparisons use the body's heave, pitch and roll, every
occupant and the first occupant's acceleration (else the first shown
coordinates), or the outputs the caller names (``--outputs``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mrgear.sim.errors import MrgearError
from mrgear.sim.linear import linear_view
from mrgear.sim.parameters import ModelParameters

from . import frequency as fr
from . import modal
from . import stepped_sine as ssr
from .output import atomic_output_dir, markdown_code, markdown_table, markdown_text, write_csv
from .paper_data import generic_figure, study_for
from .plotting import plt, save


def response_outputs(model) -> list[tuple[str, str, str, str]]:
    """(coordinate, label, unit per m of ground input, tire selection) of every shown coordinate."""
    roles = model.roles
    left = [name for name, track in zip(model.inputs, model.input_tracks) if track == "left"]
    rows = []
    for c in roles.shown:
        tires = left[0] if roles.roles[model.index(c)] == "roll" and len(left) == 1 else "all"
        rows.append((c, roles.label(c), f"{roles.unit(c)}/m", tires))
    return rows


def reference_output(model) -> str:
    """The output the amplitude study and the voltage sweep follow: the body's heave, else the first shown."""
    return model.roles.role_of("heave") or model.roles.shown[0]


def output_choices(model) -> list[str]:
    """Every output the detailed comparisons can show: each coordinate, and the acceleration of each one
    that has no ground damper on it (``<coordinate>_acc``)."""
    return list(model.coordinates) + [f"{model.coordinates[i]}_acc" for i in fr.output_rows(model)[1]]


def default_outputs(model) -> list[str]:
    """The detailed comparisons' outputs by role: the body's heave, pitch and roll and every occupant (else the
    first three shown coordinates), and the acceleration of the first occupant (else of the heave) if it can be
    an output."""
    roles = model.roles
    picks = roles.with_role("heave", "pitch", "roll") + roles.with_role("occupant")
    picks = picks or roles.shown[:3]
    felt = (roles.with_role("occupant") or roles.with_role("heave") or [None])[0]
    if felt is not None and f"{felt}_acc" in output_choices(model):
        picks.append(f"{felt}_acc")
    return picks


def compare_outputs(model, outputs: list[str] | None = None) -> list[tuple[str, str]]:
    """(output, axis label) of the detailed comparisons: ``outputs`` (default: :func:`default_outputs`).

    Raises
    ------
    MrgearError
        An output that is neither a coordinate nor the acceleration of one without a ground damper.
    """
    roles = model.roles
    choices = output_choices(model)
    outputs = list(dict.fromkeys(outputs)) if outputs else default_outputs(model)
    unknown = [o for o in outputs if o not in choices]
    if unknown:
        raise MrgearError(f"--outputs {','.join(unknown)}: model '{model.name}' has no such output; choose from "
                          f"{', '.join(choices)}")
    rows = []
    for out in outputs:
        c = out.removesuffix("_acc")
        if out.endswith("_acc") and c in model.coordinates:
            rows.append((out, f"{roles.label(c)} acc. [({roles.unit(c)}/s$^2$)/m]"))
        else:
            rows.append((out, f"{roles.label(out)} [{roles.unit(out)}/m]"))
    return rows


def _curve_csv(path: Path, freqs, curves: dict[str, np.ndarray]) -> None:
    header = ["frequency_hz"]
    cols = [freqs]
    for name, H in curves.items():
        header += [f"{name}_magnitude", f"{name}_phase_deg"]
        cols += [np.abs(H), np.degrees(np.angle(H))]
    write_csv(path, header, np.column_stack(cols))


# ---------------------------------------------------------------- compute (no files)

def frequency_responses(params, model, freqs, voltage) -> dict:
    """The structural view's response of every shown coordinate (:func:`response_outputs`) and its peaks."""
    sys = fr.linear_system(model, fr.structural_damping(params, voltage, model), name="structural")
    curves, peak_rows = {}, []
    outputs = response_outputs(model)
    for out, _, _, tires in outputs:
        H = fr.response(sys, freqs, ssr.tire_weights(model, tires))[sys.output_labels.index(out)]
        curves[f"{out}_{tires}"] = H
        for f, m in fr.peaks(freqs, np.abs(H))[:3]:
            peak_rows.append(("structural", f"{out} ({tires})", f, m))
    return {"outputs": outputs, "curves": curves, "peaks": peak_rows}


def bode_curves(params, model, freqs, voltage, tires, outputs: list[str] | None = None) -> dict:
    """Structural and small-signal responses of the compared displacements (:func:`compare_outputs`)."""
    w = ssr.tire_weights(model, tires)
    views = {"structural": fr.linear_system(model, fr.structural_damping(params, voltage, model)),
             "small-signal": fr.linear_system(model, small_signal=params, voltage=voltage)}
    chosen = [o for o in compare_outputs(model, outputs) if o[0] in model.coordinates]
    curves = {(name, out): fr.response(sys, freqs, w)[sys.output_labels.index(out)]
              for out, _ in chosen for name, sys in views.items()}
    return {"outputs": chosen, "views": list(views), "curves": curves}


def views_and_stepped_sine(params, model, freqs, sine_freqs, voltage, amplitude, tires, progress, sine: dict,
                           outputs: list[str] | None = None) -> dict:
    """The linear views, the harmonic balance and the nonlinear stepped sine of the compared outputs."""
    w = ssr.tire_weights(model, tires)
    st = fr.linear_system(model, fr.structural_damping(params, voltage, model))
    sm = fr.linear_system(model, small_signal=params, voltage=voltage)
    views = {"structural": (st, fr.response(st, freqs, w)), "small-signal": (sm, fr.response(sm, freqs, w))}
    hb, _ = fr.harmonic_balance_response(model, params, voltage, amplitude, sine_freqs, w)
    nl = ssr.run(params, sine_freqs, amplitude, voltage, tires, progress=progress, **sine)
    chosen = compare_outputs(model, outputs)
    peak_rows, settle_rows, balance = [], [], {}
    for out, _ in chosen:
        for name, (sys, H) in views.items():
            for f, m in fr.peaks(freqs, np.abs(H[sys.output_labels.index(out)]))[:2]:
                peak_rows.append((name, out, f, m))
        if out in model.coordinates:
            balance[out] = hb[model.coordinates.index(out)]
        else:  # acceleration of a coordinate = -w^2 x
            balance[out] = -(2 * np.pi * sine_freqs) ** 2 * hb[model.coordinates.index(out.removesuffix("_acc"))]
        settle_rows.append((out, float(nl.settling[nl.names.index(out)].max())))
        for f, m in fr.peaks(sine_freqs, np.abs(nl[out]))[:2]:
            peak_rows.append(("stepped sine", out, f, m))
    return {"outputs": chosen, "views": views, "balance": balance, "hb": hb, "stepped_sine": nl,
            "peaks": peak_rows, "settling": settle_rows, "model": model}


def amplitude_study(params, model, sine_freqs, voltage, amplitudes, progress, sine: dict) -> list[tuple]:
    """Where the nonlinear reference_output response sits between the small-signal (0) and structural (1) views."""
    w = np.ones(len(model.inputs))
    st = fr.linear_system(model, fr.structural_damping(params, voltage, model))
    sm = fr.linear_system(model, small_signal=params, voltage=voltage)
    ref = reference_output(model)
    h_st = np.abs(fr.response(st, sine_freqs, w)[st.output_labels.index(ref)])
    h_sm = np.abs(fr.response(sm, sine_freqs, w)[sm.output_labels.index(ref)])
    rows = []
    for amp in amplitudes:
        nl = np.abs(ssr.run(params, sine_freqs, amp, voltage, "all", progress=progress, **sine)[ref])
        rel_sm = np.max(np.abs(nl / h_sm - 1))
        rel_st = np.max(np.abs(nl / h_st - 1))
        spread = np.log(h_st) - np.log(h_sm)
        # where the two linear views coincide (a valve shorted by a stop) there is no position between them
        position = float(np.median((np.log(nl) - np.log(h_sm)) / spread)) if np.all(np.abs(spread) > 1e-9) else None
        rows.append((amp, rel_sm, rel_st, position, float(nl.max())))
    return rows


def voltage_sweep(params, model, freqs, sine_freqs, voltages, amplitude, progress, sine: dict) -> dict:
    """The reference output's small-signal and stepped-sine responses at each voltage, and their peaks."""
    w = np.ones(len(model.inputs))
    ref = reference_output(model)
    rows, small_signal, stepped = [], {}, {}
    for v in voltages:
        sm = fr.linear_system(model, small_signal=params, voltage=v)
        h = np.abs(fr.response(sm, freqs, w)[sm.output_labels.index(ref)])
        nl = np.abs(ssr.run(params, sine_freqs, amplitude, v, "all", progress=progress, **sine)[ref])
        small_signal[v], stepped[v] = h, nl
        pk_lin = (fr.peaks(freqs, h) or [(float(freqs[np.argmax(h)]), float(h.max()))])[0]
        pk_nl = fr.peaks(sine_freqs, nl)[0] if fr.peaks(sine_freqs, nl) else (float(sine_freqs[np.argmax(nl)]), float(nl.max()))
        rows.append((v, pk_lin[0], pk_lin[1], pk_nl[0], pk_nl[1]))
    return {"reference": ref, "rows": rows, "small_signal": small_signal, "stepped_sine": stepped,
            "sine_freqs": sine_freqs}


@dataclass
class FrequencyStudy:
    """What ``mrgear freq`` computes (:func:`compute`), before :func:`write` draws and writes it."""

    params: ModelParameters
    voltage: float
    amplitude: float
    tires: str
    freqs: np.ndarray
    sine_freqs: np.ndarray
    modes: object
    responses: dict
    bode: dict
    views: dict
    sweep: dict
    amplitude_rows: list

    def summary(self) -> dict:
        return {"peaks": self.responses["peaks"] + self.views["peaks"], "sweep": self.sweep["rows"],
                "amplitude_study": self.amplitude_rows}


def compute(params: ModelParameters, voltage: float = 0.0, amplitude: float = 0.005, fmin: float = 0.2,
            fmax: float = 25.0, sine_points: int = 28, voltages=(0.0, 0.5, 1.0, 2.0, 5.0), progress: bool = True,
            tires: str = "all", sine_duration: float = 60.0, outputs: list[str] | None = None) -> FrequencyStudy:
    """Every response of ``mrgear freq``; each stepped-sine run lasts ``sine_duration`` s, fitted over its last
    third (at most 8 s).  ``outputs``: the coordinates (and ``<coordinate>_acc``) of the detailed comparisons;
    default by role (:func:`default_outputs`)."""
    from . import checks

    checks.band(fmin, fmax)
    checks.voltage(voltage)
    checks.voltages(voltages)
    checks.positive(amplitude, "amplitude")
    checks.whole(sine_points, "sine_points")
    ssr.tire_weights(params.numeric(), tires)  # an unknown selection, before any work
    if sine_duration < 3.0:
        raise MrgearError(f"--sine-duration {sine_duration} s: a stepped-sine run needs at least 3 s")
    sine = {"duration": sine_duration, "window_s": min(8.0, sine_duration / 3)}
    if not 0 < fmin < fmax:
        raise ValueError(f"need 0 < fmin < fmax (got {fmin}, {fmax})")
    freqs = np.logspace(np.log10(fmin), np.log10(fmax), 600)
    sine_freqs = np.logspace(np.log10(max(fmin, 0.3)), np.log10(fmax), sine_points)
    model = linear_view(params)  # tires and struts at their static state, once for every view
    compare_outputs(model, outputs)  # an unknown output, before any work
    modes = modal.natural_frequencies(model)
    responses = frequency_responses(params, model, freqs, voltage)
    bode = bode_curves(params, model, freqs, voltage, tires, outputs)
    views = views_and_stepped_sine(params, model, freqs, sine_freqs, voltage, amplitude, tires, progress, sine, outputs)
    # the sweep and the amplitude study look at the low modes, where the peaks move
    resonance = np.logspace(np.log10(max(fmin, 0.5)), np.log10(max(min(fmax, 5.0), fmin * 1.01)),
                            min(24, sine_points))
    sweep = voltage_sweep(params, model, freqs, resonance, voltages, amplitude, progress, sine)
    study = amplitude_study(params, model, resonance, voltage, (1e-5, 1e-4, 1e-3, 5e-3, 2e-2), progress, sine)
    return FrequencyStudy(params, voltage, amplitude, tires, freqs, sine_freqs, modes, responses, bode, views,
                          sweep, study)


# ---------------------------------------------------------------- write (figures with their CSVs, tables)

def _response_figure(study: FrequencyStudy, tmp: Path) -> str:
    outputs, curves, freqs = study.responses["outputs"], study.responses["curves"], study.freqs
    cols = min(4, len(outputs))
    rows = int(np.ceil(len(outputs) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3.5 * cols, 3.25 * rows), squeeze=False)
    for ax in axes.flat[len(outputs):]:
        ax.axis("off")
    for ax, (out, label, unit, tires) in zip(axes.flat, outputs):
        ax.semilogy(freqs, np.abs(curves[f"{out}_{tires}"]), color="k")
        ax.set_title(f"{label} ({'all tires in phase' if tires == 'all' else tires + ' alone'})", fontsize=9)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel(f"|H| [{unit}]")
        ax.grid(alpha=0.3, which="both")
    stem, title = generic_figure(study_for(study.views["model"]), "frequency_response", "frequency_response",
                                 "Frequency responses")
    fig.suptitle(f"{title}, MR {study.voltage:g} V (structural view: dampers as c0(V) x scaling)")
    save(fig, tmp / f"{stem}.png")
    _curve_csv(tmp / f"{stem}.csv", freqs, curves)
    return stem


def _bode_figure(study: FrequencyStudy, tmp: Path) -> None:
    """Bode magnitude and phase of the structural and small-signal views (the compared displacements)."""
    outputs, names, freqs = study.bode["outputs"], study.bode["views"], study.freqs
    fig, axes = plt.subplots(2, len(outputs), figsize=(min(4.7 * len(outputs), 24), 6.5), sharex=True, squeeze=False)
    curves = {}
    for j, (out, label) in enumerate(outputs):
        for name, style in zip(names, ("-", "--")):
            h = study.bode["curves"][(name, out)]
            curves[f"{name}_{out}"] = h
            axes[0, j].loglog(freqs, np.abs(h), style, label=name)
            axes[1, j].semilogx(freqs, np.degrees(np.unwrap(np.angle(h))), style, label=name)
        axes[0, j].set_title(label.split(" [")[0])
        axes[0, j].set_ylabel(f"|H| {label}")
        axes[1, j].set_ylabel("phase [deg]")
        axes[1, j].set_xlabel("frequency [Hz]")
        for ax in axes[:, j]:
            ax.grid(alpha=0.3, which="both")
    axes[0, 0].legend()
    fig.suptitle(f"Bode plots of the linear views, {study.voltage:g} V, {study.tires} tires")
    save(fig, tmp / "bode.png")
    _curve_csv(tmp / "bode.csv", freqs, curves)


def _views_figure(study: FrequencyStudy, tmp: Path) -> None:
    data, freqs, sine_freqs, amplitude = study.views, study.freqs, study.sine_freqs, study.amplitude
    outputs, views, nl, model = data["outputs"], data["views"], data["stepped_sine"], data["model"]
    cols = 2 if len(outputs) > 1 else 1
    fig, axes = plt.subplots(int(np.ceil(len(outputs) / cols)), cols, figsize=(6 * cols, 4 * np.ceil(len(outputs) / cols)),
                             squeeze=False)
    for ax in axes.flat[len(outputs):]:
        ax.axis("off")
    curves = {}
    for ax, (out, label) in zip(axes.flat, outputs):
        for (name, (sys, H)), style in zip(views.items(), ("-", "--")):
            h = H[sys.output_labels.index(out)]
            curves[f"{name}_{out}"] = h
            ax.loglog(freqs, np.abs(h), style, label=f"{name} (linear)")
        h = data["balance"][out]
        ax.loglog(sine_freqs, np.abs(h), ":", marker=".", label=f"equivalent linear (harmonic balance, X_g = {amplitude * 1e3:g} mm)")
        ax.loglog(sine_freqs, np.abs(nl[out]), "o", mfc="none", color="k", label=f"nonlinear stepped sine, X_g = {amplitude * 1e3:g} mm")
        curves[f"harmonic_balance_{out}"] = np.interp(freqs, sine_freqs, np.abs(h))
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel(f"|H| {label}")
        ax.set_title(label.split(" [")[0])
        ax.grid(alpha=0.3, which="both")
    axes.flat[0].legend(fontsize=7)
    fig.suptitle(f"Linear views of the MR gear vs the nonlinear response, {study.voltage:g} V, {study.tires} tires")
    save(fig, tmp / "views_vs_stepped_sine.png")
    _curve_csv(tmp / "linear_views.csv", freqs, curves)
    hb = data["hb"]
    _curve_csv(tmp / "stepped_sine.csv", sine_freqs, {o: nl[o] for o, _ in outputs} |
               {f"harmonic_balance_{o}": hb[model.coordinates.index(o)] for o, _ in outputs if o in model.coordinates})


def _sweep_figure(study: FrequencyStudy, tmp: Path) -> None:
    sweep, freqs, model = study.sweep, study.freqs, study.views["model"]
    ref, voltages = sweep["reference"], list(sweep["small_signal"])
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))
    cmap = plt.get_cmap("viridis")
    curves = {}
    for i, v in enumerate(voltages):
        color = cmap(i / max(1, len(voltages) - 1))
        h = sweep["small_signal"][v]
        axes[0].loglog(freqs, h, color=color, label=f"{v:g} V")
        axes[1].loglog(sweep["sine_freqs"], sweep["stepped_sine"][v], "o-", color=color, ms=3, label=f"{v:g} V")
        curves[f"small_signal_{v:g}V"] = h
    for ax, title in zip(axes, ("small-signal (linearised at rest)", f"nonlinear stepped sine, X_g = {study.amplitude * 1e3:g} mm")):
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel(f"|{ref} / x_g| {model.roles.label(ref)} [{model.roles.unit(ref)}/m]")
        ax.set_title(title)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    fig.suptitle(f"Voltage sweep: {model.roles.label(ref)} response, all tires in phase")
    save(fig, tmp / "voltage_sweep.png")
    _curve_csv(tmp / "voltage_sweep_small_signal.csv", freqs, curves)
    write_csv(tmp / "voltage_sweep_peaks.csv",
              ["voltage_V", "small_signal_peak_hz", "small_signal_peak_m_per_m", "stepped_sine_peak_hz", "stepped_sine_peak_m_per_m"],
              sweep["rows"])


def write(study: FrequencyStudy, out: Path) -> dict:
    """``out/``: every figure with its CSV, ``peaks.csv``, ``amplitude_study.csv`` and ``freq.md``, atomically."""
    model, voltage, tires = study.views["model"], study.voltage, study.tires
    peaks_response, peaks_views = study.responses["peaks"], study.views["peaks"]
    modes, sweep, amplitude_rows = study.modes, study.sweep["rows"], study.amplitude_rows
    with atomic_output_dir(out) as tmp:
        response_stem = _response_figure(study, tmp)
        _bode_figure(study, tmp)
        _views_figure(study, tmp)
        _sweep_figure(study, tmp)
        write_csv(tmp / "peaks.csv", ["view", "output", "peak_hz", "peak_magnitude"], peaks_response + peaks_views)
        write_csv(tmp / "amplitude_study.csv", ["ground_amplitude_m", "max_rel_diff_to_small_signal",
                                                "max_rel_diff_to_structural", "position_0_small_signal_1_structural",
                                                "peak_reference_per_m_0p5_to_5hz"], amplitude_rows)
        md = [f"# Frequency response of {markdown_code(model.name)} (MR {voltage:g} V)", "",
              f"![frequency response]({response_stem}.png)", "",
              "The frequency responses use the *structural* view (each damper a viscous c0(V) x gear scaling)"
              + (", the linear M, C, K model behind the paper's frequency-response figure" if study_for(model) is not None else "")
              + "; tires and struts enter at their tangent stiffness and damping at the static state; a roll "
              "coordinate is excited by its left-track tire alone (with all tires in phase a symmetric vehicle "
              "does not roll).", "",
              "Peaks of the frequency responses beside the undamped modes (derived model):", "",
              markdown_table(["output", "peak [Hz]", "|H|"], [(o, f"{f:.3f}", f"{m:.3g}") for _, o, f, m in peaks_response]),
              markdown_table(["mode", "f [Hz]", "dominant"], [(i + 1, f"{h:.3f}", markdown_text(lab)) for i, (h, lab) in enumerate(zip(modes.hz, modes.labels))]),
              "## Bode plots of the linear views", "", "![bode](bode.png)", "",
              f"## Three linear views against the nonlinear stepped-sine response ({tires} tires)", "",
              "![views](views_vs_stepped_sine.png)", "",
              markdown_table(["view", "output", "peak [Hz]", "|H|"], [(v, o, f"{f:.3f}", f"{m:.3g}") for v, o, f, m in peaks_views]),
              "Settling of the stepped-sine fits (largest change of the phasor between the last two "
              "8 s windows): " + ", ".join(f"{o} {s:.1e}" for o, s in study.views["settling"]) + ".", "",
              "## How the nonlinear response moves with amplitude", "",
              f"For each ground amplitude, the largest relative difference of the stepped-sine `{reference_output(model)}` response "
              "from each linear view, and where it sits between them (median over frequency of "
              "log(nonlinear/small-signal)/log(structural/small-signal): 0 = small-signal, 1 = structural).", "",
              markdown_table(["X_g [m]", "max rel. diff. to small-signal", "max rel. diff. to structural", "position", "peak |x/x_g| (0.5-5 Hz)"],
                             [(f"{a:g}", f"{s:.3g}", f"{t:.3g}", "-" if p is None else f"{p:.2f}", f"{m:.3g}")
                              for a, s, t, p, m in amplitude_rows]),
              "## Voltage sweep", "", "![sweep](voltage_sweep.png)", "",
              markdown_table(["V", "small-signal peak [Hz]", "|x/x_g|", "stepped-sine peak [Hz]", "|x/x_g|"],
                             [(f"{v:g}", f"{a:.3f}", f"{b:.3g}", f"{c:.3f}", f"{d:.3g}") for v, a, b, c, d in sweep])]
        (tmp / "freq.md").write_text("\n".join(md) + "\n")
    return study.summary()


def run(params: ModelParameters, out: Path, voltage: float = 0.0, amplitude: float = 0.005, fmin: float = 0.2,
        fmax: float = 25.0, sine_points: int = 28, voltages=(0.0, 0.5, 1.0, 2.0, 5.0), progress: bool = True,
        tires: str = "all", sine_duration: float = 60.0, outputs: list[str] | None = None) -> dict:
    """:func:`compute`, then :func:`write` into ``out``; returns the peaks, the voltage sweep and the amplitude study."""
    return write(compute(params, voltage, amplitude, fmin, fmax, sine_points, voltages, progress, tires, sine_duration,
                         outputs), out)
