"""FMPy's simulation of an mrgear FMU beside mrgear's own run: the independent check of `mrgear fmu`.

:func:`fmpy_response` feeds an FMU the runway inputs (displacement and velocity)
and the constant voltages of a :class:`sim.simulate.SimulationResult` and runs it
with FMPy's own solver (SUNDIALS CVode for Model Exchange, the FMU's RK4 for
Co-Simulation); :func:`agreement` compares the RMS of every coordinate.
:func:`report` writes the figure, CSV and Markdown of the comparison.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .output import atomic_output_dir, markdown_table, write_csv
from .plotting import plt, save


#: Hz: FMPy holds continuous inputs between communication points (it sets them only there), so the
#: runway is handed over at 10 kHz: a 1 kHz hold would put steps into the ground input that CVode
#: stumbles over (error-test failures, 2 % RMS differences at rtol 1e-6).
INPUT_RATE = 10000.0


def fmpy_response(fmu: Path, result, voltage: float, coordinates, fmi_type: str = "ModelExchange",
                  start_values: dict | None = None, rtol: float = 1e-8, inputs=None) -> dict[str, np.ndarray]:
    """FMPy's run of ``fmu`` under the runway of ``inputs`` (a SimulationResult recorded at INPUT_RATE,
    default ``result``) and a constant ``voltage``; the coordinates on ``result``'s time grid."""
    from fmpy import read_model_description, simulate_fmu

    inputs = result if inputs is None else inputs
    md = read_model_description(str(fmu))
    names = [v.name for v in md.modelVariables if v.causality == "input"]
    signal = np.zeros(len(inputs.t), dtype=[("time", float)] + [(n, float) for n in names])
    signal["time"] = inputs.t
    for name in names:
        signal[name] = voltage if name.startswith("voltage_cmd_") else inputs[name]
    out = simulate_fmu(str(fmu), fmi_type=fmi_type, stop_time=float(result.t[-1]),
                       output_interval=float(inputs.t[1] - inputs.t[0]), input=signal, output=list(coordinates),
                       relative_tolerance=rtol, start_values=start_values or {})
    return {c: np.interp(result.t, out["time"], out[c]) for c in coordinates}


def agreement(result, theirs: dict[str, np.ndarray]) -> dict[str, float]:
    """|RMS_fmpy / RMS_mrgear - 1| per coordinate."""
    rms = lambda x: float(np.sqrt(np.mean(np.square(x))))
    return {c: abs(rms(theirs[c]) / rms(result[c]) - 1.0) if rms(result[c]) > 0 else abs(rms(theirs[c]))
            for c in theirs}


def report(result, theirs: dict[str, np.ndarray], out: Path, fmu_name: str, voltage: float, shown) -> dict[str, float]:
    """Figure (FMPy beside mrgear for the shown coordinates), CSV of both, and fmu.md with the agreement."""
    diff = agreement(result, theirs)
    with atomic_output_dir(out) as tmp:
        fig, axes = plt.subplots(len(shown), 1, figsize=(9, 2.2 * len(shown)), sharex=True, squeeze=False)
        for ax, c in zip(axes[:, 0], shown):
            unit = result.units[result.names.index(c)]
            ax.plot(result.t, result[c], color="C0", label="mrgear (numba kernel, RK4)")
            ax.plot(result.t, theirs[c], color="C3", linestyle="--", label="FMPy (FMU, CVode)")
            ax.set_ylabel(f"{c} [{unit}]")
            ax.grid(alpha=0.3)
        axes[0, 0].legend(loc="upper right", fontsize=8)
        axes[-1, 0].set_xlabel("time [s]")
        fig.suptitle(f"{fmu_name}: FMPy's simulation of the exported FMU beside mrgear's ({voltage:g} V)")
        save(fig, tmp / "fmu_vs_mrgear.png")
        cols = list(theirs)
        write_csv(tmp / "fmu_vs_mrgear.csv", ["t_s"] + [f"{c}_mrgear" for c in cols] + [f"{c}_fmpy" for c in cols],
                  np.column_stack([result.t] + [result[c] for c in cols] + [theirs[c] for c in cols]))
        (tmp / "fmu.md").write_text(
            f"# The model elsewhere: FMI 2.0\n\n`mrgear fmu` exported `{fmu_name}`; FMPy simulated it (Model Exchange, "
            f"CVode, rtol 1e-8) under the runway inputs of `mrgear simulate --controller constant:{voltage:g}` "
            f"(handed over at {INPUT_RATE / 1000:g} kHz).\n\n"
            "![FMPy beside mrgear](fmu_vs_mrgear.png)\n\n"
            + markdown_table(["coordinate", "RMS mrgear", "RMS FMPy", "relative difference"],
                             [(c, f"{np.sqrt(np.mean(result[c] ** 2)):.6g}", f"{np.sqrt(np.mean(theirs[c] ** 2)):.6g}",
                               f"{diff[c]:.2e}") for c in cols]))
    return diff
