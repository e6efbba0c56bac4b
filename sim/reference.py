"""Reference solver: the same equations in plain numpy, integrated by scipy, for every element kind and load case.

``solve_ivp`` with the implicit Radau method at tight tolerances, piecewise
between the runway's breakpoints and restarted at every switch of an element law
(a tire touching or leaving the ground, a strut reaching an end stop, located as
events), so that no step straddles a kink.  The element laws are the numpy ones
of :mod:`sim.reference_elements`, written apart from the compiled core's, so an
agreement checks the laws as well as the integrator.  It is slow; it exists to
check the core (tests) and to time it (``mrgear bench``).  Constant-voltage laws
only: a sampled-data controller would need one solve per sample.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from . import reference_elements as law
from .controllers import ConstantVoltage, Controller
from .errors import MrgearError
from .parameters import ModelParameters
from .road import Scenario

MR_KINDS = ("mr_damper", "mr_strut")


@dataclass
class ReferenceRun:
    """A reference integration: times, states ``[q, qd, y, z, u]`` and the times of every element switch."""

    t: np.ndarray
    x: np.ndarray
    events: list[tuple[float, str]]


class _Plant:
    """The model's right-hand side and outputs in numpy (states: q, qd, then y, z, u of each MR element)."""

    def __init__(self, params: ModelParameters, runway, voltages, lift: float | None, held=(),
                 lift_speed: tuple[float, float] | None = None, zero_lift: float | None = None):
        self.params = params
        self.held = tuple(held)  # sim.attitude.AttitudeSchedule of each held reference (an attitude hold's)
        self.model = m = params.numeric()
        self.n = m.n
        self.mr = [i for i, k in enumerate(m.force_kinds) if k in MR_KINDS]
        self.nm = len(self.mr)
        self.Minv = np.linalg.inv(m.M)
        self.runway = runway
        self.voltages = np.broadcast_to(np.asarray(voltages, float), (self.nm,))
        self.lift0 = m.lift_factor if lift is None else lift
        self.lift_speed, self.zero_lift = lift_speed, zero_lift
        self._check_lift()
        self.Q = m.Q_gravity + self.lift0 * m.Q_lift  # the load with a constant lift factor
        self.valves = [params.damper_of(m.forces[i]) for i in self.mr]
        self.eta = np.array([v.eta for v in self.valves])

    def _check_lift(self) -> None:
        if self.lift_speed is not None and not self.lift_speed[0] > 0:
            raise MrgearError(f"speed {self.lift_speed[0]!r} m/s: lift that follows the speed needs a positive speed "
                              "at t = 0")
        if self.zero_lift is not None:
            if not self.held:
                raise MrgearError("a lift that follows the attitude needs an attitude hold ([attitude_hold])")
            nose_up = abs(self.held[0].start)  # the touchdown attitude, nose up
            if not nose_up - self.zero_lift > 0:
                raise MrgearError(f"zero-lift attitude {np.degrees(self.zero_lift):.3g} deg: must lie below the "
                                  f"touchdown attitude {np.degrees(nose_up):.3g} deg nose up")

    def lift_factor(self, t: float) -> float:
        """The lift factor at t, written here on its own (the core samples sim.core.inputs' schedules).

        The parameter file's factor (or the given one), times (V(t) / V(0))^2 with V = V(0) + a t, never
        below zero, when it follows the speed; times (a(t) - a0) / (a(0) - a0), a(t) the first held attitude
        nose up and a0 the zero-lift attitude, when it follows the attitude.
        """
        factor = self.lift0
        if self.lift_speed is not None:
            speed0, acceleration = self.lift_speed
            factor *= (max(speed0 + acceleration * t, 0.0) / speed0) ** 2
        if self.zero_lift is not None:
            schedule = self.held[0]
            nose_up = 1.0 if schedule.start >= 0 else -1.0  # a touchdown lands nose up
            attitude = nose_up * float(schedule.values(np.array([t]))[0][0])
            factor *= (attitude - self.zero_lift) / (nose_up * schedule.start - self.zero_lift)
        return factor

    def load(self, t: float) -> np.ndarray:
        """Gravity and lift on the coordinates at t."""
        if self.lift_speed is None and self.zero_lift is None:
            return self.Q
        return self.model.Q_gravity + self.lift_factor(t) * self.model.Q_lift

    def ground(self, t):
        if self.runway is None or self.model.inputs == ():
            z = np.zeros(len(self.model.inputs))
            return z, z
        return self.runway.displacement(t)[0], self.runway.velocity(t)[0]

    def reference(self, t) -> tuple[np.ndarray, np.ndarray]:
        """The held reference attitudes (rad) and their rates (rad/s) at t."""
        values = [schedule.values(np.array([t])) for schedule in self.held]
        return np.array([v[0] for v, _ in values]), np.array([r[0] for _, r in values])

    def forces(self, t, x):
        n, m = self.n, self.model
        q, qd = x[:n], x[n:2 * n]
        xg, xgd = self.ground(t)
        s = m.S @ q + m.S_g @ xg
        sd = m.S @ qd + m.S_g @ xgd
        F = np.zeros(len(m.forces))
        yd = np.zeros(self.nm)
        zd = np.zeros(self.nm)
        for i, (name, kind) in enumerate(zip(m.forces, m.force_kinds)):
            element = self.params.elements.get(name)
            if kind == "tire":
                F[i] = law.tire(element, s[i], sd[i])
            elif kind == "oleo":
                F[i] = law.oleo(element, s[i], sd[i])
            else:
                j = self.mr.index(i)
                y, z, u = x[2 * n + j], x[2 * n + self.nm + j], x[2 * n + 2 * self.nm + j]
                if kind == "mr_strut":
                    F[i], yd[j], zd[j] = law.mr_strut(element, s[i], sd[i], y, z, u)
                else:
                    F[i], yd[j], zd[j] = law.mr_damper(self.valves[j], self.params.force_scaling[i], s[i], sd[i], y, z, u)
        return s, sd, F, yd, zd, xg, xgd

    def rhs(self, t, x):
        n, m = self.n, self.model
        q, qd = x[:n], x[n:2 * n]
        _, _, F, yd, zd, xg, xgd = self.forces(t, x)
        qdd = self.Minv @ (-m.K @ q - m.C @ qd + m.B_F @ F + m.B_g @ xg + m.B_gd @ xgd + self.load(t))
        if self.held:
            r, rd = self.reference(t)
            qdd += self.Minv @ (m.B_h @ r + m.B_hd @ rd)
        ud = -self.eta * (x[2 * n + 2 * self.nm:] - self.voltages)
        return np.concatenate([qd, qdd, yd, zd, ud])

    def switches(self):
        """solve_ivp events: every kink of an element law, through zero.

        A tire's penetration, the breakpoints of its force table and (with a loss factor) the sign of
        its rate; a strut's compression at its stops, at its metering pin's points and (with a recoil
        orifice of its own) the sign of its rate.
        """
        m, n = self.model, self.n
        events = []

        def penetration(i, at=0.0):
            return lambda t, x: -(m.S[i] @ x[:n] + m.S_g[i] @ self.ground(t)[0]) - at

        def compression(i, at=0.0):
            return lambda t, x: -(m.S[i] @ x[:n]) - at

        def rate(i):
            return lambda t, x: -(m.S[i] @ x[n:2 * n] + m.S_g[i] @ self.ground(t)[1])

        for i, (name, kind) in enumerate(zip(m.forces, m.force_kinds)):
            element = self.params.elements.get(name)
            if kind == "tire":
                events.append((f"{name} contact", penetration(i)))
                if element.force_table is not None:
                    events += [(f"{name} table point {k}", penetration(i, d))
                               for k, d in enumerate(element.force_table.deflection[1:-1], start=1)]
                if element.loss_factor > 0:
                    events.append((f"{name} loading/unloading", rate(i)))
            elif kind in ("oleo", "mr_strut"):
                stroke_max = element.stroke_max
                events.append((f"{name} top stop", compression(i)))
                events.append((f"{name} bottom stop", compression(i, stroke_max)))
                pin = getattr(element, "metering_pin", None)
                if pin is not None:
                    events += [(f"{name} metering pin point {k}", compression(i, c))
                               for k, c in enumerate(pin.stroke) if 0.0 < c < stroke_max]
                if getattr(element, "recoil_orifice_area", None) is not None:
                    events.append((f"{name} compression/recoil", rate(i)))
        for _, fn in events:
            fn.terminal = True
        return events


