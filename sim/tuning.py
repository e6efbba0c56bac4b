"""Tuning a law's gains (PID: Kp, Ki, Kd per force element) on a scenario.

The paper tunes by PSO but does not give its fitness.  Ours:

    J(gains) = 1/N * sum_s RMS_s(gains) / RMS_s(passive),
    s = the accelerations of the model's fitness coordinates (sim.model.Roles.fitness:
        the body and the occupants; for aircraft10 bounce, pitch, roll, pilot 1, pilot 2),

so J = 1 is "as good as passive", each term is dimensionless and the
comfort-relevant accelerations weigh equally.  Each PSO iteration is one
parallel batch of simulations on the compiled kernel.  A baseline,
scipy.optimize.differential_evolution, gets the same evaluation budget.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import differential_evolution
from tqdm.auto import tqdm

from .controllers import Passive, PIDHeaviside, controlled_forces
from .errors import MrgearError
from .parameters import ModelParameters
from .pso import PSOResult, PSOSettings, minimize
from .road import Scenario
from .simulate import simulate_batch



def fitness_signals(model) -> list[str]:
    """The accelerations J weighs, from the model's roles."""
    return [f"{c}_acc" for c in model.roles.fitness]


def pid_box(forces) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Lower and upper bounds and names of the PID gain vector (Kp, Ki, Kd of each MR element in turn)."""
    lower, upper = PIDHeaviside.bounds(len(forces))
    return lower, upper, PIDHeaviside.vector_names(forces)


class PIDFitness:
    """Batch fitness of PID gain vectors (P, 3 nf) -> (P,) on one scenario."""

    def __init__(self, params: ModelParameters, scenario: Scenario, template: PIDHeaviside = PIDHeaviside()):
        self.params, self.scenario, self.template = params, scenario, template
        self.model = params.numeric()
        self.forces = controlled_forces(self.model)
        self.nf = len(self.forces)
        self.signals = fitness_signals(self.model)
        passive = simulate_batch([params], scenario, Passive())
        self.columns = [passive.column(s) for s in self.signals]
        self.passive_rms = passive.rms[0, self.columns]
        quiet = [s for s, r in zip(self.signals, self.passive_rms) if not r > 0]
        if quiet:
            raise MrgearError(f"tuning fitness: the passive run does not move {quiet} on scenario "
                              f"'{scenario.name}' (RMS 0), so J = RMS/RMS(passive) is undefined: choose a scenario "
                              "that excites them")
        self.evaluations = 0

    def kernel_params(self, gains: np.ndarray) -> np.ndarray:
        rows = []
        for g in np.atleast_2d(gains):
            rows.append(PIDHeaviside(gains=tuple(map(tuple, np.reshape(g, (self.nf, 3)))), vmax=self.template.vmax,
                                     derivative_tau=self.template.derivative_tau,
                                     sample_rate=self.template.sample_rate).kernel_params(self.nf))
        return np.array(rows)

    def __call__(self, gains: np.ndarray) -> np.ndarray:
        gains = np.atleast_2d(gains)
        batch = simulate_batch([self.params], self.scenario, self.template, controller_params=self.kernel_params(gains))
        self.evaluations += len(gains)
        return (batch.rms[:, self.columns] / self.passive_rms).mean(axis=1)


class LawFitness(PIDFitness):
    """The same fitness for any law that maps a gain vector to itself (``from_vector``)."""

    def kernel_params(self, gains: np.ndarray) -> np.ndarray:
        return np.array([self.template.from_vector(g).kernel_params(self.nf) for g in np.atleast_2d(gains)])


def tune_law(params: ModelParameters, scenario: Scenario, template, settings: PSOSettings = PSOSettings(),
             progress: bool = True) -> PSOResult:
    """PSO over ``template.bounds(nf)`` (skyhook, hybrid, ...): same fitness, same batch evaluation.

    The template's own gains (the gains file's, or a fuzzy law's sized scales) seed one particle, so the
    result is never worse than what the tuning started from.
    """
    fitness = LawFitness(params, scenario, template)
    lower, upper = template.bounds(fitness.nf)
    return minimize(fitness, lower, upper, settings, progress=progress, label=f"PSO {template.name}",
                    initial=np.ravel(template.vector(fitness.nf)))


@dataclass
class TuningResult:
    pso: PSOResult
    de_x: np.ndarray
    de_f: float
    de_history: np.ndarray
    de_evaluations: int
    reference_f: float  # J of the gains the template came with (the paper's for aircraft10, paper.md §5.3), nan if none
    passive_f: float = 1.0


def run_de(fitness: PIDFitness, budget: int, seed: int, progress: bool = True):
    """differential_evolution on the same box with about ``budget`` evaluations."""
    lower, upper, _ = pid_box(fitness.forces)
    dims = lower.size
    popsize = max(1, int(np.ceil(30 / dims)))
    pop = popsize * dims
    maxiter = max(1, budget // pop - 1)
    history = []
    bar = tqdm(total=maxiter, desc="DE", disable=None if progress else True, leave=False)

    def vectorized(x):  # scipy passes (dims, S)
        return fitness(x.T)

    def callback(intermediate_result):
        history.append(float(intermediate_result.fun))
        bar.update(1)

    start = fitness.evaluations
    res = differential_evolution(vectorized, list(zip(lower, upper)), popsize=popsize, maxiter=maxiter,
                                 seed=seed, vectorized=True, updating="deferred", polish=False, tol=0,
                                 callback=callback)
    bar.close()
    return res.x, float(res.fun), np.array(history), fitness.evaluations - start


def tune_pid(params: ModelParameters, scenario: Scenario, settings: PSOSettings = PSOSettings(),
             progress: bool = True, with_de: bool = True, template: PIDHeaviside = PIDHeaviside()) -> TuningResult:
    """PSO (and a DE baseline) of the PID gains; ``template`` gives Vmax, the filter and reference gains."""
    fitness = PIDFitness(params, scenario, template)
    lower, upper, _ = pid_box(fitness.forces)
    reference_f = float(fitness(np.ravel(template.gains))[0]) if len(template.gains) else float("nan")
    pso = minimize(fitness, lower, upper, settings, progress=progress, label="PSO")
    if with_de:
        de_x, de_f, de_hist, de_evals = run_de(fitness, pso.evaluations, settings.seed, progress)
    else:
        de_x, de_f, de_hist, de_evals = np.full(lower.size, np.nan), np.nan, np.array([]), 0
    return TuningResult(pso, de_x, de_f, de_hist, de_evals, reference_f)
