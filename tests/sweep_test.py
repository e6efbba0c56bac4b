"""Sweeps: cases, resume, and the Dask executor against the local one."""

import json

import pytest

from mrgear.analysis import sweep

pytestmark = pytest.mark.slow  # compiles kernels of several models or runs long (make check skips it)

CONTROLLERS = ["passive", "fuzzy"]


@pytest.fixture(scope="module")
def setup():
    from mrgear.sim.parameters import load_parameters
    return sweep.SweepSetup.of(load_parameters(None, "aircraft10"), None, 2.0)


def test_cross_product_of_cases():
    cases = sweep.make_cases(CONTROLLERS, [5.0, 10.0], ["A", "C"], 2, ["", "M=1.1"])
    assert len(cases) == 2 * 2 * 2 * 2 * 2
    assert len({c.key for c in cases}) == len(cases)


@pytest.mark.dask
def test_local_and_dask_executors_agree(setup):
    distributed = pytest.importorskip("dask.distributed")
    cases = sweep.make_cases(CONTROLLERS, [8.0], ["B"], 2)
    local = sweep.execute(cases, setup, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                    silence_logs=40) as cluster:
        remote = sweep.execute(cases, setup, scheduler=cluster.scheduler_address, progress=False)
    assert [r["controller"] for r in local] == [r["controller"] for r in remote]
    for a, b in zip(local, remote):
        differing = {k: (a[k], b[k]) for k in a if a[k] != b[k]}
        assert not differing, differing  # identical numbers, not just close


def test_interrupted_sweep_resumes_without_redoing(tmp_path, monkeypatch, setup):
    cases = sweep.make_cases(CONTROLLERS, [8.0], ["A"], 2)
    ledger = tmp_path / "ledger.jsonl"
    first = sweep.execute(cases[:2], setup, ledger=ledger, progress=False)  # "interrupted" after two
    calls = []
    real = sweep.run_chunk
    monkeypatch.setattr(sweep, "run_chunk", lambda chunk, *a: calls.append(len(chunk)) or real(chunk, *a))
    rows = sweep.execute(cases, setup, ledger=ledger, progress=False)
    assert sum(calls) == len(cases) - 2
    assert rows[:2] == first
    assert len(ledger.read_text().splitlines()) == len(cases)


def test_sweep_writes_tables_and_figure(tmp_path, params):
    rows = sweep.run(tmp_path / "out", params, CONTROLLERS, [5.0, 10.0], ["A"], 1, duration=2.0, progress=False)
    assert (tmp_path / "out" / "comfort_vs_speed.png").is_file()
    assert (tmp_path / "out" / "summary.csv").read_text().count("\n") == 1 + 4
    assert all(r["xp1_wk_weighted_rms"] > 0 for r in rows)
    assert not list(tmp_path.glob(".out.ledger-*"))  # the ledger goes once the sweep is complete


def test_ledger_survives_a_torn_line_and_is_keyed_by_content(tmp_path, params):
    cases = sweep.make_cases(["passive"], [8.0], ["A"], 2)
    setup = sweep.SweepSetup.of(params, None, 2.0)
    ledger = tmp_path / "ledger.jsonl"
    first = sweep.execute(cases[:1], setup, ledger=ledger, progress=False)
    with open(ledger, "a") as fh:
        fh.write('{"controller": "passive", "spe')  # killed mid-write
    rows = sweep.execute(cases, setup, ledger=ledger, progress=False)
    assert rows[0] == first[0] and len(ledger.read_text().splitlines()) == 2
    from mrgear.sim.parameters import load_parameters

    edited = tmp_path / "p.toml"
    edited.write_text(open(params.source).read().replace("M = 22000.0", "M = 23000.0"))
    same_path_other_content = sweep.SweepSetup.of(load_parameters(edited, "aircraft10"), None, 2.0)
    a = sweep._config_hash(cases, setup)
    b = sweep._config_hash(cases, same_path_other_content)
    edited.write_text(open(params.source).read())
    c = sweep._config_hash(cases, sweep.SweepSetup.of(load_parameters(edited, "aircraft10"), None, 2.0))
    assert a != b and a == c  # the content decides, not the path


def _runs(out):
    return (out / "runs.csv").read_text()


