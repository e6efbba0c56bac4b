"""Simulation-side subcommands of `mrgear` (registered by analysis.cli), and the options they share."""

from __future__ import annotations

import argparse
import dataclasses
import math
from pathlib import Path

RESULTS = Path("results")
DEFAULT_MODEL = "aircraft10"
#: the commands that cannot take a model with tires or struts yet (their linear views take the [mr_damper] table)
LINEAR_ONLY_COMMANDS = ("hysteresis",)


def parse_floats(text: str) -> list[float]:
    """Comma-separated finite numbers, at least one."""
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got '{text}'") from None
    if not values:
        raise argparse.ArgumentTypeError("expected at least one number")
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected finite numbers, got '{text}'")
    return values


def finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got '{text}'") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text}")
    return value


def positive_float(text: str) -> float:
    value = finite_float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {value}")
    return value


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got '{text}'") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def nonnegative_int(text: str) -> int:
    """A whole number >= 0 (a random seed)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got '{text}'") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {value}")
    return value


def at_least_two(text: str) -> int:
    value = positive_int(text)
    if value < 2:
        raise argparse.ArgumentTypeError(f"expected an integer of at least 2, got {value}")
    return value


def name_list(text: str) -> list[str]:
    """Comma-separated names, at least one."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise argparse.ArgumentTypeError("expected at least one name")
    return names


def add_model_args(p: argparse.ArgumentParser, gains: bool = False, gains_writer: str = "mrgear tune") -> None:
    """--model, --params (and --gains for commands that run voltage laws)."""
    p.add_argument("--model", default=DEFAULT_MODEL, metavar="NAME|FILE.toml",
                   help="a model shipped in derive/models, or a model description file derived with "
                        "`mrgear derive FILE.toml` (default: %(default)s)")
    p.add_argument("--params", type=Path, default=None, metavar="FILE",
                   help="parameter TOML file (default: params/<model>.toml)")
    if gains:
        p.add_argument("--gains", type=Path, default=None, metavar="FILE",
                       help=f"controller gains TOML file, as `{gains_writer}` writes it (default: params/<model>.gains.toml "
                            "if it exists; the paper's Table 2 for aircraft10)")


def resolve_model(text: str) -> str:
    """The generated model a --model value names, refusing a missing or stale one (analysis.checks.resolve_model)."""
    from .checks import resolve_model as resolve

    return resolve(text)


def load_model_params(args):
    from mrgear.sim.atomic import note_run
    from mrgear.sim.parameters import load_parameters

    from .checks import has_damper

    params = load_parameters(args.params, resolve_model(args.model))
    command = getattr(args, "command", None)
    if command in LINEAR_ONLY_COMMANDS:
        has_damper(params, f"`mrgear {command}`")
    note_run(**params.provenance())
    return params


def load_case(args):
    """Parameters, numeric model and scenario of a command's --model, --params and --scenario."""
    from mrgear.sim.road import load_scenario

    params = load_model_params(args)
    model = params.numeric()
    scenario = load_scenario(getattr(args, "scenario", None), model)
    return params, model, scenario


def load_gains(args, model):
    from mrgear.sim.atomic import note_run
    from mrgear.sim.gains import load_gains as load

    gains = load(getattr(args, "gains", None), model)
    if gains.source:  # provenance in every mrgear.json of the command: the file and its bytes' hash
        note_run(gains=str(gains.source), gains_sha256=gains.sha256)
    return gains


def build_controllers(names: list[str], model, gains) -> list:
    from .checks import build_controllers as build

    return build(names, model, gains)


def cmd_hysteresis(args) -> None:
    from . import hysteresis

    params = load_model_params(args)
    damper = params.damper if args.x0 is None else dataclasses.replace(params.damper, x0=args.x0)
    from .checks import voltages

    voltages(args.voltages, "--voltages")
    peaks = hysteresis.run(damper, args.out, args.freq, args.amp, args.voltages, args.cycles)
    for p in peaks:
        print(f"{p['voltage_V']:4.1f} V: F in [{p['f_min_N']:8.1f}, {p['f_max_N']:8.1f}] N, "
              f"{p['energy_per_cycle_J']:.3f} J/cycle")
    print(f"wrote {args.out}/")


