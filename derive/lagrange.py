"""Energies and Lagrange's equation for a model description.

Given a :class:`~derive.description.ModelDescription`, build

* kinetic energy ``T = 1/2 sum_i I_i qdot_i^2``,
* potential energy ``V = 1/2 sum_springs k (end1 - end2)^2``,
* Rayleigh dissipation ``D = 1/2 sum_dampers c (d/dt(end1 - end2))^2``,
* with a ``[gravity]`` table, the weight's potential ``g sum_on I_c c`` and the
  lift ``L g sum_on I_c`` as a generalized force on its coordinate,
* with an ``[attitude_hold]`` table, a torsional spring and damper from the held
  rotation ``q_h`` to a prescribed reference ``r``: ``k (q_h - r)^2 / 2`` in V and
  ``c (q_h' - r')^2 / 2`` in D,

apply the paper's eq. (9),

    d/dt dT/dqdot_i - dT/dq_i + dV/dq_i + dD/dqdot_i = Q_i,

with the generalized forces of the force elements from virtual work
(``Q = -F ds/dq`` for stroke ``s = top - bottom``, paper.md §3), and read off the
linear structure

    M qddot + C qdot + K q = B_F F + B_g x_g + B_gd x_g' + B_h r + B_hd r' + Q_0,

with ``Q_0`` the constant generalized forces (gravity and lift; zero without
``[gravity]``) and ``B_h``, ``B_hd`` the held reference's inputs (no columns
without ``[attitude_hold]``).

Everything is symbolic in the parameters; numbers come later, at call time.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .description import ModelDescription


@dataclass(frozen=True)
class DerivedModel:
    """The symbolic result of a derivation.

    Attributes
    ----------
    equations : list of sympy.Eq
        One equation of motion per coordinate, ``lhs = Q`` with ``lhs`` the
        left side of eq. (9) and ``Q`` the generalized force of the force elements.
    q, qd, qdd, xg, xgd, forces, held, held_d : list of sympy.Symbol
        Plain symbols that stand for the coordinates, their rates, their
        accelerations, the runway displacements and velocities, the force
        element forces and the held reference attitude and its rate (empty
        without an attitude hold) inside the matrices.
    """

    description: ModelDescription
    T: sp.Expr
    V: sp.Expr
    D: sp.Expr
    equations: list
    q: list
    qd: list
    qdd: list
    xg: list
    xgd: list
    forces: list
    mass: sp.Matrix
    damping: sp.Matrix
    stiffness: sp.Matrix
    force_input: sp.Matrix
    ground_displacement_input: sp.Matrix
    ground_velocity_input: sp.Matrix
    point_displacement: sp.Matrix
    stroke: sp.Matrix
    top_point: sp.Matrix
    input_position: sp.Matrix
    constant_force: sp.Matrix
    stroke_ground: sp.Matrix
    ground_stiffness: sp.Matrix
    ground_damping: sp.Matrix
    held: list
    held_d: list
    hold_input: sp.Matrix
    hold_rate_input: sp.Matrix
    hold_stiffness: sp.Matrix
    hold_damping: sp.Matrix


def derive(desc: ModelDescription) -> DerivedModel:
    """Derive the equations of motion and linear matrices of a model."""
    t = sp.Symbol("t", real=True)
    par = {p.name: sp.Symbol(p.name, real=True) for p in desc.parameters}
    q_fun = [sp.Function(c.name, real=True)(t) for c in desc.coordinates]
    g_fun = [sp.Function(i.name, real=True)(t) for i in desc.inputs]
    hold = desc.attitude_hold
    h_fun = [sp.Function(hold.reference, real=True)(t)] if hold is not None else []
    forces = [sp.Symbol(f"F_{f.name}", real=True) for f in desc.forces]

    # Express every endpoint as a function of time.
    coord_sym = {c.name: sp.Symbol(c.name, real=True) for c in desc.coordinates}
    to_time = {coord_sym[c.name]: qf for c, qf in zip(desc.coordinates, q_fun)}
    endpoint = {c.name: qf for c, qf in zip(desc.coordinates, q_fun)}
    endpoint |= {i.name: gf for i, gf in zip(desc.inputs, g_fun)}
    endpoint |= {p.name: p.expr.subs(to_time) for p in desc.points}

    zero = sp.Integer(0)  # the start of every sum: a model may have no springs or no dampers
    T = sum((sp.Rational(1, 2) * par[c.inertia] * qf.diff(t) ** 2 for c, qf in zip(desc.coordinates, q_fun)), zero)
    V = sum((sp.Rational(1, 2) * par[s.coefficient] * (endpoint[s.ends[0]] - endpoint[s.ends[1]]) ** 2
             for s in desc.springs), zero)
    D = sum((sp.Rational(1, 2) * par[d.coefficient] * (endpoint[d.ends[0]] - endpoint[d.ends[1]]).diff(t) ** 2
             for d in desc.dampers), zero)
    if hold is not None:  # the pilot's hold: a torsional spring and damper to the reference attitude
        twist = endpoint[hold.on] - h_fun[0]
        V += sp.Rational(1, 2) * par[hold.stiffness] * twist ** 2
        D += sp.Rational(1, 2) * par[hold.damping] * twist.diff(t) ** 2
    strokes = [endpoint[f.top] - endpoint[f.bottom] for f in desc.forces]
    lift = {}
    if desc.gravity is not None:
        g = par[desc.gravity.acceleration]
        weighed = {c.name: (par[c.inertia], qf) for c, qf in zip(desc.coordinates, q_fun)}
        V += sum(g * weighed[c][0] * weighed[c][1] for c in desc.gravity.on)
        if desc.gravity.lift_on is not None:
            lift[desc.gravity.lift_on] = par[desc.gravity.lift_factor] * g * sum(weighed[c][0] for c in desc.gravity.on)

    # Plain symbols for q, q', q'', xg, xg' so that jacobians are ordinary derivatives.
    q = [sp.Symbol(c.name, real=True) for c in desc.coordinates]
    qd = [sp.Symbol(f"{c.name}_d", real=True) for c in desc.coordinates]
    qdd = [sp.Symbol(f"{c.name}_dd", real=True) for c in desc.coordinates]
    xg = [sp.Symbol(i.name, real=True) for i in desc.inputs]
    xgd = [sp.Symbol(f"{i.name}_d", real=True) for i in desc.inputs]
    held = [sp.Symbol(hold.reference, real=True)] if hold is not None else []
    held_d = [sp.Symbol(f"{hold.reference}_d", real=True)] if hold is not None else []
    plain = {}
    for f, s0, s1, s2 in zip(q_fun, q, qd, qdd):
        plain[f.diff(t, 2)] = s2
        plain[f.diff(t)] = s1
    for f, s0, s1 in zip(g_fun + h_fun, xg + held, xgd + held_d):
        plain[f.diff(t)] = s1

    def to_plain(expr: sp.Expr) -> sp.Expr:
        # Derivatives first (highest order first), then the functions themselves.
        expr = expr.subs(plain)
        return expr.subs(dict(zip(q_fun, q))).subs(dict(zip(g_fun + h_fun, xg + held)))

    equations = []
    lhs_list = []
    for c, qf in zip(desc.coordinates, q_fun):
        lhs = (T.diff(qf.diff(t))).diff(t) - T.diff(qf) + V.diff(qf) + D.diff(qf.diff(t))
        # Virtual work of the force elements: delta W = -F delta s; the lift does L g m delta q.
        Q = sum((-F * s.diff(qf) for F, s in zip(forces, strokes)), zero) + lift.get(c.name, zero)
        lhs_p, Q_p = sp.expand(to_plain(lhs)), sp.expand(to_plain(Q))
        equations.append(sp.Eq(lhs_p, Q_p))
        lhs_list.append(lhs_p - Q_p)

    residual = sp.Matrix(lhs_list)
    mass = residual.jacobian(qdd)
    damping = residual.jacobian(qd)
    stiffness = residual.jacobian(q)
    force_input = -residual.jacobian(forces) if forces else sp.zeros(len(q), 0)
    ground_displacement_input = -residual.jacobian(xg) if xg else sp.zeros(len(q), 0)
    ground_velocity_input = -residual.jacobian(xgd) if xgd else sp.zeros(len(q), 0)
    hold_input = -residual.jacobian(held) if held else sp.zeros(len(q), 0)
    hold_rate_input = -residual.jacobian(held_d) if held else sp.zeros(len(q), 0)
    constant_force = -residual.subs({s: 0 for s in q + qd + qdd + xg + xgd + forces + held + held_d})
    # The energies' ground-ground blocks (d2V/dxg2, d2D/dxg'2): the equations of motion do not
    # need them, the energy balance of a run on a moving runway does (stored energy, ground work).
    V_plain, D_plain = to_plain(V), to_plain(D)
    ground_stiffness = sp.hessian(V_plain, xg) if xg else sp.zeros(0, 0)
    ground_damping = sp.hessian(D_plain, xgd) if xgd else sp.zeros(0, 0)
    hold_stiffness = sp.hessian(V_plain, held) if held else sp.zeros(0, 0)
    hold_damping = sp.hessian(D_plain, held_d) if held else sp.zeros(0, 0)

    # The model is linear by construction; prove it rather than assume it.
    column = lambda symbols: sp.Matrix(len(symbols), 1, symbols)  # noqa: E731  (n x 1, also for n = 0)
    rebuilt = (
        mass * column(qdd) + damping * column(qd) + stiffness * column(q)
        - force_input * column(forces)
        - ground_displacement_input * column(xg) - ground_velocity_input * column(xgd)
        - hold_input * column(held) - hold_rate_input * column(held_d) - constant_force
    )
    if sp.expand(rebuilt - residual) != sp.zeros(len(q), 1):
        raise ValueError(f"model '{desc.name}': equations of motion are not linear in the states")

    points_plain = [to_plain(endpoint[p.name]) for p in desc.points]
    point_displacement = sp.Matrix(points_plain).jacobian(q) if points_plain else sp.zeros(0, len(q))
    strokes_plain = sp.Matrix([to_plain(s) for s in strokes])
    tops_plain = sp.Matrix([to_plain(endpoint[f.top]) for f in desc.forces])
    # Only a tire's stroke may depend on the ground under it (the description checks which ends it has).
    stroke_ground = strokes_plain.jacobian(xg) if xg and desc.forces else sp.zeros(len(desc.forces), len(xg))
    for f, row, top in zip(desc.forces, strokes_plain, tops_plain):
        for name, expr in (("stroke", row), ("top point", top)):
            if f.kind != "tire" and any(sym in expr.free_symbols for sym in xg):
                raise ValueError(f"model '{desc.name}': force element '{f.name}': its {name} depends on a runway input")

    return DerivedModel(
        description=desc, T=to_plain(T), V=to_plain(V), D=to_plain(D), equations=equations,
        q=q, qd=qd, qdd=qdd, xg=xg, xgd=xgd, forces=forces,
        mass=mass, damping=damping, stiffness=stiffness, force_input=force_input,
        ground_displacement_input=ground_displacement_input, ground_velocity_input=ground_velocity_input,
        point_displacement=point_displacement,
        stroke=strokes_plain.jacobian(q) if desc.forces else sp.zeros(0, len(q)),
        top_point=tops_plain.jacobian(q) if desc.forces else sp.zeros(0, len(q)),
        input_position=sp.Matrix(len(desc.inputs), 1, [i.position for i in desc.inputs]),
        constant_force=constant_force, stroke_ground=stroke_ground,
        ground_stiffness=ground_stiffness, ground_damping=ground_damping,
        held=held, held_d=held_d, hold_input=hold_input, hold_rate_input=hold_rate_input,
        hold_stiffness=hold_stiffness, hold_damping=hold_damping,
    )
