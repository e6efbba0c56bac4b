"""The `mrgear` command line: the parser of every command group, and what every command shares at run time.

:func:`build_parser` registers the groups of :data:`GROUPS` (each module's
``register(sub)`` adds its subcommands); :func:`main` parses, sets the process
up (matplotlib's file backend, ``--generated``, logging), runs the command and
turns every error into one line and an exit code: 0 done, 1 an error
(``mrgear <command>: error: ...``), 2 a malformed option, 130 interrupted,
143 terminated.
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import logging
import os
import signal
import sys
import threading
from pathlib import Path

from mrgear.sim.errors import MrgearError

from ..output import one_line
from . import bench, export, landing, model, paper, ride, touchdown
from .options import add_output_args, log_level

#: The command groups, in the order ``mrgear --help`` lists their commands.
GROUPS = (model, ride, touchdown, landing, export, bench, paper)

#: The commands that lock and check their --out before any work (the others manage their outputs themselves).
_SELF_MANAGED_OUTPUT = ("report", "reproduce", "fmu")


class OneLineParser(argparse.ArgumentParser):
    """argparse, but a usage error is one line, `mrgear <command>: error: ...` (exit 2), like every other error."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """The parser of `mrgear` and every subcommand of :data:`GROUPS`."""
    parser = OneLineParser(
        prog="mrgear",
        description="Semi-active (MR damper) aircraft landing gear: derive models, analyse, simulate, control.",
    )
    parser.add_argument("--generated", type=Path, default=None, metavar="DIR",
                        help="directory for generated model modules of your own: `derive` writes there and every "
                             "command looks there first (default: $MRGEAR_GENERATED_DIR, else the package's generated/)")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for group in GROUPS:
        group.register(sub)
    for command in sub.choices.values():  # --quiet/--verbose on every command (a group may word --quiet itself)
        if "--verbose" not in command._option_string_actions:
            add_output_args(command)
    return parser


class _LogFormatter(logging.Formatter):
    """One plain line: ``mrgear: message``, ``mrgear: warning: message`` from WARNING up."""

    def format(self, record: logging.LogRecord) -> str:
        message = " ".join(record.getMessage().split())
        if record.levelno >= logging.WARNING:
            return f"mrgear: {record.levelname.lower()}: {message}"
        return f"mrgear: {message}"


@contextlib.contextmanager
def _logging_to_stderr(level: int):
    """The package logger's records on stderr at ``level`` while a command runs (and nothing left behind)."""
    logger = logging.getLogger("mrgear")
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(_LogFormatter())
    previous = logger.level
    logger.addHandler(handler)
    logger.setLevel(level)
    try:
        yield
    finally:
        logger.removeHandler(handler)
        logger.setLevel(previous)


class _Stop:
    """SIGTERM and SIGINT, made reliable: an exception raised until it reaches :func:`main`.

    The handler raises (:class:`~mrgear.sim.atomic.Terminated` or
    KeyboardInterrupt) wherever the main thread is, and that can be a place that
    swallows it: a garbage-collection callback or a ``__del__`` ("Exception
    ignored in ..."), a library's ``except BaseException``.  So the first signal
    also (1) tells sim.atomic that no result may be swapped into place any more,
    and (2) starts a thread that sends the signal again every 0.25 s until main()
    has caught it; main() checks the request once more when the command returns.
    """

    RESEND_S = 0.25

    def __init__(self):
        self.caught = threading.Event()
        self.thread: threading.Thread | None = None

    def handler(self, signum, frame):
        from mrgear.sim.atomic import Terminated, hold_stop, request_termination

        request_termination()
        if self.caught.is_set():
            return  # main() has it already
        if self.thread is None:
            self.thread = threading.Thread(target=self._resend, args=(signum,), daemon=True, name="mrgear-stop")
            self.thread.start()
        stop = KeyboardInterrupt() if signum == signal.SIGINT else Terminated()
        if hold_stop(stop):
            return  # a swap or a clean-up is running: it raises this when it is done
        raise stop

    def _resend(self, signum: int) -> None:
        while not self.caught.wait(self.RESEND_S):
            os.kill(os.getpid(), signum)

    def finish(self) -> None:
        """Stop resending; after this no signal of ours is sent (the handlers can be restored)."""
        self.caught.set()
        if self.thread is not None:
            self.thread.join()

    def unraisable(self, previous):
        """A sys.unraisablehook that keeps a swallowed stop quiet (no traceback on stderr)."""
        from mrgear.sim.atomic import Terminated

        def hook(info):
            if not isinstance(info.exc_value, (Terminated, KeyboardInterrupt)):
                previous(info)
        return hook


