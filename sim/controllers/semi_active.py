"""Classic semi-active laws beyond the paper, each run by the compiled kernel.

Signs (SPEC §3): the stroke s is extension positive, the damper force F acts
-F on the fuselage (top) and +F on the wheel (bottom); a damper can only
produce F with the sign of the stroke rate ds/dt.  With v_b the top point's
(body) velocity and v_w = v_b - ds/dt the wheel's:

* **skyhook** wants -c v_b on the body: possible when v_b ds/dt > 0.
  On-off: Vmax then, else 0.  Continuous: ``min(g |v_b|, Vmax)`` then.
* **groundhook** wants -c v_w on the wheel: possible when -v_w ds/dt > 0.
* **hybrid**: ``min(g |alpha s_sky + (1 - alpha) s_gnd|, Vmax)`` with
  s_sky = v_b and s_gnd = -v_w where each is possible, 0 where not.
* **LQR clipped-optimal**: LQR on the structural linear model with the damper
  forces as inputs gives the desired forces f_c = -K [q, v]; the Heaviside law
  of eq. (8) turns them into voltages.
* **passive-on**: a constant Vmax.

Each law's tunable gains are a vector (``to_vector``/``from_vector`` with
``bounds``), so the PSO of sim.pso tunes them like the PID gains.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..mr_damper import VOLTAGE_MAX
from . import kinds
from .base import Controller, ControllerError, per_gear
from .constant import PassiveOn

DEFAULT_VMAX = VOLTAGE_MAX  # V, the MR damper's full range


@dataclass(frozen=True)
class SkyhookOnOff(Controller):
    vmax: tuple | float = DEFAULT_VMAX
    name = "skyhook"

    def kernel_kind(self):
        return kinds.SKYHOOK_ON_OFF

    def kernel_params(self, n_forces):
        return per_gear(self.vmax, n_forces, "SkyhookOnOff.vmax")


@dataclass(frozen=True)
class SkyhookContinuous(Controller):
    """v = min(gain |v_body|, Vmax) when skyhook is possible; gain in V s/m."""

    gain: tuple | float = 100.0
    vmax: tuple | float = DEFAULT_VMAX
    name = "skyhook-continuous"

    def kernel_kind(self):
        return kinds.SKYHOOK_CONTINUOUS

    def kernel_params(self, n_forces):
        return np.concatenate([per_gear(self.gain, n_forces, "gain"), per_gear(self.vmax, n_forces, "vmax")])

    @staticmethod
    def bounds(n_forces):
        return np.zeros(n_forces), np.full(n_forces, 2000.0)

    @staticmethod
    def vector_names(forces):
        return [f"gain_{f}" for f in forces]

    def from_vector(self, v):
        return SkyhookContinuous(gain=tuple(v), vmax=self.vmax, sample_rate=self.sample_rate, v_limit=self.v_limit)


@dataclass(frozen=True)
class Groundhook(Controller):
    vmax: tuple | float = DEFAULT_VMAX
    name = "groundhook"

    def kernel_kind(self):
        return kinds.GROUNDHOOK

    def kernel_params(self, n_forces):
        return per_gear(self.vmax, n_forces, "Groundhook.vmax")


@dataclass(frozen=True)
class Hybrid(Controller):
    """alpha = 1 is continuous skyhook, alpha = 0 continuous groundhook."""

    alpha: float = 0.7
    gain: tuple | float = 100.0
    vmax: tuple | float = DEFAULT_VMAX
    name = "hybrid"

    def kernel_kind(self):
        return kinds.HYBRID

    def kernel_params(self, n_forces):
        return np.concatenate([[self.alpha], per_gear(self.gain, n_forces, "gain"), per_gear(self.vmax, n_forces, "vmax")])

    @staticmethod
    def bounds(n_forces):
        return np.zeros(1 + n_forces), np.concatenate([[1.0], np.full(n_forces, 2000.0)])

    @staticmethod
    def vector_names(forces):
        return ["alpha"] + [f"gain_{f}" for f in forces]

    def from_vector(self, v):
        return Hybrid(alpha=float(v[0]), gain=tuple(v[1:]), vmax=self.vmax, sample_rate=self.sample_rate, v_limit=self.v_limit)


@dataclass(frozen=True)
class LQRClipped(Controller):
    """LQR desired forces through the Heaviside law of eq. (8).

    ``gains``: (forces, 2n) matrix K on the state [q, v]; ``E``: (n, inputs), so
    the kernel forms v = qd - E x_g.  Build it with :func:`design_lqr`.
    """

    gains: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    E: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    vmax: tuple | float = DEFAULT_VMAX
    #: the output scales and force weight it was designed with
    outputs: tuple = ()
    force_weight: float = 1e-7
    #: the model it was designed on, so that PSO can redesign it (from_vector)
    model: object = field(default=None, compare=False, repr=False)
    name = "lqr"

    def kernel_kind(self):
        return kinds.LQR_CLIPPED

    def kernel_params(self, n_forces):
        if self.gains.shape[0] != n_forces:
            raise ControllerError(f"LQR gains were designed for {self.gains.shape[0]} force elements, "
                                  f"the model has {n_forces}: design on this model (design_lqr)")
        return np.concatenate([per_gear(self.vmax, n_forces, "vmax"), np.ravel(self.gains), np.ravel(self.E)])

    def bounds(self, n_forces):
        """log10 of each LQR output's scale (m/s^2 or rad/s^2), then log10 of the force weight."""
        k = len(self.outputs)
        return np.concatenate([np.full(k, -2.0), [-10.0]]), np.concatenate([np.full(k, 2.0), [-4.0]])

    def vector_names(self, forces):
        return [f"log10_scale_{name}" for name, _ in self.outputs] + ["log10_force_weight"]

    def from_vector(self, v):
        """Redesign on the same model with output scales 10^v[:-1] and force weight 10^v[-1]."""
        scales = {name: 10.0 ** float(x) for (name, _), x in zip(self.outputs, v[:-1])}
        return design_lqr(self.model, scales, force_weight=10.0 ** float(v[-1]), vmax=self.vmax,
                          sample_rate=self.sample_rate, v_limit=self.v_limit)


