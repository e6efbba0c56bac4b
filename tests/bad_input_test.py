"""A corpus of bad inputs through the CLI: each ends in one error line, never a traceback, and loses nothing.

Every case runs `main(argv)` in-process with ``--out`` (where the command has
one) pointing at an earlier run's results, which must stay byte-for-byte the same.
"""

import hashlib
import json
import re
from pathlib import Path

import numpy as np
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
#: what a hostile description tries to run (the corpus checks that the file never appears)
ATTACK = "import os; os.system('touch /tmp/mrgear-pwned')"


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
        "scenario-unknown-type": SCENARIO.replace('type = "paper"', 'type = "wavy"'),
        "scenario-bad-toml": SCENARIO + "\n= =\n",
        "scenario-zero-speed": SCENARIO.replace("taxi_speed = 10.0", "taxi_speed = 0.0"),
    }
    for name, text in scenarios.items():
        for command in ("simulate", "compare"):
            cases.append((command, ["--scenario", "{params}"], ("params", text)))
    # a 500 Hz runway: the default step follows it (1 ms halved to 0.125 ms); a step given that cannot is refused
    aliased = SCENARIO.replace("frequency = 2.0", "frequency = 500.0")
    cases.append(("simulate", ["--scenario", "{params}", "--dt", "0.001"], ("params", aliased)))
    for controller in ["magic", "constant:nan", "constant:-1", "constant:7", "constant:", "pid,pid"]:
        cases.append(("simulate", ["--controller", controller], None))
    for listing in ["", ",", "passive,magic", "passive,passive"]:
        cases.append(("compare", ["--controllers", listing], None))
    cases += [
        ("sweep", ["--speeds", "0"], None), ("sweep", ["--speeds", "-5"], None), ("sweep", ["--runway-classes", "Z"], None),
        ("sweep", ["--runway-classes", ""], None), ("sweep", ["--controllers", ""], None),
        ("sweep", ["--vary", "M=0"], None), ("sweep", ["--vary", "nosuch=2"], None),
        ("sweep", ["--scheduler", "tcp://127.0.0.1:9", "--speeds", "10", "--runway-classes", "A"], None),
        ("tune", ["--particles", "1"], None), ("tune", ["--law", "skyhook"], None),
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


def _second_round():
    """Issue 19: hostile expressions, parameter kinds, strings, scenario types, steps beyond memory, seeds.

    (command, options, file, what the one error line must say)
    """
    cases = []
    model = (ROOT / "derive" / "models" / "quarter_car.toml").read_text().replace('name = "quarter_car"', 'name = "qc19"')
    # expressions that ran for ever, overflowed or gave complex numbers: refused naming the element and the term
    for expr, term in [("zs*10**10**10", "'10 ** 10 ** 10': the exponent 10000000000"),
                       ("9**9**9", "'9 ** 9 ** 9': the exponent 387420489"), ("2**100000", "'2 ** 100000': the exponent 100000"),
                       ("zs*exp(1000)", "'exp(1000)' = 1.97E+434"), ("sqrt(-1)*zs", "'sqrt(-1)' is not a real number"),
                       ("zs/0", "'zs / 0' is not finite"), ("zs*1e309", "'1e309' is not finite"),
                       ("-" * 1990 + "zs", "nested 1991 deep"), ("zs*exp(exp(exp(10)))", "'exp(exp(10))' ="),
                       ("zs*(ks+cs+kt+ct)**16", "'zs*(ks+cs+kt+ct)**16' expands to 969 terms"),
                       ("zs*ks**ms", "'ks ** ms': the exponent ms is not a number"),
                       ("zs*(ks**16)**16", "'(ks ** 16) ** 16' has the power 256")]:
        text = model + f'\n[[point]]\nname = "probe"\nexpr = "{expr}"\n'
        for command, options in (("derive", ["{params}"]), ("modal", ["--model", "{params}"])):
            cases.append((command, options, ("params", text), f"[[point]] 'probe': expr: {term}"))
    # a parameter of the wrong kind, an element from an endpoint to itself, a shipped model's name
    drop = (ROOT / "derive" / "models" / "droprig.toml").read_text().replace('name = "droprig"', 'name = "dr19"')
    edits = [(model, 'inertia = "ms"', 'inertia = "ks"', "inertia = 'ks' is a parameter of kind 'stiffness'"),
             (model, 'stiffness = "ks"', 'stiffness = "ms"', "stiffness = 'ms' is a parameter of kind 'mass'"),
             (model, 'damping = "cs"', 'damping = "kt"', "damping = 'kt' is a parameter of kind 'stiffness'"),
             (model, 'stiffness = "ks"\nbetween = ["zs", "zu"]', 'stiffness = "ks"\nbetween = ["zs", "zs"]',
              "[[spring]] 'suspension': between = ['zs', 'zs']: an element from an endpoint to itself"),
             (model, 'damping = "cs"\nbetween = ["zs", "zu"]', 'damping = "cs"\nbetween = ["zu", "zu"]',
              "[[damper]] 'suspension': between = ['zu', 'zu']"),
             (model, 'bottom = "zu"', 'bottom = "zs"', "[[force]] 'mr': top = bottom = 'zs'"),
             (drop, 'acceleration = "g"', 'acceleration = "m1"', "[gravity] acceleration = 'm1' is a parameter of kind 'mass'"),
             (drop, 'lift_factor = "L"', 'lift_factor = "m2"', "[gravity] lift_factor = 'm2' is a parameter of kind 'mass'"),
             (model, 'name = "qc19"', 'name = "quarter_car"', "[model] name = 'quarter_car' is the name of a shipped model")]
    # strings that would not stay data in the generated module, the figures or the Markdown
    edits += [(model, 'title = "2-DOF quarter car with an MR damper"', 'title = "a\\nb"', "title = 'a\\nb': control character"),
              (model, 'label = "body"', 'label = "b\\u001bdy"', "label = 'b\\x1bdy': control character"),
              (model, 'unit = "N/m"', 'unit = "N/m\\u2028"', "unit = 'N/m\\u2028': control character"),
              (model, 'label = "wheel"', 'label = "$w$"', "label = '$w$': '$' is not allowed in plain text"),
              (model, 'latex = "z_s"', 'latex = "z$$ <b>"', "latex = 'z$$ <b>': only letters, digits"),
              (model, 'group = "body"', 'group = "body.mass"', "group = 'body.mass': a group is a table name"),
              (model, 'title = "2-DOF quarter car with an MR damper"',
               f'title = """x\\"\\"\\"\n{ATTACK}\n\\"\\"\\""""', "[model]: title = 'x\"\"\"\\nimport os"),
              (model, 'description = "sprung (body) mass"', f'description = "\\n{ATTACK}"',
               "[[parameter]] 'ms': description = \"\\nimport os")]
    for text, old, new, message in edits:
        assert old in text, old
        edited = text.replace(old, new, 1)
        cases += [("derive", ["{params}"], ("params", edited), message),
                  ("modal", ["--model", "{params}"], ("params", edited), message)]
    # scenario files of the wrong TOML types, and an ISO 8608 runway that would be all zero or beyond memory
    rough = (ROOT / "scenarios" / "rough_c.toml").read_text()
    tires = "[scenario]\nduration = 2.0\ntaxi_speed = 10.0\n"
    for text, message in [
            ("scenario = 5\n[runway]" + SCENARIO.split("[runway]")[1], "[scenario] must be a table, got 5"),
            ("runway = 3\n" + SCENARIO.split("[runway]")[0], "[runway] must be a table, got 3"),
            (SCENARIO.replace('name = "paper"', "name = 5"), "[scenario] name = 5: must be a string"),
            (SCENARIO.replace('name = "paper"', 'name = "a\\nb"'), "name = 'a\\nb': control character"),
            (SCENARIO.replace('name = "paper"', 'name = "$x$"'), "'$' is not allowed in a name"),
            (SCENARIO.replace('description = "10 m/s taxi over a 5 mm, 2 Hz sinusoidal disturbance met obliquely"',
                              'description = ["10"]'), "description = ['10']: must be a string"),
            (tires + '[[tire]]\ncomponents = ["sine"]\n' * 3, "[tire 1] components must be an array of tables, got ['sine']"),
            ("tire = 5\n" + tires, "[[tire]] must be an array of tables, got 5"),
            (tires + "[[tire]]\ncomponents = 5\n" * 3, "[tire 1] components must be an array of tables, got 5"),
            (rough.replace("seed = 1", "seed = -1"), "seed = -1: must be >= 0"),
            (rough.replace("seed = 1", "seed = 1.5"), "seed = 1.5: must be a whole number"),
            (rough.replace("seed = 1", 'seed = "1"'), "seed = '1': must be a whole number"),
            (rough.replace('class = "C"', 'class = ["C"]'), "class = ['C']: unknown ISO 8608 class"),
            (rough.replace("seed = 1", "seed = 1\ncomponents = 0.5"), "components = 0.5: must be a whole number"),
            (rough.replace("seed = 1", "seed = 1\ncomponents = 0"), "components = 0: must be in [1, 4000]"),
            (rough.replace("seed = 1", "seed = 1\ncomponents = 1e9"), "components = 1000000000.0: must be a whole number"),
            (rough.replace("seed = 1", "seed = 1\ncomponents = 100000000"), "components = 100000000: must be in [1, 4000]"),
            (rough.replace('nose_track = "left"', "nose_track = 1"), "nose_track = 1: must be a string"),
            ("event = 2\n" + rough.split("[[event]]")[0], "[[event]] must be an array of tables, got 2"),
            (rough.replace('type = "bump"', "type = 7"), "type = 7: unknown (bump, pothole, step)")]:
        cases.append(("simulate", ["--scenario", "{params}"], ("params", text), message))
    # parameter and gains files of the wrong TOML types
    no_damper_table = "mr_damper = 5\n" + PARAMS.split("[mr_damper]")[0] + "[gear_force_scaling]" + PARAMS.split("[gear_force_scaling]")[1]
    for text, message in [(no_damper_table, "[mr_damper] must be a table"),
                          (PARAMS.replace("front = 8.0", "front = [8.0]"), "front = [8.0]: not a number"),
                          (PARAMS.replace("M = 22000.0", 'M = "heavy"'), "M = 'heavy': not a number")]:
        cases.append(("simulate", ["--params", "{params}"], ("params", text), message))
    for text, message in [(GAINS.replace("Kp = 75000.0", "Kp = [75000.0]", 1), "Kp = [75000.0]: not a finite number"),
                          ("skyhook = 5\n" + GAINS, "skyhook must be a table [skyhook]"),
                          (GAINS.replace("Kp = 75000.0", 'Kp = "fast"', 1), "Kp = 'fast': not a finite number")]:
        cases.append(("simulate", ["--controller", "pid", "--gains", "{params}"], ("params", text), message))
    # steps a loop would need beyond memory; a damper the frequency response cannot integrate
    beta = "\n".join("beta = 1e30" if line.startswith("beta ") else line for line in PARAMS.splitlines())
    cases += [("hysteresis", ["--freq", "1e-6"], None, "needs 9.5e+08 integration steps for 5 cycle(s)"),
              ("hysteresis", ["--amp", "1e6"], None, "from the Bouc-Wen z equation"),
              ("hysteresis", ["--freq", "1e-3", "--cycles", "100"], None, "from the voltage filter eta"),
              ("freq", ["--points", "2", "--params", "{params}"], ("params", beta), "integration steps")]
    # drops that cannot give an impact, or would run for hours; attitudes a model cannot take; a step the
    # reference solver would ignore; a gain whose commanded force squares beyond a float (once inf in metrics.json)
    cases += [("droptest", ["--sink", "0"], None, "sink 0 m/s from clearance 0 m is no drop"),
              ("droptest", ["--tune", "--sink", "0", "--particles", "2", "--iterations", "1"], None, "is no drop"),
              ("droptest", ["--clearance", "1e6"], None, "no tire touched the ground in 1 s"),
              ("droptest", ["--duration", "1e-6"], None, "shorter than two record intervals"),
              ("droptest", ["--dt", "1e-9"], None, "needs 1e+09 integration steps per run"),
              ("touchdown", ["--clearance", "1000"], None, "no tire touched the ground"),
              ("touchdown", ["--duration", "0.00001"], None, "shorter than two record intervals"),
              ("touchdown", ["--model", "droprig", "--nose-up", "3"], None, "has no pitch coordinate"),
              ("touchdown", ["--model", "droprig", "--nose-up", "0", "--roll", "2"], None, "has no roll coordinate"),
              ("simulate", ["--solver", "reference", "--dt", "0.3"], None, "the reference solver (Radau) chooses"),
              ("simulate", ["--dt", "1e-9"], None, "integration steps per run"),
              ("tune", ["--model", "droprig"], None, "has no MR element (kind mr_damper or mr_strut)"),
              ("droptest", ["--model", "droprig", "--controllers", "constant:5"], None,
               "law 'constant:5' cannot run on model 'droprig'"),
              ("tune", ["--model", "droprig", "--law", "hybrid"], None, "has no MR element")]
    # negative seeds
    cases += [("tune", ["--seed", "-1"], None, "--seed: expected an integer >= 0, got -1"),
              ("droptest", ["--tune", "--seed", "-1"], None, "--seed: expected an integer >= 0"),
              ("touchdown", ["--tune", "--seed", "-5"], None, "--seed: expected an integer >= 0"),
              ("tune", ["--seed", "1.5"], None, "--seed: expected an integer, got '1.5'")]
    return cases


#: (command, options, file, text the error must hold or None) of every case
CASES = [(c, o, f, None) for c, o, f in _cases()] + _second_round()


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


_NOT_FINITE = re.compile(rb"(?i)(?<![a-z_])-?(nan|inf|infinity)(?![a-z_])")


def not_finite_files(root: Path) -> list[str]:
    """Text files under ``root`` that hold a NaN or an infinity."""
    return [str(p) for p in root.rglob("*") if p.suffix in (".csv", ".json", ".md", ".toml") and
            _NOT_FINITE.search(p.read_bytes())]


def check_bad(capsys, argv, earlier, expected=None):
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
    assert expected is None or expected in lines[0], (expected, lines[0])
    assert tree_digest(out) == digest, argv
    assert sorted(p.name for p in out.parent.iterdir()) == [out.name], "nothing left beside it (temporaries, locks)"
    assert not_finite_files(out.parent) == []


def test_the_corpus_is_large_and_covers_every_command():
    assert len(CASES) >= 300
    assert {c for c, *_ in CASES} >= set(COMMANDS)


def _needs_a_run(command: str, options: list[str]) -> bool:
    """Cases refused only after a run (a drop that never touches, a response that cannot integrate) or a
    connection attempt (a Dask scheduler that is not there): seconds each."""
    return ((command in ("droptest", "touchdown") and "--clearance" in options)
            or (command == "freq" and "--params" in options) or "--scheduler" in options)


def _lanes(cases) -> list:
    """The corpus as pytest params: the fast lane (make check) keeps the first case of each kind (command,
    option names, with or without a file), those refused in parsing or loading; every other case is slow."""
    seen, params = set(), []
    for i, (command, options, file, expected) in enumerate(cases):
        kind = (command, tuple(o for o in options if o.startswith("--")), file is not None)
        fast = kind not in seen and not _needs_a_run(command, options)
        seen.add(kind)
        params.append(pytest.param(command, options, file, expected, id=f"{i}-{command}",
                                   marks=() if fast else pytest.mark.slow))
    return params


@pytest.mark.parametrize("command,options,file,expected", _lanes(CASES))
def test_bad_input_is_one_error_line_and_loses_nothing(command, options, file, expected, tmp_path, capsys, earlier,
                                                       monkeypatch):
    monkeypatch.setenv("MRGEAR_GENERATED_DIR", str(tmp_path / "gen"))  # a case's derive never writes the checkout's
    if file is not None:
        path = tmp_path / "input.toml"
        path.write_bytes(file[1] if isinstance(file[1], bytes) else file[1].encode())
        options = [str(path) if o == "{params}" else o for o in options]
    out = [] if command == "derive" else ["--out", str(earlier[0])]
    check_bad(capsys, [command, *options, *out], earlier, expected)
    assert not Path("/tmp/mrgear-pwned").exists()
    assert not (tmp_path / "gen").exists() or not list((tmp_path / "gen").iterdir()), "a refused model was written"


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


@pytest.mark.slow  # 40 examples through main(); the corpus's --dt cases are in the fast lane
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.one_of(st.floats(allow_nan=True, allow_infinity=True).filter(lambda v: not v > 0 or v != v),
                 st.text(max_size=12).filter(lambda s: s.strip() and not _is_positive_number(s))))