def _stopped_message(command: str, what: str) -> str:
    from mrgear.sim.atomic import written_outputs

    written = written_outputs()
    tail = (f"{', '.join(str(p) for p in written)} had been written already" if written
            else "earlier results left untouched")
    return f"mrgear {command}: {what}; {tail}"


def main(argv: list[str] | None = None) -> int:
    """Run `mrgear` with ``argv`` (default: the process's arguments); return the exit code."""
    from mrgear.sim.atomic import Terminated, check_output, end_run, output_lock, start_run, termination_requested

    from mrgear.api import configure

    parser = build_parser()
    args = parser.parse_args(argv)
    configure(backend="Agg")  # figures go to files; set by main(), never by importing
    environment = os.environ.get("MRGEAR_GENERATED_DIR")  # --generated holds for this command only
    if args.generated is not None:
        if args.generated.exists() and not args.generated.is_dir():  # a malformed option: exit 2, like argparse
            print(f"mrgear {args.command}: error: --generated {args.generated}: not a directory (see mrgear --help)",
                  file=sys.stderr)
            return 2
        os.environ["MRGEAR_GENERATED_DIR"] = str(args.generated.resolve())
    start_run(args.command)
    stop = _Stop()
    handled = (signal.SIGTERM, signal.SIGINT)
    previous = {s: signal.signal(s, stop.handler) for s in handled} if _main_thread() else {}
    previous_hook, sys.unraisablehook = sys.unraisablehook, stop.unraisable(sys.unraisablehook)
    try:
        try:
            out = getattr(args, "out", None)
            lock = contextlib.nullcontext()
            if out is not None and args.command not in _SELF_MANAGED_OUTPUT:
                if Path(out).parent.is_dir():  # else nobody writes it yet; the writer locks it when it starts
                    lock = output_lock(Path(out))  # for the whole command: a second writer is refused at once
            with lock, _logging_to_stderr(log_level(args)):
                if out is not None and args.command not in _SELF_MANAGED_OUTPUT:
                    check_output(Path(out))  # before any work: an --out we may not replace
                args.func(args)
            if termination_requested():
                raise Terminated()
        except MrgearError as err:
            print(f"mrgear {args.command}: error: {one_line(err)}", file=sys.stderr)
            return 1
        except ValueError as err:  # a malformed description (its module imports SymPy: only when one is raised)
            from mrgear.derive.description import ModelDescriptionError

            if not isinstance(err, ModelDescriptionError):
                raise
            print(f"mrgear {args.command}: error: {one_line(err)}", file=sys.stderr)
            return 1
        except OSError as err:  # a file system's refusal that no check foresaw: still one line
            where = f"{err.filename}: " if err.filename else ""
            print(f"mrgear {args.command}: error: {where}{one_line(err.strerror or err)}", file=sys.stderr)
            return 1
    except (Terminated, KeyboardInterrupt) as err:  # outside: also when it lands in one of the handlers above
        stop.caught.set()
        interrupted = isinstance(err, KeyboardInterrupt)
        print(_stopped_message(args.command, "interrupted" if interrupted else "terminated"), file=sys.stderr)
        return 130 if interrupted else 143
    finally:
        stop.finish()
        for s, handler in previous.items():
            signal.signal(s, handler)
        end_run()
        sys.unraisablehook = previous_hook
        if environment is None:
            os.environ.pop("MRGEAR_GENERATED_DIR", None)
        else:
            os.environ["MRGEAR_GENERATED_DIR"] = environment
    return 0


#: The process's cyclic-garbage collection while a command runs: a first generation of 50,000 objects
#: (Python's default is 700).  Importing numba and loading its cached functions leaves some 120,000
#: objects that live as long as the process, and the collector's passes over them were 7 % of a warm
#: `mrgear simulate` (py-spy).  Cycles are still collected, in larger batches: a 30 x 50 `mrgear tune`
#: peaks at the same memory (261.5 against 260.9 MB with the default).
COMMAND_GC_THRESHOLD = (50_000, 10, 10)


def run() -> None:
    """The `mrgear` process: :func:`main` over the process's arguments, then exit with its code.

    Only here, never in :func:`main` (which tests and notebooks call in their own process), the garbage
    collector is tuned for one command (:data:`COMMAND_GC_THRESHOLD`), and at the end every object is
    frozen (:func:`gc.freeze`): the interpreter's last collection at exit then has nothing to traverse
    (the memory goes back to the system with the process anyway).  Together: a warm `mrgear simulate`
    in 0.87 s instead of 1.03 s (medians of 8 alternating runs).
    """
    gc.set_threshold(*COMMAND_GC_THRESHOLD)
    code = main()
    gc.freeze()
    sys.exit(code)


def _main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()
