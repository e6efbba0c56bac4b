"""`mrgear report`, `reproduce`: the report of the results present, and the paper's whole reproduction."""

from __future__ import annotations

from pathlib import Path

from .options import RESULTS


def cmd_report(args) -> None:
    from mrgear import api

    print(f"wrote {api.report(args.out)}")


def cmd_reproduce(args) -> None:
    from mrgear import api

    api.reproduce(args.out, quick=args.quick)


def register(sub) -> None:
    """Add report and reproduce to the subparsers ``sub``."""
    p = sub.add_parser("report", help="assemble results/REPORT.md from the results present",
                       description="Collect every results/*/ section into one Markdown report.")
    p.add_argument("--out", type=Path, default=RESULTS, help="results directory (default: %(default)s)")
    p.set_defaults(func=cmd_report)

    p = sub.add_parser("reproduce", help="the whole paper reproduction into results/ (what `make reproduce` runs)",
                       description="derive (only what is stale), modal, hysteresis, compare, tune, freq, sweep, bench, "
                                   "report, all on the paper's model aircraft10.")
    p.add_argument("--out", type=Path, default=RESULTS, help="results directory (default: %(default)s)")
    p.add_argument("--quick", action="store_true", help="smaller tuning and sweep budgets (for a fast look)")
    p.set_defaults(func=cmd_reproduce)
