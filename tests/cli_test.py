"""The command line: clean one-line errors, and commands that write what they say."""

import pytest

from mrgear.analysis.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    return code, capsys.readouterr()


@pytest.mark.parametrize("argv,message", [
    (["freq", "--fmin", "5", "--fmax", "1"], "--fmin 5.0 must be below --fmax 1.0"),
    (["simulate", "--controller", "constant:abc"], "constant:V needs a voltage"),
    (["simulate", "--controller", "magic"], "unknown controller 'magic'"),
    (["sweep", "--runway-classes", "Z"], "unknown runway class"),
    (["sweep", "--vary", "mass=1.1"], "unknown parameter 'mass'"),
    (["sweep", "--vary", "M=heavy"], "factors must be numbers"),
    (["modal", "--model", "nosuch"], "no generated model 'nosuch'"),
    (["derive", "nosuch"], "no model description 'nosuch'"),
])
def test_bad_input_is_one_line(capsys, argv, message):
    code, out = run(capsys, *argv)
    assert code == 1
    assert message in out.err and "Traceback" not in out.err
    assert len(out.err.strip().splitlines()) == 1


def test_bad_parameter_file_names_file_and_key(tmp_path, capsys):
    bad = tmp_path / "p.toml"
    from mrgear.sim.parameters import default_parameter_file
    bad.write_text(default_parameter_file("aircraft10").read_text().replace("ks2 = 408000.0", "ks2 = -1.0"))
    code, out = run(capsys, "modal", "--params", str(bad), "--out", str(tmp_path / "m"))
    assert code == 1 and str(bad) in out.err and "ks2 = -1.0" in out.err
    assert not (tmp_path / "m").exists()


def test_derive_check_passes(capsys):
    code, out = run(capsys, "derive", "--check")
    assert code == 0 and "up to date" in out.out


def test_simulate_and_hysteresis_write_results(tmp_path, capsys):
    assert run(capsys, "simulate", "--controller", "fuzzy", "--out", str(tmp_path / "run"))[0] == 0
    assert (tmp_path / "run" / "signals.csv").is_file() and (tmp_path / "run" / "metrics.json").is_file()
    assert run(capsys, "hysteresis", "--voltages", "0,1", "--out", str(tmp_path / "h"))[0] == 0
    assert (tmp_path / "h" / "peaks.csv").read_text().startswith("voltage_V,freq_hz,amp_m,x0_m,f_max_N,f_min_N")


def test_failed_command_keeps_earlier_results(tmp_path, capsys, monkeypatch):
    out = tmp_path / "h"
    assert run(capsys, "hysteresis", "--out", str(out))[0] == 0
    before = (out / "peaks.csv").read_text()
    from mrgear.analysis import hysteresis

    def broken(*a, **k):
        raise RuntimeError("disk full halfway")
    monkeypatch.setattr(hysteresis, "write_csv", broken)
    with pytest.raises(RuntimeError):
        main(["hysteresis", "--voltages", "0,3", "--out", str(out)])
    assert (out / "peaks.csv").read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["h"]


# ------------------------------------------------------------------ messages: logging, --quiet, --verbose

from pathlib import Path  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def _fast_runway(tmp_path) -> Path:
    """The paper's scenario with 500 Hz content: the default step is halved to 0.25 ms for the quarter car (an info message)."""
    text = (ROOT / "scenarios" / "paper.toml").read_text().replace("frequency = 2.0", "frequency = 500.0")
    path = tmp_path / "fast.toml"
    path.write_text(text.replace("duration = 8.0", "duration = 1.0"))
    return path


