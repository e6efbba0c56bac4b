"""Bad input, the output side: a kill between the swap's renames, files of the user's, two writers, full and
read-only disks, outputs that are files.  Each case ends in one line (or recovers) and loses no complete result."""

from __future__ import annotations

import errno
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mrgear.analysis.cli import main
from mrgear.sim.errors import MrgearError

ROOT = Path(__file__).resolve().parent.parent
HYSTERESIS = ["hysteresis", "--model", "quarter_car", "--cycles", "1"]


def _tree(path: Path) -> dict[str, bytes]:
    return {str(p.relative_to(path)): p.read_bytes() for p in sorted(path.rglob("*")) if p.is_file()}


def _beside(out: Path) -> list[str]:
    """What lies beside ``out`` that is not ``out``: temporaries, a previous result, a lock."""
    return sorted(p.name for p in out.parent.iterdir() if p.name != out.name and p.name.startswith(f".{out.name}."))


def _one_error_line(capsys, command: str, *needles: str) -> str:
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith(f"mrgear {command}: error:"), err
    assert "Traceback" not in err and all(n in lines[0] for n in needles), (needles, err)
    return lines[0]


@pytest.fixture
def earlier(tmp_path, capsys):
    """A complete earlier result (hysteresis at the default voltages) and its files."""
    out = tmp_path / "h"
    assert main([*HYSTERESIS, "--out", str(out)]) == 0
    capsys.readouterr()
    return out, _tree(out)


# ------------------------------------------------------------------ a kill between the two renames of the swap

KILLED_SWAP = """
import os, pathlib, signal, sys
real = pathlib.Path.rename
when = sys.argv[1]
def rename(self, target):
    done = real(self, target)
    if (when == "between" and str(target).endswith(".old")) or (when == "after" and ".tmp-" in self.name):
        os.kill(os.getpid(), signal.SIGKILL)  # the swap cut short, as by SIGKILL or a power cut
    return done
pathlib.Path.rename = rename
from mrgear.analysis.cli import main
sys.exit(main(sys.argv[2:]))
"""


def _killed_swap(when: str, out: Path) -> None:
    proc = subprocess.run([sys.executable, "-c", KILLED_SWAP, when, *HYSTERESIS, "--voltages", "1", "--out", str(out)],
                          capture_output=True, text=True, cwd=out.parent)
    assert proc.returncode == -signal.SIGKILL, proc.stderr


@pytest.mark.subprocess  # a child killed mid-swap
def test_kill_between_the_renames_then_a_failing_rerun_keeps_the_previous_result(tmp_path, capsys, monkeypatch,
                                                                                 earlier):
    from mrgear.analysis import hysteresis

    out, before = earlier
    _killed_swap("between", out)
    assert not out.exists()  # what the kill leaves: the previous result in .h.old, the new one in a temporary
    assert _tree(tmp_path / ".h.old") == before and any(".h.tmp-" in n for n in _beside(out))
    # a rerun that fails before it writes touches nothing: the previous result stays where it is
    assert main([*HYSTERESIS, "--voltages", "0,6", "--out", str(out)]) == 1
    _one_error_line(capsys, "hysteresis", "--voltages")
    assert _tree(tmp_path / ".h.old") == before
    # a rerun that fails while it writes puts the previous result back first
    monkeypatch.setattr(hysteresis, "save", lambda fig, path: (_ for _ in ()).throw(MrgearError("no figure today")))
    assert main([*HYSTERESIS, "--voltages", "3", "--out", str(out)]) == 1
    _one_error_line(capsys, "hysteresis", "no figure today")
    assert _tree(out) == before and _beside(out) == []


@pytest.mark.subprocess  # a child killed mid-swap
def test_kill_after_the_renames_keeps_the_new_result(tmp_path, capsys, monkeypatch, earlier):
    from mrgear.analysis import hysteresis

    out, before = earlier
    _killed_swap("after", out)
    new = _tree(out)
    assert new != before and json.loads(new["mrgear.json"])["command"] == "hysteresis"
    assert new["peaks.csv"].decode().splitlines()[1].startswith("1,")  # the new result, at 1 V
    monkeypatch.setattr(hysteresis, "save", lambda fig, path: (_ for _ in ()).throw(MrgearError("no figure today")))
    assert main([*HYSTERESIS, "--out", str(out)]) == 1
    _one_error_line(capsys, "hysteresis")
    assert _tree(out) == new and _beside(out) == []  # the new result was complete: the previous one goes


