"""`mrgear hysteresis`: the damper alone under a sinusoidal stroke (the paper's setting: paper.md §7)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mrgear.sim.errors import MrgearError
from mrgear.sim.mr_damper import MRDamperParams, sine_response, z_saturation
from mrgear.sim.records import require_memory

from .output import atomic_output_dir, markdown_table, write_csv
from .plotting import plt, save

#: Most integration steps of one sine response (its four recorded arrays then hold 2.6 GB).
MAX_SINE_STEPS = 10_000_000
_BYTES_PER_STEP = 4 * 8  # t, x, xdot, F


def sine_steps(damper: MRDamperParams, freq_hz: float, amp_m: float, voltages, cycles: int,
               steps_per_cycle: int = 4000) -> int:
    """Steps per cycle for :func:`~mrgear.sim.mr_damper.sine_response` that resolve every rate of the damper.

    sine_response resolves the Bouc-Wen z equation near saturation; a slow
    stroke needs more than that too: RK4 keeps ``rate x dt`` at most 1 here for
    the voltage filter (eta) and the internal dashpot, whose rate at rest is
    ``(k0 + A alpha) / (c0 + c1)`` (the non-zero eigenvalue of the y, z equations
    linearised at z = 0), taken at 0 V and at each voltage.

    Raises
    ------
    MrgearError
        If the loops would need more than MAX_SINE_STEPS steps or more memory than the machine has to spare.
    """
    p = damper
    rates = {"the voltage filter eta": p.eta}
    for u in {0.0, *map(float, voltages)}:
        dashpot = (p.k0 + p.A * (p.alpha_a + p.alpha_b * u)) / (p.c0a + p.c1a + (p.c0b + p.c1b) * u)
        rates[f"the dashpot (k0 + A alpha)/(c0 + c1) at {u:g} V"] = dashpot
    zeta = p.n * z_saturation(p.as_array()) ** (p.n - 1) * (p.beta + p.gamma) * 2 * math.pi * freq_hz * amp_m
    rates["the Bouc-Wen z equation n z_sat^(n-1) (beta + gamma) |x'|"] = zeta
    cause, rate = max(rates.items(), key=lambda kv: kv[1])
    per_cycle = max(float(steps_per_cycle), math.ceil(rate / freq_hz)) if math.isfinite(rate) else math.inf
    total = cycles * per_cycle
    what = f"a {amp_m:g} m, {freq_hz:g} Hz stroke of the damper"
    if not total <= MAX_SINE_STEPS:
        raise MrgearError(f"{what} needs {total:.3g} integration steps for {cycles} cycle(s), more than "
                          f"{MAX_SINE_STEPS:.0e} ({total * _BYTES_PER_STEP / 2 ** 30:.3g} GiB): its fastest rate is "
                          f"{rate:.3g} 1/s, from {cause}; a faster or smaller stroke, fewer cycles, or other "
                          "[mr_damper] values")
    require_memory(total * len(voltages) * _BYTES_PER_STEP, what, "fewer cycles or voltages")  # all loops are kept
    return int(per_cycle)


@dataclass(frozen=True)
class HysteresisStudy:
    """The damper's loops under a sinusoidal stroke, computed (:func:`compute`) and not yet written (:func:`write`).

    ``responses``: per voltage (V) the whole response (mrgear.sim.mr_damper.sine_response); ``peaks``: per voltage
    the last cycle's force extremes (N) and dissipated energy (J).
    """

    freq_hz: float
    amp_m: float
    cycles: int
    scaling: float
    responses: dict
    peaks: list[dict]


def compute(damper: MRDamperParams, freq_hz: float = 2.0, amp_m: float = 0.005, voltages=(0.0, 2.0, 4.0),
            cycles: int = 5, scaling: float = 1.0) -> HysteresisStudy:
    """The loops at each voltage (V) of a ``freq_hz`` (Hz), ``amp_m`` (m) stroke over ``cycles`` cycles."""
    from . import checks

    checks.voltages(voltages)
    freq_hz, amp_m = checks.positive(freq_hz, "freq_hz"), checks.positive(amp_m, "amp_m")
    cycles = checks.whole(cycles, "cycles")
    steps = sine_steps(damper, freq_hz, amp_m, voltages, cycles)
    responses = {v: _response(damper, freq_hz, amp_m, v, cycles, steps, scaling) for v in voltages}
    peaks = []
    for v, r in responses.items():
        s = r.last_cycle()
        peaks.append(dict(voltage_V=v, freq_hz=freq_hz, amp_m=amp_m, x0_m=damper.x0,
                          f_max_N=float(r.force[s].max()), f_min_N=float(r.force[s].min()),
                          energy_per_cycle_J=r.dissipated_energy()))
    return HysteresisStudy(freq_hz, amp_m, cycles, scaling, responses, peaks)


def write(study: HysteresisStudy, out: Path) -> list[dict]:
    """``out/``: the loops' figure and CSV, ``peaks.csv`` and ``hysteresis.md``, atomically; returns the peaks."""
    peaks = study.peaks
    with atomic_output_dir(out) as tmp:
        fig, (ax_x, ax_v) = plt.subplots(1, 2, figsize=(11, 4.2))
        loop_cols, loop_header = [], []
        for v, r in study.responses.items():
            s = r.last_cycle()
            ax_x.plot(r.stroke[s] * 1e3, r.force[s], label=f"{v:g} V")
            ax_v.plot(r.velocity[s], r.force[s], label=f"{v:g} V")
            loop_cols += [r.stroke[s], r.velocity[s], r.force[s]]
            loop_header += [f"stroke_m_{v:g}V", f"velocity_m_s_{v:g}V", f"force_N_{v:g}V"]
        ax_x.set_xlabel("displacement [mm]")
        ax_v.set_xlabel("velocity [m/s]")
        for ax in (ax_x, ax_v):
            ax.set_ylabel("damper force [N]")
            ax.grid(alpha=0.3)
            ax.legend()
        note = "" if study.scaling == 1 else f", force x {study.scaling:g}"
        fig.suptitle(f"MR damper, {study.freq_hz:g} Hz, {study.amp_m * 1e3:g} mm sinusoidal stroke "
                     f"(last of {study.cycles} cycles{note})")
        save(fig, tmp / "hysteresis.png")
        write_csv(tmp / "loops.csv", loop_header, np.column_stack(loop_cols))
        keys = ["voltage_V", "freq_hz", "amp_m", "x0_m", "f_max_N", "f_min_N"]
        write_csv(tmp / "peaks.csv", keys + ["energy_per_cycle_J"], [[p[k] for k in keys + ["energy_per_cycle_J"]] for p in peaks])
        (tmp / "hysteresis.md").write_text(
            "# MR damper hysteresis\n\n![loops](hysteresis.png)\n\n"
            + markdown_table(["V [V]", "f [Hz]", "X [m]", "F max [N]", "F min [N]", "E/cycle [J]"],
                             [(p["voltage_V"], p["freq_hz"], p["amp_m"], f"{p['f_max_N']:.1f}", f"{p['f_min_N']:.1f}",
                               f"{p['energy_per_cycle_J']:.3f}") for p in peaks]))
    return peaks


def run(damper: MRDamperParams, out: Path, freq_hz: float = 2.0, amp_m: float = 0.005,
        voltages=(0.0, 2.0, 4.0), cycles: int = 5, scaling: float = 1.0) -> list[dict]:
    """:func:`compute`, then :func:`write` into ``out``; return the peaks."""
    return write(compute(damper, freq_hz, amp_m, voltages, cycles, scaling), out)


def _response(damper, freq_hz, amp_m, voltage, cycles, steps, scaling):
    try:
        return sine_response(damper, freq_hz, amp_m, voltage, cycles=cycles, steps_per_cycle=steps, scaling=scaling)
    except FloatingPointError as err:
        raise MrgearError(f"{err}: the [mr_damper] values give no finite loop at this stroke") from None
