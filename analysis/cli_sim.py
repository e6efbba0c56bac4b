"""Simulation-side subcommands of `mrgear` (registered by analysis.cli)."""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from sim.errors import MrgearError

RESULTS = Path("results")


def parse_floats(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got '{text}'") from None


def positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got '{text}'") from None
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


def controller_from_name(name: str):
    """'passive', 'constant:V', 'pid', 'fuzzy' -> a controller with the paper's defaults."""
    from sim.controllers import ConstantVoltage, FuzzyController, Passive, PIDHeaviside

    if name == "passive":
        return Passive()
    if name.startswith("constant:"):
        try:
            return ConstantVoltage(voltage=float(name.split(":", 1)[1]))
        except ValueError:
            raise MrgearError(f"controller '{name}': constant:V needs a voltage in V, e.g. constant:1.5") from None
    if name == "pid":
        return PIDHeaviside()
    if name == "fuzzy":
        return FuzzyController()
    from sim.controllers.semi_active import by_name
    law = by_name(name)
    if law is None:
        raise MrgearError(f"unknown controller '{name}' (passive, constant:V, pid, fuzzy, skyhook, ...)")
    return law


def add_common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--params", type=Path, default=None, help="parameter TOML file (default: params/aircraft10.toml)")


def load_case(args):
    from sim.parameters import load_parameters
    from sim.road import load_scenario

    params = load_parameters(args.params, "aircraft10")
    scenario = load_scenario(getattr(args, "scenario", None), params.values, len(params.numeric().inputs))
    return params, scenario


def cmd_hysteresis(args) -> None:
    from sim.parameters import load_parameters

    from . import hysteresis

    params = load_parameters(args.params, "aircraft10")
    damper = params.damper if args.x0 is None else dataclasses.replace(params.damper, x0=args.x0)
    peaks = hysteresis.run(damper, args.out, args.freq, args.amp, args.voltages, args.cycles)
    for p in peaks:
        print(f"{p['voltage_V']:4.1f} V: F in [{p['f_min_N']:8.1f}, {p['f_max_N']:8.1f}] N, "
              f"{p['energy_per_cycle_J']:.3f} J/cycle")
    print(f"wrote {args.out}/")


def cmd_simulate(args) -> None:
    from sim.simulate import simulate

    params, scenario = load_case(args)
    result = simulate(params, scenario, controller_from_name(args.controller), dt=args.dt, solver=args.solver)
    result.save(args.out)
    m = result.metrics()
    for name in ("x", "theta", "beta", "xp1_acc", "xp2_acc"):
        print(f"{name:8s} rms {m[name]['rms']:.4g}  peak {m[name]['peak']:.4g}")
    print(f"wrote {args.out}/signals.csv, metrics.json")


def cmd_bench(args) -> None:
    from . import bench

    bench.run(args.out, batch_runs=args.batch_runs, repeats=args.repeats, skip_reference=args.skip_reference,
              tune=args.tune)


def register(sub) -> None:
    from sim.simulate import DEFAULT_DT

    p = sub.add_parser("hysteresis", help="MR damper alone under a sinusoidal stroke (Fig. 11)",
                       description="Force-displacement and force-velocity loops of one MR damper.")
    add_common(p)
    p.add_argument("--freq", type=positive_float, default=2.0, help="stroke frequency, Hz (default: %(default)s)")
    p.add_argument("--amp", type=positive_float, default=0.005, help="stroke amplitude, m (default: %(default)s)")
    p.add_argument("--voltages", type=parse_floats, default=[0.0, 2.0, 4.0],
                   help="comma-separated voltages, V (default: 0,2,4)")
    p.add_argument("--x0", type=float, default=None, help="accumulator preload x0, m (default: from the parameter file)")
    p.add_argument("--cycles", type=positive_int, default=5, help="cycles to run; the last is reported (default: %(default)s)")
    p.add_argument("--out", type=Path, default=RESULTS / "hysteresis", help="output directory (default: %(default)s)")
    p.set_defaults(func=cmd_hysteresis)

    p = sub.add_parser("simulate", help="one nonlinear taxi run; signals CSV + metrics.json",
                       description="Simulate the aircraft on a runway scenario with one voltage law.")
    add_common(p)
    p.add_argument("--scenario", type=Path, default=None, help="scenario TOML (default: scenarios/paper.toml)")
    p.add_argument("--controller", default="passive",
                   help="passive, constant:V, pid, fuzzy, skyhook, groundhook, hybrid, lqr, passive-on (default: %(default)s)")
    p.add_argument("--dt", type=positive_float, default=DEFAULT_DT, help="integrator step, s (default: %(default)s)")
    p.add_argument("--solver", choices=["fast", "reference"], default="fast",
                   help="fast: compiled kernel; reference: scipy solve_ivp Radau (constant voltages only)")
    p.add_argument("--out", type=Path, default=RESULTS / "run", help="output directory (default: %(default)s)")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("bench", help="speed of the kernel against a plain scipy baseline, side by side",
                       description="Times the compiled kernel, the scipy reference and a parallel batch in one run.")
    p.add_argument("--batch-runs", type=positive_int, default=200, help="runs in the batch (default: %(default)s)")
    p.add_argument("--repeats", type=positive_int, default=20, help="repeats of the single run; best is kept (default: %(default)s)")
    p.add_argument("--skip-reference", action="store_true", help="skip the (slow, ~30 s) scipy reference run")
    p.add_argument("--tune", action="store_true", help="also time a 30 x 50 PSO tuning run")
    p.add_argument("--out", type=Path, default=RESULTS / "bench", help="output directory (default: %(default)s)")
    p.set_defaults(func=cmd_bench)

    from . import cli_control

    cli_control.register(sub)
