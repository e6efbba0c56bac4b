"""`mrgear sweep`: controllers x taxi speeds x runway classes x realisations (x parameter variations).

Every case is one taxi run over an ISO 8608 runway (sim.road.Roughness, seeded
by its realisation number).  Cases are grouped into chunks that share a
controller and run as one batch on the compiled kernel; the *same* chunk
function runs locally (all cores, no extra service) or, with ``--scheduler``,
as tasks on a Dask distributed cluster, so both executors give identical
numbers.  Finished chunks are appended to a ledger beside the output
directory; an interrupted sweep resumes from it without redoing them, and
the results directory is only replaced when the sweep is complete.

Every input is read once, by the submitting process: the parameter and gains
files (the default gains file too) travel to every chunk as the objects read
(:class:`SweepSetup`), never as paths to read again, and the ledger is keyed
by the hash of the bytes that were read.  A file edited while a sweep runs, or
between an interrupted sweep and its resume, therefore cannot mix into its rows.
A ledger row that cannot be read (a missing key, a non-number) is dropped and
its run redone.
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
from dataclasses import asdict, dataclass
from itertools import product
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from mrgear.sim.atomic import note_command, note_run
from mrgear.sim.controllers import build, controlled_forces
from mrgear.sim.errors import MrgearError
from mrgear.sim.gains import Gains, load_gains
from mrgear.sim.parameters import ModelParameters
from mrgear.sim.road import Roughness, Scenario, SpatialRunway, TireLayout
from mrgear.sim.simulate import DEFAULT_RECORD_RATE, default_dt, simulate_batch

from .comfort import WK, comfort
from .output import atomic_output_dir, markdown_code, markdown_table, markdown_text, one_line, write_csv
from .plotting import plt, save, style_for

logger = logging.getLogger(__name__)

CHUNK = 12


@dataclass(frozen=True)
class SweepSetup:
    """What every chunk runs from, read once by the submitting process (picklable: sent to Dask workers as is).

    ``model_sha256``: the source hash of the generated model the sweep started
    with; a chunk that finds another one (derived again meanwhile) refuses to run.
    """

    params: ModelParameters
    gains: Gains
    duration: float  # s per run
    model_sha256: str
    generated_dir: str | None = None  # MRGEAR_GENERATED_DIR of the submitting process

    @classmethod
    def of(cls, params: ModelParameters, gains: Gains | str | Path | None, duration: float) -> "SweepSetup":
        """The setup of ``params`` and ``gains`` (a Gains read already, a file to read now, or None: the default)."""
        import os

        model = params.numeric()
        if not isinstance(gains, Gains):
            gains = load_gains(gains, model, params.source)
        return cls(params, gains, duration, model.source_sha256, os.environ.get("MRGEAR_GENERATED_DIR"))

    @property
    def model(self) -> str:
        return self.params.model


def rms_signals(model) -> list[str]:
    """Accelerations whose RMS the sweep reports: every shown coordinate's (roles other than unsprung)."""
    return [f"{c}_acc" for c in model.roles.shown]


def law_settings(controllers, model, gains: Gains) -> dict:
    """Every law's parameters as the sweep's runs use them, and where its gains came from (for mrgear.json)."""
    laws = {}
    for name in controllers:
        law = build(name, model, gains)
        laws[name] = law.settings(controlled_forces(model)) | law.provenance()
    return laws


def reference_signal(model) -> str:
    """The acceleration the summary's figure and table headline: the heave's, else the first shown."""
    return f"{model.roles.role_of('heave') or model.roles.shown[0]}_acc"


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


def scenario_for(case: SweepCase, model, duration: float) -> Scenario:
    layout = TireLayout.of(model)
    runway = SpatialRunway(layout.offsets, layout.spatial_tracks("left"), case.speed,
                           roughness=Roughness(case.runway_class, case.seed))
    return Scenario(f"ISO 8608 {case.runway_class} #{case.seed} at {case.speed:g} m/s", runway, duration, case.speed)


def varied(params: ModelParameters, variation: str) -> ModelParameters:
    if not variation:
        return params
    name, factor = variation.split("=")
    return params.with_values(**{name: params.values[name] * float(factor)})