def test_hypothesis_bad_steps(capsys, earlier, value):
    text = value if isinstance(value, str) else repr(value)
    check_bad(capsys, ["simulate", "--dt", text, "--out", str(earlier[0])], earlier)


@pytest.mark.slow  # 40 examples through main(); the corpus's --controller cases are in the fast lane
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


@pytest.mark.slow  # two cycles at 0.01 Hz, and Radau at rtol 1e-10 beside them
def test_a_slow_stroke_now_gives_the_right_loop(tmp_path, capsys):
    """`--freq 0.01` diverged (4000 steps a cycle gave the voltage filter eta dt = 4.75, beyond RK4's reach): the
    steps now resolve the damper's own rates.  The loop's peak forces agree with scipy's Radau on eqs 1-6."""
    import csv

    from scipy.integrate import solve_ivp

    from mrgear.sim.parameters import load_parameters

    freq, amp, cycles = 0.01, 0.005, 2
    assert main(["hysteresis", "--freq", str(freq), "--cycles", str(cycles), "--voltages", "0", "--out",
                 str(tmp_path / "slow")]) == 0
    capsys.readouterr()
    row = list(csv.DictReader(open(tmp_path / "slow" / "peaks.csv")))[0]
    d = load_parameters().damper  # at 0 V from u = 0 the filtered voltage stays 0
    w = 2 * np.pi * freq

    def force_and_rates(t, state):
        y, z = state
        x, xd = amp * np.sin(w * t), amp * w * np.cos(w * t)
        ydot = (d.alpha_a * z + d.c0a * xd + d.k0 * (x - y)) / (d.c0a + d.c1a)
        rel = xd - ydot
        zdot = -d.gamma * abs(rel) * abs(z) ** (d.n - 1) * z - d.beta * rel * abs(z) ** d.n + d.A * rel
        return d.c1a * ydot + d.k1 * (x - d.x0), (ydot, zdot)

    t = np.linspace((cycles - 1) / freq, cycles / freq, 20001)
    sol = solve_ivp(lambda t, s: force_and_rates(t, s)[1], (0, cycles / freq), [0.0, 0.0], method="Radau",
                    rtol=1e-10, atol=1e-14, t_eval=t)
    force = np.array([force_and_rates(ti, si)[0] for ti, si in zip(sol.t, sol.y.T)])
    assert float(row["f_max_N"]) == pytest.approx(force.max(), rel=1e-3)
    assert float(row["f_min_N"]) == pytest.approx(force.min(), rel=1e-3)