SWEEP = ["sweep", "--controllers", "passive,pid", "--speeds", "8", "--runway-classes", "A", "--seeds", "2",
         "--duration", "1", "--quiet"]


def test_a_ledger_row_missing_a_key_is_redone_not_fatal(tmp_path, capsys, monkeypatch):
    """Issue 19: a row without a key failed every rerun until the hidden ledger was deleted."""
    from mrgear.analysis.cli import main

    out = tmp_path / "out"
    assert main([*SWEEP, "--out", str(tmp_path / "reference")]) == 0
    reference = _runs(tmp_path / "reference")
    real = sweep.run_chunk
    calls = []

    def interrupted(chunk, setup):
        if calls:
            raise KeyboardInterrupt
        calls.append(len(chunk))
        return real(chunk, setup)

    monkeypatch.setattr(sweep, "run_chunk", interrupted)
    assert main([*SWEEP, "--out", str(out)]) == 130
    ledger, = tmp_path.glob(".out.ledger-*.jsonl")
    rows = [json.loads(line) for line in ledger.read_text().splitlines()]
    del rows[0]["force_peak_N"]
    rows[1]["speed"] = "fast"
    ledger.write_text("".join(json.dumps(r) + "\n" for r in rows))
    monkeypatch.setattr(sweep, "run_chunk", real)
    capsys.readouterr()
    assert main([*SWEEP, "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "dropped 2 unreadable row(s)" in err and "their runs are redone" in err, err
    assert _runs(out) == reference and not list(tmp_path.glob(".out.ledger-*"))


def test_a_parameter_file_edited_while_the_sweep_runs_does_not_mix(tmp_path, monkeypatch):
    """Issue 19: each chunk re-read --params, so an edit mid-sweep mixed two parameter sets in one summary."""
    from mrgear.analysis.cli import main
    from mrgear.sim.parameters import default_parameter_file

    params = tmp_path / "p.toml"
    original = default_parameter_file("aircraft10").read_text()
    params.write_text(original)
    assert main([*SWEEP, "--params", str(params), "--out", str(tmp_path / "reference")]) == 0
    real = sweep.run_chunk

    def edit_after_first(chunk, setup):
        rows = real(chunk, setup)
        params.write_text(original.replace("M = 22000.0", "M = 30000.0"))
        return rows

    monkeypatch.setattr(sweep, "run_chunk", edit_after_first)
    params.write_text(original)
    assert main([*SWEEP, "--params", str(params), "--out", str(tmp_path / "out")]) == 0
    assert _runs(tmp_path / "out") == _runs(tmp_path / "reference")  # every chunk ran from the copy read first


def test_the_default_gains_file_is_read_once_and_keys_the_ledger(tmp_path, monkeypatch, capsys):
    """Issue 19: editing the default gains file between an interrupted sweep and its resume gave 12 old-gains and
    4 new-gains runs in one summary (only an explicit --gains was hashed)."""
    from mrgear.analysis.cli import main
    from mrgear.sim import gains as gains_module

    PID_FIRST = [a.replace("passive,pid", "pid,passive") for a in SWEEP]  # the interrupted chunk is the PID one
    default = tmp_path / "aircraft10.gains.toml"
    text = gains_module.default_gains_file("aircraft10").read_text()
    default.write_text(text)
    monkeypatch.setattr(gains_module, "default_gains_file", lambda model, params_source=None: default)
    real = sweep.run_chunk
    calls = []

    def interrupted(chunk, setup):
        if calls:
            raise KeyboardInterrupt
        calls.append(len(chunk))
        return real(chunk, setup)

    monkeypatch.setattr(sweep, "run_chunk", interrupted)
    assert main([*PID_FIRST, "--out", str(tmp_path / "out")]) == 130
    default.write_text(text.replace("Kp = 75000.0", "Kp = 150000.0"))  # edited before the resume
    monkeypatch.setattr(sweep, "run_chunk", real)
    capsys.readouterr()
    assert main([*PID_FIRST, "--out", str(tmp_path / "out")]) == 0
    assert "unfinished sweep(s) of other settings" in capsys.readouterr().err  # the old rows are not reused
    assert main([*PID_FIRST, "--out", str(tmp_path / "fresh")]) == 0  # a sweep with the edited gains from the start
    assert _runs(tmp_path / "out") == _runs(tmp_path / "fresh")
