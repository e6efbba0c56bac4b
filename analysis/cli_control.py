"""Controller-side subcommands of `mrgear`: compare, tune, report, reproduce."""

from __future__ import annotations

from pathlib import Path

from sim.errors import MrgearError

from .cli_sim import RESULTS, add_common, controller_from_name, load_case, parse_floats, positive_float, positive_int


def cmd_compare(args) -> None:
    from . import compare

    params, scenario = load_case(args)
    controllers = [controller_from_name(n.strip()) for n in args.controllers.split(",") if n.strip()]
    summary = compare.run(params, scenario, controllers, args.out)
    agree = sum(c["agree"] == "yes" for c in summary["claims"])
    print(f"{agree} of {len(summary['claims'])} of the paper's claims hold; wrote {args.out}/")


def cmd_tune(args) -> None:
    from sim.pso import PSOSettings

    from . import tune

    params, scenario = load_case(args)
    settings = PSOSettings(particles=args.particles, iterations=args.iterations, seed=args.seed)
    if args.law != "pid":
        out = args.out if args.out != RESULTS / "tune" else RESULTS / f"tune-{args.law}"
        s = tune.run_law(params, scenario, args.law, settings, out, progress=not args.quiet)
        print(f"PSO J = {s['best_fitness']:.4f} for {args.law} in {s['elapsed_s']:.1f} s; wrote {out}/")
        return
    s = tune.run(params, scenario, settings, args.out, with_de=not args.no_de, progress=not args.quiet)
    print(f"PSO J = {s['pso_best_fitness']:.4f} (Table 2: {s['table2_fitness']:.4f}, DE: {s['de_best_fitness']:.4f}) "
          f"in {s['elapsed_s']:.1f} s; wrote {args.out}/")


def cmd_freq(args) -> None:
    from sim.parameters import load_parameters

    from . import freq_report

    if args.fmin >= args.fmax:
        raise MrgearError(f"--fmin {args.fmin} must be below --fmax {args.fmax}")
    params = load_parameters(args.params, "aircraft10")
    summary = freq_report.run(params, args.out, voltage=args.voltage, amplitude=args.amplitude, fmin=args.fmin,
                              fmax=args.fmax, sine_points=args.points, progress=not args.quiet, tires=args.tires)
    for a, s, t, p, m in summary["amplitude_study"]:
        print(f"X_g = {a:g} m: {s:.3g} from small-signal, {t:.3g} from structural (position {p:.2f})")
    print(f"wrote {args.out}/")


def cmd_sweep(args) -> None:
    from . import sweep

    controllers = [c.strip() for c in args.controllers.split(",") if c.strip()]
    for name in controllers:
        controller_from_name(name)  # fail early on an unknown name
    classes = [c.strip().upper() for c in args.runway_classes.split(",") if c.strip()]
    from sim.road import ISO8608_GD_N0
    bad = [c for c in classes if c not in ISO8608_GD_N0]
    if bad:
        raise MrgearError(f"unknown runway class(es) {bad}: ISO 8608 classes are A-H")
    from sim.parameters import load_parameters
    known = load_parameters(args.params).values
    variations = [""]
    for spec in args.vary:
        name, _, factors = spec.partition("=")
        if name not in known:
            raise MrgearError(f"--vary {spec}: unknown parameter '{name}'")
        try:
            variations += [f"{name}={float(f):g}" for f in factors.split(",")]
        except ValueError:
            raise MrgearError(f"--vary {spec}: factors must be numbers, e.g. M=0.9,1.1") from None
    rows = sweep.run(args.out, controllers, args.speeds, classes, args.seeds, variations, args.duration,
                     args.params, args.scheduler, progress=not args.quiet)
    print(f"{len(rows)} runs; wrote {args.out}/")


def cmd_report(args) -> None:
    from . import report

    path = report.write(args.out)
    print(f"wrote {path}")


def cmd_reproduce(args) -> None:
    from . import reproduce

    reproduce.run(args.out, quick=args.quick)