def cmd_simulate(args) -> None:
    from mrgear.sim.simulate import simulate

    params, model, scenario = load_case(args)
    controller = build_controllers([args.controller], model, load_gains(args, model))[0]
    result = simulate(params, scenario, controller, dt=args.dt, solver=args.solver)
    result.save(args.out)
    m = result.metrics()
    for name in model.roles.fitness:
        print(f"{name + '_acc':12s} rms {m[name + '_acc']['rms']:.4g}  peak {m[name + '_acc']['peak']:.4g}")
    print(f"wrote {args.out}/signals.csv, metrics.json")


def cmd_bench(args) -> None:
    from . import bench

    params = load_model_params(args)
    bench.run(params, args.out, batch_runs=args.batch_runs, repeats=args.repeats, skip_reference=args.skip_reference,
              tune=args.tune, drop_model=None if args.drop_model == "none" else resolve_model(args.drop_model),
              first=not args.skip_first_command, scenario_file=args.scenario, description=args.model,
              drop_params=args.drop_params)


def register(sub) -> None:
    from mrgear.sim.simulate import DEFAULT_DT

    p = sub.add_parser("hysteresis", help="MR damper alone under a sinusoidal stroke (Fig. 11)",
                       description="Force-displacement and force-velocity loops of one MR damper (the [mr_damper] "
                                   "table of the model's parameter file).")
    add_model_args(p)
    p.add_argument("--freq", type=positive_float, default=2.0, help="stroke frequency, Hz (default: %(default)s)")
    p.add_argument("--amp", type=positive_float, default=0.005, help="stroke amplitude, m (default: %(default)s)")
    p.add_argument("--voltages", type=parse_floats, default=[0.0, 2.0, 4.0],
                   help="comma-separated voltages in [0, 5] V (default: 0,2,4)")
    p.add_argument("--x0", type=finite_float, default=None, help="accumulator preload x0, m (default: from the parameter file)")
    p.add_argument("--cycles", type=positive_int, default=5, help="cycles to run; the last is reported (default: %(default)s)")
    p.add_argument("--out", type=Path, default=RESULTS / "hysteresis", help="output directory (default: %(default)s)")
    p.set_defaults(func=cmd_hysteresis)

    p = sub.add_parser("simulate", help="one nonlinear taxi run; signals CSV + metrics.json",
                       description="Simulate a model on a runway scenario with one voltage law.")
    add_model_args(p, gains=True)
    p.add_argument("--scenario", type=Path, default=None, help="scenario TOML (default: scenarios/paper.toml)")
    p.add_argument("--controller", default="passive",
                   help="passive, constant:V, pid, fuzzy, skyhook, skyhook-continuous, groundhook, hybrid, lqr, "
                        "passive-on (default: %(default)s)")
    p.add_argument("--dt", type=positive_float, default=None,
                   help=f"integrator step of the fast solver, s (default: {DEFAULT_DT:g}, halved until the "
                        "runway's fastest content has 8 steps per cycle)")
    p.add_argument("--solver", choices=["fast", "reference"], default="fast",
                   help="fast: compiled kernel; reference: scipy solve_ivp Radau (constant voltages only)")
    p.add_argument("--out", type=Path, default=RESULTS / "run", help="output directory (default: %(default)s)")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("bench", help="speed and accuracy of the simulation core beside scipy Radau, in one run",
                       description="Times the first command with an empty cache (compilation) and warm, one run "
                                   "passive and fuzzy, the scipy reference and its agreement, a parallel batch, a "
                                   "drop, and (--tune) a PSO tuning, in one run; writes bench.md and bench.json.")
    add_model_args(p)
    p.add_argument("--scenario", type=Path, default=None, help="scenario TOML (default: scenarios/paper.toml)")
    p.add_argument("--skip-first-command", action="store_true",
                   help="skip timing `mrgear derive` of the model and `mrgear simulate` in new processes with an "
                        "empty and a warm cache (~30 s)")
    p.add_argument("--batch-runs", type=positive_int, default=200, help="runs in the batch (default: %(default)s)")
    p.add_argument("--repeats", type=positive_int, default=20, help="repeats of the single run; best is kept (default: %(default)s)")
    p.add_argument("--skip-reference", action="store_true", help="skip the (slow, ~30 s) scipy reference run")
    p.add_argument("--tune", action="store_true", help="also time a 30 x 50 PSO tuning run of the PID gains")
    p.add_argument("--drop-model", default="droprig_mr", metavar="NAME|none",
                   help="drop model for the 1 s drop timed on the drop kernel and on scipy (default: %(default)s; "
                        "none: skip)")
    p.add_argument("--drop-params", type=Path, default=None, metavar="FILE",
                   help="parameter TOML file of the drop model (default: params/<drop model>.toml)")
    p.add_argument("--out", type=Path, default=RESULTS / "bench", help="output directory (default: %(default)s)")
    p.set_defaults(func=cmd_bench)

    _register_touchdown(sub)

    p = sub.add_parser("fmu", help="export the model as an FMI 2.0 FMU (Model Exchange; --cosim adds Co-Simulation)",
                       description="Write an FMI 2.0 FMU of a model: C code generated from its description, compiled "
                                   "with the system C compiler; parameters from --params are the FMU's start values.")
    add_model_args(p)
    from . import fmu as fmu_export

    fmu_export.add_arguments(p)
    p.set_defaults(func=cmd_fmu)

    from . import cli_control, validation

    cli_control.register(sub)
    validation.register(sub)


