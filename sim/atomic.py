"""Writing results without ever half-overwriting an earlier run, or replacing what is not ours.

Output goes into a fresh temporary directory beside its destination, which is
swapped into place only when everything was written: an error halfway (or
Ctrl-C, or SIGTERM, which the CLI turns into the same) leaves the previous
results untouched.  Every result directory carries ``mrgear.json``: what wrote
it (command, model, source hash, parameters) and the list of its files and folders.

* **Not ours**: a destination that exists and is not a directory, a non-empty
  directory without that marker, or a result directory holding a file mrgear
  did not write (a ``NOTES.txt`` of the user's, not in the marker's list) is
  refused, never replaced: mrgear replaces a result directory as a whole, and a
  file of the user's in it would be lost.  (Directories written before the
  marker listed its files count as wholly mrgear's.)
* **One writer at a time**: a writer holds a lock on ``.<name>.lock`` beside the
  destination (:func:`output_lock`, the CLI takes it for the whole command); a
  second writer of the same output is refused at once, naming the first.
* **A killed swap is recovered**: the swap renames the previous result to
  ``.<name>.old`` and the new one into place.  A run killed (SIGKILL) between the
  two renames leaves no result under the name; the next writer puts the previous
  result back before anything else (the killed run never finished, so its
  result is not kept), and removes the temporaries of dead runs.  ``.<name>.old``
  is deleted only once a complete result is in place.
* **Termination** (:func:`request_termination`): once requested, no result is
  swapped into place any more, whatever code caught the first exception.
"""

from __future__ import annotations

import errno
import fcntl
import json
import os
import shutil
import struct
import tempfile
from contextlib import contextmanager
from datetime import datetime, timezone
from pathlib import Path
from typing import Iterator

from .errors import MrgearError

MARKER = "mrgear.json"
_run: dict = {}
#: output directory (resolved) -> [lock file descriptor, depth] of the locks this process holds
_held: dict[str, list[int]] = {}
_state = {"terminating": False, "written": [], "holding": 0, "pending": None}


class OutputError(MrgearError):
    """An output path that mrgear must not replace, or cannot write."""


class OutputBusyError(OutputError):
    """Another process is writing the same output."""


class Terminated(BaseException):
    """SIGTERM, handled like Ctrl-C: temporaries removed, earlier results kept."""


def start_run(command: str) -> None:
    """Begin the metadata of one command (the CLI calls this once per command)."""
    _run.clear()
    _run["command"] = command
    _state.update(terminating=False, written=[], holding=0, pending=None)


def note_run(**items) -> None:
    """Add to the metadata every result directory of this command records (model, source hash, ...)."""
    _run.update(items)


def request_termination() -> None:
    """From now on no result of this process is swapped into place (:class:`Terminated` instead)."""
    _state["terminating"] = True


def termination_requested() -> bool:
    return _state["terminating"]


def end_run() -> None:
    """The command is over: a termination it received does not stop later writers of this process, and its
    metadata is not recorded by them."""
    _state.update(terminating=False, holding=0, pending=None)
    _run.clear()


def note_command(command: str) -> None:
    """Name the command in the metadata, unless one has begun (a library call outside the CLI names its own)."""
    _run.setdefault("command", command)


def hold_stop(stop: BaseException) -> bool:
    """For a signal handler: True if a swap or clean-up is running, which then raises ``stop`` when it is done."""
    if _state["holding"]:
        _state["pending"] = stop
        return True
    return False


def written_outputs() -> list[Path]:
    """The outputs this command has put in place so far."""
    return list(_state["written"])


# ------------------------------------------------------------------ what may be replaced

def check_output(out: Path) -> None:
    """Refuse an ``out`` that is not a directory mrgear may replace (nothing is written).

    What is in ``out`` changes while another process swaps it: call this holding
    :func:`output_lock` (the CLI and :func:`atomic_output_dir` do).
    """
    out = Path(out)
    _check_place(out)
    if out.is_symlink() or (out.exists() and not out.is_dir()):
        raise OutputError(f"{out}: exists and is not a directory; mrgear writes a directory of results there "
                          "(choose another --out)")
    if out.is_dir():
        _check_ours(out)
        if not os.access(out, os.W_OK) or _immutable(out):
            raise OutputError(f"{out}: read-only or immutable; mrgear replaces it as a whole (make it writable, or "
                              "choose another --out)")