def test_functions_of_parameters_in_a_position_are_generated_with_math(tmp_path, monkeypatch):
    """sqrt of a parameter was printed as math.sqrt in a module that never imported math."""
    from mrgear import generated
    from mrgear.derive.codegen import generate

    text = (ROOT / "derive" / "models" / "quarter_car.toml").read_text().replace('name = "quarter_car"', 'name = "qpos"')
    text = text.replace('name = "zr"', 'name = "zr"\nposition = "sqrt(ks)/100 + exp(2)"')
    path = tmp_path / "qpos.toml"
    path.write_text(text)
    generate(path, tmp_path / "gen")
    monkeypatch.setenv(generated.ENV, str(tmp_path / "gen"))
    module = generated.load("qpos")
    position = module.input_position_matrix({"ks": 16000.0})
    assert position[0, 0] == pytest.approx(16000.0 ** 0.5 / 100 + 2.718281828459045 ** 2, rel=1e-12)


def test_a_huge_gain_gives_a_finite_result(tmp_path, capsys):
    """Kp = 1e300 saturates the valve (a correct run); its commanded force ~1e300 N once squared to inf in the RMS
    of metrics.json (a traceback).  Now every number written is finite and the voltage is the law's maximum."""
    gains = (ROOT / "params" / "quarter_car.gains.toml").read_text()
    assert "Kp = " in gains
    huge = re.sub(r"Kp = [0-9.e+]+", "Kp = 1e300", gains)
    (tmp_path / "g.toml").write_text(huge)
    scenario = (ROOT / "scenarios" / "bump.toml").read_text().replace("duration = 5.0", "duration = 1.0")
    (tmp_path / "s.toml").write_text(scenario)
    out = tmp_path / "run"
    assert main(["simulate", "--model", "quarter_car", "--controller", "pid", "--gains", str(tmp_path / "g.toml"),
                 "--scenario", str(tmp_path / "s.toml"), "--out", str(out)]) == 0
    assert not not_finite_files(out)
    metrics = json.loads((out / "metrics.json").read_text())["metrics"]
    desired = [k for k in metrics if k.startswith("force_desired_")]
    assert desired and max(metrics[k]["peak"] for k in desired) > 1e250
    assert all(np.isfinite(m["rms"]) for m in metrics.values())
