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