def _check_place(out: Path) -> None:
    """Refuse an ``out`` that cannot be a result directory wherever it is: under a file, or holding the working
    directory (these do not change while another writer swaps ``out``)."""
    if not out.absolute().name or Path.cwd().resolve().is_relative_to(out.resolve()):
        raise OutputError(f"{out}: is the working directory or one of its parents; mrgear replaces its --out as a "
                          "whole (choose a directory of its own)")
    ancestor = next(p for p in out.absolute().parents if p.exists() or p == Path(p.anchor))
    if not ancestor.is_dir():
        raise OutputError(f"{out}: {ancestor} is not a directory (choose another --out)")


def _check_ours(out: Path) -> None:
    entries = sorted(p.relative_to(out).as_posix() for p in out.rglob("*"))
    if not entries:
        return
    try:
        meta = json.loads((out / MARKER).read_text())
    except (OSError, ValueError):
        raise OutputError(f"{out}: a non-empty directory that mrgear did not write (it has no {MARKER}); refusing to "
                          "replace it (choose another --out, or empty it)") from None
    if not isinstance(meta, dict) or "files" not in meta:
        return  # written before mrgear listed its files: all of it is mrgear's
    ours = set(meta["files"]) if isinstance(meta["files"], list) else set()
    foreign = [e for e in entries if e not in ours]
    if foreign:
        more = f" and {len(foreign) - 1} more" if len(foreign) > 1 else ""
        raise OutputError(f"{out}: {foreign[0]}{more} not written by mrgear (not in {MARKER}'s list of its files); "
                          f"mrgear replaces {out} as a whole: move {'them' if more else 'it'} elsewhere first")


def _immutable(path: Path) -> bool:
    """Whether ``path`` has the Linux immutable or append-only attribute (``chattr +i``); False where unknown."""
    FS_IOC_GETFLAGS, FS_IMMUTABLE_FL, FS_APPEND_FL = 0x80086601, 0x10, 0x20
    try:
        fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
    except OSError:
        return False
    try:
        flags = struct.unpack("l", fcntl.ioctl(fd, FS_IOC_GETFLAGS, struct.pack("l", 0)))[0]
    except OSError:
        return False
    finally:
        os.close(fd)
    return bool(flags & (FS_IMMUTABLE_FL | FS_APPEND_FL))


# ------------------------------------------------------------------ one writer at a time

@contextmanager
def output_lock(out: str | Path) -> Iterator[None]:
    """Hold the lock of ``out`` (re-entrant within this process); another holder is refused as busy.

    The lock is ``flock`` on ``.<name>.lock`` beside ``out``, which records who
    holds it and is removed when released.

    Raises
    ------
    OutputBusyError
        If another process holds it.
    OutputError
        If the lock file cannot be created (a read-only or full file system).
    """
    out = Path(out)
    key = str(out.absolute())
    if key in _held:
        _held[key][1] += 1
        try:
            yield
        finally:
            _held[key][1] -= 1
        return
    path = out.parent / f".{out.name}.lock"
    fd = _acquire(path, out)
    _held[key] = [fd, 1]
    try:
        yield
    finally:
        del _held[key]
        try:
            os.unlink(path)  # while still holding it: a waiting opener then sees another inode and retries
        except OSError:
            pass
        os.close(fd)


def _acquire(path: Path, out: Path) -> int:
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as err:
            raise OutputError(f"{out}: cannot write in {path.parent}: {err.strerror}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as err:
            holder = _holder(fd)
            os.close(fd)
            if err.errno in (errno.EWOULDBLOCK, errno.EAGAIN):
                raise OutputBusyError(f"{out}: busy: {holder} is writing it; wait for it to finish or choose "
                                      "another --out") from None
            return -1  # no locks on this file system: go on without
        try:
            same = os.stat(path).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)  # the previous holder removed it after we opened it: take the new one
    try:
        os.ftruncate(fd, 0)
        os.write(fd, json.dumps({"pid": os.getpid(), "command": _run.get("command", "?"),
                                 "since": datetime.now(timezone.utc).isoformat(timespec="seconds")}).encode())
    except OSError:
        pass  # a full disk: the lock holds all the same, only without its note
    return fd


