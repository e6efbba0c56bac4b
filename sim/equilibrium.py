"""The static equilibrium of a model under weight less lift: where a run with gravity starts.

At rest, ``M qdd = -K q + B_F F(S q) + Q_0 = 0`` with each force element's static
law (sim.reference_elements: tires compressed, struts on their gas spring or
their top stop, an MR valve's Bouc-Wen element relaxed).  That is the minimum of
the potential energy

    Pi(q) = q^T K q / 2 - Q_0^T q + sum_e V_e(s_e(q)),

which is convex (linear springs, gas springs, stops and tires all store convex
energies), so Newton's method with a backtracking line search on Pi finds it.
Where lift equals weight nothing holds the body up or down and Pi is flat along
that direction; a tiny mass-weighted pull towards the starting guess (the
touchdown position: struts extended, the lowest tire touching the ground) makes
the minimum unique there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import MrgearError
from .reference_elements import static_energy, static_force, static_stiffness

#: Relative weight of the pull towards the starting guess (per unit mass, of the stiffest element).
REGULARISATION = 1e-10
MAX_ITERATIONS = 100
#: Converged when a Newton step moves no coordinate by more than this (relative, m or rad): where lift equals
#: weight the Hessian's condition number is ~1/REGULARISATION and the gradient's round-off exceeds any tolerance.
STEP_TOLERANCE = 1e-13
#: The pull towards the guess may hold this fraction of the largest constant force; more, and the state found is
#: not an equilibrium on the ground but the regularisation's (lift at or above the weight, an unbalanced moment).
HELD_TOLERANCE = 1e-6


class EquilibriumError(MrgearError, ValueError):
    """No static equilibrium could be found."""


@dataclass(frozen=True)
class Equilibrium:
    """The state at rest: coordinates q (m or rad), each force element's stroke (m) and static force (N)."""

    q: np.ndarray
    strokes: np.ndarray
    forces: np.ndarray
    iterations: int


def _elements(params, model):
    out = []
    for i, (name, kind) in enumerate(zip(model.forces, model.force_kinds)):
        element = params.elements.get(name)
        out.append((kind, element, float(params.force_scaling[i]), params.damper_of(name)))
    return out


def potential(params, model, q: np.ndarray) -> float:
    """Pi(q), J (see the module docstring); not finite where a gas spring would be compressed to nothing."""
    s = model.S @ q
    energy = 0.5 * q @ model.K @ q - model.Q0 @ q
    with np.errstate(invalid="ignore", divide="ignore"):
        for (kind, element, scale, damper), si in zip(_elements(params, model), s):
            energy += float(static_energy(kind, element, si, scale, damper))
    return float(energy)


def static_forces(params, model, q: np.ndarray) -> np.ndarray:
    s = model.S @ q
    return np.array([float(static_force(kind, element, si, scale, damper))
                     for (kind, element, scale, damper), si in zip(_elements(params, model), s)])


def static_stiffnesses(params, model, q: np.ndarray) -> np.ndarray:
    s = model.S @ q
    return np.array([float(static_stiffness(kind, element, si, scale, damper))
                     for (kind, element, scale, damper), si in zip(_elements(params, model), s)])