def design_lqr(model, outputs: dict[str, float] | None = None, force_weight: float = 1e-7,
               vmax=DEFAULT_VMAX, **kw) -> LQRClipped:
    """LQR on the structural model (dampers as force inputs) weighing accelerations.

    J = int( sum_o (a_o / scale_o)^2 + force_weight |F|^2 ) dt with a_o the
    acceleration of coordinate o, in SI units (force_weight in 1/N^2 per
    (m/s^2)^2 of output).  The accelerations depend on F directly, so the cost
    has a cross term; python-control's ``lqr(A, B, Q, R, N)`` takes it.
    """
    import control

    outputs = {name: 1.0 for name in model.roles.fitness} if outputs is None else outputs
    unknown = sorted(set(outputs) - set(model.coordinates))
    if unknown:
        raise ControllerError(f"LQR outputs {unknown} are not coordinates of model '{model.name}'")
    ss = structural(model)
    n = model.n
    rows = [model.index(o) for o in outputs]
    Cz = ss.A[n:][rows]
    Dz = ss.B_force[n:][rows]
    W = np.diag([1.0 / s ** 2 for s in outputs.values()])
    Q = Cz.T @ W @ Cz
    R = Dz.T @ W @ Dz + force_weight * np.eye(Dz.shape[1])
    N = Cz.T @ W @ Dz
    # a tiny state weight keeps (A, Q) detectable on the rigid-body-free but undamped directions;
    # Q and R are symmetric by construction, make them so to the last bit (weights span decades)
    Q = 0.5 * (Q + Q.T) + 1e-9 * np.eye(Q.shape[0])
    R = 0.5 * (R + R.T)
    K, _, _ = control.lqr(ss.A, ss.B_force, Q, R, N)
    return LQRClipped(gains=np.asarray(K), E=ss.E, vmax=vmax, outputs=tuple(outputs.items()),
                      force_weight=force_weight, model=model, **kw)


from ..linear import structural  # noqa: E402  (after the classes: keeps the module readable top-down)
