"""The linear (structural) state-space form of a model, for design and analysis.

States ``[q, v]`` with the shifted velocity ``v = qd - E x_g``, ``E = M^-1 B_gd``,
which keeps the model proper with ground *displacements* as inputs::

    q' = v + E x_g
    v' = M^-1 (-K_t q - C_t (v + E x_g) + B_g x_g + B_F F)

``K_t = K + S^T diag(k) S`` and ``C_t = C + S^T diag(c) S`` add each force
element as a linear spring k and dashpot c (``k = c = 0``: the force F is an
input).  analysis.frequency builds its views on this; the LQR law designs on it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model import NumericModel


@dataclass(frozen=True)
class StateSpace:
    A: np.ndarray      # (2n, 2n)
    B_ground: np.ndarray  # (2n, inputs)
    B_force: np.ndarray   # (2n, forces)
    E: np.ndarray      # (n, inputs): qd = v + E x_g


def structural(model: NumericModel, stiffness: np.ndarray | None = None, viscous: np.ndarray | None = None) -> StateSpace:
    n = model.n
    nf = len(model.forces)
    k = np.zeros(nf) if stiffness is None else np.asarray(stiffness, float)
    c = np.zeros(nf) if viscous is None else np.asarray(viscous, float)
    S = model.S
    K_t = model.K + S.T @ np.diag(k) @ S
    C_t = model.C + S.T @ np.diag(c) @ S
    Minv = np.linalg.inv(model.M)
    E = Minv @ model.B_gd
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K_t, -Minv @ C_t]])
    B_ground = np.vstack([E, Minv @ (model.B_g - C_t @ E)])
    B_force = np.vstack([np.zeros((n, nf)), Minv @ model.B_F])
    return StateSpace(A, B_ground, B_force, E)
