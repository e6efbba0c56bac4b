"""A vehicle written from scratch runs through every command, and nothing it writes is the paper's.

``tests/data/trainer4.toml`` is a 4-DOF trainer (airframe heave and pitch, nose up
positive, on a nose and a main gear with MR dampers) whose names share nothing with
the paper's aircraft.  Every command that applies to a ride model runs on it in
process; then every text file it wrote is searched for the paper's words and for
the paper's coordinates.
"""

import csv
import json
import re
from pathlib import Path

import numpy as np
import pytest

from mrgear.analysis.cli import main

pytestmark = pytest.mark.slow  # compiles its own kernels and runs every command (make check skips it)

DATA = Path(__file__).resolve().parent / "data"
MODEL, PARAMS, SCENARIO = DATA / "trainer4.toml", DATA / "trainer4_params.toml", DATA / "trainer4_bump.toml"

#: What no output of another model may say: the paper, its figure and table numbers, its aircraft's names.
PAPER_WORDS = re.compile(r"paper|Fig\. ?\d|Table \d|eqs? \(?\d|aircraft10|\btheta\b|\bbeta\b|\bxp1\b|\bxk1\b|\bxt1\b|"
                         r"pilot|rear_left|rear-left|\bfront\b", re.I)


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """Every command on the trainer, once for the module's tests: (results directory, stdout and stderr)."""
    tmp = tmp_path_factory.mktemp("trainer")
    mp = pytest.MonkeyPatch()
    mp.setenv("MRGEAR_GENERATED_DIR", str(tmp / "gen"))
    res = tmp / "results"
    common = ["--model", str(MODEL), "--params", str(PARAMS)]
    ride = common + ["--scenario", str(SCENARIO)]
    commands = [
        ["derive", str(MODEL)],
        ["modal", *common, "--out", str(res / "modal")],
        ["hysteresis", *common, "--voltages", "0,2", "--cycles", "2", "--out", str(res / "hysteresis")],
        ["simulate", *ride, "--controller", "fuzzy", "--out", str(res / "run-fuzzy")],
        ["tune", *ride, "--law", "fuzzy", "--particles", "10", "--iterations", "8", "--no-de", "--quiet",
         "--out", str(res / "tune-fuzzy")],
        ["tune", *ride, "--particles", "6", "--iterations", "3", "--no-de", "--quiet", "--out", str(res / "tune")],
        ["compare", *ride, "--gains", str(res / "tune" / "gains.toml"), "--controllers", "passive,pid,fuzzy,skyhook",
         "--out", str(res / "compare")],
        ["freq", *common, "--points", "3", "--sine-duration", "9", "--quiet", "--out", str(res / "freq")],
        ["sweep", *common, "--controllers", "passive,fuzzy", "--speeds", "10", "--runway-classes", "B", "--seeds", "1",
         "--duration", "2", "--vary", "m_air=1.2", "--quiet", "--out", str(res / "sweep")],
        ["bench", *ride, "--skip-reference", "--skip-first-command", "--batch-runs", "4", "--repeats", "1",
         "--drop-model", "none", "--out", str(res / "bench")],
        ["fmu", *common, "--out", str(res / "trainer4.fmu")],
        ["report", "--out", str(res)],
    ]
    outputs = []
    try:
        for argv in commands:
            outputs.append(run_ok_capture(argv))
    finally:
        mp.undo()
    return res, "\n".join(outputs)


def run_ok_capture(argv) -> str:
    """Run one command; return what it printed (stdout and stderr), failing on an error."""
    import contextlib
    import io

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    assert code == 0, (argv, err.getvalue())
    assert "Traceback" not in err.getvalue()
    return out.getvalue() + err.getvalue()


def text_files(res: Path):
    return [p for p in sorted(res.rglob("*")) if p.is_file() and p.suffix in (".md", ".csv", ".json", ".toml", ".txt")]


def test_no_output_mentions_the_paper_or_a_coordinate_the_trainer_lacks(results):
    res, printed = results
    files = text_files(res)
    assert len(files) > 40
    found = {str(p.relative_to(res)): m.group(0) for p in files if (m := PAPER_WORDS.search(p.read_text()))}
    assert found == {}
    assert PAPER_WORDS.search(printed) is None, PAPER_WORDS.search(printed)


