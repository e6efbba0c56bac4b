"""`mrgear sweep`: controllers x taxi speeds x runway classes x realisations (x parameter variations).

Every case is one taxi run over an ISO 8608 runway (sim.road.Roughness, seeded
by its realisation number).  Cases are grouped into chunks that share a
controller and run as one batch on the compiled kernel; the *same* chunk
function runs locally (all cores, no extra service) or, with ``--scheduler``,
as tasks on a Dask distributed cluster, so both executors give identical
numbers.  Finished chunks are appended to a ledger beside the output
directory; an interrupted sweep resumes from it without redoing them, and
the results directory is only replaced when the sweep is complete.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass
from itertools import product
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from sim.parameters import ModelParameters, load_parameters
from sim.road import Roughness, Scenario, SpatialRunway, aircraft_tires
from sim.simulate import DEFAULT_RECORD_RATE, simulate_batch

from .comfort import WK, comfort
from .output import atomic_output_dir, markdown_table, write_csv
from .plotting import plt, save, style_for

COMFORT_SIGNALS = ("xp1", "xp2", "xk1", "xk2")
RMS_SIGNALS = ("x_acc", "theta_acc", "beta_acc")
CHUNK = 12


@dataclass(frozen=True)
class SweepCase:
    controller: str
    speed: float
    runway_class: str
    seed: int
    variation: str = ""  # e.g. "M=1.1": multiply parameter M by 1.1

    @classmethod
    def of_row(cls, row: dict) -> "SweepCase":
        """The case a metrics row (or ledger line) belongs to."""
        return cls(**{k: row[k] for k in cls.__dataclass_fields__})

    @property
    def key(self) -> str:
        return f"{self.controller}|{self.speed:g}|{self.runway_class}|{self.seed}|{self.variation}"


def make_cases(controllers, speeds, classes, seeds: int, variations=("",)) -> list[SweepCase]:
    return [SweepCase(c, float(v), k, s, var) for c, v, k, s, var in product(controllers, speeds, classes, range(seeds), variations)]


def scenario_for(case: SweepCase, params: ModelParameters, duration: float) -> Scenario:
    offsets, tracks = aircraft_tires(params.values)
    runway = SpatialRunway(offsets, tracks, case.speed, roughness=Roughness(case.runway_class, case.seed))
    return Scenario(f"ISO 8608 {case.runway_class} #{case.seed} at {case.speed:g} m/s", runway, duration, case.speed)


def varied(params: ModelParameters, variation: str) -> ModelParameters:
    if not variation:
        return params
    name, factor = variation.split("=")
    return params.with_values(**{name: params.values[name] * float(factor)})


def run_chunk(cases: list[SweepCase], params_path: str | None, duration: float) -> list[dict]:
    """Metrics of cases that share one controller (runs in this process or on a Dask worker)."""
    from .cli_sim import controller_from_name

    params = load_parameters(params_path)
    law = controller_from_name(cases[0].controller)
    scenarios = [scenario_for(c, params, duration) for c in cases]
    sets = [varied(params, c.variation) for c in cases]
    batch = simulate_batch(sets, scenarios, law, record=True, road_index=np.arange(len(cases)))
    fs = DEFAULT_RECORD_RATE
    rows = []
    for b, case in enumerate(cases):
        row = asdict(case)
        for sig in RMS_SIGNALS:
            row[f"{sig}_rms"] = float(batch.rms[b, batch.column(sig)])
        for sig in COMFORT_SIGNALS:
            acc = batch.data[b, :, batch.column(f"{sig}_acc")]
            row |= comfort(acc, fs, WK).as_dict(f"{sig}_wk_")
        row["force_peak_N"] = float(max(batch.peak[b, batch.column(f"force_{g}")] for g in ("front", "rear_left", "rear_right")))
        rows.append(row)
    return rows


def _chunks(cases: list[SweepCase]) -> list[list[SweepCase]]:
    by_law: dict[str, list[SweepCase]] = {}
    for c in cases:
        by_law.setdefault(c.controller, []).append(c)
    return [group[i:i + CHUNK] for group in by_law.values() for i in range(0, len(group), CHUNK)]


def execute(cases, params_path, duration, scheduler: str | None = None, ledger: Path | None = None,
            progress: bool = True) -> list[dict]:
    """Run every case not yet in the ledger; return all rows in case order."""
    done: dict[str, dict] = {}
    if ledger is not None and ledger.is_file():
        for line in ledger.read_text().splitlines():
            if line.strip():
                row = json.loads(line)
                done[SweepCase.of_row(row).key] = row
    todo = [c for c in cases if c.key not in done]
    chunks = _chunks(todo)
    bar = tqdm(total=len(cases), initial=len(cases) - len(todo), desc="sweep", disable=None if progress else True, unit="run")

    def record(rows):
        for row in rows:
            done[SweepCase.of_row(row).key] = row
        if ledger is not None:
            with open(ledger, "a") as fh:
                fh.writelines(json.dumps(r) + "\n" for r in rows)
        bar.update(len(rows))

    if scheduler is None:
        for chunk in chunks:
            record(run_chunk(chunk, params_path, duration))
    else:
        from dask.distributed import Client, as_completed

        with Client(scheduler) as client:
            futures = [client.submit(run_chunk, chunk, params_path, duration, pure=False) for chunk in chunks]
            for future in as_completed(futures):
                record(future.result())
    bar.close()
    return [done[c.key] for c in cases]


def _config_hash(cases, params_path, duration) -> str:
    text = json.dumps([[c.key for c in cases], str(params_path), duration])
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def summarise(rows: list[dict]) -> list[tuple]:
    """controller, class, speed, variation: mean, min, max of pilot 1's Wk-weighted RMS over realisations."""
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault((r["controller"], r["runway_class"], r["speed"], r["variation"]), []).append(r)
    out = []
    for (law, cls, speed, var), rs in sorted(groups.items(), key=lambda kv: (kv[0][1], kv[0][0], kv[0][2], kv[0][3])):
        w = np.array([r["xp1_wk_weighted_rms"] for r in rs])
        vdv = np.array([r["xp1_wk_vdv"] for r in rs])
        bounce = np.array([r["x_acc_rms"] for r in rs])
        out.append((law, cls, speed, var, len(rs), w.mean(), w.min(), w.max(), vdv.mean(), bounce.mean()))
    return out


