"""`mrgear derive`, `modal`, `hysteresis`: the model itself (its equations, its modes, its damper)."""

from __future__ import annotations

from pathlib import Path

from .options import RESULTS, add_model_args, finite_float, load, parse_floats, positive_float, positive_int


def cmd_derive(args) -> None:
    from mrgear import api
    from mrgear.derive.description import shipped_models

    if args.check:  # each model where commands find it (else where derive would write it)
        checked = api.derive_check(args.models)
        print(f"{', '.join(str(d) for d in checked)}: up to date")
        return
    for name in args.models or shipped_models():
        written = api.derive(name)
        print(f"{name}: " + (", ".join(str(p) for p in written) + " written" if written else "up to date"))


def cmd_modal(args) -> None:
    from ..checks import viscous

    model = load(args)
    viscous(args.damper_viscous, "--damper-viscous")
    summary = model.modal_report(args.out, damper_viscous=args.damper_viscous)
    for i, (w, label) in enumerate(zip(summary["omega_rad_s"], summary["labels"]), 1):
        print(f"mode {i:2d}: {w:10.4f} rad/s  {label}")
    print(f"wrote {args.out}/")


def cmd_hysteresis(args) -> None:
    from ..checks import voltages

    model = load(args)  # refuses a model without an [mr_damper] table, naming the command
    voltages(args.voltages, "--voltages")
    peaks = model.hysteresis_report(args.out, args.freq, args.amp, args.voltages, args.cycles, x0=args.x0)
    for p in peaks:
        print(f"{p['voltage_V']:4.1f} V: F in [{p['f_min_N']:8.1f}, {p['f_max_N']:8.1f}] N, "
              f"{p['energy_per_cycle_J']:.3f} J/cycle")
    print(f"wrote {args.out}/")


def register(sub) -> None:
    """Add derive, modal and hysteresis to the subparsers ``sub``."""
    p = sub.add_parser("derive", help="regenerate generated/ from model descriptions (writes only changed files)",
                       description="Derive the equations of motion of model descriptions and emit their numeric "
                                   "modules. A model whose generated module records its description's hash is not "
                                   "derived again.")
    p.add_argument("models", nargs="*", metavar="NAME|FILE.toml",
                   help="shipped model names or description files (default: every model in derive/models); a "
                        "file's module is generated/<[model] name>.py")
    p.add_argument("--check", action="store_true", help="only check that generated/ is up to date; exit 1 if stale")
    p.set_defaults(func=cmd_derive)

    p = sub.add_parser("modal", help="natural frequencies, mode shapes, damped modes (and the paper's comparison for aircraft10)",
                       description="Modal analysis of a model; writes CSV and Markdown tables and a mode-shape figure.")
    add_model_args(p)
    p.add_argument("--damper-viscous", type=finite_float, default=None, metavar="NS_PER_M",
                   help="viscous coefficient of each MR damper for the damped modes, before gear force "
                        "scaling, N s/m, >= 0 (default: c0a of the parameter file)")
    p.add_argument("--out", type=Path, default=RESULTS / "modal", help="output directory (default: %(default)s)")
    p.set_defaults(func=cmd_modal)

    p = sub.add_parser("hysteresis", help="MR damper alone under a sinusoidal stroke: force-displacement and "
                                          "force-velocity loops",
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