def test_verbose_adds_debug_lines_and_quiet_keeps_only_warnings(tmp_path, capsys):
    common = ["simulate", "--model", "quarter_car", "--scenario", str(_fast_runway(tmp_path))]
    code, out = run(capsys, *common, "--out", str(tmp_path / "a"))
    info = "mrgear: step 0.00025 s instead of 0.001 s: the runway's fastest content needs 8 steps per cycle"
    assert code == 0 and out.err.splitlines() == [info]  # default: info, no debug
    assert "wrote" in out.out and "mrgear:" not in out.out  # the command's own lines stay on stdout
    code, out = run(capsys, *common, "--verbose", "--out", str(tmp_path / "b"))
    lines = out.err.splitlines()
    assert code == 0 and info in lines
    assert "mrgear: simulate quarter_car: passive on paper, 1 s at dt 0.00025 s" in lines
    code, out = run(capsys, *common, "--quiet", "--out", str(tmp_path / "c"))
    assert code == 0 and out.err == "" and "wrote" in out.out
    # the results do not depend on how much was said
    assert (tmp_path / "a" / "signals.csv").read_text() == (tmp_path / "c" / "signals.csv").read_text()


def test_quiet_and_verbose_together_is_a_malformed_option(capsys):
    with pytest.raises(SystemExit) as stop:  # argparse's exit, as for every malformed option
        main(["modal", "--quiet", "--verbose"])
    out = capsys.readouterr()
    assert stop.value.code == 2 and out.err.strip().splitlines() == [
        "mrgear modal: error: argument --verbose: not allowed with argument --quiet (see mrgear modal --help)"]


def _commands() -> dict:
    """Every `mrgear` command's name and its parser."""
    import argparse

    from mrgear.analysis.cli import build_parser

    return next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)).choices


def test_every_command_takes_quiet_and_verbose():
    for name, command in _commands().items():
        assert {"--quiet", "--verbose"} <= set(command._option_string_actions), name


def test_help_of_mrgear_and_of_every_command_prints_and_exits_0(capsys):
    """`mrgear --help` (a newcomer's first command, and where every usage error points) and each command's
    --help: argparse %-formats every help text, so a bare "%" in one had made `mrgear --help` a traceback."""
    with pytest.raises(SystemExit) as stop:
        main(["--help"])
    assert stop.value.code == 0
    listing = capsys.readouterr().out
    for name in _commands():
        assert name in listing, name
        with pytest.raises(SystemExit) as stop:
            main([name, "--help"])
        assert stop.value.code == 0, name
        assert capsys.readouterr().out.startswith(f"usage: mrgear {name}"), name


def test_a_warning_is_one_plain_line_and_the_handler_goes_with_the_command(capsys, monkeypatch):
    import logging

    from mrgear.analysis.cli import model as group

    def warn(args):
        logging.getLogger("mrgear.analysis.tune").warning("the best gains found give J = 1.2 > 1:\n worse")
    monkeypatch.setattr(group, "cmd_derive", warn)
    code, out = run(capsys, "derive")
    assert code == 0 and out.err == "mrgear: warning: the best gains found give J = 1.2 > 1: worse\n"
    assert [type(h) for h in logging.getLogger("mrgear").handlers] == [logging.NullHandler]