def plot(summary, path: Path) -> None:
    classes = sorted({s[1] for s in summary})
    laws = list(dict.fromkeys(s[0] for s in summary))
    fig, axes = plt.subplots(1, len(classes), figsize=(5 * len(classes), 4), squeeze=False, sharey=False)
    for ax, cls in zip(axes[0], classes):
        for i, law in enumerate(laws):
            pts = sorted((s[2], s[5], s[6], s[7]) for s in summary if s[0] == law and s[1] == cls and not s[3])
            if not pts:
                continue
            v, mean, lo, hi = map(np.array, zip(*pts))
            st = style_for(law, i)
            ax.plot(v, mean, marker="o", **st)
            ax.fill_between(v, lo, hi, color=st["color"], alpha=0.15)
        ax.set_title(f"ISO 8608 class {cls}")
        ax.set_xlabel("taxi speed [m/s]")
        ax.set_ylabel("pilot 1 Wk-weighted RMS [m/s$^2$]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Ride comfort vs taxi speed (line: mean, band: min-max over runway realisations)")
    save(fig, path)


def run(out: Path, controllers, speeds, classes, seeds: int, variations=("",), duration: float = 8.0,
        params_path: str | None = None, scheduler: str | None = None, progress: bool = True) -> list[dict]:
    out = Path(out)
    cases = make_cases(controllers, speeds, classes, seeds, variations)
    out.parent.mkdir(parents=True, exist_ok=True)
    ledger = out.parent / f".{out.name}.ledger-{_config_hash(cases, params_path, duration)}.jsonl"
    rows = execute(cases, params_path, duration, scheduler, ledger, progress)
    summary = summarise(rows)
    with atomic_output_dir(out) as tmp:
        keys = list(rows[0])
        write_csv(tmp / "runs.csv", keys, [[r[k] for k in keys] for r in rows])
        header = ["controller", "runway_class", "speed_m_s", "variation", "realisations", "pilot1_wk_rms_mean",
                  "pilot1_wk_rms_min", "pilot1_wk_rms_max", "pilot1_vdv_mean", "bounce_acc_rms_mean"]
        write_csv(tmp / "summary.csv", header, summary)
        plot(summary, tmp / "comfort_vs_speed.png")
        (tmp / "sweep.md").write_text(
            "# Ride comfort over runway roughness and taxi speed\n\n"
            f"{len(rows)} runs of {duration:g} s: controllers {', '.join(controllers)}; speeds {', '.join(f'{v:g}' for v in speeds)} m/s; "
            f"ISO 8608 classes {', '.join(classes)}; {seeds} realisations each. Pilot 1's vertical acceleration weighted by "
            "ISO 2631-1 Wk (RMS in m/s^2, VDV in m/s^1.75).\n\n![comfort](comfort_vs_speed.png)\n\n"
            + markdown_table(["controller", "class", "speed [m/s]", "variation", "runs", "Wk RMS mean", "min", "max",
                              "VDV mean", "bounce acc. RMS"],
                             [(a, b, f"{c:g}", d or "-", e, f"{f:.3f}", f"{g:.3f}", f"{h:.3f}", f"{i:.3f}", f"{j:.3f}")
                              for a, b, c, d, e, f, g, h, i, j in summary]))
    ledger.unlink(missing_ok=True)
    return rows


def run_default(out: Path, quick: bool = False) -> list[dict]:
    """The small sweep of `make sweep` / `mrgear reproduce`."""
    return run(out, ["passive", "pid", "fuzzy", "skyhook", "hybrid"], [5.0, 10.0, 20.0], ["A", "B", "C"],
               1 if quick else 2)
