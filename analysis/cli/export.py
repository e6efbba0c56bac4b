"""`mrgear fmu`: the model as an FMI 2.0 FMU."""

from __future__ import annotations

from .options import RESULTS, add_model_args, load


def cmd_fmu(args) -> None:
    from ..fmu import FMUError

    model = load(args)
    if args.sink is None and (args.nose_up or args.roll or args.clearance or args.lift is not None):
        raise FMUError("--nose-up, --roll, --lift and --clearance set the touchdown start: give --sink too")
    out = args.out if args.out is not None else RESULTS / f"{model.name}.fmu"
    if out.suffix != ".fmu":
        raise FMUError(f"--out {out}: an FMU file name ends in .fmu")
    written = model.fmu(out, cosim=args.cosim, sink=args.sink, nose_up=args.nose_up, roll=args.roll, lift=args.lift,
                        clearance=args.clearance)
    print(f"wrote {written}")


def register(sub) -> None:
    """Add fmu to the subparsers ``sub``."""
    from .. import fmu

    p = sub.add_parser("fmu", help="export the model as an FMI 2.0 FMU (Model Exchange; --cosim adds Co-Simulation)",
                       description="Write an FMI 2.0 FMU of a model: C code generated from its description, compiled "
                                   "with the system C compiler; parameters from --params are the FMU's start values.")
    add_model_args(p)
    fmu.add_arguments(p)
    p.set_defaults(func=cmd_fmu)
