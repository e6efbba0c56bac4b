"""The README's walkthrough runs as written: add a DOF, derive, analyse, simulate, compare."""

import pytest
import csv
import re
import shlex
import shutil
from pathlib import Path

from mrgear.analysis.cli import main

from .model_edit_test import every_command, header, run_ok

pytestmark = pytest.mark.slow  # compiles kernels of several models or runs long (make check skips it)

ROOT = Path(__file__).resolve().parent.parent


def walkthrough_blocks() -> dict[str, str]:
    text = (ROOT / "README.md").read_text()
    return dict(re.findall(r"<!-- walkthrough:(\w+) -->\n```\w+\n(.*?)```", text, flags=re.S))


def test_walkthrough_adds_a_coordinate_that_every_command_shows(tmp_path, capsys, monkeypatch):
    blocks = walkthrough_blocks()
    assert set(blocks) == {"commands", "model", "params", "run"}
    monkeypatch.setenv("MRGEAR_GENERATED_DIR", str(tmp_path / "gen"))
    monkeypatch.chdir(tmp_path)
    for line in blocks["commands"].splitlines():
        _, src, dst = shlex.split(line)
        shutil.copy(ROOT / src, tmp_path / dst)
    model = tmp_path / "my_aircraft.toml"
    model.write_text(model.read_text().replace('name = "aircraft10"', 'name = "my_aircraft"') + "\n" + blocks["model"])
    params = tmp_path / "my_aircraft_params.toml"
    params.write_text(params.read_text() + "\n" + blocks["params"])
    (tmp_path / "params").mkdir()
    shutil.copy(ROOT / "params/aircraft10.gains.toml", tmp_path / "params")
    for line in blocks["run"].splitlines():
        argv = shlex.split(line)
        assert argv[0] == "mrgear"
        run_ok(capsys, *argv[1:])
    res = tmp_path / "results"
    shapes = (res / "modal" / "mode_shapes.csv").read_text()
    assert "\nxs," in shapes
    assert "xs [m]" in header(res / "run" / "signals.csv") and "xs_acc [m/s^2]" in header(res / "run" / "signals.csv")
    rows = list(csv.DictReader(open(res / "compare" / "metrics.csv")))
    assert any(r["signal"] == "xs" for r in rows)
    assert "passive_xs_m" in header(res / "compare" / "motion_xs.csv")
    assert "xs_all_magnitude" in header(res / "freq" / "frequency_response.csv")
    assert (res / "compare-tuned" / "metrics.csv").is_file()
    # the pylon mode is there: 2e6 N/m on 500 kg is about 10 Hz
    freqs = [float(r["freq_hz"]) for r in csv.DictReader(open(res / "modal" / "frequencies.csv"))]
    assert len(freqs) == 11 and any(9.0 < f < 11.0 for f in freqs)
    # and the commands the walkthrough leaves out run on it too
    every_command(capsys, tmp_path / "all", model, params)
    assert main(["derive", str(model)]) == 0 and "up to date" in capsys.readouterr().out


def test_the_command_table_lists_every_command_and_option_of_the_parser():
    """The README's table of commands is the parser's: every subcommand a row, every option in its row (the
    common --model, --params, --gains, --quiet and --verbose are stated once above the table)."""
    from mrgear.analysis.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    rows = {}
    for line in (ROOT / "README.md").read_text().splitlines():
        m = re.match(r"^\| [^|]+ \| `mrgear ([a-z-]+)([^`]*)` \|", line)
        if m:
            rows[m.group(1)] = set(re.findall(r"--[a-z][a-z0-9-]*", m.group(2)))
    assert set(rows) == set(sub.choices)
    for name, command in sub.choices.items():
        options = {o for a in command._actions for o in a.option_strings if o.startswith("--")}
        assert rows[name] == options - {"--help", "--model", "--params", "--gains", "--quiet", "--verbose"}, name
