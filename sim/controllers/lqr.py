"""LQR clipped-optimal: LQR desired forces through the Heaviside law of eq. (8).

LQR on the linear model with the MR elements' forces as inputs gives the desired
forces ``f_c = -K [q - q_ref, v]`` with the shifted velocity ``v = qd - E x_g``
(sim.linear) and ``q_ref`` the state the model was linearised about (its static
equilibrium; zero for a ride model without gravity); the Heaviside law turns
them into voltages.  ``p = [Vmax_i (nm)] + K (nm x 2n, row-major) + E (n x ng,
row-major) + q_ref (n)``.

The design weighs accelerations: ``J = int( sum_o (a_o / scale_o)^2 +
force_weight |F|^2 ) dt`` with a_o the acceleration of coordinate o, in SI units
(force_weight in 1/N^2 per (m/s^2)^2 of output).  The accelerations depend on F
directly, so the cost has a cross term; python-control's ``lqr(A, B, Q, R, N)``
takes it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ..linear import linearised
from ..mr_damper import VOLTAGE_MAX
from .base import SAMPLE_OPTIONS, M_VALVE, Controller, ControllerError, LawSpec, column, controlled_forces, per_gear
from .pid import heaviside
from .schema import LawGains, LawSchema

KIND = 7


@njit(**SAMPLE_OPTIONS)
def command(p, meas, x, xg, n, ng, vcmd, fc):
    nm = vcmd.shape[0]
    k0 = nm
    e0 = nm + nm * 2 * n
    r0 = e0 + n * ng
    for i in range(nm):
        acc = 0.0
        for j in range(n):
            shifted = x[n + j]
            for g in range(ng):
                shifted -= p[e0 + j * ng + g] * xg[g]
            acc += p[k0 + i * 2 * n + j] * (x[j] - p[r0 + j]) + p[k0 + i * 2 * n + n + j] * shifted
        fc[i] = -acc
        vcmd[i] = heaviside(-acc, meas[M_VALVE, i], p[i])


@dataclass(frozen=True)
class LQRClipped(Controller):
    """LQR desired forces through the Heaviside law of eq. (8).  Build it with :func:`design_lqr`.

    ``gains``: (MR elements, 2n) matrix K on the state [q - q_ref, v]; ``E``: (n, inputs),
    so the kernel forms v = qd - E x_g; ``q_ref``: (n,) the linearisation's state.
    """

    gains: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    E: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    q_ref: np.ndarray = field(default_factory=lambda: np.zeros(0))
    vmax: tuple | float = VOLTAGE_MAX
    #: the output scales and force weight it was designed with
    outputs: tuple = ()
    force_weight: float = 1e-7
    #: the model (and parameters) it was designed on, so that PSO can redesign it (from_vector)
    model: object = field(default=None, compare=False, repr=False)
    params: object = field(default=None, compare=False, repr=False)
    name = "lqr"

    def kernel_kind(self):
        return KIND

    def kernel_params(self, n_mr):
        if self.gains.shape[0] != n_mr:
            raise ControllerError(f"LQR gains were designed for {self.gains.shape[0]} MR elements, "
                                  f"the model has {n_mr}: design on this model (design_lqr)")
        return np.concatenate([per_gear(self.vmax, n_mr, "vmax"), np.ravel(self.gains), np.ravel(self.E),
                               np.ravel(self.q_ref)])

    def bounds(self, n_mr):
        """log10 of each LQR output's scale (m/s^2 or rad/s^2), then log10 of the force weight."""
        k = len(self.outputs)
        return np.concatenate([np.full(k, -2.0), [-10.0]]), np.concatenate([np.full(k, 2.0), [-4.0]])

    def vector_names(self, forces):
        return [f"log10_scale_{name}" for name, _ in self.outputs] + ["log10_force_weight"]

    def vector(self, n_mr):
        return np.array([np.log10(s) for _, s in self.outputs] + [np.log10(self.force_weight)])

    def from_vector(self, v):
        """Redesign on the same model with output scales 10^v[:-1] and force weight 10^v[-1]."""
        scales = {name: 10.0 ** float(x) for (name, _), x in zip(self.outputs, v[:-1])}
        return design_lqr(self.model, scales, force_weight=10.0 ** float(v[-1]), vmax=self.vmax, params=self.params,
                          sample_rate=self.sample_rate, v_limit=self.v_limit)

    def to_gains(self, forces) -> LawGains:
        n = len(forces)
        return LawGains(self.name, {f: {"vmax": float(v)} for f, v in zip(forces, per_gear(self.vmax, n, "vmax"))},
                        {"force_weight": float(self.force_weight)}, {"output_scales": dict(self.outputs)})

    def settings(self, forces) -> dict:
        return {"law": self.name, "output_scales": dict(self.outputs), "force_weight": self.force_weight,
                "vmax": dict(zip(forces, per_gear(self.vmax, len(forces), "vmax").tolist())),
                "gains_K": np.asarray(self.gains).tolist()}


