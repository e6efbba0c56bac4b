"""The paper's claims (section 4 and conclusions) beside our numbers: the paper's own study of aircraft10.

Only :func:`analysis.compare.run` calls this, and only where the study of
analysis/paper/aircraft10.toml applies to the model (analysis.paper_data), so
the coordinate and gear names below are the paper's, never a model's in general.
"""

from __future__ import annotations

import numpy as np

from mrgear.sim.controllers import fuzzy as fz
from mrgear.sim.simulate import SimulationResult

from .output import markdown_table

#: The paper's names of the signals it discusses -> the aircraft10 coordinates.
LABELS = {"x": "bounce", "theta": "pitch", "beta": "roll", "xp1": "pilot1", "xp2": "pilot2", "xk1": "seat1",
          "xk2": "seat2"}
GEARS = ("front", "rear_left", "rear_right")


def _range(r, gear):
    f = r[f"force_{gear}"]
    return float(f.min()), float(f.max())


def findings(results: dict[str, SimulationResult], rows: list[tuple], controllers: dict) -> tuple[str, list[dict]]:
    """Our numbers beside each claim of the paper's section 4 and conclusions (``rows``: compare.metrics_rows)."""
    change = {(c, LABELS[s], q): ch for c, s, _, q, _, _, ch, *_ in rows if s in LABELS}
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
        vmax = dict(zip(GEARS, np.broadcast_to(controllers["pid"].vmax, len(GEARS))))
        levels = {g: set(np.unique(p[f"voltage_cmd_{g}"])) for g in GEARS}
        add("PID voltage takes only 0, Vmax/2, Vmax (Heaviside law)",
            "; ".join(f"{g}: " + ", ".join(f"{v:g}" for v in sorted(vs)) + " V" for g, vs in levels.items()),
            all(vs <= {0.0, vmax[g] / 2, vmax[g]} for g, vs in levels.items()))
    if {"fuzzy", "pid"} <= set(results):
        better = sum(change[("fuzzy", s, q)] < change[("pid", s, q)] for s in LABELS.values() for q in ("displacement", "acceleration"))
        add("Fuzzy performs better than PID", f"fuzzy has the lower RMS in {better} of {2 * len(LABELS)} signals",
            better > len(LABELS))
    agree = sum(c["agree"] == "yes" for c in claims)
    text = (f"{agree} of {len(claims)} of the paper's claims hold in our simulation.\n\n"
            + markdown_table(["paper's claim", "ours", "agrees"], [(c["claim"], c["ours"], c["agree"]) for c in claims]))
    return text, claims


