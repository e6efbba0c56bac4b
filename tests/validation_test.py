"""`mrgear validate` (issue 21.3): NASA TM X-3561's level drops beside the measurements."""

from __future__ import annotations

import csv
from dataclasses import replace

import numpy as np
import pytest

from mrgear.analysis import validation as V
from mrgear.analysis.cli import main
from mrgear.sim.parameters import load_parameters

MEASURED = {1.2192: 0.05588, 1.524: 0.09398, 1.8288: 0.11176}


def _rows(path):
    return list(csv.DictReader(open(path)))


def test_the_shipped_drops_file_reads_as_the_reports_values():
    spec = V.load_drops()
    assert spec.model == "tm_x_3561" and spec.lift_force == pytest.approx(3600 * 4.4482216, rel=1e-4)
    assert {d.sink: d.stroke for d in spec.drops} == MEASURED
    assert [d.acceleration_bound_g for d in spec.drops] == [None, None, 1.6]
    assert not any(a.fitted for a in spec.assumed)
    params = load_parameters(spec.params, spec.model)
    for a in spec.assumed:  # every assumed value is a key of the model and its nominal lies in its range
        nominal = V.nominal_value(params, a.key)
        assert nominal is None or a.low <= nominal <= a.high, a.key


def test_a_varied_value_is_validated_like_the_file():
    spec = V.load_drops()
    params = load_parameters(spec.params, spec.model)
    assert V.with_value(params, "element.tire.loss_factor", 0.2).elements["tire"].loss_factor == 0.2
    assert V.with_value(params, "element.tire.smiley_horne.pressure", 5e5).elements["tire"].smiley_horne.pressure == 5e5
    assert V.with_value(params, "rig.m1", 1400.0).values["m1"] == 1400.0
    with pytest.raises(V.ValidationError, match=r"\[element.tire\] loss_factor = 1.0: must be in \[0, 1\)"):
        V.with_value(params, "element.tire.loss_factor", 1.0)
    with pytest.raises(V.ValidationError, match="no structural parameter"):
        V.with_value(params, "rig.m3", 1.0)
    with pytest.raises(V.ValidationError, match="not element.<name>.<key>"):
        V.with_value(params, "element.wheel.loss_factor", 0.1)


def test_the_lift_is_the_honeycomb_force_whatever_the_masses():
    spec = V.load_drops()
    params = load_parameters(spec.params, spec.model)
    for m1 in (1462.5, 1487.8):
        drop = V.with_lift_force(V.with_value(params, "rig.m1", m1), spec.lift_force)
        assert drop.model.lift_factor * drop.weight == pytest.approx(spec.lift_force, rel=1e-12)


@pytest.mark.slow  # every drop of the validation
def test_validate_without_reference_and_sweep_meets_the_measurements(tmp_path):
    """Physical, unfitted values: every peak stroke within 20 % of the measured, the acceleration within its bound."""
    out = tmp_path / "val"
    assert main(["validate", "--skip-reference", "--skip-sensitivity", "--out", str(out)]) == 0
    rows = _rows(out / "validation.csv")
    assert [float(r["sink_m_s"]) for r in rows] == list(MEASURED)
    for r in rows:
        assert abs(float(r["deviation"])) <= 0.20 and r["within_tolerance"] == "True", r
        assert float(r["energy_balance_rel_err"]) < 1e-4
        assert float(r["t_stroke_s"]) <= float(r["window_end_s"]) + 1e-3
    assert rows[2]["within_bound"] == "True" and float(rows[2]["acceleration_peak_g"]) <= 1.6
    # the strokes grow with the impact velocity
    assert float(rows[0]["stroke_m"]) < float(rows[1]["stroke_m"]) < float(rows[2]["stroke_m"])
    for figure in ("strokes", "peak_stroke", "acceleration"):
        assert (out / f"{figure}.png").stat().st_size > 0 and (out / f"{figure}.csv").stat().st_size > 0