def run_chunk(cases: list[SweepCase], setup: SweepSetup) -> list[dict]:
    """Metrics of cases that share one controller (runs in this process or on a Dask worker)."""
    import os

    if setup.generated_dir:
        os.environ.setdefault("MRGEAR_GENERATED_DIR", setup.generated_dir)
    params = setup.params
    model = params.numeric()
    if model.source_sha256 != setup.model_sha256:
        raise MrgearError(f"model '{model.name}' was derived again while the sweep ran (source hash "
                          f"{model.source_sha256[:12]}, the sweep started with {setup.model_sha256[:12]}); run the "
                          "sweep again")
    law = build(cases[0].controller, model, setup.gains)
    scenarios = [scenario_for(c, model, setup.duration) for c in cases]
    sets = [varied(params, c.variation) for c in cases]
    batch = simulate_batch(sets, scenarios, law, record=True, road_index=np.arange(len(cases)))
    fs = DEFAULT_RECORD_RATE
    rows = []
    for b, case in enumerate(cases):
        row = asdict(case)
        for sig in rms_signals(model):
            row[f"{sig}_rms"] = float(batch.rms[b, batch.column(sig)])
        for sig in model.roles.comfort:
            acc = batch.data[b, :, batch.column(f"{sig}_acc")]
            row |= comfort(acc, fs, WK).as_dict(f"{sig}_wk_")
        row["force_peak_N"] = float(max(batch.peak[b, batch.column(f"force_{g}")] for g in model.forces))
        rows.append(row)
    return rows


def _chunks(cases: list[SweepCase], setup: "SweepSetup") -> list[list[SweepCase]]:
    """Cases in batches that share a law and a step: each case's step is its own runway's default
    (sim.simulate.default_dt), so its result never depends on which other cases share its batch."""
    model = setup.params.numeric()
    groups: dict[tuple[str, float], list[SweepCase]] = {}
    for c in cases:
        groups.setdefault((c.controller, default_dt([scenario_for(c, model, setup.duration)])), []).append(c)
    return [group[i:i + CHUNK] for group in groups.values() for i in range(0, len(group), CHUNK)]


def execute(cases, setup: SweepSetup, scheduler: str | None = None, ledger: Path | None = None,
            progress: bool = True) -> list[dict]:
    """Run every case not yet in the ledger; return all rows in case order."""
    done = read_ledger(ledger, row_keys(setup.params.numeric())) if ledger is not None else {}
    todo = [c for c in cases if c.key not in done]
    chunks = _chunks(todo, setup)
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
            record(run_chunk(chunk, setup))
    else:
        from dask.distributed import Client, as_completed

        try:
            client = Client(scheduler, timeout=5)
        except (OSError, TimeoutError, ValueError) as err:
            raise MrgearError(f"--scheduler {scheduler}: no Dask scheduler answers there ({one_line(err)[:200]})") from None
        with client:
            futures = [client.submit(run_chunk, chunk, setup, pure=False) for chunk in chunks]
            for future in as_completed(futures):
                record(future.result())
    bar.close()
    return [done[c.key] for c in cases]


def _code_hash() -> str:
    """The simulation code a row was computed with (sim/, and this module)."""
    from mrgear.sim import code_digest

    return hashlib.sha256((code_digest() + hashlib.sha256(Path(__file__).read_bytes()).hexdigest()).encode()).hexdigest()


def _config_hash(cases, setup: SweepSetup) -> str:
    """Hash of everything that decides the runs: cases, model, the parameter and gains bytes read (and the values
    they gave, for a set made in memory), options, code."""
    p, g = setup.params, setup.gains
    values = repr((sorted(p.values.items()), p.damper, p.force_scaling.tolist(), sorted(p.elements.items()),
                   sorted(g.laws.items())))
    text = json.dumps([[c.key for c in cases], setup.model, setup.model_sha256, p.sha256, g.sha256,
                       hashlib.sha256(values.encode()).hexdigest(), setup.duration, _code_hash()])
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def row_keys(model) -> list[str]:
    """The keys of a metrics row of ``model``: the case's, then the metrics :func:`run_chunk` computes."""
    from .comfort import Comfort

    keys = list(SweepCase.__dataclass_fields__) + [f"{sig}_rms" for sig in rms_signals(model)]
    for sig in model.roles.comfort:
        keys += list(Comfort(0.0, 0.0, 0.0).as_dict(f"{sig}_wk_"))
    return keys + ["force_peak_N"]


