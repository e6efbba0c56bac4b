"""`mrgear droptest`, `touchdown`, `validate`: drops of a gear, an aircraft's landing impact, drops beside measurements."""

from __future__ import annotations

import argparse
from pathlib import Path

from .options import (RESULTS, add_model_args, at_least_two, finite_float, load, name_list, nonnegative_float,
                      nonnegative_int, parse_floats, positive_float, positive_int)

LAWS_HELP = ("passive, constant:V, skyhook, force-tracking (default: passive for a model without MR elements; "
             "else passive, constant:5, skyhook, force-tracking)")
CLEARANCE_HELP = "height of the lowest tire above the ground at t = 0, m, >= 0 (default: 0, touching)"
LIFT_HELP = ("lift factor, lift = LIFT x weight; --lift alone is 1.0, lift equal to weight (CS/FAR 25.473) "
             "(default: the parameter file's)")


def _drop_laws(args, model) -> list[str]:
    from mrgear.sim.drop import default_laws

    return args.controllers or default_laws(model)


def _tune_budget(args) -> dict | None:
    return {"particles": args.particles, "iterations": args.iterations, "seed": args.seed} if args.tune else None


def cmd_droptest(args) -> None:
    model = load(args)
    rows = model.droptest(args.out, args.sink, _drop_laws(args, model.numeric), lift=args.lift,
                          duration=args.duration, dt=args.dt, tune=_tune_budget(args), clearance=args.clearance)
    for row in rows:
        print(f"{row['controller']:>16s} {row['sink_m_s']:5.2f} m/s: stroke {row['s_max_m']:.3f} m, strut "
              f"{row['strut_force_max_N'] / 1e3:7.1f} kN, efficiency {_or_blank(row['efficiency'], '.3f')}, "
              f"balance {_or_blank(row['energy_balance_rel_err'], '.1e')}{', BOTTOMED' if row['bottomed'] else ''}")
    print(f"wrote {args.out}/")


def cmd_touchdown(args) -> None:
    from mrgear.sim.road import load_scenario

    model = load(args)
    numeric = model.numeric
    scenario = None if args.scenario is None else load_scenario(args.scenario, numeric)
    duration = args.duration or (scenario.duration if scenario is not None else 1.0)
    # the default attitude: 6 deg nose up where the model can pitch, level where it cannot
    nose_up = args.nose_up if args.nose_up is not None else (6.0 if "pitch" in numeric.coordinate_roles else 0.0)
    rows = model.touchdown_report(args.out, args.sink, nose_up, args.roll, _drop_laws(args, numeric), lift=args.lift,
                                  duration=duration, clearance=args.clearance, tune=_tune_budget(args),
                                  scenario=scenario, derotation_time=args.derotate_at,
                                  derotation_rate=args.derotation_rate, zero_lift_attitude=args.zero_lift_attitude)
    for row in rows:
        print(f"{row['controller']:>16s}: load factor {row['load_factor']:.2f}, energy balance "
              f"{_or_blank(row['energy_balance_rel_err'], '.1e')}")
    print(f"wrote {args.out}/")


def cmd_validate(args) -> None:
    """`mrgear validate`: run a drops file and print its table."""
    from mrgear import api

    result = api.validate(args.drops, args.out, reference=not args.skip_reference,
                          sensitivity=not args.skip_sensitivity, dt=args.dt)
    for row in result["rows"]:
        ref = "" if row["stroke_reference_m"] == "" else (
            f", reference {row['stroke_reference_m'] * 100:.3f} cm ({row['reference_pointwise_rel_diff']:.1e})")
        bound = "" if row["acceleration_bound_g"] == "" else f" (bound {row['acceleration_bound_g']:g} g)"
        print(f"{row['sink_m_s']:6.4f} m/s: stroke {row['stroke_m'] * 100:.2f} cm, measured "
              f"{row['stroke_measured_m'] * 100:.2f} cm ({row['deviation']:+.1%}), peak |a| "
              f"{row['acceleration_peak_g']:.2f} g{bound}{ref}")
    print(f"wrote {args.out}/")


def _or_blank(value, spec: str) -> str:
    """``value`` formatted, or "-" where a summary leaves it undefined (None)."""
    return "-" if value is None else format(value, spec)


def _sinks(text: str) -> list[float]:
    values = parse_floats(text)
    if any(not v >= 0 for v in values):
        raise argparse.ArgumentTypeError(f"sink speeds must be >= 0 m/s: {text!r}")
    return values


def _tune_args(p, where: str) -> None:
    p.add_argument("--tune", action="store_true",
                   help=f"first tune the force-tracking law by PSO on {where} (efficiency and peak strut force; "
                        "bottoming penalised); writes gains.toml")
    p.add_argument("--particles", type=at_least_two, default=20, help="PSO particles with --tune (default: %(default)s)")
    p.add_argument("--iterations", type=positive_int, default=20, help="PSO iterations with --tune (default: %(default)s)")
    p.add_argument("--seed", type=nonnegative_int, default=0, help="PSO seed with --tune, >= 0 (default: %(default)s)")