def test_the_api_prints_nothing(tmp_path):
    """Importing mrgear and running it says nothing unless the program configures logging (a NullHandler)."""
    import subprocess
    import sys

    script = (f"import logging, mrgear\n"
              f"run = mrgear.load_model('quarter_car').simulate({str(_fast_runway(tmp_path))!r})\n"
              f"logging.getLogger('mrgear.analysis.tune').warning('not shown')\n"
              f"assert run.t[-1] > 0.9\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout == "" and done.stderr == ""
    shown = subprocess.run([sys.executable, "-c", "import logging; logging.basicConfig(level=logging.INFO)\n" + script],
                           capture_output=True, text=True, cwd=tmp_path)
    assert "step 0.00025 s instead of 0.001 s" in shown.stderr and "not shown" in shown.stderr


def test_the_process_entry_exits_with_mains_code_and_tunes_only_its_own_process(monkeypatch):
    """run() (the console script) exits with main()'s code; main() itself leaves the collector alone."""
    import gc
    import importlib

    cli_main = importlib.import_module("mrgear.analysis.cli.main")  # the module (the package's `main` is the function)
    before = gc.get_threshold()
    monkeypatch.setattr(cli_main, "main", lambda: 3)
    try:
        with pytest.raises(SystemExit) as stop:
            cli_main.run()
        assert stop.value.code == 3
        assert gc.get_threshold() == cli_main.COMMAND_GC_THRESHOLD
        assert gc.get_freeze_count() > 0  # the exit's last collection has nothing left to traverse
    finally:
        gc.unfreeze()
        gc.set_threshold(*before)


def test_main_leaves_the_collector_as_it_found_it(tmp_path, capsys):
    import gc

    before = gc.get_threshold(), gc.get_freeze_count()
    assert main(["hysteresis", "--out", str(tmp_path / "h")]) == 0
    assert (gc.get_threshold(), gc.get_freeze_count()) == before


def test_pid_without_gains_says_which_file_it_looked_for(tmp_path, capsys):
    """One line: no --gains and no default file, or a gains file without a [pid] table."""
    out = str(tmp_path / "run")
    assert main(["simulate", "--model", "quarter_car_liftoff", "--controller", "pid", "--out", out]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "has no PID gains" in err
    assert err.endswith("no --gains was given and "
                        f"{Path(__file__).resolve().parent.parent / 'params' / 'quarter_car_liftoff.gains.toml'} "
                        "does not exist")
    gains = tmp_path / "g.toml"
    gains.write_text("# no law\n")
    assert main(["simulate", "--model", "quarter_car_liftoff", "--controller", "pid", "--gains", str(gains),
                 "--out", out]) == 1
    assert capsys.readouterr().err.strip().endswith(f"; {gains} has no [pid] table")
    assert not (tmp_path / "run").exists()


def test_the_default_gains_file_sits_beside_the_parameter_file_else_in_params(tmp_path, capsys):
    """Without --gains a command reads <params stem>.gains.toml beside the parameter file, else the shipped
    params/<model>.gains.toml (Table 2 for the paper's aircraft with a parameter file of the user's)."""
    import json

    import mrgear
    from mrgear.sim.gains import default_gains_files

    root = Path(__file__).resolve().parent.parent
    shipped = root / "params" / "quarter_car.gains.toml"
    mine = tmp_path / "stiff.toml"
    mine.write_text((root / "params" / "quarter_car.toml").read_text())
    assert default_gains_files("quarter_car", mine) == (tmp_path / "stiff.gains.toml", shipped)
    assert default_gains_files("quarter_car", root / "params" / "quarter_car.toml") == (shipped,)
    assert mrgear.load_model("quarter_car", params=mine).gains.source == str(shipped)  # the fallback
    (tmp_path / "stiff.gains.toml").write_text(shipped.read_text())
    assert mrgear.load_model("quarter_car", params=mine).gains.source == str(tmp_path / "stiff.gains.toml")
    out = tmp_path / "run"
    assert main(["simulate", "--model", "quarter_car", "--params", str(mine), "--controller", "pid",
                 "--out", str(out)]) == 0
    assert json.loads((out / "mrgear.json").read_text())["gains"] == str(tmp_path / "stiff.gains.toml")
    from mrgear.analysis.sweep import SweepSetup
    from mrgear.sim.parameters import load_parameters

    assert SweepSetup.of(load_parameters(mine, "quarter_car"), None, 1.0).gains.source == str(
        tmp_path / "stiff.gains.toml")  # a sweep reads (and its ledger hashes) the same file
    # neither file: PID names both places it looked (a folder's name may hold " or ")
    (tmp_path / "cats or dogs").mkdir()
    lonely = tmp_path / "cats or dogs" / "lonely.toml"
    lonely.write_text((root / "params" / "quarter_car_liftoff.toml").read_text())
    assert main(["simulate", "--model", "quarter_car_liftoff", "--params", str(lonely), "--controller", "pid",
                 "--out", str(tmp_path / "none")]) == 1
    assert capsys.readouterr().err.strip().endswith(
        f"no --gains was given and neither {lonely.with_name('lonely.gains.toml')} nor "
        f"{root / 'params' / 'quarter_car_liftoff.gains.toml'} exists")
