"""`mrgear tune`: PSO tuning of a law's gains (PID: Kp, Ki, Kd per force element), with a DE baseline.

Writes ``gains.toml`` in the gains-file format (sim.gains), so the tuned law
runs again with ``--gains results/tune/gains.toml``.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mrgear.sim.controllers import PIDHeaviside, build, controlled_forces
from mrgear.sim.controllers.base import needs_mr
from mrgear.sim.gains import Gains, LawGains, render_gains
from mrgear.sim.errors import MrgearError
from mrgear.sim.parameters import ModelParameters
from mrgear.sim.pso import PSOSettings
from mrgear.sim.road import Scenario
from mrgear.sim.simulate import sized
from mrgear.sim.tuning import fitness_signals, pid_box, tune_law, tune_pid

from .paper_data import study_for
from .output import atomic_output_dir, markdown_code, markdown_table, write_csv, write_json
from .plotting import plt, save

logger = logging.getLogger(__name__)


def _nan_to_none(value: float):
    return None if value is None or not np.isfinite(value) else float(value)


def _require_mr(model) -> None:
    reason = needs_mr(model)
    if reason:
        raise MrgearError(f"`mrgear tune` tunes a voltage law: {reason}; its force elements are "
                          f"{sorted(set(model.force_kinds))}")


def pid_template(model, gains: Gains) -> PIDHeaviside:
    """The model's PID law from its gains file (reference gains, Vmax, filter), or a generic one (5 V, no gains)."""
    return build("pid", model, gains) if gains.get("pid") is not None else PIDHeaviside()


def pid_gains(template: PIDHeaviside, forces, vector) -> LawGains:
    return template.from_vector(vector).to_gains(forces)


@dataclass
class PidTuning:
    """What ``mrgear tune`` (PID) computes (:func:`compute`), before anything is written (:func:`write`)."""

    model: object
    scenario: Scenario
    settings: PSOSettings
    gains: Gains
    template: PIDHeaviside
    result: object          # sim.tuning.TuningResult
    elapsed: float          # s
    summary: dict
    best_x: np.ndarray
    best_f: float
    by: str
    warning: str


def compute(params: ModelParameters, scenario: Scenario, settings: PSOSettings, gains: Gains,
            with_de: bool = True, progress: bool = True) -> PidTuning:
    """PSO (and a DE baseline) of the PID gains on ``scenario``; the best found of the two."""
    model = params.numeric()
    _require_mr(model)
    template = pid_template(model, gains)
    t0 = time.perf_counter()
    result = tune_pid(params, scenario, settings, progress=progress, with_de=with_de, template=template)
    elapsed = time.perf_counter() - t0
    names = pid_box(controlled_forces(model))[2]
    summary = {
        "model": model.name, "scenario": scenario.name,
        "particles": settings.particles, "iterations": settings.iterations, "seed": settings.seed,
        "w": settings.w, "c1": settings.c1, "c2": settings.c2,
        "fitness_signals": fitness_signals(model),
        "pso_best_fitness": result.pso.best_f, "pso_best_gains": dict(zip(names, result.pso.best_x.tolist())),
        "pso_evaluations": result.pso.evaluations,
        "reference_gains_source": gains.source, "reference_fitness": _nan_to_none(result.reference_f),
        "passive_fitness": 1.0,
        "de_best_fitness": _nan_to_none(result.de_f),
        "de_best_gains": dict(zip(names, [_nan_to_none(v) for v in result.de_x])),
        "de_evaluations": result.de_evaluations, "elapsed_s": elapsed,
    }
    # the gains written are the best found: the swarm's, or its differential-evolution baseline's if better
    de_better = np.isfinite(result.de_f) and result.de_f < result.pso.best_f
    best_x, best_f, by = (result.de_x, result.de_f, "differential evolution") if de_better else (
        result.pso.best_x, result.pso.best_f, "PSO")
    summary |= {"best_fitness": float(best_f), "best_by": by, "worse_than_passive": bool(best_f > 1.0)}
    warning = _worse_than_passive(best_f, model.name, scenario.name)
    return PidTuning(model, scenario, settings, gains, template, result, elapsed, summary, best_x, best_f, by, warning)