def design_lqr(model, outputs: dict[str, float] | None = None, force_weight: float = 1e-7,
               vmax=VOLTAGE_MAX, params=None, **kw) -> LQRClipped:
    """LQR on the model's linear form (its MR elements' forces as inputs) weighing accelerations.

    ``model``: a sim.model.NumericModel; ``params``: its ModelParameters, needed for a
    model with tires or struts (linearised about its static equilibrium, sim.linear).
    """
    import control

    outputs = {name: 1.0 for name in model.roles.fitness} if outputs is None else outputs
    unknown = sorted(set(outputs) - set(model.coordinates))
    if unknown:
        raise ControllerError(f"LQR outputs {unknown} are not coordinates of model '{model.name}'")
    lin = linearised(model, params)
    n = model.n
    mr = [model.forces.index(f) for f in controlled_forces(model)]
    B = lin.B_force[:, mr]
    rows = [model.index(o) for o in outputs]
    Cz = lin.A[n:][rows]
    Dz = B[n:][rows]
    W = np.diag([1.0 / s ** 2 for s in outputs.values()])
    Q = Cz.T @ W @ Cz
    R = Dz.T @ W @ Dz + force_weight * np.eye(Dz.shape[1])
    N = Cz.T @ W @ Dz
    # a tiny state weight keeps (A, Q) detectable on the rigid-body-free but undamped directions;
    # Q and R are symmetric by construction, make them so to the last bit (weights span decades)
    Q = 0.5 * (Q + Q.T) + 1e-9 * np.eye(Q.shape[0])
    R = 0.5 * (R + R.T)
    try:
        K, _, _ = control.lqr(lin.A, B, Q, R, N)
    except Exception as err:  # python-control raises several kinds for an unstabilisable design
        raise ControllerError(f"LQR design on model '{model.name}' failed: {str(err).splitlines()[0]}") from None
    return LQRClipped(gains=np.asarray(K), E=lin.E, q_ref=lin.q_ref, vmax=vmax, outputs=tuple(outputs.items()),
                      force_weight=force_weight, model=model, params=params, **kw)


def _build(model, law: LawGains | None, params=None) -> LQRClipped:
    outputs = law.tables.get("output_scales") if law else None
    weight = law.law_wide.get("force_weight", 1e-7) if law else 1e-7
    return design_lqr(model, outputs or None, force_weight=weight,
                      vmax=column(law, "vmax", controlled_forces(model), VOLTAGE_MAX), params=params)


SPEC = LawSpec("lqr", KIND, "LQR clipped-optimal: LQR desired forces on the linear model (about the static "
               "equilibrium) through the Heaviside law",
               LawSchema(per_force=(("vmax", 0.0, VOLTAGE_MAX),), law_wide=(("force_weight", 0.0, None),),
                         per_coordinate=(("output_scales", 0.0, None),)),
               lambda n, nm, ng: nm + nm * 2 * n + n * ng + n, _build, tunable=True)