def _holder(fd: int) -> str:
    try:
        note = json.loads(os.pread(fd, 4096, 0) or b"{}")
        return f"mrgear {note['command']} (pid {note['pid']}, since {note['since']})"
    except (OSError, ValueError, KeyError, TypeError):
        return "another process"


# ------------------------------------------------------------------ the swap

def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _recover(out: Path) -> None:
    """Under the lock: undo a swap that was cut between its renames, and remove temporaries of dead runs."""
    old = out.parent / f".{out.name}.old"
    if old.is_dir() and not out.exists():
        old.rename(out)  # the killed run never finished: the previous result is the last complete one
    elif old.is_dir():
        try:
            shutil.rmtree(old)  # a complete result is in place: the previous one can go
        except OSError as err:
            raise OutputError(f"{out}: cannot remove the previous result {old}: {err.strerror}") from None
    for tmp in out.parent.glob(f".{out.name}.tmp-*"):
        pid = tmp.name.removeprefix(f".{out.name}.tmp-").split("-", 1)[0]
        if pid.isdigit() and not _alive(int(pid)) and tmp.is_dir():
            shutil.rmtree(tmp, ignore_errors=True)


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextmanager
def _signals_held() -> Iterator[None]:
    """A stop (the CLI's SIGTERM or SIGINT handler asks :func:`hold_stop`) waits until the block is done: a rename
    pair or a clean-up is not cut halfway.  (Python runs signal handlers in the main thread whichever thread the
    signal reached, so blocking the signal in this thread would not do.)"""
    _state["holding"] += 1
    try:
        yield
    finally:
        _state["holding"] -= 1
    pending = _state["pending"]
    if pending is not None and not _state["holding"]:
        _state["pending"] = None
        raise pending


def _os_error(out: Path, err: OSError) -> OutputError:
    where = f"{err.filename}: " if err.filename else ""
    return OutputError(f"{out}: {where}{err.strerror or err}; nothing replaced (earlier results left untouched)")


def _manifest(tmp: Path) -> list[str]:
    """Every file and folder of a result (the marker included), relative to it."""
    return sorted([p.relative_to(tmp).as_posix() for p in tmp.rglob("*")] + [MARKER])


@contextmanager
def atomic_output_dir(out: str | Path) -> Iterator[Path]:
    """Yield a temporary directory that replaces ``out`` on success.

    Raises
    ------
    OutputError
        For an ``out`` mrgear may not replace (:func:`check_output`), or an
        operating-system error while writing (a full disk, a read-only
        directory): ``out`` is then left as it was.
    OutputBusyError
        If another process is writing ``out``.
    """
    out = Path(out)
    _check_place(out)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise _os_error(out, err) from None
    with output_lock(out):
        check_output(out)
        try:
            _recover(out)
            tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-{os.getpid()}-", dir=out.parent))
            os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp makes 0700; results follow the umask like any file
        except OSError as err:
            raise _os_error(out, err) from None
        try:
            yield tmp
            if termination_requested():
                raise Terminated()
            meta = dict(_run, written=datetime.now(timezone.utc).isoformat(timespec="seconds"), files=_manifest(tmp))
            (tmp / MARKER).write_text(json.dumps(meta, indent=2, sort_keys=True) + "\n")
            check_output(out)  # still ours after the work?
        except OSError as err:
            _remove(tmp)
            raise _os_error(out, err) from None
        except BaseException:
            _remove(tmp)
            raise
        _swap(tmp, out)


def _remove(tmp: Path) -> None:
    with _signals_held():
        shutil.rmtree(tmp, ignore_errors=True)


def _swap(tmp: Path, out: Path) -> None:
    old = out.parent / f".{out.name}.old"
    with _signals_held():
        try:
            if out.exists():
                out.rename(old)
            try:
                tmp.rename(out)
            except OSError:
                if old.exists() and not out.exists():
                    old.rename(out)
                raise
        except OSError as err:
            shutil.rmtree(tmp, ignore_errors=True)
            raise _os_error(out, err) from None
        _state["written"].append(out)
        shutil.rmtree(old, ignore_errors=True)  # if a kill cuts this short, the next writer removes the rest