_CASE_TYPES = {"controller": str, "speed": (int, float), "runway_class": str, "seed": int, "variation": str}


def _valid_row(row, keys: list[str] | None) -> bool:
    """A complete ledger row: exactly ``keys`` (if given), a case of the right types, finite metrics."""
    if not isinstance(row, dict) or (keys is not None and sorted(row) != sorted(keys)):
        return False
    if not all(isinstance(row.get(k), t) and not isinstance(row.get(k), bool) for k, t in _CASE_TYPES.items()):
        return False
    metrics = [v for k, v in row.items() if k not in _CASE_TYPES]
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in metrics)


def read_ledger(ledger: Path, keys: list[str] | None = None) -> dict[str, dict]:
    """Rows of finished cases by key.

    A line that is not a complete row of ``keys`` (the torn last line of a killed
    write, a missing key, a non-number) is dropped and the ledger rewritten
    without it: its run is redone, and every rerun does not fail on it.
    """
    done: dict[str, dict] = {}
    if not ledger.is_file():
        return done
    lines = [line for line in ledger.read_text(encoding="utf-8", errors="replace").splitlines() if line.strip()]
    good, dropped = [], []
    for number, line in enumerate(lines, 1):
        try:
            row = json.loads(line)
        except ValueError:
            row = None
        if not _valid_row(row, keys):
            dropped.append(number)
            continue
        done[SweepCase.of_row(row).key] = row
        good.append(line)
    if dropped:
        ledger.write_text("".join(g + "\n" for g in good))
        if dropped != [len(lines)]:  # more than the torn last line of a killed write: say so
            shown = ", ".join(map(str, dropped[:5])) + (", ..." if len(dropped) > 5 else "")
            logger.warning(f"sweep: dropped {len(dropped)} unreadable row(s) of {ledger} (line(s) {shown}); "
                           "their runs are redone")
    return done


def summarise(rows: list[dict], comfort_signal: str, rms_accs: list[str]) -> list[tuple]:
    """controller, class, speed, variation, runs: mean, min, max of the Wk-weighted RMS of ``comfort_signal``,
    its mean VDV, and the mean RMS of each of ``rms_accs``."""
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault((r["controller"], r["runway_class"], r["speed"], r["variation"]), []).append(r)
    out = []
    for (law, cls, speed, var), rs in sorted(groups.items(), key=lambda kv: (kv[0][1], kv[0][0], kv[0][2], kv[0][3])):
        w = np.array([r[f"{comfort_signal}_wk_weighted_rms"] for r in rs])
        vdv = np.array([r[f"{comfort_signal}_wk_vdv"] for r in rs])
        means = [float(np.mean([r[f"{sig}_rms"] for r in rs])) for sig in rms_accs]
        out.append((law, cls, speed, var, len(rs), w.mean(), w.min(), w.max(), vdv.mean(), *means))
    return out


def plot(summary, label: str, path: Path) -> None:
    classes = sorted({s[1] for s in summary})
    laws = list(dict.fromkeys(s[0] for s in summary))
    variations = list(dict.fromkeys(s[3] for s in summary))  # "" (the parameters as given) first when present
    markers = ("o", "s", "^", "D", "v", "P")
    fig, axes = plt.subplots(1, len(classes), figsize=(5 * len(classes), 4), squeeze=False, sharey=False)
    for ax, cls in zip(axes[0], classes):
        for i, law in enumerate(laws):
            for j, var in enumerate(variations):
                pts = sorted((s[2], s[5], s[6], s[7]) for s in summary if s[0] == law and s[1] == cls and s[3] == var)
                if not pts:
                    continue
                v, mean, lo, hi = map(np.array, zip(*pts))
                st = style_for(law, i) | {"marker": markers[j % len(markers)]}
                if var:  # a --vary case: the law's colour and line, its own marker, the variation in the legend
                    st["label"] = f"{st['label']}, {var}"
                ax.plot(v, mean, **st)
                ax.fill_between(v, lo, hi, color=st["color"], alpha=0.15)
        ax.set_title(f"ISO 8608 class {cls}")
        ax.set_xlabel("taxi speed [m/s]")
        ax.set_ylabel(f"{label} Wk-weighted RMS [m/s$^2$]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Ride comfort vs taxi speed (line: mean, band: min-max over runway realisations)")
    save(fig, path)