def _drop_laws(args, model) -> list[str]:
    from mrgear.sim.drop import default_laws

    return args.controllers or default_laws(model)


def cmd_fmu(args) -> None:
    from . import fmu

    params = load_model_params(args)
    print(f"wrote {fmu.run(args, params)}")


def cmd_droptest(args) -> None:
    from . import droptest

    params = load_model_params(args)
    model = params.numeric()
    tune = {"particles": args.particles, "iterations": args.iterations, "seed": args.seed} if args.tune else None
    rows = droptest.run_droptest(params, args.out, args.sink, _drop_laws(args, model), load_gains(args, model),
                                 lift=args.lift, duration=args.duration, dt=args.dt, tune=tune,
                                 clearance=args.clearance)
    for row in rows:
        print(f"{row['controller']:>16s} {row['sink_m_s']:5.2f} m/s: stroke {row['s_max_m']:.3f} m, strut "
              f"{row['strut_force_max_N'] / 1e3:7.1f} kN, efficiency {_or_blank(row['efficiency'], '.3f')}, "
              f"balance {_or_blank(row['energy_balance_rel_err'], '.1e')}{', BOTTOMED' if row['bottomed'] else ''}")
    print(f"wrote {args.out}/")


def cmd_touchdown(args) -> None:
    from . import droptest

    from mrgear.sim.road import load_scenario

    params = load_model_params(args)
    tune = {"particles": args.particles, "iterations": args.iterations, "seed": args.seed} if args.tune else None
    model = params.numeric()
    scenario = None if args.scenario is None else load_scenario(args.scenario, model)
    duration = args.duration or (scenario.duration if scenario is not None else 1.0)
    # the default attitude: 6 deg nose up where the model can pitch, level where it cannot
    nose_up = args.nose_up if args.nose_up is not None else (6.0 if "pitch" in model.coordinate_roles else 0.0)
    rows = droptest.run_touchdown(params, args.out, args.sink, nose_up, args.roll, _drop_laws(args, model),
                                  load_gains(args, model), lift=args.lift, duration=duration,
                                  clearance=args.clearance, tune=tune, scenario=scenario)
    for row in rows:
        print(f"{row['controller']:>16s}: load factor {row['load_factor']:.2f}, energy balance "
              f"{_or_blank(row['energy_balance_rel_err'], '.1e')}")
    print(f"wrote {args.out}/")


