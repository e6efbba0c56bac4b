"""A corpus of bad inputs through the CLI: each ends in one error line, never a traceback, and loses nothing.

Every case runs `main(argv)` in-process with ``--out`` (where the command has
one) pointing at an earlier run's results, which must stay byte-for-byte the same.
"""

import hashlib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mrgear.analysis.cli import main

ROOT = Path(__file__).resolve().parent.parent
PARAMS = (ROOT / "params" / "aircraft10.toml").read_text()
GAINS = (ROOT / "params" / "aircraft10.gains.toml").read_text()
SCENARIO = (ROOT / "scenarios" / "paper.toml").read_text()

#: (command, options) of every command that writes results; each takes --out
COMMANDS = {
    "modal": [], "hysteresis": [], "simulate": [], "compare": [], "tune": ["--particles", "2", "--iterations", "1"],
    "freq": ["--points", "2"], "sweep": ["--seeds", "1"], "bench": ["--skip-reference"],
}
NUMERIC_OPTIONS = {
    "simulate": ["--dt"], "hysteresis": ["--freq", "--amp", "--cycles", "--x0", "--voltages"],
    "freq": ["--fmin", "--fmax", "--amplitude", "--points", "--voltage", "--sine-duration"],
    "tune": ["--particles", "--iterations"], "sweep": ["--speeds", "--seeds", "--duration"],
    "modal": ["--damper-viscous"], "bench": ["--batch-runs", "--repeats"],
}
BAD_NUMBERS = ["nan", "inf", "-inf", "-1", "abc", ""]


def _param_file(edit):
    return ("params", PARAMS if edit is None else edit(PARAMS))


def _cases():
    cases = []
    for command, options in NUMERIC_OPTIONS.items():
        for option in options:
            for value in BAD_NUMBERS:
                if option in ("--x0",) and value == "-1":
                    continue  # a negative preload is a valid number
                cases.append((command, [option, value], None))
    files = {
        "params-missing-key": lambda t: t.replace("ks2 = 408000.0", ""),
        "params-unknown-key": lambda t: t.replace("ks2 = 408000.0", "ks2 = 408000.0\nks4 = 1.0"),
        "params-negative-mass": lambda t: t.replace("M = 22000.0", "M = -22000.0"),
        "params-zero-inertia": lambda t: t.replace("I_pitch = 100000.0", "I_pitch = 0.0"),
        "params-string": lambda t: t.replace("kt1 = 1590000.0", 'kt1 = "stiff"'),
        "params-nan": lambda t: t.replace("kt1 = 1590000.0", "kt1 = nan"),
        "params-inf": lambda t: t.replace("kt1 = 1590000.0", "kt1 = inf"),
        "params-bad-toml": lambda t: t + "\n[[[",
        "params-unknown-table": lambda t: t + "\n[extra]\nq = 1\n",
        "params-negative-damper": lambda t: t.replace("c0a = 784.0", "c0a = -784.0"),
        "params-zero-scaling": lambda t: t.replace("front = 8.0", "front = 0.0"),
    }
    for name, edit in files.items():
        for command in ("modal", "simulate", "compare"):
            cases.append((command, ["--params", "{params}"], ("params", edit(PARAMS))))
    for command in ("simulate", "compare", "sweep"):
        cases.append((command, ["--params", "{params}"], ("params", b"\xff\xfe not utf-8")))
    for option in ("--scenario", "--gains"):
        cases.append(("simulate", [option, "{params}"], ("params", b"\xff\xfe not utf-8")))
    gains = {
        "gains-missing-force": GAINS.replace("[pid.rear_right]", "[other]"),
        "gains-unknown-key": GAINS.replace("Kd = 80.0", "Kd = 80.0\nKf = 1.0"),
        "gains-negative": GAINS.replace("Kp = 75000.0", "Kp = -75000.0"),
        "gains-vmax-high": GAINS.replace("vmax = 0.76", "vmax = 50.0"),
        "gains-unknown-law": GAINS + "\n[magic]\nx = 1\n",
    }
    for name, text in gains.items():
        cases.append(("simulate", ["--controller", "pid", "--gains", "{params}"], ("params", text)))
    scenarios = {
        "scenario-negative-duration": SCENARIO.replace("duration = 8.0", "duration = -8.0"),
        "scenario-huge-duration": SCENARIO.replace("duration = 8.0", "duration = 1e7"),
        "scenario-onset-after-end": SCENARIO.replace("front_onset = 0.5", "front_onset = 9.0"),
        "scenario-unknown-key": SCENARIO.replace("amplitude = 0.005", "amplitude = 0.005\nphase = 1"),
        "scenario-aliased": SCENARIO.replace("frequency = 2.0", "frequency = 500.0"),
        "scenario-unknown-type": SCENARIO.replace('type = "paper"', 'type = "wavy"'),
        "scenario-bad-toml": SCENARIO + "\n= =\n",
        "scenario-zero-speed": SCENARIO.replace("taxi_speed = 10.0", "taxi_speed = 0.0"),
    }
    for name, text in scenarios.items():
        for command in ("simulate", "compare"):
            cases.append((command, ["--scenario", "{params}"], ("params", text)))
    for controller in ["magic", "constant:nan", "constant:-1", "constant:7", "constant:", "pid,pid"]:
        cases.append(("simulate", ["--controller", controller], None))
    for listing in ["", ",", "passive,magic", "passive,passive"]:
        cases.append(("compare", ["--controllers", listing], None))
    cases += [
        ("sweep", ["--speeds", "0"], None), ("sweep", ["--speeds", "-5"], None), ("sweep", ["--runway-classes", "Z"], None),
        ("sweep", ["--runway-classes", ""], None), ("sweep", ["--controllers", ""], None),
        ("sweep", ["--vary", "M=0"], None), ("sweep", ["--vary", "nosuch=2"], None),
        ("sweep", ["--scheduler", "tcp://127.0.0.1:9", "--speeds", "10", "--runway-classes", "A"], None),
        ("tune", ["--particles", "1"], None), ("tune", ["--law", "fuzzy"], None),
        ("freq", ["--fmin", "5", "--fmax", "1"], None), ("freq", ["--tires", "nose"], None),
        ("freq", ["--voltage", "-1"], None), ("freq", ["--sine-duration", "1"], None),
        ("hysteresis", ["--voltages", "-1,2"], None), ("hysteresis", ["--voltages", "0,6"], None),
        ("modal", ["--model", "nosuch"], None), ("modal", ["--model", "nosuch.toml"], None),
        ("simulate", ["--model", "quarter_car", "--controller", "pid", "--gains", str(ROOT / "params/aircraft10.gains.toml")], None),
    ]
    model = (ROOT / "derive" / "models" / "quarter_car.toml").read_text()
    attacks = ["__import__('os').system('touch /tmp/mrgear-pwned') or zs", "zs.__class__", "(lambda: zs)()",
               "[q for q in (zs,)][0]", "zs*zu", "zs + 1"]
    for attack in attacks:
        text = model + f'\n[[point]]\nname = "probe"\nexpr = "{attack}"\n'
        cases += [("derive", ["{params}"], ("params", text)), ("modal", ["--model", "{params}"], ("params", text))]
    cases += [("derive", ["{params}"], ("params", model.replace('stiffness = "ks"', 'stifness = "ks"'))),
              ("derive", ["{params}"], ("params", b"\xff not utf-8"))]
    for extreme in ("ks1 = 1e30", "mt2 = 1e-30"):  # once a frozen state that "succeeded"
        key = extreme.split()[0]
        cases.append(("simulate", ["--params", "{params}"],
                      ("params", "\n".join(extreme if line.startswith(key + " ") else line for line in PARAMS.splitlines()))))
    return cases


