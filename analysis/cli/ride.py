"""`mrgear simulate`, `compare`, `tune`, `freq`, `sweep`: the aircraft rolling on a runway, and its ride."""

from __future__ import annotations

from pathlib import Path

from .options import (RESULTS, add_model_args, add_output_args, at_least_two, load, name_list, nonnegative_int,
                      parse_floats, positive_float, positive_int)

TUNABLE = ["pid", "fuzzy", "skyhook-continuous", "hybrid", "lqr"]
LAWS = ("passive, constant:V, pid, fuzzy, skyhook, skyhook-continuous, groundhook, hybrid, lqr, passive-on")


def cmd_simulate(args) -> None:
    model = load(args)
    scenario = model.scenario(args.scenario, duration=args.duration)
    controller = model.controller(args.controller)
    result = model.simulate(scenario, controller, dt=args.dt, solver=args.solver)
    result.save(args.out)
    m = result.metrics()
    for name in model.numeric.roles.fitness:
        print(f"{name + '_acc':12s} rms {m[name + '_acc']['rms']:.4g}  peak {m[name + '_acc']['peak']:.4g}")
    print(f"wrote {args.out}/signals.csv, metrics.json")


def cmd_compare(args) -> None:
    model = load(args)
    summary = model.compare(args.out, model.scenario(args.scenario), args.controllers)
    if summary["claims"]:
        agree = sum(c["agree"] == "yes" for c in summary["claims"])
        print(f"{agree} of {len(summary['claims'])} of the paper's claims hold")
    print(f"{len(summary['figures'])} figures, metrics.csv; wrote {args.out}/")


def cmd_tune(args) -> None:
    model = load(args)
    scenario = model.scenario(args.scenario)
    out = args.out if args.out is not None else RESULTS / ("tune" if args.law == "pid" else f"tune-{args.law}")
    s = model.tune_report(out, scenario, args.law, particles=args.particles, iterations=args.iterations,
                          seed=args.seed, with_de=not args.no_de, progress=not args.quiet)
    if args.law != "pid":
        print(f"PSO J = {s['best_fitness']:.4f} for {args.law} in {s['elapsed_s']:.1f} s; wrote {out}/ (gains.toml)")
        return
    ref = f"{s['reference_fitness']:.4f}" if s["reference_fitness"] is not None else "none"
    de = f"{s['de_best_fitness']:.4f}" if s["de_best_fitness"] is not None else "skipped"
    print(f"PSO J = {s['pso_best_fitness']:.4f} (gains file: {ref}, DE: {de}) in {s['elapsed_s']:.1f} s; "
          f"wrote {out}/ (gains.toml: J = {s['best_fitness']:.4f}, by {s['best_by']})")


def cmd_freq(args) -> None:
    from .. import checks

    checks.band(args.fmin, args.fmax, ("--fmin", "--fmax"))
    checks.voltage(args.voltage, "--voltage")
    model = load(args)
    summary = model.freq_report(args.out, voltage=args.voltage, amplitude=args.amplitude, fmin=args.fmin,
                                fmax=args.fmax, points=args.points, tires=args.tires,
                                sine_duration=args.sine_duration, outputs=args.outputs,
                                progress=not args.quiet)
    for a, s, t, p, m in summary["amplitude_study"]:
        print(f"X_g = {a:g} m: {s:.3g} from small-signal, {t:.3g} from structural (position {'-' if p is None else format(p, '.2f')})")
    print(f"wrote {args.out}/")


def cmd_sweep(args) -> None:
    model = load(args)
    rows = model.sweep(args.out, args.controllers, args.speeds, args.runway_classes, args.seeds, args.vary,
                       args.duration, scheduler=args.scheduler, progress=not args.quiet,
                       names=("--speeds", "--vary"))
    print(f"{len(rows)} runs; wrote {args.out}/")


