"""What the `mrgear` commands share: option types, the model options, and loading the model they name.

Every option type raises :class:`argparse.ArgumentTypeError`, so a malformed
value is argparse's one-line usage error (exit 2).  The model and its gains come
from :func:`mrgear.load_model`, the API's front door, so a command and a Python
caller load them the same way and get the same one-line errors.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

RESULTS = Path("results")
DEFAULT_MODEL = "aircraft10"
#: the commands that cannot take a model with tires or struts yet (their linear views take the [mr_damper] table)
LINEAR_ONLY_COMMANDS = ("hysteresis",)


# ------------------------------------------------------------------ option types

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
    """A finite number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got '{text}'") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text}")
    return value


def positive_float(text: str) -> float:
    """A finite number > 0."""
    value = finite_float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {value}")
    return value


def nonnegative_float(text: str) -> float:
    """A finite number >= 0 (a lift factor, a clearance)."""
    value = finite_float(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0: {text!r}")
    return value


def positive_int(text: str) -> int:
    """A whole number >= 1."""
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
    """A whole number >= 2 (a swarm size)."""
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


# ------------------------------------------------------------------ options every command group uses

def add_model_args(p: argparse.ArgumentParser, gains: bool = False, gains_writer: str = "mrgear tune") -> None:
    """--model, --params (and --gains for commands that run voltage laws)."""
    p.add_argument("--model", default=DEFAULT_MODEL, metavar="NAME|FILE.toml",
                   help="a model shipped in derive/models, or a model description file derived with "
                        "`mrgear derive FILE.toml` (default: %(default)s)")
    p.add_argument("--params", type=Path, default=None, metavar="FILE",
                   help="parameter TOML file (default: params/<model>.toml)")
    if gains:
        p.add_argument("--gains", type=Path, default=None, metavar="FILE",
                       help=f"controller gains TOML file, as `{gains_writer}` writes it (default: <params file stem>.gains.toml "
                            "beside the parameter file, else params/<model>.gains.toml, if either exists; the paper's "
                            "Table 2 for aircraft10)")


def add_output_args(p: argparse.ArgumentParser, quiet_help: str = "only warnings and errors on stderr") -> None:
    """--quiet and --verbose: how much the command tells on stderr (:func:`log_level` reads them)."""
    group = p.add_mutually_exclusive_group()
    group.add_argument("--quiet", action="store_true", help=quiet_help)
    group.add_argument("--verbose", action="store_true",
                       help="also debug lines on stderr (each run's model, law, runway and step)")


def log_level(args) -> int:
    """The logging level --quiet and --verbose ask for: WARNING, DEBUG, else INFO."""
    import logging

    if getattr(args, "verbose", False):
        return logging.DEBUG
    return logging.WARNING if getattr(args, "quiet", False) else logging.INFO


# ------------------------------------------------------------------ loading what the options name

def resolve_model(text: str) -> str:
    """The generated model a --model value names, refusing a missing or stale one (analysis.checks.resolve_model)."""
    from ..checks import resolve_model as resolve

    return resolve(text)


def load(args):
    """The :class:`mrgear.Model` of a command's --model, --params and --gains (:func:`mrgear.load_model`).

    The run's metadata records the parameters' provenance; a command of
    :data:`LINEAR_ONLY_COMMANDS` refuses a model without an ``[mr_damper]``
    table, naming itself.
    """
    from mrgear import api
    from mrgear.sim.atomic import note_run

    from ..checks import has_damper

    model = api.load_model(args.model, args.params, getattr(args, "gains", None))
    command = getattr(args, "command", None)
    if command in LINEAR_ONLY_COMMANDS:
        has_damper(model.params, f"`mrgear {command}`")
    note_run(**model.params.provenance())
    gains = model.gains
    if hasattr(args, "gains") and gains is not None and gains.source:  # mrgear.json: the gains file, its hash
        note_run(gains=str(gains.source), gains_sha256=gains.sha256)
    return model
