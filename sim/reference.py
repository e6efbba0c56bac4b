"""Reference solver: the same equations in plain numpy, integrated by scipy.

``solve_ivp`` with the implicit Radau method at tight tolerances, piecewise
between the runway's breakpoints (sine onsets, bump ends) so that no step
straddles a kink of the input.  It is slow and independent of the compiled
kernel's code path (numpy here, numba there), which is what makes the
agreement test of tests/simulate_test.py mean something.  Constant-voltage
laws only: a sampled-data controller would need one solve per sample.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from .controllers import ConstantVoltage, Controller
from .errors import MrgearError
from .parameters import ModelParameters
from .road import Scenario


def _damper(x, xd, y, z, u, p):
    """Vectorized eqs (1)-(5) over the dampers (same equations as sim.mr_damper.bouc_wen)."""
    alpha = p.alpha_a + p.alpha_b * u
    c0 = p.c0a + p.c0b * u
    c1 = p.c1a + p.c1b * u
    yd = (alpha * z + c0 * xd + p.k0 * (x - y)) / (c0 + c1)
    rel = xd - yd
    zd = -p.gamma * np.abs(rel) * np.abs(z) ** (p.n - 1) * z - p.beta * rel * np.abs(z) ** p.n + p.A * rel
    force = c1 * yd + p.k1 * (x - p.x0)
    return yd, zd, force


def simulate_reference(params: ModelParameters, scenario: Scenario, controller: Controller,
                       record_rate: float = 1000.0, rtol: float = 1e-9, atol: float = 1e-12,
                       method: str = "Radau"):
    """Integrate with ``solve_ivp``; returns a sim.simulate.SimulationResult."""
    from .simulate import SimulationResult, signal_names

    if not isinstance(controller, ConstantVoltage):
        raise MrgearError(f"the reference solver runs constant-voltage laws only, not '{controller.name}'")
    model = params.numeric()
    n, nf = model.n, len(model.forces)
    Minv = np.linalg.inv(model.M)
    d = params.damper
    scale = params.force_scaling
    voltage = controller.kernel_params(nf)
    runway = scenario.runway

    def rhs(t, x):
        q, qd = x[:n], x[n:2 * n]
        y, z, u = x[2 * n:2 * n + nf], x[2 * n + nf:2 * n + 2 * nf], x[2 * n + 2 * nf:]
        yd, zd, f = _damper(model.S @ q, model.S @ qd, y, z, u, d)
        xg = runway.displacement(t)[0]
        xgd = runway.velocity(t)[0]
        qdd = Minv @ (-model.K @ q - model.C @ qd + model.B_F @ (scale * f) + model.B_g @ xg + model.B_gd @ xgd)
        return np.concatenate([qd, qdd, yd, zd, -d.eta * (u - voltage)])

    t_rec = np.arange(int(round(scenario.duration * record_rate)) + 1) / record_rate
    edges = [0.0] + [b for b in runway.breakpoints() if 0 < b < scenario.duration] + [scenario.duration]
    x = np.zeros(2 * n + 3 * nf)
    states = []
    times = []
    for i, (a, b) in enumerate(zip(edges[:-1], edges[1:])):
        last = i == len(edges) - 2
        inside = t_rec[(t_rec >= a) & ((t_rec < b) | (last & (t_rec <= b)))]
        sol = solve_ivp(rhs, (a, b), x, method=method, t_eval=inside, rtol=rtol, atol=atol)
        if not sol.success or not np.all(np.isfinite(sol.y)):
            raise MrgearError(f"reference solver failed on [{a:.3f}, {b:.3f}] s: {sol.message}")
        x = sol.y[:, -1] if b == sol.t[-1] else solve_ivp(rhs, (a, b), x, method=method, rtol=rtol, atol=atol).y[:, -1]
        states.append(sol.y.T)
        times.append(sol.t)
    X = np.vstack(states)
    t = np.concatenate(times)

    # Outputs from the states, in the kernel's signal layout.
    q, qd = X[:, :n], X[:, n:2 * n]
    y, z, u = X[:, 2 * n:2 * n + nf], X[:, 2 * n + nf:2 * n + 2 * nf], X[:, 2 * n + 2 * nf:]
    s, sd = q @ model.S.T, qd @ model.S.T
    _, _, f = _damper(s, sd, y, z, u, d)
    force = f * scale
    xg, xgd = runway.displacement(t), runway.velocity(t)
    qdd = (-q @ model.K.T - qd @ model.C.T + force @ model.B_F.T + xg @ model.B_g.T + xgd @ model.B_gd.T) @ Minv.T
    vcmd = np.tile(voltage, (len(t), 1))
    data = np.hstack([q, qd, qdd, s, sd, force, vcmd, u, q @ model.A_top.T, qd @ model.A_top.T,
                      np.zeros_like(force), xg, xgd])
    names = signal_names(model)
    return SimulationResult(t, data, [a for a, _ in names], [b for _, b in names], controller.name, scenario.name,
                            {"solver": f"scipy solve_ivp {method} rtol={rtol:g} atol={atol:g}", **params.provenance()})