def write(tuning: PidTuning, out: Path) -> dict:
    """``out/``: ``gains.toml``, ``tune.json``, the convergence figure with its CSVs and ``tune.md``; the summary."""
    model, scenario, settings, gains, template, result = (tuning.model, tuning.scenario, tuning.settings,
                                                          tuning.gains, tuning.template, tuning.result)
    summary, best_x, best_f, by, warning, elapsed = (tuning.summary, tuning.best_x, tuning.best_f, tuning.by,
                                                     tuning.warning, tuning.elapsed)
    lower, upper, names = pid_box(controlled_forces(model))
    reference = np.ravel(template.gains) if len(template.gains) else np.full(len(names), np.nan)
    with atomic_output_dir(out) as tmp:
        write_json(tmp / "tune.json", summary)
        (tmp / "gains.toml").write_text(render_gains(
            pid_gains(template, controlled_forces(model), best_x), controlled_forces(model),
            f"PID gains of model '{model.name}' tuned by `mrgear tune` (PSO {settings.particles} x "
            f"{settings.iterations}, seed {settings.seed}) on scenario '{scenario.name}': J = {best_f:.4f}, "
            f"found by {by}.\nUse with --gains FILE."))
        write_csv(tmp / "best_gains.csv", ["gain", "pso", "de", "reference", "lower", "upper"],
                  zip(names, result.pso.best_x, result.de_x, reference, lower, upper))
        it = np.arange(len(result.pso.history))
        evals = (it + 1) * settings.particles
        de_evals = (np.arange(len(result.de_history)) + 2) * (result.de_evaluations / max(1, len(result.de_history) + 1))
        write_csv(tmp / "convergence.csv", ["iteration", "evaluations", "pso_best_fitness"], zip(it, evals, result.pso.history))
        write_csv(tmp / "convergence_de.csv", ["generation", "evaluations", "de_best_fitness"],
                  zip(range(1, len(result.de_history) + 1), de_evals, result.de_history))
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.plot(evals, result.pso.history, label=f"PSO ({settings.particles} particles)")
        if len(result.de_history):
            ax.plot(de_evals, result.de_history, "--", label="differential evolution (same budget)")
        if np.isfinite(result.reference_f):
            ax.axhline(result.reference_f, color="tab:red", ls=":", label=f"gains file (J = {result.reference_f:.3f})")
        ax.axhline(1.0, color="k", lw=0.8, label="passive (J = 1)")
        if np.isfinite(result.reference_f):  # the one-point baseline: the gains file before any search
            ax.plot([0], [result.reference_f], "o", color="tab:red", label="gains file, evaluated once")
        ax.set_xlabel("fitness evaluations (simulations) [-]")
        ax.set_ylabel("fitness J [-] (mean RMS ratio to passive)")
        ax.grid(alpha=0.3)
        ax.legend()
        ax.set_title(f"PID gain tuning of {model.name} on {scenario.name}")
        save(fig, tmp / "convergence.png")
        fmt = lambda v: f"{v:.4g}" if np.isfinite(v) else "-"  # noqa: E731
        rows = [(n, fmt(p), fmt(d), fmt(t)) for n, p, d, t in zip(names, result.pso.best_x, result.de_x, reference)]
        (tmp / "tune.md").write_text(
            f"# PID tuning of {markdown_code(model.name)} by PSO\n\n"
            + (f"**{warning}**\n\n" if warning else "")
            + f"Fitness J = mean of RMS({', '.join(fitness_signals(model))}) / RMS(passive); "
            f"J = 1 is passive. {settings.particles} particles x {settings.iterations} iterations, seed {settings.seed}, "
            f"w = {settings.w}, c1 = {settings.c1}, c2 = {settings.c2}; {elapsed:.1f} s in all. The reference gains "
            f"are those of {markdown_code(gains.source)}"
            + _gains_note(study_for(model))
            + f". `gains.toml` holds the best found (J = {best_f:.4f}, by {by}).\n\n"
            + markdown_table(["", "J", "evaluations"], [
                ("reference gains (gains file)", fmt(result.reference_f), "-"),
                ("PSO (ours)", f"{result.pso.best_f:.4f}", result.pso.evaluations),
                ("differential evolution", fmt(result.de_f), result.de_evaluations)])
            + "\n" + markdown_table(["gain", "PSO", "DE", "reference"], rows)
            + "\n![convergence](convergence.png)\n\n`gains.toml` holds the best gains for `--gains`.\n")
    return summary


def run(params: ModelParameters, scenario: Scenario, settings: PSOSettings, out: Path, gains: Gains,
        with_de: bool = True, progress: bool = True) -> dict:
    """:func:`compute`, then :func:`write` into ``out``; returns the summary."""
    return write(compute(params, scenario, settings, gains, with_de, progress), out)