# ------------------------------------------------------------------ files mrgear did not write

@pytest.mark.parametrize("mine", ["NOTES.txt", "analysis/plot.py"])
def test_a_users_file_in_a_result_directory_is_refused_and_kept(mine, capsys, earlier):
    """Decision: mrgear replaces a result directory as a whole, so a file of the user's in it is refused
    (named), never deleted and never carried over."""
    out, before = earlier
    (out / mine).parent.mkdir(exist_ok=True)
    (out / mine).write_text("my own notes")
    assert main([*HYSTERESIS, "--out", str(out)]) == 1
    pronoun = "it" if mine == "NOTES.txt" else "them"  # one file, or a folder and the file in it
    _one_error_line(capsys, "hysteresis", mine.split("/")[0], "not written by mrgear", f"move {pronoun} elsewhere first")
    assert (out / mine).read_text() == "my own notes"
    assert {k: v for k, v in _tree(out).items() if k != mine} == before and _beside(out) == []


def test_a_result_directory_lists_its_files(earlier):
    out, _ = earlier
    meta = json.loads((out / "mrgear.json").read_text())
    assert meta["files"] == sorted(p.relative_to(out).as_posix() for p in out.rglob("*"))


def test_a_result_of_an_older_mrgear_without_a_file_list_is_still_replaced(capsys, earlier):
    out, _ = earlier
    meta = json.loads((out / "mrgear.json").read_text())
    del meta["files"]
    (out / "mrgear.json").write_text(json.dumps(meta))
    (out / "extra.csv").write_text("1\n")
    assert main([*HYSTERESIS, "--out", str(out)]) == 0
    assert not (out / "extra.csv").exists() and "files" in json.loads((out / "mrgear.json").read_text())


# ------------------------------------------------------------------ two writers of one output

@pytest.mark.subprocess
def test_two_real_commands_on_one_out_the_second_is_busy(tmp_path, capsys, earlier):
    out, before = earlier
    first = subprocess.Popen([sys.executable, "-m", "mrgear.analysis.cli", "tune", "--model", "quarter_car",
                              "--scenario", str(ROOT / "scenarios" / "bump.toml"), "--particles", "30",
                              "--iterations", "1000", "--no-de", "--quiet", "--out", str(out)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    try:
        lock = tmp_path / ".h.lock"
        deadline = time.monotonic() + 120
        while not (lock.is_file() and lock.read_text()) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert first.poll() is None, first.communicate()
        assert main([*HYSTERESIS, "--out", str(out)]) == 1
        _one_error_line(capsys, "hysteresis", "busy", f"mrgear tune (pid {first.pid}", "wait for it to finish")
        assert main(["modal", "--model", "quarter_car", "--out", str(out)]) == 1
        _one_error_line(capsys, "modal", "busy", f"pid {first.pid}")
    finally:
        first.send_signal(signal.SIGTERM)
        _, err = first.communicate(timeout=120)
    assert first.returncode == 143, err
    assert _tree(out) == before and _beside(out) == []
    assert main([*HYSTERESIS, "--out", str(out)]) == 0  # the lock went with its holder


STRESS = """
import json, os, sys
from pathlib import Path
from mrgear.sim.atomic import OutputBusyError, atomic_output_dir, start_run
out, n = Path(sys.argv[1]), int(sys.argv[2])
start_run("stress")
ok = busy = 0
other = []
for i in range(n):
    try:
        with atomic_output_dir(out) as tmp:
            (tmp / "payload.txt").write_text(f"{os.getpid()} {i}")
            (tmp / "sub").mkdir()
            (tmp / "sub" / "again.txt").write_text(f"{os.getpid()} {i}")
        ok += 1
    except OutputBusyError:
        busy += 1
    except Exception as err:
        other.append(repr(err))
print(json.dumps({"ok": ok, "busy": busy, "other": other[:5], "n_other": len(other)}))
"""


@pytest.mark.subprocess
def test_3000_swaps_from_each_of_two_processes(tmp_path):
    """Issue 19: two processes swapping one output 3000 times each had 417 failures (ENOTEMPTY, FileNotFoundError,
    false refusals) and left 62 temporaries.  Now each swap either completes or is refused as busy."""
    out = tmp_path / "stress"
    n = 3000
    procs = [subprocess.Popen([sys.executable, "-c", STRESS, str(out), str(n)], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(2)]
    results = []
    for proc in procs:
        stdout, stderr = proc.communicate(timeout=600)
        assert proc.returncode == 0, stderr
        results.append(json.loads(stdout))
    assert all(r["n_other"] == 0 for r in results), results
    assert all(r["ok"] + r["busy"] == n and r["ok"] > 0 for r in results), results
    payload = (out / "payload.txt").read_text()
    assert (out / "sub" / "again.txt").read_text() == payload  # one complete result, never a mix
    assert json.loads((out / "mrgear.json").read_text())["files"] == ["mrgear.json", "payload.txt", "sub",
                                                                      "sub/again.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["stress"]  # no temporary, old result or lock left


# ------------------------------------------------------------------ disks that refuse

@pytest.mark.subprocess
def test_a_full_disk_while_writing_is_one_line_and_loses_nothing(tmp_path, capsys, monkeypatch, earlier):
    from mrgear.analysis import hysteresis

    out, before = earlier

    def full(path, header, rows):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))

    monkeypatch.setattr(hysteresis, "write_csv", full)
    assert main([*HYSTERESIS, "--out", str(out)]) == 1
    _one_error_line(capsys, "hysteresis", "No space left on device", "loops.csv", "earlier results left untouched")
    assert _tree(out) == before and _beside(out) == []


@pytest.fixture
def mount_point(tmp_path):
    """A directory to mount a tmpfs on (root only); unmounted afterwards."""
    point = tmp_path / "mnt"
    point.mkdir()
    mounted = []

    def mount(options: str) -> Path:
        proc = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(point)], capture_output=True)
        if proc.returncode != 0:
            pytest.skip(f"cannot mount a tmpfs here: {proc.stderr.decode().strip()}")
        mounted.append(point)
        return point

    yield mount
    for p in mounted:
        subprocess.run(["umount", str(p)], check=True)