CASES = _cases()


def tree_digest(path: Path) -> str:
    h = hashlib.sha256()
    for p in sorted(path.rglob("*")):
        h.update(str(p.relative_to(path)).encode())
        if p.is_file():
            h.update(p.read_bytes())
    return h.hexdigest()


@pytest.fixture(scope="module")
def earlier(tmp_path_factory):
    """An earlier run's results: a hysteresis directory every bad case targets with --out."""
    out = tmp_path_factory.mktemp("earlier") / "results"
    assert main(["hysteresis", "--cycles", "1", "--out", str(out)]) == 0
    return out, tree_digest(out)


def check_bad(capsys, argv, earlier):
    out, digest = earlier
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse
        code = exc.code
    err = capsys.readouterr().err
    command = argv[0]
    assert code in (1, 2), (argv, code, err)
    assert "Traceback" not in err, (argv, err)
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith(f"mrgear {command}: error:"), (argv, err)
    assert tree_digest(out) == digest, argv


def test_the_corpus_is_large_and_covers_every_command():
    assert len(CASES) >= 100
    assert {c for c, _, _ in CASES} >= set(COMMANDS)


@pytest.mark.parametrize("command,options,file", CASES, ids=[f"{i}-{c}" for i, (c, _, _) in enumerate(CASES)])
def test_bad_input_is_one_error_line_and_loses_nothing(command, options, file, tmp_path, capsys, earlier):
    if file is not None:
        path = tmp_path / "input.toml"
        path.write_bytes(file[1] if isinstance(file[1], bytes) else file[1].encode())
        options = [str(path) if o == "{params}" else o for o in options]
    out = [] if command == "derive" else ["--out", str(earlier[0])]
    check_bad(capsys, [command, *options, *out], earlier)
    assert not Path("/tmp/mrgear-pwned").exists()


def test_out_that_is_a_file_or_a_foreign_directory_is_refused(tmp_path, capsys, earlier):
    regular = tmp_path / "notes.txt"
    regular.write_text("mine")
    foreign = tmp_path / "thesis"
    foreign.mkdir()
    (foreign / "chapter1.tex").write_text("mine too")
    for target in (regular, foreign, Path("/dev/null")):
        code = main(["hysteresis", "--cycles", "1", "--out", str(target)])
        err = capsys.readouterr().err
        assert code == 1 and err.startswith("mrgear hysteresis: error:") and "Traceback" not in err
    assert regular.read_text() == "mine" and (foreign / "chapter1.tex").read_text() == "mine too"
    assert Path("/dev/null").is_char_device()


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.one_of(st.floats(allow_nan=True, allow_infinity=True).filter(lambda v: not v > 0 or v != v),
                 st.text(max_size=12).filter(lambda s: s.strip() and not _is_positive_number(s))))
def test_hypothesis_bad_steps(capsys, earlier, value):
    text = value if isinstance(value, str) else repr(value)
    check_bad(capsys, ["simulate", "--dt", text, "--out", str(earlier[0])], earlier)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.text(alphabet=st.characters(blacklist_categories=("Cs",)), min_size=1, max_size=16)
       .filter(lambda s: s.strip() and s.strip() not in KNOWN_LAWS and not s.startswith("constant:")))
def test_hypothesis_bad_controller_names(capsys, earlier, name):
    check_bad(capsys, ["simulate", "--controller", name, "--out", str(earlier[0])], earlier)


KNOWN_LAWS = {"passive", "pid", "fuzzy", "skyhook", "skyhook-onoff", "skyhook-continuous", "groundhook", "hybrid",
              "lqr", "passive-on"}


def _is_positive_number(text: str) -> bool:
    try:
        return float(text) > 0
    except ValueError:
        return False