def _gains_note(study) -> str:
    """The study's words for the model's shipped gains (its ``[notes] gains``), blank for any other model."""
    note = study.notes.get("gains") if study is not None else None
    return f" ({note})" if note else ""


def _worse_than_passive(best_f: float, model: str, scenario: str) -> str:
    """The warning (stderr and tune.md) when the best gains found are worse than passive (J > 1); else ""."""
    if not best_f > 1.0:
        return ""
    text = (f"the best gains found give J = {best_f:.4f} > 1: worse than passive on '{scenario}' for model "
            f"'{model}'; keep the valve passive, or widen the search (--particles, --iterations)")
    logger.warning(text)
    return "Worse than passive: " + text


@dataclass
class LawTuning:
    """What ``mrgear tune --law LAW`` computes (:func:`compute_law`), before :func:`write_law` writes it."""

    model: object
    scenario: Scenario
    law: str
    template: object
    result: object          # sim.pso.PSOResult
    elapsed: float          # s
    summary: dict
    warning: str


def compute_law(params: ModelParameters, scenario: Scenario, law_name: str, settings: PSOSettings, gains: Gains,
                progress: bool = True) -> LawTuning:
    """PSO of a law's gains (the law's own module in sim.controllers) with the same fitness."""
    model = params.numeric()
    _require_mr(model)
    forces = controlled_forces(model)
    template = sized(build(law_name, model, gains, params), params, scenario)
    t0 = time.perf_counter()
    res = tune_law(params, scenario, template, settings, progress=progress)
    elapsed = time.perf_counter() - t0
    names = template.vector_names(forces)
    summary = {"model": model.name, "law": law_name, "best_fitness": res.best_f, "best": dict(zip(names, res.best_x.tolist())),
               "evaluations": res.evaluations, "elapsed_s": elapsed, "seed": settings.seed,
               "worse_than_passive": bool(res.best_f > 1.0)}
    warning = _worse_than_passive(res.best_f, model.name, scenario.name)
    return LawTuning(model, scenario, law_name, template, res, elapsed, summary, warning)


def write_law(tuning: LawTuning, out: Path) -> dict:
    """``out/``: ``gains.toml``, ``tune.json``, the convergence figure with its CSV and ``tune.md``; the summary."""
    model, scenario, law_name, template, res = tuning.model, tuning.scenario, tuning.law, tuning.template, tuning.result
    summary, warning, elapsed = tuning.summary, tuning.warning, tuning.elapsed
    forces = controlled_forces(model)
    lower, upper = template.bounds(len(forces))
    names = template.vector_names(forces)
    with atomic_output_dir(out) as tmp:
        write_json(tmp / "tune.json", summary)
        (tmp / "gains.toml").write_text(render_gains(
            template.from_vector(res.best_x).to_gains(forces), forces,
            f"{law_name} gains of model '{model.name}' tuned by `mrgear tune --law {law_name}` on scenario "
            f"'{scenario.name}': J = {res.best_f:.4f}.\nUse with --gains FILE."))
        write_csv(tmp / "best_gains.csv", ["gain", "value", "lower", "upper"], zip(names, res.best_x, lower, upper))
        write_csv(tmp / "convergence.csv", ["iteration", "best_fitness"], enumerate(res.history))
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.plot(np.arange(len(res.history)), res.history)
        ax.axhline(1.0, color="k", lw=0.8, label="passive (J = 1)")
        ax.set_xlabel("iteration [-]")
        ax.set_ylabel("fitness J [-]")
        ax.set_title(f"PSO tuning of {law_name} ({model.name})")
        ax.grid(alpha=0.3)
        ax.legend()
        save(fig, tmp / "convergence.png")
        (tmp / "tune.md").write_text(f"# PSO tuning of {law_name} on {markdown_code(model.name)}\n\n"
                                     + (f"**{warning}**\n\n" if warning else "")
                                     + f"J = {res.best_f:.4f} after {res.evaluations} "
                                     f"evaluations ({elapsed:.1f} s).\n\n"
                                     + markdown_table(["gain", "value"], [(n, f"{v:.4g}") for n, v in zip(names, res.best_x)])
                                     + "\n![convergence](convergence.png)\n")
    return summary


def run_law(params: ModelParameters, scenario: Scenario, law_name: str, settings: PSOSettings, out: Path,
            gains: Gains, progress: bool = True) -> dict:
    """:func:`compute_law`, then :func:`write_law` into ``out``; returns the summary."""
    return write_law(compute_law(params, scenario, law_name, settings, gains, progress), out)