def test_a_really_full_disk(mount_point, capsys):
    small = mount_point("size=96k")
    out = small / "m"
    assert main(["modal", "--model", "quarter_car", "--out", str(out)]) == 0  # about 40 kB: fits
    before = _tree(out)
    assert main([*HYSTERESIS, "--out", str(out)]) == 1  # about 300 kB of loops: does not
    _one_error_line(capsys, "hysteresis", "No space left on device")
    assert _tree(out) == before and sorted(p.name for p in small.iterdir()) == ["m"]


@pytest.mark.subprocess
def test_a_read_only_file_system(mount_point, capsys):
    read_only = mount_point("ro,size=64k")
    assert main([*HYSTERESIS, "--out", str(read_only / "h")]) == 1
    _one_error_line(capsys, "hysteresis", "Read-only file system")
    assert list(read_only.iterdir()) == []


def _chattr(flag: str, path: Path) -> None:
    proc = subprocess.run(["chattr", flag, str(path)], capture_output=True)
    if proc.returncode != 0:
        pytest.skip(f"chattr {flag} not possible here: {proc.stderr.decode().strip()}")


@pytest.mark.subprocess
@pytest.mark.parametrize("which", ["out", "parent"])
def test_an_immutable_out_or_parent(which, tmp_path, capsys, earlier):
    out, before = earlier
    target = out if which == "out" else tmp_path
    _chattr("+i", target)
    try:
        assert main([*HYSTERESIS, "--out", str(out)]) == 1
        _one_error_line(capsys, "hysteresis", "read-only or immutable" if which == "out" else "cannot write in")
    finally:
        subprocess.run(["chattr", "-i", str(target)], check=True)
    assert _tree(out) == before and _beside(out) == []


def test_a_read_only_out_for_a_user(tmp_path, capsys, earlier):
    if os.geteuid() == 0:
        pytest.skip("root writes into read-only directories")
    out, before = earlier
    out.chmod(0o555)
    try:
        assert main([*HYSTERESIS, "--out", str(out)]) == 1
        _one_error_line(capsys, "hysteresis", "read-only or immutable")
    finally:
        out.chmod(0o755)
    assert _tree(out) == before


# ------------------------------------------------------------------ outputs that are files, or not ours

