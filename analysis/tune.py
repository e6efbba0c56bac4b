"""`mrgear tune`: PSO tuning of the nine PID gains, with a DE baseline."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from sim.controllers.pid import TABLE2_GAINS
from sim.parameters import ModelParameters
from sim.pso import PSOSettings
from sim.road import Scenario
from sim.tuning import FITNESS_SIGNALS, GAIN_LOWER, GAIN_NAMES, GAIN_UPPER, tune_pid

from .output import atomic_output_dir, markdown_table, write_csv, write_json
from .plotting import plt, save


def run(params: ModelParameters, scenario: Scenario, settings: PSOSettings, out: Path,
        with_de: bool = True, progress: bool = True) -> dict:
    t0 = time.perf_counter()
    result = tune_pid(params, scenario, settings, progress=progress, with_de=with_de)
    elapsed = time.perf_counter() - t0
    table2 = np.array(TABLE2_GAINS).ravel()
    summary = {
        "particles": settings.particles, "iterations": settings.iterations, "seed": settings.seed,
        "w": settings.w, "c1": settings.c1, "c2": settings.c2,
        "fitness_signals": list(FITNESS_SIGNALS),
        "pso_best_fitness": result.pso.best_f, "pso_best_gains": dict(zip(GAIN_NAMES, result.pso.best_x.tolist())),
        "pso_evaluations": result.pso.evaluations,
        "table2_fitness": result.table2_f, "passive_fitness": 1.0,
        "de_best_fitness": result.de_f, "de_best_gains": dict(zip(GAIN_NAMES, result.de_x.tolist())),
        "de_evaluations": result.de_evaluations, "elapsed_s": elapsed,
    }
    with atomic_output_dir(out) as tmp:
        write_json(tmp / "tune.json", summary)
        write_csv(tmp / "best_gains.csv", ["gain", "pso", "de", "table2", "lower", "upper"],
                  zip(GAIN_NAMES, result.pso.best_x, result.de_x, table2, GAIN_LOWER, GAIN_UPPER))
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
        ax.axhline(result.table2_f, color="tab:red", ls=":", label=f"Table 2 gains (J = {result.table2_f:.3f})")
        ax.axhline(1.0, color="k", lw=0.8, label="passive (J = 1)")
        ax.set_xlabel("fitness evaluations (simulations) [-]")
        ax.set_ylabel("fitness J [-] (mean RMS ratio to passive)")
        ax.grid(alpha=0.3)
        ax.legend()
        ax.set_title("PID gain tuning on the default scenario")
        save(fig, tmp / "convergence.png")
        rows = [(n, f"{p:.4g}", f"{d:.4g}", f"{t:.4g}") for n, p, d, t in zip(GAIN_NAMES, result.pso.best_x, result.de_x, table2)]
        (tmp / "tune.md").write_text(
            "# PID tuning by PSO (eqs 21-22)\n\n"
            f"Fitness J = mean of RMS({', '.join(FITNESS_SIGNALS)}) / RMS(passive); J = 1 is passive. "
            f"{settings.particles} particles x {settings.iterations} iterations, seed {settings.seed}, "
            f"w = {settings.w}, c1 = {settings.c1}, c2 = {settings.c2}; {elapsed:.1f} s in all.\n\n"
            + markdown_table(["", "J", "evaluations"], [
                ("Table 2 gains (paper)", f"{result.table2_f:.4f}", "-"),
                ("PSO (ours)", f"{result.pso.best_f:.4f}", result.pso.evaluations),
                ("differential evolution", f"{result.de_f:.4f}", result.de_evaluations)])
            + "\n" + markdown_table(["gain", "PSO", "DE", "Table 2"], rows)
            + "\n![convergence](convergence.png)\n")
    return summary


def run_law(params: ModelParameters, scenario: Scenario, law_name: str, settings: PSOSettings, out: Path,
            progress: bool = True) -> dict:
    """PSO of a semi-active law's gains (sim.controllers.semi_active) with the same fitness."""
    from sim.controllers.semi_active import by_name
    from sim.tuning import tune_law

    template = by_name(law_name)
    if template is None or not hasattr(template, "bounds"):
        from sim.errors import MrgearError
        raise MrgearError(f"law '{law_name}' has no tunable gains (pid, skyhook-continuous, hybrid, lqr)")
    t0 = time.perf_counter()
    res = tune_law(params, scenario, template, settings, progress=progress)
    elapsed = time.perf_counter() - t0
    lower, upper = template.bounds()
    names = [f"x{i}" for i in range(len(lower))]
    if law_name == "hybrid":
        names = ["alpha", "gain1", "gain2", "gain3"]
    elif law_name == "lqr":
        from sim.controllers.semi_active import LQR_OUTPUTS
        names = [f"log10_scale_{o}" for o in LQR_OUTPUTS] + ["log10_force_weight"]
    elif law_name == "skyhook-continuous":
        names = ["gain1", "gain2", "gain3"]
    summary = {"law": law_name, "best_fitness": res.best_f, "best": dict(zip(names, res.best_x.tolist())),
               "evaluations": res.evaluations, "elapsed_s": elapsed, "seed": settings.seed}
    with atomic_output_dir(out) as tmp:
        write_json(tmp / "tune.json", summary)
        write_csv(tmp / "best_gains.csv", ["gain", "value", "lower", "upper"], zip(names, res.best_x, lower, upper))
        write_csv(tmp / "convergence.csv", ["iteration", "best_fitness"], enumerate(res.history))
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.plot(np.arange(len(res.history)), res.history)
        ax.axhline(1.0, color="k", lw=0.8, label="passive (J = 1)")
        ax.set_xlabel("iteration [-]")
        ax.set_ylabel("fitness J [-]")
        ax.set_title(f"PSO tuning of {law_name}")
        ax.grid(alpha=0.3)
        ax.legend()
        save(fig, tmp / "convergence.png")
        (tmp / "tune.md").write_text(f"# PSO tuning of {law_name}\n\nJ = {res.best_f:.4f} after {res.evaluations} "
                                     f"evaluations ({elapsed:.1f} s).\n\n"
                                     + markdown_table(["gain", "value"], [(n, f"{v:.4g}") for n, v in zip(names, res.best_x)])
                                     + "\n![convergence](convergence.png)\n")
    return summary
