"""`mrgear bench`: the simulation core's speed and accuracy beside scipy Radau."""

from __future__ import annotations

from pathlib import Path

from .options import RESULTS, add_model_args, load, positive_int, resolve_model


def cmd_bench(args) -> None:
    from .. import bench

    model = load(args)
    results = model.bench(batch_runs=args.batch_runs, repeats=args.repeats, skip_reference=args.skip_reference,
                          tune=args.tune, drop_model=None if args.drop_model == "none" else resolve_model(args.drop_model),
                          first=not args.skip_first_command, scenario=args.scenario, drop_params=args.drop_params)
    for key, what, _ in bench.ROWS:
        if key in results:
            print(f"{what}: {bench.shown(key, results[key])}")
    bench.write(results, args.out)


def register(sub) -> None:
    """Add bench to the subparsers ``sub``."""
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