def test_out_under_a_file_report_into_a_file_and_generated_a_file(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "FILE").write_text("mine")
    assert main([*HYSTERESIS, "--out", "FILE/sub"]) == 1
    _one_error_line(capsys, "hysteresis", "FILE is not a directory")
    assert main(["report", "--out", "FILE"]) == 1
    _one_error_line(capsys, "report", "FILE: not a directory")
    assert main(["--generated", "FILE", "modal", "--out", "m"]) == 2
    _one_error_line(capsys, "modal", "--generated FILE: not a directory")
    assert main([*HYSTERESIS, "--out", "."]) == 1
    _one_error_line(capsys, "hysteresis", "is the working directory")
    assert (tmp_path / "FILE").read_text() == "mine" and sorted(p.name for p in tmp_path.iterdir()) == ["FILE"]


def test_report_refuses_a_directory_named_report_md_and_a_section_that_is_not_utf8(tmp_path, capsys, earlier):
    results = tmp_path / "results"
    (results / "REPORT.md").mkdir(parents=True)
    assert main(["report", "--out", str(results)]) == 1
    _one_error_line(capsys, "report", "REPORT.md: exists and is not a file")
    (results / "REPORT.md").rmdir()
    (results / "modal").mkdir()
    (results / "modal" / "mrgear.json").write_text('{"command": "modal", "model": "quarter_car", "files": ["modal.md"]}')
    (results / "modal" / "modal.md").write_bytes(b"# modal \xff\xfe\n")
    assert main(["report", "--out", str(results)]) == 1
    _one_error_line(capsys, "report", "modal.md: not UTF-8 text (byte 8)")
    assert sorted(p.name for p in results.iterdir()) == ["modal"]


def test_a_hand_edited_generated_module_is_refused_naming_derive(tmp_path, capsys, monkeypatch):
    """Issue 19 item 2: `out[0, 0] = 4 * ms` gave 3.80 rad/s instead of 7.60, exit 0."""
    gen = tmp_path / "gen"
    model = tmp_path / "car.toml"
    model.write_text((ROOT / "derive/models/quarter_car.toml").read_text().replace('name = "quarter_car"', 'name = "car"'))
    common = ["--model", str(model), "--params", str(ROOT / "params/quarter_car.toml")]
    assert main(["--generated", str(gen), "derive", str(model)]) == 0
    assert main(["--generated", str(gen), "modal", *common, "--out", str(tmp_path / "m")]) == 0
    before = _tree(tmp_path / "m")
    module = gen / "car.py"
    module.write_text(module.read_text().replace("out[0, 0] = ms", "out[0, 0] = 4 * ms", 1))
    capsys.readouterr()
    for argv in (["modal", *common], ["modal", "--model", "car", "--params", str(ROOT / "params/quarter_car.toml")]):
        assert main(["--generated", str(gen), *argv, "--out", str(tmp_path / "m")]) == 1
        _one_error_line(capsys, "modal", "edited", f"mrgear --generated {gen} derive {model.name if argv[2] == 'car' else model}")
    assert _tree(tmp_path / "m") == before
    assert main(["--generated", str(gen), "derive", "--check", str(model)]) == 1
    _one_error_line(capsys, "derive", f"{module} was edited")
    assert main(["--generated", str(gen), "derive", str(model)]) == 0  # the command the message names mends it
    assert main(["--generated", str(gen), "derive", "--check", str(model)]) == 0
    assert capsys.readouterr().out.strip().endswith(f"{gen}: up to date")
    assert main(["--generated", str(gen), "modal", *common, "--out", str(tmp_path / "m")]) == 0
    assert _tree(tmp_path / "m")["frequencies.csv"] == before["frequencies.csv"]


def test_a_shipped_modules_edit_names_the_shipped_model(tmp_path, monkeypatch, capsys):
    """An edited module anywhere on the search path: the message names the model, --generated included."""
    from mrgear import generated

    gen = tmp_path / "gen"
    gen.mkdir()
    text = (ROOT / "generated" / "quarter_car.py").read_text()
    (gen / "quarter_car.py").write_text(text.replace("out[0, 0] = ms", "out[0, 0] = 4 * ms", 1))
    shutil.copy(ROOT / "generated" / "quarter_car_equations.md", gen)
    assert main(["--generated", str(gen), "modal", "--model", "quarter_car", "--out", str(tmp_path / "m")]) == 1
    _one_error_line(capsys, "modal", f"run `mrgear --generated {gen} derive quarter_car`")
    monkeypatch.setenv(generated.ENV, str(gen))
    with pytest.raises(generated.EditedModuleError, match="derive quarter_car"):
        generated.load("quarter_car")
