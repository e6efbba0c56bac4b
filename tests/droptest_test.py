"""analysis.droptest: `mrgear droptest` and `mrgear touchdown` (issue 11), their outputs and option errors."""

from __future__ import annotations

import csv

import pytest

from mrgear.analysis.cli import main
from mrgear.sim import drop as D

pytestmark = pytest.mark.slow  # compiles kernels of several models or runs long (make check skips it)


def test_droptest_cli_writes_every_output(tmp_path):
    out = tmp_path / "drop"
    assert main(["droptest", "--model", "droprig_mr", "--sink", "3.05,3.66", "--duration", "0.5",
                 "--out", str(out)]) == 0
    header = open(out / "summary.csv").readline().strip().split(",")
    assert header == list(D.SUMMARY_COLUMNS)
    rows = list(csv.DictReader(open(out / "summary.csv")))
    assert {r["controller"] for r in rows} == {"passive", "constant:5", "skyhook", "force-tracking"}
    assert len(rows) == 8
    for name in ("load_stroke.png", "load_stroke.csv", "time_histories.png", "time_histories.csv", "summary.md"):
        assert (out / name).stat().st_size > 0
    history = list(csv.DictReader(open(out / "histories" / "force-tracking_3.05.csv")))
    assert float(history[-1]["t_s"]) == pytest.approx(0.5)
    assert all(float(h["push_tire_N"]) >= 0 for h in history)


def test_touchdown_main_gears_first_then_nose(tmp_path):
    out = tmp_path / "td"
    assert main(["touchdown", "--controllers", "passive,force-tracking", "--duration", "0.8", "--out", str(out)]) == 0
    history = list(csv.DictReader(open(out / "histories" / "passive.csv")))
    first = {}
    for f in ("front_tire", "rear_left_tire", "rear_right_tire"):
        first[f] = next(float(h["t_s"]) for h in history if float(h[f"push_{f}_N"]) > 0)
    assert first["rear_left_tire"] == first["rear_right_tire"] < first["front_tire"]
    rows = list(csv.DictReader(open(out / "summary.csv")))
    assert all(float(r["energy_balance_rel_err"]) < 1e-2 for r in rows)
    assert {"xp1_acc_peak_g", "xp1_wk_rms_m_s2", "theta_min_deg"} <= set(rows[0])
    loads = list(csv.DictReader(open(out / "gear_loads.csv")))
    assert len(loads) == 2 * 6
    curves = open(out / "touchdown.csv").readline().strip().split(",")
    assert curves[0] == "t_s" and "passive_xp1_g" in curves and "force-tracking_all_tires_load_factor" in curves


def test_an_edited_drop_model_runs_through_both_commands(tmp_path):
    """Renamed coordinates and elements, a second rig mass on the cage: nothing in the code names the rig's."""
    from mrgear.derive.description import MODELS_DIR
    from mrgear.sim.parameters import PARAMS_DIR

    text = (MODELS_DIR / "droprig_mr.toml").read_text()
    for old, new in (('"z1"', '"cage"'), ('"z2"', '"wheel"'), ('name = "strut"', 'name = "shock"'), ('name = "tire"', 'name = "tyre"'),
                     ('name = "droprig_mr"', 'name = "my_rig"')):
        text = text.replace(old, new)
    model = tmp_path / "my_rig.toml"
    model.write_text(text)
    params = (PARAMS_DIR / "droprig_mr.toml").read_text().replace("[element.strut", "[element.shock").replace(
        "[element.tire]", "[element.tyre]")
    (tmp_path / "my_rig_params.toml").write_text(params)
    gen = ["--generated", str(tmp_path / "gen")]
    assert main(gen + ["derive", str(model)]) == 0
    common = ["--model", str(model), "--params", str(tmp_path / "my_rig_params.toml")]
    assert main(gen + ["droptest", *common, "--sink", "3.05", "--duration", "0.4", "--out", str(tmp_path / "d")]) == 0
    rows = list(csv.DictReader(open(tmp_path / "d" / "summary.csv")))
    assert len(rows) == 4 and all(float(r["energy_balance_rel_err"]) < 1e-2 for r in rows)
    assert "push_tyre_N" in open(tmp_path / "d" / "histories" / "passive_3.05.csv").readline()
    assert main(gen + ["touchdown", *common, "--duration", "0.4", "--out", str(tmp_path / "t")]) == 0
    assert "shock_force_max_N" in open(tmp_path / "t" / "summary.csv").readline()


@pytest.mark.parametrize("argv,message", [
    (["droptest", "--dt", "0.01"], "too long for the end stops and tires"),
    (["droptest", "--duration", "1e9"], "integration steps per run"),
    (["droptest", "--controllers", "constant:9"], "voltage must be a number in [0, 5] V"),
    (["droptest", "--model", "droprig", "--controllers", "skyhook"], "has no MR element"),
    (["droptest", "--model", "droprig", "--controllers", "constant:5"], "has no MR element"),
    (["droptest", "--lift", "1e30", "--duration", "0.1"], "drop diverged at t ="),
    (["touchdown", "--nose-up", "80"], "keep them within 20 deg"),
    (["fmu", "--out", "/proc/mrgear-test.fmu"], "cannot write there"),
])
def test_bad_drop_and_fmu_options_are_one_line_errors(tmp_path, capsys, argv, message):
    out = [] if argv[0] == "fmu" else ["--out", str(tmp_path / "o")]
    assert main(argv + out) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"mrgear {argv[0]}: error:") and message in err and "\n" not in err, err
    assert not (tmp_path / "o").exists()