@pytest.mark.parametrize("edit,message", [
    (("lift_force_N = 16014.0", "lift_force_N = -1.0"), "[validation] lift_force_N = -1.0: must be >= 0"),
    (("stroke_m = 0.05588", "stroke_m = 0.0"), "[drop 1] stroke_m = 0.0: must be a finite number > 0"),
    (("range = [0.6, 0.95]", "range = [0.95, 0.6]"), "[assumed 1] range = [0.95, 0.6]: low must be below high"),
    (("range = [0.6, 0.95]", "range = [0.6]"), "[assumed 1] range = [0.6]: must be [low, high]"),
    (("range = [0.05, 0.2]", "range = [0.05, 1.0]"), "[element.tire] loss_factor = 1.0: must be in [0, 1)"),
    (('key = "element.strut.discharge_coefficient"', 'key = "element.strut.cd"'), "unknown key(s) ['cd']"),
    (('strut = "strut"', 'strut = "oleo"'), "[validation] strut = 'oleo': not a force element"),
    (("duration_s = 0.3", "duraton_s = 0.3"), "[validation] missing key(s) ['duration_s']"),
    (('title = "NASA', 'title = "$x$ NASA'), "[validation] title = '$x$ NASA"),
    (('why = "gas process', 'why = "gas\\nprocess'), "holds '\\n'; one line of text without $"),
])
def test_bad_drops_files_are_one_line_errors(tmp_path, capsys, edit, message):
    text = V.DEFAULT_DROPS.read_text()
    assert edit[0] in text
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace(edit[0], edit[1], 1).replace("../params/tm_x_3561.toml",
                                                             str(V.DEFAULT_DROPS.parent.parent / "params" /
                                                                 "tm_x_3561.toml")))
    assert main(["validate", "--drops", str(bad), "--skip-reference", "--skip-sensitivity",
                 "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("mrgear validate: error:") and message in err and "\n" not in err, err
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_full_validation_reference_agrees_and_every_assumed_value_is_swept(tmp_path):
    out = tmp_path / "val"
    assert main(["validate", "--out", str(out)]) == 0
    rows = _rows(out / "validation.csv")
    for r in rows:
        assert r["within_tolerance"] == "True" and r["reference_agrees"] == "True", r
        for key in ("reference_stroke_rel_diff", "reference_pointwise_rel_diff", "reference_acceleration_rel_diff"):
            assert float(r[key]) < 1e-3, (key, r)
    spec = V.load_drops()
    sweep = _rows(out / "sensitivity.csv")
    assert len(sweep) == 1 + 2 * len(spec.assumed)
    assert {r["key"] for r in sweep[1:]} == {a.key for a in spec.assumed}
    assert all(r["status"] == "assumed" for r in sweep[1:])
    # the gas and the orifice matter most: each moves the 1.8 m/s stroke by more than 2 %
    change = {(r["key"], r["value"]): float(r["change_from_nominal_1.8288"]) for r in sweep[1:]}
    assert abs(change[("element.strut.discharge_coefficient", "0.6")]) > 0.02
    assert abs(change[("element.strut.polytropic_index", "1.4")]) > 0.02
    for figure in ("strokes", "peak_stroke", "acceleration"):
        assert (out / f"{figure}.csv").is_file()
    assert (out / "sensitivity.png").is_file() and (out / "sensitivity_figure.csv").is_file()
    assert "Fitted values: none" in (out / "summary.md").read_text()


def test_at_the_peak_stroke_the_upper_mass_carries_the_gas_force_alone():
    """Closed form: at the peak stroke the strut's rate is zero (no orifice flow, no friction), so the upper mass's
    acceleration is (F_gas(s_max) + lift - m1 g) / m1, with F_gas = p0 A2 (V2/(V2 - A2 s))^n - p_atm A2."""
    spec = V.load_drops()
    params = load_parameters(spec.params, spec.model)
    strut = params.elements["strut"]
    assert strut.preload == pytest.approx(1916.7e3 * 5.3456e-3, rel=1e-4)  # 10.25 kN: the TM's 1917 kPa gauge
    # isothermal static stroke under the drop mass: 6.6 cm (the research notes' check of the TM's numbers)
    assert replace(strut, polytropic_index=1.0).static_compression(1487.8 * 9.80665) == pytest.approx(0.066, abs=5e-4)
    m1, g = params.values["m1"], params.values["g"]
    for outcome in V.run_set(spec, params):
        c = outcome.stroke
        gas = (strut.gas_pressure * strut.piston_area * (strut.gas_volume / (strut.gas_volume - strut.piston_area * c))
               ** strut.polytropic_index - strut.atmospheric_pressure * strut.piston_area)
        k = int(np.argmax(outcome.compression))
        # at the recorded peak (0.5 ms grid) the rate is within a few mm/s of zero: 20 N of friction, at most
        assert outcome.acceleration[k] == pytest.approx((gas + spec.lift_force - m1 * g) / m1, abs=25.0 / m1)