def integrate(params: ModelParameters, x0: np.ndarray, duration: float, runway=None, voltages=0.0,
              lift: float | None = None, t_eval: np.ndarray | None = None, rtol: float = 1e-10, atol: float = 1e-12,
              method: str = "Radau", max_events: int = 10000, held=(), lift_speed: tuple[float, float] | None = None,
              zero_lift: float | None = None) -> ReferenceRun:
    """Integrate ``params``' model from ``x0`` (q, qd, y, z, u) for ``duration`` s at constant ``voltages``.

    ``runway``: a sim.road runway (None: flat, still ground); ``lift``: the lift factor
    (None: the parameter file's); ``held``: the sim.attitude.AttitudeSchedule of each held
    reference (a model with an attitude hold; default: held level).  ``lift_speed`` =
    (speed at t = 0, m/s; acceleration, m/s^2): the lift follows the square of the speed;
    ``zero_lift`` (rad nose up): it also follows the first held attitude (as sim.drop.run_drops).
    Output at ``t_eval`` (default: the solver's steps).
    """
    from .attitude import AttitudeSchedule

    model = params.numeric()
    held = tuple(held) or (AttitudeSchedule(0.0),) * model.held
    plant = _Plant(params, runway, voltages, lift, held, lift_speed, zero_lift)
    events = plant.switches()
    # restart at every jump of the ground and at every smooth join too (a short bump is never stepped over),
    # and where a held attitude starts or stops moving
    joins = getattr(runway, "feature_times", list)
    breaks = [] if runway is None else [b for b in {*runway.breakpoints(), *joins()} if 0 < b < duration]
    breaks = sorted(set(breaks) | {b for h in held for b in h.breakpoints() if 0 < b < duration})
    if lift_speed is not None and lift_speed[1] < 0 and 0 < -lift_speed[0] / lift_speed[1] < duration:
        breaks = sorted(set(breaks) | {-lift_speed[0] / lift_speed[1]})  # the speed, and the lift, reach zero
    edges = [0.0] + sorted(breaks) + [duration]
    x = np.asarray(x0, float).copy()
    times, states, switched = [], [], []
    t0 = 0.0
    for b in edges[1:]:
        while t0 < b:
            inside = None if t_eval is None else t_eval[(t_eval >= t0) & (t_eval <= b)]
            sol = solve_ivp(plant.rhs, (t0, b), x, method=method, t_eval=inside, rtol=rtol, atol=atol,
                            events=[fn for _, fn in events] or None)
            sol.t, sol.y = np.asarray(sol.t, float), np.asarray(sol.y, float).reshape(len(x), -1)  # scipy gives
            # lists when a piece between two switches holds no output time
            if sol.status == -1 or not np.all(np.isfinite(sol.y)):
                raise MrgearError(f"reference solver failed on [{t0:.4f}, {b:.4f}] s: {sol.message}")
            if t_eval is None:
                times.append(sol.t)
                states.append(sol.y.T)
            elif sol.t.size:
                times.append(sol.t)
                states.append(sol.y.T)
            if sol.status == 1:  # an element switched: restart just past it from the event state
                which = next(k for k, te in enumerate(sol.t_events) if te.size)
                t_switch = float(sol.t_events[which][0])
                x = sol.y_events[which][0].copy()
                switched.append((t_switch, events[which][0]))
                if len(switched) > max_events:
                    raise MrgearError("reference solver: more element switches than it allows (chatter?)")
                # step the event function's state past zero by a hair, so it does not fire again at once
                dt = max(1e-12, 1e-9 * max(1.0, abs(t_switch)))
                x = x + dt * plant.rhs(t_switch, x)
                if t_eval is not None:
                    inside = t_eval[(t_eval > sol.t[-1] if sol.t.size else t_eval >= t0) & (t_eval <= t_switch + dt)]
                    for te in inside:
                        times.append(np.array([te]))
                        states.append(x[None, :])
                t0 = t_switch + dt
            else:
                x = sol.y[:, -1] if sol.t.size and sol.t[-1] == b else solve_ivp(
                    plant.rhs, (t0, b), x, method=method, rtol=rtol, atol=atol).y[:, -1]
                t0 = b
    t = np.concatenate(times) if times else np.zeros(0)
    X = np.vstack(states) if states else np.zeros((0, len(x)))
    order = np.argsort(t, kind="stable")
    t, X = t[order], X[order]
    keep = np.concatenate([[True], np.diff(t) > 0]) if len(t) else np.zeros(0, bool)
    return ReferenceRun(t[keep], X[keep], switched)