def test_every_command_wrote_the_trainers_own_coordinates(results):
    res, _ = results
    assert [r["dominant"] for r in csv.DictReader(open(res / "modal" / "frequencies.csv"))][:2] == \
        ["airframe heave", "airframe pitch (nose up +)"]
    rows = list(csv.DictReader(open(res / "compare" / "metrics.csv")))
    assert {r["signal"] for r in rows} == {"sink", "nose_up"}
    forces = open(res / "compare" / "forces.csv").readline()
    for law in ("passive", "pid", "fuzzy", "skyhook"):  # every law's forces, passive included (issue 17 item 12)
        assert f"{law}_force_nose_mr" in forces and f"{law}_force_main_mr" in forces
    stepped = open(res / "freq" / "stepped_sine.csv").readline()
    assert "sink" in stepped and "nose_up" in stepped and "sink_acc" in stepped  # heave, pitch and the felt acc.
    summary = open(res / "sweep" / "summary.csv").readline().strip().split(",")
    assert "sink_acc_rms_mean" in summary and "nose_up_acc_rms_mean" in summary
    variations = {r["variation"] for r in csv.DictReader(open(res / "sweep" / "summary.csv"))}
    assert variations == {"", "m_air=1.2"}
    assert (res / "trainer4.fmu").stat().st_size > 1000
    report = (res / "REPORT.md").read_text()
    assert "trainer4" in report


def test_fuzzy_with_default_sizing_commands_a_voltage_that_varies(results):
    res, _ = results
    data = np.genfromtxt(res / "run-fuzzy" / "signals.csv", delimiter=",", names=True)
    for gear in ("nose_mr", "main_mr"):
        v = data[f"voltage_cmd_{gear}_V"]
        assert v.std() >= 0.1 * v.mean() > 0, gear
    law = json.loads((res / "run-fuzzy" / "metrics.json").read_text())["law"]
    assert law["nose_mr"]["x_scale"] > 0 and law["main_mr"]["v_scale"] > 0  # the sized scales, as used


def test_tuning_the_fuzzy_law_reaches_passive_or_better(results):
    res, _ = results
    summary = json.loads((res / "tune-fuzzy" / "tune.json").read_text())
    # better than passive with a voltage on (vmax = 0 everywhere would be passive itself, J = 1)
    assert summary["best_fitness"] < 1.0 and not summary["worse_than_passive"]
    assert max(summary["best"]["vmax_nose_mr"], summary["best"]["vmax_main_mr"]) > 0.1
    gains = (res / "tune-fuzzy" / "gains.toml").read_text()
    assert "[fuzzy.nose_mr]" in gains and "[fuzzy.main_mr]" in gains


def test_mrgear_json_records_the_gains_file_and_every_law_as_used(results):
    import hashlib

    res, _ = results
    meta = json.loads((res / "compare" / "mrgear.json").read_text())
    gains = res / "tune" / "gains.toml"
    assert meta["gains"] == str(gains) and meta["gains_sha256"] == hashlib.sha256(gains.read_bytes()).hexdigest()
    assert set(meta["laws"]) == {"passive", "pid", "fuzzy", "skyhook"}
    assert meta["laws"]["pid"]["gains_table"] == "[pid]" and "nose_mr" in meta["laws"]["pid"]
    assert meta["laws"]["skyhook"]["gains_table"] is None and meta["laws"]["skyhook"]["vmax"]["main_mr"] == 5.0


def test_a_rolling_model_compares_roll_when_one_side_is_driven(tmp_path):
    """On the paper's aircraft (which rolls), freq driven by one rear tire compares the roll too."""
    code = main(["freq", "--tires", "rear_right", "--points", "3", "--sine-duration", "9", "--quiet",
                 "--out", str(tmp_path / "freq")])
    assert code == 0
    header = open(tmp_path / "freq" / "stepped_sine.csv").readline().strip().split(",")
    assert any(h.startswith("beta") for h in header) and any(h.startswith("theta") for h in header)
    assert main(["freq", "--outputs", "beta,xp1_acc", "--points", "3", "--sine-duration", "9", "--quiet",
                 "--out", str(tmp_path / "chosen")]) == 0
    header = open(tmp_path / "chosen" / "stepped_sine.csv").readline().strip().split(",")
    assert sorted(h for h in header if not h.startswith(("frequency", "harmonic"))) == \
        ["beta_magnitude", "beta_phase_deg", "xp1_acc_magnitude", "xp1_acc_phase_deg"]
