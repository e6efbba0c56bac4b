"""Sweeps: cases, resume, and the Dask executor against the local one."""

import json

import numpy as np
import pytest

from mrgear.analysis import sweep

CONTROLLERS = ["passive", "fuzzy"]


@pytest.fixture(scope="module")
def setup():
    from mrgear.sim.parameters import default_parameter_file
    return sweep.SweepSetup("aircraft10", str(default_parameter_file("aircraft10")), None, 2.0)


def test_cross_product_of_cases():
    cases = sweep.make_cases(CONTROLLERS, [5.0, 10.0], ["A", "C"], 2, ["", "M=1.1"])
    assert len(cases) == 2 * 2 * 2 * 2 * 2
    assert len({c.key for c in cases}) == len(cases)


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
    out = tmp_path / "out"
    cases = sweep.make_cases(["passive"], [8.0], ["A"], 2)
    setup = sweep.SweepSetup("aircraft10", params.source, None, 2.0)
    ledger = tmp_path / "ledger.jsonl"
    first = sweep.execute(cases[:1], setup, ledger=ledger, progress=False)
    with open(ledger, "a") as fh:
        fh.write('{"controller": "passive", "spe')  # killed mid-write
    rows = sweep.execute(cases, setup, ledger=ledger, progress=False)
    assert rows[0] == first[0] and len(ledger.read_text().splitlines()) == 2
    edited = tmp_path / "p.toml"
    edited.write_text(open(params.source).read().replace("M = 22000.0", "M = 23000.0"))
    same_path_other_content = sweep.SweepSetup("aircraft10", str(edited), None, 2.0)
    a = sweep._config_hash(cases, setup, "x")
    b = sweep._config_hash(cases, same_path_other_content, "x")
    edited.write_text(open(params.source).read())
    c = sweep._config_hash(cases, sweep.SweepSetup("aircraft10", str(edited), None, 2.0), "x")
    assert a != b and a == c  # the content decides, not the path