def outputs(params: ModelParameters, run: ReferenceRun, runway=None, voltages=0.0, lift=None):
    """Every signal of the fast path's records (sim.records.signal_names) from the reference's states."""
    from .records import signal_names

    plant = _Plant(params, runway, voltages, lift)
    m, n, nm = plant.model, plant.n, plant.nm
    rows = []
    for t, x in zip(run.t, run.x):
        s, sd, F, _, _, xg, xgd = plant.forces(t, x)
        qdd = plant.rhs(t, x)[n:2 * n]
        rows.append(np.concatenate([x[:2 * n], qdd, s, sd, F, m.A_top @ x[:n], m.A_top @ x[n:2 * n],
                                    plant.voltages, x[2 * n + 2 * nm:], np.zeros(nm), xg, xgd]))
    names = signal_names(m)
    return [a for a, _ in names], [b for _, b in names], np.array(rows).reshape(len(run.t), len(names))


def simulate_reference(params: ModelParameters, scenario: Scenario, controller: Controller,
                       record_rate: float = 1000.0, rtol: float = 1e-9, atol: float = 1e-12,
                       method: str = "Radau"):
    """A taxi run on the reference solver; returns a sim.records.SimulationResult."""
    from .records import SimulationResult
    from .simulate import initial_state
    from .core.kernel import structure

    if not isinstance(controller, ConstantVoltage):
        raise MrgearError(f"the reference solver runs constant-voltage laws only, not '{controller.name}'")
    st = structure(params.model)
    x0, _ = initial_state(params, st)
    voltage = controller.kernel_params(st.nm)
    t_rec = np.arange(int(round(scenario.duration * record_rate)) + 1) / record_rate
    run = integrate(params, x0, scenario.duration, scenario.runway, voltage, t_eval=t_rec, rtol=rtol, atol=atol,
                    method=method)
    names, units, data = outputs(params, run, scenario.runway, voltage)
    return SimulationResult(run.t, data, names, units, controller.name, scenario.name,
                            {"solver": f"scipy solve_ivp {method} rtol={rtol:g} atol={atol:g}",
                             "element_switches": len(run.events), **params.provenance()})


def reference_drop(drop, case, voltage: float = 0.0, duration: float = 1.0, t_eval: np.ndarray | None = None,
                   rtol: float = 1e-10, atol: float = 1e-12, runway=None,
                   lift_speed: tuple[float, float] | None = None):
    """A drop on the reference solver at a constant ``voltage`` (V); returns ``(t, q, qd)``.

    ``runway`` and ``lift_speed`` as for sim.drop.run_drops; the case's zero-lift attitude, if it has one,
    makes the lift follow its held attitude there too.
    """
    from .drop import initial_state

    start = initial_state(drop, case)
    x0 = start[:drop.structure.state_size(False)]
    lift = drop.model.lift_factor if case.lift is None else case.lift
    run = integrate(drop.params, x0, duration, runway, voltage, lift, t_eval=t_eval, rtol=rtol, atol=atol,
                    held=case.held(drop, start), lift_speed=lift_speed, zero_lift=case.zero_lift)
    n = drop.n
    return run.t, run.x[:, :n], run.x[:, n:2 * n]
