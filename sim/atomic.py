"""Writing results without ever half-overwriting an earlier run, or replacing what is not ours.

Output goes into a fresh temporary directory beside its destination, which is
swapped into place only when everything was written: an error halfway (or
Ctrl-C, or SIGTERM, which the CLI turns into the same) leaves the previous
results untouched.  Every result directory carries ``mrgear.json`` (what
wrote it: command, model, source hash, parameters); a destination that
exists and is not a directory, or is a non-empty directory without that
marker, is refused rather than replaced.  Temporaries left by a killed run
(SIGKILL) are removed by the next run writing the same output.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from contextlib import contextmanager
from datetime import datetime, timezone
from pathlib import Path
from typing import Iterator

from .errors import MrgearError

MARKER = "mrgear.json"
_run: dict = {}


class OutputError(MrgearError):
    """An output path that mrgear must not replace."""


def start_run(command: str) -> None:
    """Begin the metadata of one command (the CLI calls this once per command)."""
    _run.clear()
    _run["command"] = command


def note_run(**items) -> None:
    """Add to the metadata every result directory of this command records (model, source hash, ...)."""
    _run.update(items)


def check_output(out: Path) -> None:
    """Refuse an ``out`` that is not a directory mrgear may replace."""
    if out.is_symlink() or (out.exists() and not out.is_dir()):
        raise OutputError(f"{out}: exists and is not a directory; mrgear writes a directory of results there "
                          "(choose another --out)")
    if out.is_dir() and any(out.iterdir()) and not (out / MARKER).is_file():
        raise OutputError(f"{out}: a non-empty directory that mrgear did not write (it has no {MARKER}); refusing to "
                          "replace it (choose another --out, or empty it)")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _clean_stale(out: Path) -> None:
    """Remove temporaries of ``out`` whose writing process is gone (a SIGKILLed run)."""
    for tmp in out.parent.glob(f".{out.name}.tmp-*"):
        pid = tmp.name.removeprefix(f".{out.name}.tmp-").split("-", 1)[0]
        if pid.isdigit() and not _alive(int(pid)) and tmp.is_dir():
            shutil.rmtree(tmp, ignore_errors=True)
    old = out.parent / f".{out.name}.old"
    if old.is_dir():
        shutil.rmtree(old, ignore_errors=True)


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextmanager
def atomic_output_dir(out: str | Path) -> Iterator[Path]:
    """Yield a temporary directory that replaces ``out`` on success."""
    out = Path(out)
    check_output(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    _clean_stale(out)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-{os.getpid()}-", dir=out.parent))
    try:
        os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp makes 0700; results follow the umask like any file
        yield tmp
        meta = dict(_run, written=datetime.now(timezone.utc).isoformat(timespec="seconds"))
        (tmp / MARKER).write_text(json.dumps(meta, indent=2, sort_keys=True) + "\n")
        check_output(out)  # still ours after the work?
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    old = out.parent / f".{out.name}.old"
    shutil.rmtree(old, ignore_errors=True)
    if out.exists():
        out.rename(old)
    tmp.rename(out)
    shutil.rmtree(old, ignore_errors=True)