def _or_blank(value, spec: str) -> str:
    """``value`` formatted, or "-" where a summary leaves it undefined (None)."""
    return "-" if value is None else format(value, spec)


def _sinks(text: str) -> list[float]:
    values = parse_floats(text)
    if any(not v >= 0 for v in values):
        raise argparse.ArgumentTypeError(f"sink speeds must be >= 0 m/s: {text!r}")
    return values


def _lift(text: str) -> float:
    """A finite number >= 0 (a lift factor, a clearance)."""
    value = finite_float(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0: {text!r}")
    return value


def _tune_args(p, where: str) -> None:
    p.add_argument("--tune", action="store_true",
                   help=f"first tune the force-tracking law by PSO on {where} (efficiency and peak strut force; "
                        "bottoming penalised); writes gains.toml")
    p.add_argument("--particles", type=at_least_two, default=20, help="PSO particles with --tune (default: %(default)s)")
    p.add_argument("--iterations", type=positive_int, default=20, help="PSO iterations with --tune (default: %(default)s)")
    p.add_argument("--seed", type=nonnegative_int, default=0, help="PSO seed with --tune, >= 0 (default: %(default)s)")


def _register_touchdown(sub) -> None:
    from mrgear.sim.drop import DEFAULT_DT as DROP_DT

    laws = "passive, constant:V, skyhook, force-tracking (default: passive for a model without MR elements; " \
           "else passive, constant:5, skyhook, force-tracking)"
    clearance_help = "height of the lowest tire above the ground at t = 0, m, >= 0 (default: 0, touching)"
    lift_help = ("lift factor, lift = LIFT x weight; --lift alone is 1.0, lift equal to weight (CS/FAR 25.473) "
                 "(default: the parameter file's)")
    p = sub.add_parser("droptest", help="drop tests of a gear: load-stroke, efficiency, energy balance (CS/FAR 25.723)",
                       description="Drop a drop-rig model at each sink speed with each touchdown law; writes time "
                                   "histories, load-stroke curves and summary.csv.")
    add_model_args(p, gains=True, gains_writer="mrgear droptest --tune")
    p.set_defaults(model="droprig_mr")
    p.add_argument("--sink", type=_sinks, default=[3.05, 3.66],
                   help="comma-separated sink speeds, m/s (default: 3.05,3.66: the limit and reserve-energy drops)")
    p.add_argument("--lift", type=_lift, nargs="?", const=1.0, default=None, metavar="LIFT", help=lift_help)
    p.add_argument("--controllers", type=name_list, default=None, help=f"comma-separated laws: {laws}")
    p.add_argument("--clearance", type=_lift, default=0.0, metavar="M", help=clearance_help)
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
    p.add_argument("--lift", type=_lift, nargs="?", const=1.0, default=None, metavar="LIFT", help=lift_help)
    p.add_argument("--controllers", type=name_list, default=None, help=f"comma-separated laws: {laws}")
    p.add_argument("--clearance", type=_lift, default=0.0, metavar="M", help=clearance_help)
    p.add_argument("--scenario", type=Path, default=None,
                   help="scenario TOML whose runway lies under the tires: the touchdown followed by the roll-out "
                        "(default: a flat, still ground)")
    p.add_argument("--duration", type=positive_float, default=None,
                   help="seconds (default: the scenario's duration, else 1)")
    _tune_args(p, "this touchdown")
    p.add_argument("--out", type=Path, default=RESULTS / "touchdown", help="output directory (default: %(default)s)")
    p.set_defaults(func=cmd_touchdown)
