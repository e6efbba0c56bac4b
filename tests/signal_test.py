"""SIGTERM and SIGKILL: a stopped command leaves earlier results and no temporaries behind."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from mrgear.analysis.cli import main

ROOT = Path(__file__).resolve().parents[1]


def _tree(path: Path) -> dict[str, bytes]:
    return {str(p.relative_to(path)): p.read_bytes() for p in sorted(path.rglob("*")) if p.is_file()}


def _leftovers(parent: Path, name: str) -> list[Path]:
    return sorted(parent.glob(f".{name}.tmp-*")) + sorted(parent.glob(f".{name}.old"))


def test_sigterm_during_a_real_run_exits_143_and_keeps_the_earlier_result(tmp_path):
    out = tmp_path / "tune"
    assert main(["hysteresis", "--model", "quarter_car", "--cycles", "1", "--out", str(out)]) == 0
    before = _tree(out)
    proc = subprocess.Popen([sys.executable, "-m", "mrgear.analysis.cli", "tune", "--model", "quarter_car",
                             "--scenario", str(ROOT / "scenarios" / "bump.toml"), "--particles", "30", "--iterations", "1000", "--no-de",
                             "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=tmp_path)
    time.sleep(8.0)  # imports, compilation and the first PSO iterations
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    assert "mrgear tune: terminated; earlier results left untouched" in err
    assert "Traceback" not in err
    assert _tree(out) == before
    assert _leftovers(tmp_path, "tune") == []


def test_sigterm_while_writing_removes_the_temporary(tmp_path, monkeypatch, capsys):
    from mrgear.analysis import hysteresis

    out = tmp_path / "h"
    assert main(["hysteresis", "--model", "quarter_car", "--cycles", "1", "--out", str(out)]) == 0
    before = _tree(out)
    real_save = hysteresis.save

    def save_then_terminated(fig, path):
        real_save(fig, path)
        assert _leftovers(tmp_path, "h"), "the temporary exists while writing"
        os.kill(os.getpid(), signal.SIGTERM)  # the handler main() installed raises here

    monkeypatch.setattr(hysteresis, "save", save_then_terminated)
    assert main(["hysteresis", "--model", "quarter_car", "--cycles", "1", "--out", str(out)]) == 143
    assert "terminated; earlier results left untouched" in capsys.readouterr().err
    assert _tree(out) == before
    assert _leftovers(tmp_path, "h") == []


def test_temporaries_of_a_killed_run_are_removed_by_the_next(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()  # a pid that no longer runs: what a SIGKILLed mrgear leaves in its temporary's name
    stale = tmp_path / f".h.tmp-{dead.pid}-abc123"
    stale.mkdir()
    (stale / "half.csv").write_text("1,2\n")
    alive = tmp_path / f".h.tmp-{os.getpid()}-def456"  # a live run's temporary stays
    alive.mkdir()
    assert main(["hysteresis", "--model", "quarter_car", "--cycles", "1", "--out", str(tmp_path / "h")]) == 0
    assert not stale.exists() and alive.exists()
    assert (tmp_path / "h" / "mrgear.json").is_file()
