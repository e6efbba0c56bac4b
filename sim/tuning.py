"""Tuning the nine PID gains (Kp, Ki, Kd of three gears) on the default scenario.

The paper tunes by PSO but does not give its fitness.  Ours:

    J(gains) = 1/5 * sum_s RMS_s(gains) / RMS_s(passive),
    s in {bounce acc., pitch acc., roll acc., pilot 1 acc., pilot 2 acc.},

so J = 1 is "as good as passive", each term is dimensionless and the five
comfort-relevant accelerations weigh equally.  Each PSO iteration is one
parallel batch of simulations on the compiled kernel.  A baseline,
scipy.optimize.differential_evolution, gets the same evaluation budget.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import differential_evolution
from tqdm.auto import tqdm

from .controllers import Passive, PIDHeaviside
from .controllers.pid import TABLE2_GAINS
from .parameters import ModelParameters
from .pso import PSOResult, PSOSettings, minimize
from .road import Scenario
from .simulate import simulate_batch

FITNESS_SIGNALS = ("x_acc", "theta_acc", "beta_acc", "xp1_acc", "xp2_acc")
#: Search box per gear: Kp [N/m], Ki [N/(m s)], Kd [N s/m]; it contains Table 2.
GAIN_LOWER = np.array([0.0, 0.0, 0.0] * 3)
GAIN_UPPER = np.array([1.0e6, 5.0e3, 1.0e5] * 3)
GAIN_NAMES = [f"{k}{i}" for i in (1, 2, 3) for k in ("Kp", "Ki", "Kd")]


class PIDFitness:
    """Batch fitness of PID gain vectors (P, 9) -> (P,) on one scenario."""

    def __init__(self, params: ModelParameters, scenario: Scenario, template: PIDHeaviside = PIDHeaviside()):
        self.params, self.scenario, self.template = params, scenario, template
        passive = simulate_batch([params], scenario, Passive())
        self.columns = [passive.column(s) for s in FITNESS_SIGNALS]
        self.passive_rms = passive.rms[0, self.columns]
        self.evaluations = 0

    def kernel_params(self, gains: np.ndarray) -> np.ndarray:
        rows = []
        for g in np.atleast_2d(gains):
            rows.append(PIDHeaviside(gains=tuple(map(tuple, g.reshape(3, 3))), vmax=self.template.vmax,
                                     derivative_tau=self.template.derivative_tau,
                                     sample_rate=self.template.sample_rate).kernel_params(3))
        return np.array(rows)

    def __call__(self, gains: np.ndarray) -> np.ndarray:
        gains = np.atleast_2d(gains)
        batch = simulate_batch([self.params], self.scenario, self.template, controller_params=self.kernel_params(gains))
        self.evaluations += len(gains)
        return (batch.rms[:, self.columns] / self.passive_rms).mean(axis=1)


class LawFitness(PIDFitness):
    """The same fitness for any law that maps a gain vector to itself (``from_vector``)."""

    def __init__(self, params: ModelParameters, scenario: Scenario, template):
        super().__init__(params, scenario, template)

    def kernel_params(self, gains: np.ndarray) -> np.ndarray:
        return np.array([self.template.from_vector(g).kernel_params(3) for g in np.atleast_2d(gains)])


def tune_law(params: ModelParameters, scenario: Scenario, template, settings: PSOSettings = PSOSettings(),
             progress: bool = True) -> PSOResult:
    """PSO over ``template.bounds()`` (skyhook, hybrid, ...): same fitness, same batch evaluation."""
    lower, upper = template.bounds()
    return minimize(LawFitness(params, scenario, template), lower, upper, settings, progress=progress,
                    label=f"PSO {template.name}")


@dataclass
class TuningResult:
    pso: PSOResult
    de_x: np.ndarray
    de_f: float
    de_history: np.ndarray
    de_evaluations: int
    table2_f: float
    passive_f: float = 1.0


def run_de(fitness: PIDFitness, budget: int, seed: int, progress: bool = True):
    """differential_evolution on the same box with about ``budget`` evaluations."""
    dims = GAIN_LOWER.size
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
    res = differential_evolution(vectorized, list(zip(GAIN_LOWER, GAIN_UPPER)), popsize=popsize, maxiter=maxiter,
                                 seed=seed, vectorized=True, updating="deferred", polish=False, tol=0,
                                 callback=callback)
    bar.close()
    return res.x, float(res.fun), np.array(history), fitness.evaluations - start


def tune_pid(params: ModelParameters, scenario: Scenario, settings: PSOSettings = PSOSettings(),
             progress: bool = True, with_de: bool = True) -> TuningResult:
    fitness = PIDFitness(params, scenario)
    table2 = np.array(TABLE2_GAINS).ravel()
    table2_f = float(fitness(table2)[0])
    pso = minimize(fitness, GAIN_LOWER, GAIN_UPPER, settings, progress=progress, label="PSO")
    if with_de:
        de_x, de_f, de_hist, de_evals = run_de(fitness, pso.evaluations, settings.seed, progress)
    else:
        de_x, de_f, de_hist, de_evals = np.full(9, np.nan), np.nan, np.array([]), 0
    return TuningResult(pso, de_x, de_f, de_hist, de_evals, table2_f)
