"""The `mrgear` command line: one subcommand per task, each with its own --help."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sim.errors import MrgearError

RESULTS = Path("results")


def _add_params(p: argparse.ArgumentParser, model: bool = True) -> None:
    if model:
        p.add_argument("--model", default="aircraft10", help="generated model to use (default: %(default)s)")
    p.add_argument("--params", type=Path, default=None,
                   help="parameter TOML file (default: params/<model>.toml)")


def cmd_derive(args) -> None:
    from derive.codegen import generate, stale_models
    from derive.description import shipped_models

    names = args.models or shipped_models()
    if args.check:
        stale = [n for n in stale_models() if n in names]
        if stale:
            raise MrgearError(f"generated code is stale for {stale}: run `mrgear derive`")
        print("generated/ is up to date")
        return
    for name in names:
        written = generate(name)
        print(f"{name}: " + (", ".join(str(p.name) for p in written) + " written" if written else "up to date"))


def cmd_modal(args) -> None:
    from sim.parameters import load_parameters

    from . import modal_report

    params = load_parameters(args.params, args.model)
    summary = modal_report.run(params, args.out, viscous=args.damper_viscous)
    for i, (w, label) in enumerate(zip(summary["omega_rad_s"], summary["labels"]), 1):
        print(f"mode {i:2d}: {w:10.4f} rad/s  {label}")
    print(f"wrote {args.out}/")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="mrgear",
        description="Semi-active (MR damper) aircraft landing gear: derive models, analyse, simulate, control.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("derive", help="regenerate generated/ from derive/models (writes only changed files)",
                       description="Derive the equations of motion of model descriptions and emit generated/.")
    p.add_argument("models", nargs="*", help="model names (default: every model in derive/models)")
    p.add_argument("--check", action="store_true", help="only check that generated/ is up to date; exit 1 if stale")
    p.set_defaults(func=cmd_derive)

    p = sub.add_parser("modal", help="natural frequencies, mode shapes, damped modes, paper comparison",
                       description="Modal analysis of a model; writes CSV and Markdown tables and a mode-shape figure.")
    _add_params(p)
    p.add_argument("--damper-viscous", type=float, default=None, metavar="NS_PER_M",
                   help="viscous coefficient of each MR damper for the damped modes, before gear force "
                        "scaling, N s/m (default: c0a of the parameter file)")
    p.add_argument("--out", type=Path, default=RESULTS / "modal", help="output directory (default: %(default)s)")
    p.set_defaults(func=cmd_modal)

    from . import cli_sim  # the simulation-side commands register themselves

    cli_sim.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    from derive.description import ModelDescriptionError

    args = build_parser().parse_args(argv)
    try:
        args.func(args)
    except (MrgearError, ModelDescriptionError) as err:
        print(f"mrgear {args.command}: error: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"mrgear {args.command}: interrupted; earlier results left untouched", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