@dataclass
class SweepStudy:
    """What ``mrgear sweep`` computes (:func:`compute`), before :func:`write` writes it: every run's metrics row
    (``rows``) and their summary per law, class, speed and variation (:func:`summarise`)."""

    params: ModelParameters
    controllers: list
    speeds: list
    classes: list
    seeds: int
    duration: float
    cases: list
    rows: list
    summary: list
    ledger: Path | None = None  # the finished runs' record beside the output, until the results are in place

    @property
    def model(self):
        return self.params.numeric()


def compute(params: ModelParameters, controllers, speeds, classes, seeds: int, variations=("",),
            duration: float = 8.0, gains: Gains | str | Path | None = None, scheduler: str | None = None,
            progress: bool = True, ledger_for: Path | None = None) -> SweepStudy:
    """Every case of the sweep (locally or on Dask at ``scheduler``); ``gains``: as read (a Gains), a file, or None
    for the model's default file.  ``ledger_for``: the output whose ledger (``.<name>.ledger-<hash>.jsonl``
    beside it) records finished runs, so that an interrupted sweep resumes (None: no ledger)."""
    from . import checks

    classes = checks.runway_classes(classes)
    speeds = checks.speeds(speeds)
    seeds = checks.whole(seeds, "seeds")
    duration = checks.positive(duration, "duration")
    for variation in variations:  # each as "NAME=F", refused here rather than in a worker
        if variation:
            checks.variations(params, [variation])
    model = params.numeric()
    if not model.roles.comfort:
        raise MrgearError(f"model '{model.name}' has no coordinate to rate for comfort (role occupant, seat or heave)")
    setup = SweepSetup.of(params, gains, duration)
    note_command("sweep")
    note_run(**params.provenance(), laws=law_settings(controllers, model, setup.gains))
    cases = make_cases(controllers, speeds, classes, seeds, variations)
    ledger = None if ledger_for is None else _ledger(Path(ledger_for), cases, setup)
    rows = execute(cases, setup, scheduler, ledger, progress)
    summary = summarise(rows, model.roles.comfort[0], rms_signals(model))
    return SweepStudy(params, list(controllers), speeds, classes, seeds, duration, cases, rows, summary, ledger)


def _ledger(out: Path, cases, setup: SweepSetup) -> Path:
    """The ledger of these cases and settings beside ``out``; a note on the ledgers of other settings there."""
    out.parent.mkdir(parents=True, exist_ok=True)
    ledger = out.parent / f".{out.name}.ledger-{_config_hash(cases, setup)}.jsonl"
    others = [p for p in out.parent.glob(f".{out.name}.ledger-*.jsonl") if p != ledger]
    if others:
        logger.warning(f"sweep: {len(others)} unfinished sweep(s) of other settings (model, parameters, gains, "
                       f"cases, options or code) beside {out}; their rows are not reused: "
                       f"{', '.join(p.name for p in others)}")
    return ledger


