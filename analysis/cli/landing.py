"""`mrgear landing-loads`: the CS/FAR 25 landing conditions of a drop model, per condition, law and gear."""

from __future__ import annotations

from pathlib import Path

from .options import RESULTS, add_model_args, load, name_list, positive_float
from .touchdown import LAWS_HELP, _drop_laws, _tune_args, _tune_budget


def cmd_landing_loads(args) -> None:
    model = load(args)
    loads = model.landing_loads_report(args.out, args.conditions, _drop_laws(args, model.numeric),
                                       spin_up=args.spin_up, duration=args.duration, dt=args.dt,
                                       tune=_tune_budget(args))
    for s in loads.sizing:
        drag = "" if s["drag_N"] is None else (f", drag {s['drag_N'] / 1e3:.1f} kN in {s['drag_condition']} "
                                               f"({s['drag_from']})")
        print(f"{s['controller']:>16s} {s['gear']}: vertical {s['vertical_max_N'] / 1e3:.1f} kN in "
              f"{s['vertical_condition']}{drag}")
    print(f"wrote {args.out}/")


def register(sub) -> None:
    """Add landing-loads to the subparsers ``sub``."""
    from mrgear.sim.drop import DEFAULT_DT

    p = sub.add_parser("landing-loads", help="CS/FAR 25 landing conditions (25.479-25.483): loads per gear, the "
                                             "25 %% drag rule, optionally spin-up and spring-back",
                       description="Run the landing conditions of a conditions file (level landing with the nose "
                                   "wheel just clear and with every gear together, tail-down, one-gear) on a drop "
                                   "model with each touchdown law; writes per condition, law and gear the maximum "
                                   "vertical ground reaction, the 25 % aft drag, stroke and load factor, and the "
                                   "condition that sizes each gear.")
    add_model_args(p, gains=True, gains_writer="mrgear droptest --tune")
    p.set_defaults(model="aircraft10_touchdown")
    p.add_argument("--conditions", type=Path, default=None, metavar="FILE",
                   help="conditions TOML file (default: <params file stem>.landing.toml beside the parameter file, "
                        "e.g. params/aircraft10_touchdown.landing.toml)")
    p.add_argument("--controllers", type=name_list, default=None, help=f"comma-separated laws: {LAWS_HELP}")
    p.add_argument("--spin-up", action="store_true",
                   help="also the rational spin-up and spring-back drag of each gear (wheel inertia, tire-runway "
                        "friction, fore-aft gear compliance) from the file's [spin_up.\"<gear>\"] tables, beside "
                        "the 25 %% rule")
    p.add_argument("--duration", type=positive_float, default=1.0, help="seconds per drop (default: %(default)s)")
    p.add_argument("--dt", type=positive_float, default=DEFAULT_DT, help="integrator step, s (default: %(default)s)")
    _tune_args(p, "every condition's drop at once")
    p.add_argument("--out", type=Path, default=RESULTS / "landing-loads",
                   help="output directory (default: %(default)s)")
    p.set_defaults(func=cmd_landing_loads)