def solve(params, model, guess: np.ndarray | None = None, tolerance: float = 1e-12) -> Equilibrium:
    """The static equilibrium of ``model`` (sim.model.NumericModel) with ``params``, from ``guess``."""
    n = model.n
    q = np.zeros(n) if guess is None else np.asarray(guess, float).copy()
    anchor = q.copy()
    mass = np.diag(model.M)
    stiffest = max(np.max(np.abs(model.K)), 1.0)
    for e, (kind, element, scale, damper) in enumerate(_elements(params, model)):
        stiffest = max(stiffest, float(static_stiffness(kind, element, np.array(0.0), scale, damper)),
                       getattr(element, "stop_stiffness", 0.0))
    eps = REGULARISATION * stiffest / max(np.max(mass), 1e-300)

    def grad_and_hessian(q):
        F = static_forces(params, model, q)
        k = static_stiffnesses(params, model, q)
        grad = model.K @ q - model.Q0 - model.B_F @ F + eps * mass * (q - anchor)
        hess = model.K + model.S.T @ np.diag(k) @ model.S + np.diag(eps * mass)
        return grad, hess

    def objective(q):
        return potential(params, model, q) + 0.5 * eps * np.sum(mass * (q - anchor) ** 2)

    scale = max(np.max(np.abs(model.Q0)), np.max(np.abs(model.K @ q)), 1.0)
    for iteration in range(1, MAX_ITERATIONS + 1):
        grad, hess = grad_and_hessian(q)
        if not np.all(np.isfinite(grad)):
            raise EquilibriumError(f"model '{model.name}': no static equilibrium (a gas spring is exhausted on the way)")
        if np.max(np.abs(grad)) <= tolerance * scale:
            break
        try:
            step = np.linalg.solve(hess, -grad)
        except np.linalg.LinAlgError:
            raise EquilibriumError(f"model '{model.name}': no static equilibrium (a coordinate has nothing to "
                                   "rest on)") from None
        f0 = objective(q)
        slope = grad @ step
        t = 1.0
        while t > 1e-12:
            trial = q + t * step
            value = objective(trial)
            if np.isfinite(value) and value <= f0 + 1e-4 * t * slope:
                break
            t *= 0.5
        q = q + t * step
        if np.max(np.abs(t * step)) <= STEP_TOLERANCE * max(1.0, np.max(np.abs(q))):
            break  # Newton no longer moves q: the gradient left is the round-off of an ill-conditioned Hessian
    else:
        raise EquilibriumError(f"model '{model.name}': the static equilibrium did not converge in {MAX_ITERATIONS} "
                               "Newton steps")
    held = np.max(np.abs(eps * mass * (q - anchor)))
    if held > HELD_TOLERANCE * scale:
        lift = f" (lift factor {model.lift_factor:g})" if model.lift_factor else ""
        raise EquilibriumError(f"model '{model.name}': no static state on the ground: its weight less lift{lift} does "
                               f"not hold it there ({held:.3g} N of it would hang on nothing), so a run cannot start "
                               "at rest; give a parameter file with less lift, or run it as a drop (`mrgear droptest`, "
                               "`mrgear touchdown`)")
    return Equilibrium(q, model.S @ q, static_forces(params, model, q), iteration)


def strut_bottom(model, i: int) -> int:
    """The coordinate a strut's stroke falls with (its wheel): the one with S = -1."""
    candidates = [j for j in range(model.n) if model.S[i, j] == -1.0]
    if len(candidates) != 1:
        raise EquilibriumError(f"force element '{model.forces[i]}': a strut's bottom must be one coordinate (its wheel)")
    return candidates[0]


def touchdown_position(params, model, pitch: float = 0.0, roll: float = 0.0, clearance: float = 0.0) -> np.ndarray:
    """The coordinates just before touchdown, from the model description alone.

    1. the pitch and roll coordinates (roles) take the attitude;
    2. each strut's bottom coordinate is placed so that its top stop balances the gas
       preload, ``c = -p0 A / k_stop`` (struts fully extended);
    3. every other coordinate that is not heave, pitch or roll (seats, occupants, wheels
       on linear springs) settles statically on its springs under gravity and lift;
    4. all weight-carrying translations shift together so that the lowest tire clears
       the ground by ``clearance`` (0: touches it).
    """
    n = model.n
    q = np.zeros(n)
    for role, value in (("pitch", pitch), ("roll", roll)):
        for j, r in enumerate(model.coordinate_roles):
            if r == role:
                q[j] = value
    placed = set(j for j, r in enumerate(model.coordinate_roles) if r in ("heave", "pitch", "roll"))
    for i in model.of_kind("oleo", "mr_strut"):
        strut = params.elements[model.forces[i]]
        j = strut_bottom(model, i)
        target = strut.preload / strut.stop_stiffness  # extension s = -c = p0 A / k_stop
        q[j] = 0.0
        q[j] = -(target - model.S[i] @ q)
        placed.add(j)
    free = [j for j in range(n) if j not in placed]
    if free:
        K_ff = model.K[np.ix_(free, free)]
        rhs = model.Q0[free] - model.K[np.ix_(free, sorted(placed))] @ q[sorted(placed)]
        try:
            q[free] = np.linalg.solve(K_ff, rhs)
        except np.linalg.LinAlgError:
            names = [model.coordinates[j] for j in free]
            raise EquilibriumError(f"coordinates {names} have no springs to settle on before touchdown") from None
    tires = model.of_kind("tire")
    if tires:
        translations = [j for j, c in enumerate(model.coordinates) if c in model.gravity_on]
        heights = [model.S[i] @ q for i in tires]  # a tire's stroke is its height above the ground
        q[translations] += clearance - min(heights)
    return q


def at_rest(params, model) -> Equilibrium:
    """The static equilibrium a run with gravity starts from (from the touchdown position as the guess)."""
    guess = touchdown_position(params, model) if model.has_touchdown_elements else np.zeros(model.n)
    return solve(params, model, guess)