def register(sub) -> None:
    """Add simulate, compare, tune, freq and sweep to the subparsers ``sub``."""
    from mrgear.sim.simulate import DEFAULT_DT

    p = sub.add_parser("simulate", help="one nonlinear taxi run; signals CSV + metrics.json",
                       description="Simulate a model on a runway scenario with one voltage law.")
    add_model_args(p, gains=True)
    p.add_argument("--scenario", type=Path, default=None, help="scenario TOML (default: scenarios/paper.toml)")
    p.add_argument("--duration", type=positive_float, default=None,
                   help="length of the run, s (default: the scenario's duration)")
    p.add_argument("--controller", default="passive", help=f"{LAWS} (default: %(default)s)")
    p.add_argument("--dt", type=positive_float, default=None,
                   help=f"integrator step of the fast solver, s (default: {DEFAULT_DT:g}, halved until the "
                        "runway's fastest content has 8 steps per cycle)")
    p.add_argument("--solver", choices=["fast", "reference"], default="fast",
                   help="fast: compiled kernel; reference: scipy solve_ivp Radau (constant voltages only)")
    p.add_argument("--out", type=Path, default=RESULTS / "run", help="output directory (default: %(default)s)")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("compare", help="several voltage laws on a scenario: a figure per shown coordinate, "
                                       "voltages, forces, metrics",
                       description="Run several voltage laws on one scenario; write a figure and CSV per shown "
                                   "coordinate, voltages, forces, runway, metrics.csv (and the paper's claims table "
                                   "for the paper's model).")
    add_model_args(p, gains=True)
    p.add_argument("--scenario", type=Path, default=None, help="scenario TOML (default: scenarios/paper.toml)")
    p.add_argument("--controllers", type=name_list, default=["passive", "pid", "fuzzy"],
                   help=f"comma-separated laws: {LAWS} (default: passive,pid,fuzzy)")
    p.add_argument("--out", type=Path, default=RESULTS / "compare", help="output directory (default: %(default)s)")
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("tune", help="tune a law's gains (PID by default) by PSO, with a DE baseline; writes gains.toml",
                       description="Particle swarm optimisation of a law's gains on a scenario (the fitness of the paper's eqs 21-22). Writes "
                                   "gains.toml, which --gains of simulate, compare and sweep reads back.")
    add_model_args(p, gains=True)
    p.add_argument("--scenario", type=Path, default=None, help="scenario TOML (default: scenarios/paper.toml)")
    p.add_argument("--particles", type=at_least_two, default=30, help="swarm size, at least 2 (default: %(default)s)")
    p.add_argument("--iterations", type=positive_int, default=50, help="PSO iterations (default: %(default)s)")
    p.add_argument("--seed", type=nonnegative_int, default=0,
                   help="random seed, >= 0; same seed, same gains (default: %(default)s)")
    p.add_argument("--law", default="pid", choices=TUNABLE,
                   help="which law's gains to tune (default: %(default)s; the DE baseline runs for pid)")
    p.add_argument("--no-de", action="store_true", help="skip the differential-evolution baseline")
    add_output_args(p, "no progress bars; only warnings and errors on stderr")
    p.add_argument("--out", type=Path, default=None,
                   help="output directory (default: results/tune, or results/tune-<law> for another law)")
    p.set_defaults(func=cmd_tune)

    p = sub.add_parser("freq", help="frequency responses: linear views vs stepped sine, voltage sweep, amplitude study",
                       description="Linear views of the MR gear (python-control) against the nonlinear stepped-sine response.")
    add_model_args(p)
    p.add_argument("--voltage", type=float, default=0.0, help="MR voltage in [0, 5] V (default: %(default)s)")
    p.add_argument("--amplitude", type=positive_float, default=0.005, help="ground amplitude of the stepped sine, m (default: %(default)s)")
    p.add_argument("--fmin", type=positive_float, default=0.2, help="lowest frequency, Hz (default: %(default)s)")
    p.add_argument("--fmax", type=positive_float, default=25.0, help="highest frequency, Hz (default: %(default)s)")
    p.add_argument("--points", type=positive_int, default=28,
                   help="stepped-sine frequencies (the voltage sweep and amplitude study use at most 24) (default: %(default)s)")
    p.add_argument("--sine-duration", type=positive_float, default=60.0,
                   help="length of each stepped-sine run, s, at least 3; fitted over its last third, at most 8 s "
                        "(default: %(default)s)")
    p.add_argument("--tires", default="all", metavar="all|FORCE|INPUT",
                   help="which tires the ground moves for the views-vs-stepped-sine comparison: all in phase, or "
                        "the one under a force element (e.g. rear_left) or a runway input (e.g. xg2) alone "
                        "(default: %(default)s)")
    p.add_argument("--outputs", type=name_list, default=None, metavar="OUT,...",
                   help="outputs of the views-vs-stepped-sine comparison: coordinates, and COORDINATE_acc for an "
                        "acceleration (default: the body's heave, pitch and roll, every occupant and the first "
                        "occupant's acceleration, where the model has them)")
    add_output_args(p, "no progress bars; only warnings and errors on stderr")
    p.add_argument("--out", type=Path, default=RESULTS / "freq", help="output directory (default: %(default)s)")
    p.set_defaults(func=cmd_freq)

    p = sub.add_parser("sweep", help="controllers x speeds x ISO 8608 runways x realisations, locally or on Dask",
                       description="Ride-comfort sweep; resumable; --scheduler sends batched runs to a Dask cluster.")
    add_model_args(p, gains=True)
    p.add_argument("--controllers", type=name_list, default=["passive", "pid", "fuzzy", "skyhook", "hybrid"],
                   help="comma-separated laws (default: passive,pid,fuzzy,skyhook,hybrid)")
    p.add_argument("--speeds", type=parse_floats, default=[5.0, 10.0, 20.0], help="taxi speeds, m/s (default: 5,10,20)")
    p.add_argument("--runway-classes", type=name_list, default=["A", "B", "C"],
                   help="comma-separated ISO 8608 classes A-H (default: A,B,C)")
    p.add_argument("--seeds", type=positive_int, default=2, help="runway realisations per case (default: %(default)s)")
    p.add_argument("--vary", action="append", default=[], metavar="NAME=F1,F2",
                   help="also run with parameter NAME multiplied by each factor (repeatable), e.g. M=0.9,1.1")
    p.add_argument("--duration", type=positive_float, default=8.0, help="seconds per run (default: %(default)s)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="Dask scheduler address (tcp://host:8786); default: run locally on all cores")
    add_output_args(p, "no progress bar; only warnings and errors on stderr")
    p.add_argument("--out", type=Path, default=RESULTS / "sweep", help="output directory (default: %(default)s)")
    p.set_defaults(func=cmd_sweep)