def register(sub) -> None:
    """Add droptest, touchdown and validate to the subparsers ``sub``."""
    from mrgear.sim.drop import DEFAULT_DT as DROP_DT

    from ..validation import DEFAULT_DROPS, VALIDATION_DT
    from ..output import display_path

    p = sub.add_parser("droptest", help="drop tests of a gear: load-stroke, efficiency, energy balance (CS/FAR 25.723)",
                       description="Drop a drop-rig model at each sink speed with each touchdown law; writes time "
                                   "histories, load-stroke curves and summary.csv.")
    add_model_args(p, gains=True, gains_writer="mrgear droptest --tune")
    p.set_defaults(model="droprig_mr")
    p.add_argument("--sink", type=_sinks, default=[3.05, 3.66],
                   help="comma-separated sink speeds, m/s (default: 3.05,3.66: the limit and reserve-energy drops)")
    p.add_argument("--lift", type=nonnegative_float, nargs="?", const=1.0, default=None, metavar="LIFT", help=LIFT_HELP)
    p.add_argument("--controllers", type=name_list, default=None, help=f"comma-separated laws: {LAWS_HELP}")
    p.add_argument("--clearance", type=nonnegative_float, default=0.0, metavar="M", help=CLEARANCE_HELP)
    p.add_argument("--duration", type=positive_float, default=1.0, help="seconds per drop (default: %(default)s)")
    p.add_argument("--dt", type=positive_float, default=DROP_DT, help="integrator step, s (default: %(default)s)")
    _tune_args(p, "the sink speeds")
    p.add_argument("--out", type=Path, default=RESULTS / "droptest", help="output directory (default: %(default)s)")
    p.set_defaults(func=cmd_droptest)

    p = sub.add_parser("touchdown", help="an aircraft's landing impact: gear loads, attitude, occupant accelerations",
                       description="Land an aircraft drop model at a sink speed and attitude with each touchdown law.")
    add_model_args(p, gains=True, gains_writer="mrgear droptest --tune")
    p.set_defaults(model="aircraft10_touchdown")
    p.add_argument("--sink", type=positive_float, default=3.05, help="sink speed, m/s (default: %(default)s)")
    p.add_argument("--nose-up", type=finite_float, default=None,
                   help="attitude, degrees nose up: the main gears touch first (default: 6 for a model with a pitch "
                        "coordinate, else 0)")
    p.add_argument("--roll", type=finite_float, default=0.0,
                   help="roll coordinate at touchdown, degrees, the model's sign convention (default: %(default)s)")
    p.add_argument("--derotate-at", type=nonnegative_float, default=None, metavar="SECONDS",
                   help="with an attitude hold ([attitude_hold] in the description): when the pilot starts to lower "
                        "the nose from the touchdown attitude to level, s (default: the attitude is held)")
    p.add_argument("--derotation-rate", type=positive_float, default=2.0, metavar="DEG_PER_S",
                   help="how fast the held attitude then moves to level, deg/s (default: %(default)s)")
    p.add_argument("--zero-lift-attitude", type=finite_float, default=None, metavar="DEG",
                   help="with an attitude hold: the nose-up attitude of zero lift, degrees, below the touchdown "
                        "attitude; the lift then follows the held attitude, falling as the nose comes down "
                        "(default: it does not)")
    p.add_argument("--lift", type=nonnegative_float, nargs="?", const=1.0, default=None, metavar="LIFT", help=LIFT_HELP)
    p.add_argument("--controllers", type=name_list, default=None, help=f"comma-separated laws: {LAWS_HELP}")
    p.add_argument("--clearance", type=nonnegative_float, default=0.0, metavar="M", help=CLEARANCE_HELP)
    p.add_argument("--scenario", type=Path, default=None,
                   help="scenario TOML whose runway lies under the tires: the touchdown followed by the roll-out "
                        "(default: a flat, still ground)")
    p.add_argument("--duration", type=positive_float, default=None,
                   help="seconds (default: the scenario's duration, else 1)")
    _tune_args(p, "this touchdown")
    p.add_argument("--out", type=Path, default=RESULTS / "touchdown", help="output directory (default: %(default)s)")
    p.set_defaults(func=cmd_touchdown)

    p = sub.add_parser("validate", help="a gear model's drops beside published drop-test measurements",
                       description="Run the drops of a drops file (default: NASA TM X-3561's level drops) on the "
                                   "simulation core and the reference solver, with every assumed value over its "
                                   "range; writes validation.csv, sensitivity.csv, figures and summary.md.")
    p.add_argument("--drops", type=Path, default=None, metavar="FILE",
                   help=f"drops file (default: {display_path(DEFAULT_DROPS)})")
    p.add_argument("--skip-reference", action="store_true", help="skip the reference solver (about 5 s a drop)")
    p.add_argument("--skip-sensitivity", action="store_true", help="skip the sensitivity sweep")
    p.add_argument("--dt", type=positive_float, default=VALIDATION_DT, help="integrator step, s (default: %(default)s)")
    p.add_argument("--out", type=Path, default=RESULTS / "validate", help="output directory (default: %(default)s)")
    p.set_defaults(func=cmd_validate)