def register(sub) -> None:
    p = sub.add_parser("compare", help="passive vs PID vs fuzzy on a scenario (Figs 9-10, 13-19, 21-23)",
                       description="Run several voltage laws on one scenario and write the paper's comparison figures.")
    add_common(p)
    p.add_argument("--scenario", type=Path, default=None, help="scenario TOML (default: scenarios/paper.toml)")
    p.add_argument("--controllers", default="passive,pid,fuzzy",
                   help="comma-separated laws: passive, constant:V, pid, fuzzy, skyhook, groundhook, hybrid, lqr, "
                        "passive-on (default: %(default)s)")
    p.add_argument("--out", type=Path, default=RESULTS / "compare", help="output directory (default: %(default)s)")
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("tune", help="tune the nine PID gains (or a semi-active law's) by PSO, with a DE baseline",
                       description="Particle swarm optimisation of a law's gains on a scenario (eqs 21-22).")
    add_common(p)
    p.add_argument("--scenario", type=Path, default=None, help="scenario TOML (default: scenarios/paper.toml)")
    p.add_argument("--particles", type=positive_int, default=30, help="swarm size (default: %(default)s)")
    p.add_argument("--iterations", type=positive_int, default=50, help="PSO iterations (default: %(default)s)")
    p.add_argument("--seed", type=int, default=0, help="random seed; same seed, same gains (default: %(default)s)")
    p.add_argument("--law", default="pid", choices=["pid", "skyhook-continuous", "hybrid", "lqr"],
                   help="which law's gains to tune (default: %(default)s; the DE baseline runs for pid)")
    p.add_argument("--no-de", action="store_true", help="skip the differential-evolution baseline")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.add_argument("--out", type=Path, default=RESULTS / "tune", help="output directory (default: %(default)s)")
    p.set_defaults(func=cmd_tune)

    p = sub.add_parser("freq", help="frequency responses: Fig. 20, linear views vs stepped sine, voltage sweep",
                       description="Linear views of the MR gear (python-control) against the nonlinear stepped-sine response.")
    add_common(p)
    p.add_argument("--voltage", type=float, default=0.0, help="MR voltage, V (default: %(default)s)")
    p.add_argument("--amplitude", type=positive_float, default=0.005, help="ground amplitude of the stepped sine, m (default: %(default)s)")
    p.add_argument("--fmin", type=positive_float, default=0.2, help="lowest frequency, Hz (default: %(default)s)")
    p.add_argument("--fmax", type=positive_float, default=25.0, help="highest frequency, Hz (default: %(default)s)")
    p.add_argument("--points", type=positive_int, default=28, help="stepped-sine frequencies (default: %(default)s)")
    p.add_argument("--tires", choices=["all", "front", "rear_left", "rear_right"], default="all",
                   help="which tires the ground moves for the views-vs-stepped-sine comparison: all in phase, "
                        "or one alone (default: %(default)s)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.add_argument("--out", type=Path, default=RESULTS / "freq", help="output directory (default: %(default)s)")
    p.set_defaults(func=cmd_freq)

    p = sub.add_parser("sweep", help="controllers x speeds x ISO 8608 runways x realisations, locally or on Dask",
                       description="Ride-comfort sweep; resumable; --scheduler sends batched runs to a Dask cluster.")
    p.add_argument("--params", default=None, help="parameter TOML file (default: params/aircraft10.toml)")
    p.add_argument("--controllers", default="passive,pid,fuzzy,skyhook,hybrid",
                   help="comma-separated laws (default: %(default)s)")
    p.add_argument("--speeds", type=parse_floats, default=[5.0, 10.0, 20.0], help="taxi speeds, m/s (default: 5,10,20)")
    p.add_argument("--runway-classes", default="A,B,C", help="ISO 8608 classes A-H (default: %(default)s)")
    p.add_argument("--seeds", type=positive_int, default=2, help="runway realisations per case (default: %(default)s)")
    p.add_argument("--vary", action="append", default=[], metavar="NAME=F1,F2",
                   help="also run with parameter NAME multiplied by each factor (repeatable), e.g. M=0.9,1.1")
    p.add_argument("--duration", type=positive_float, default=8.0, help="seconds per run (default: %(default)s)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="Dask scheduler address (tcp://host:8786); default: run locally on all cores")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--out", type=Path, default=RESULTS / "sweep", help="output directory (default: %(default)s)")
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("report", help="assemble results/REPORT.md from the results present",
                       description="Collect every results/*/ section into one Markdown report.")
    p.add_argument("--out", type=Path, default=RESULTS, help="results directory (default: %(default)s)")
    p.set_defaults(func=cmd_report)

    p = sub.add_parser("reproduce", help="the whole paper reproduction into results/ (what `make reproduce` runs)",
                       description="derive (only what is stale), modal, hysteresis, compare, tune, freq, sweep, bench, report.")
    p.add_argument("--out", type=Path, default=RESULTS, help="results directory (default: %(default)s)")
    p.add_argument("--quick", action="store_true", help="smaller tuning and sweep budgets (for a fast look)")
    p.set_defaults(func=cmd_reproduce)
