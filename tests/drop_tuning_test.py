"""sim.drop_tuning: the drop and touchdown laws' gains tuned by PSO, written and read back."""

from __future__ import annotations

import csv

import pytest

from mrgear.analysis.cli import main

pytestmark = pytest.mark.slow  # compiles kernels of several models or runs long (make check skips it)


def test_tune_writes_gains_that_droptest_reads_back(tmp_path):
    out = tmp_path / "tune"
    assert main(["droptest", "--tune", "--particles", "6", "--iterations", "3", "--sink", "3.05",
                 "--duration", "0.4", "--controllers", "force-tracking", "--out", str(out)]) == 0
    again = tmp_path / "again"
    assert main(["droptest", "--gains", str(out / "gains.toml"), "--sink", "3.05", "--duration", "0.4",
                 "--controllers", "force-tracking", "--out", str(again)]) == 0
    first = list(csv.DictReader(open(out / "summary.csv")))[0]
    second = list(csv.DictReader(open(again / "summary.csv")))[0]
    assert float(first["efficiency"]) == pytest.approx(float(second["efficiency"]), rel=1e-6)


def test_touchdown_tune_writes_gains_that_load_back(tmp_path):
    out = tmp_path / "tdt"
    assert main(["touchdown", "--tune", "--particles", "4", "--iterations", "2", "--duration", "0.4",
                 "--controllers", "force-tracking", "--out", str(out)]) == 0
    again = tmp_path / "again"
    assert main(["touchdown", "--gains", str(out / "gains.toml"), "--duration", "0.4",
                 "--controllers", "force-tracking", "--out", str(again)]) == 0
    first = list(csv.DictReader(open(out / "summary.csv")))[0]
    second = list(csv.DictReader(open(again / "summary.csv")))[0]
    assert float(first["load_factor"]) == pytest.approx(float(second["load_factor"]), rel=1e-9)