def write(study: SweepStudy, out: Path) -> list[dict]:
    """``out/``: ``runs.csv``, ``summary.csv``, the comfort and runway figures with their CSVs and ``sweep.md``,
    atomically; the rows."""
    params, model, rows, summary, cases = study.params, study.model, study.rows, study.summary, study.cases
    c, reference_acc, accs = model.roles.comfort[0], reference_signal(model), rms_signals(model)
    with atomic_output_dir(out) as tmp:
        keys = list(rows[0])
        write_csv(tmp / "runs.csv", keys, [[r[k] for k in keys] for r in rows])
        header = ["controller", "runway_class", "speed_m_s", "variation", "realisations", f"{c}_wk_rms_mean",
                  f"{c}_wk_rms_min", f"{c}_wk_rms_max", f"{c}_vdv_mean"] + [f"{a}_rms_mean" for a in accs]
        write_csv(tmp / "summary.csv", header, summary)
        plot(summary, model.roles.label(c), tmp / "comfort_vs_speed.png")
        ramp = plot_runway_start(scenario_for(cases[-1], model, study.duration), model, tmp / "runway_start.png")
        (tmp / "sweep.md").write_text(
            f"# Ride comfort of {markdown_code(params.model)} over runway roughness and taxi speed\n\n"
            f"{len(rows)} runs of {study.duration:g} s: controllers {', '.join(study.controllers)}; speeds "
            f"{', '.join(f'{v:g}' for v in study.speeds)} m/s; "
            f"ISO 8608 classes {', '.join(study.classes)}; {study.seeds} realisations each. The vertical acceleration of "
            f"`{c}` ({markdown_text(model.roles.label(c))}) weighted by ISO 2631-1 Wk (RMS in m/s^2, VDV in m/s^1.75).\n\n"
            "![comfort](comfort_vs_speed.png)\n\n"
            f"The roughness fades in over the first {ramp:g} s (raised cosine, `ramp_in` of the scenario) so that "
            "a run starting at rest meets no step in the ground; the ground velocity includes the ramp's rate "
            f"(the last case's runway, {cases[-1].runway_class} at {cases[-1].speed:g} m/s):\n\n"
            "![runway start](runway_start.png)\n\n"
            + markdown_table(["controller", "class", "speed [m/s]", "variation", "runs", "Wk RMS mean", "min", "max",
                              "VDV mean", f"{reference_acc} RMS"],
                             [(a, b, f"{c:g}", d or "-", e, f"{f:.3f}", f"{g:.3f}", f"{h:.3f}", f"{i:.3f}",
                               f"{rest[accs.index(reference_acc)]:.3f}")
                              for a, b, c, d, e, f, g, h, i, *rest in summary])
            + "\n`summary.csv` has the mean RMS acceleration of every coordinate but the unsprung ones "
            + f"({', '.join(f'`{a}`' for a in accs)}); `runs.csv` has every run.\n")
    return rows


def run(out: Path, params: ModelParameters, controllers, speeds, classes, seeds: int, variations=("",),
        duration: float = 8.0, gains: Gains | str | Path | None = None, scheduler: str | None = None,
        progress: bool = True) -> list[dict]:
    """:func:`compute` (resumable through the ledger beside ``out``), then :func:`write`; the ledger goes once the
    results are in place.  Returns the rows."""
    out = Path(out)
    study = compute(params, controllers, speeds, classes, seeds, variations, duration, gains, scheduler, progress,
                    ledger_for=out)
    rows = write(study, out)
    study.ledger.unlink(missing_ok=True)
    return rows


def plot_runway_start(scenario: Scenario, model, path: Path) -> float:
    """The ground under every tire over the first seconds, the ramp-in shaded; figure and CSV. Returns ramp_in (s)."""
    runway = scenario.runway
    ramp = float(getattr(runway, "ramp_in", 0.0))
    t = np.linspace(0.0, min(scenario.duration, max(3.0 * ramp, 2.0)), 2001)
    height, velocity = runway.displacement(t), runway.velocity(t)
    fig, (ax_h, ax_v) = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
    for i, name in enumerate(model.inputs):
        ax_h.plot(t, height[:, i] * 1e3, label=model.input_labels[i])
        ax_v.plot(t, velocity[:, i], label=model.input_labels[i])
    for ax in (ax_h, ax_v):
        if ramp > 0:
            ax.axvspan(0.0, ramp, color="0.9", label="ramp-in")
        ax.grid(alpha=0.3)
    ax_h.set_ylabel("ground height [mm]")
    ax_v.set_ylabel("ground velocity [m/s]")
    ax_v.set_xlabel("time [s]")
    ax_h.legend(fontsize=8, ncol=2)
    fig.suptitle(f"runway under each tire at the start of a run ({scenario.name})")
    save(fig, path)
    write_csv(path.with_suffix(".csv"), ["t_s"] + [f"ground_{n}_m" for n in model.inputs]
              + [f"ground_vel_{n}_m_s" for n in model.inputs], np.column_stack([t, height, velocity]))
    return ramp


def run_default(out: Path, params: ModelParameters, quick: bool = False) -> list[dict]:
    """The small sweep of `mrgear reproduce`."""
    return run(out, params, ["passive", "pid", "fuzzy", "skyhook", "hybrid"], [5.0, 10.0, 20.0], ["A", "B", "C"],
               1 if quick else 2)
