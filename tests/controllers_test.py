"""Voltage laws in the kernel: signs, the Heaviside law, sampling, clipping."""

import numpy as np
import pytest

from mrgear.sim.controllers import ConstantVoltage, ControllerError, FuzzyController, Passive, PIDHeaviside
from mrgear.sim.controllers.pid import heaviside_voltage
from mrgear.sim.simulate import simulate


def test_heaviside_law_three_values():
    assert heaviside_voltage(100.0, 50.0, 0.76) == 0.76       # more force of the same sign wanted
    assert heaviside_voltage(10.0, 50.0, 0.76) == 0.0         # less wanted
    assert heaviside_voltage(10.0, 0.0, 0.76) == 0.38         # f = 0: H(0) = 1/2
    assert heaviside_voltage(-100.0, 50.0, 0.76) == 0.0       # opposite sign: release


def test_pid_voltages_are_exactly_0_half_and_vmax(params, scenario, pid):
    assert pid.vmax == (0.76, 0.65, 0.65)  # the paper's Vmax (section 4), from the gains file
    r = simulate(params, scenario, pid)
    for gear, vmax in zip(("front", "rear_left", "rear_right"), pid.vmax):
        values = set(np.unique(r[f"voltage_cmd_{gear}"]))
        assert values <= {0.0, vmax / 2, vmax} and len(values) >= 2


def test_damping_like_desired_force_lowers_bounce(params, scenario):
    """paper.md §5 sign: f_c = -U = Kd d(top)/dt is a skyhook force; it must beat passive.

    The same law with the opposite sign (f_c = +U, here Kd < 0) must do worse.
    """
    passive = simulate(params, scenario, Passive()).metrics()
    skyhook = PIDHeaviside(gains=((0.0, 0.0, 2e4),) * 3, vmax=2.0)
    wrong = PIDHeaviside(gains=((0.0, 0.0, -2e4),) * 3, vmax=2.0)
    good = simulate(params, scenario, skyhook).metrics()
    bad = simulate(params, scenario, wrong).metrics()
    for sig in ("x", "x_acc"):
        assert good[sig]["rms"] < 0.9 * passive[sig]["rms"]
        assert bad[sig]["rms"] > good[sig]["rms"]


def test_desired_force_is_minus_pid_output(params, scenario):
    """With Kp only, f_c = Kp * top displacement at every sample."""
    r = simulate(params, scenario, PIDHeaviside(gains=((1e5, 0.0, 0.0),) * 3))
    np.testing.assert_allclose(r["force_desired_front"][1:], 1e5 * r["top_front"][1:], rtol=1e-9, atol=1e-9)


def test_controller_holds_between_samples(params, scenario):
    r = simulate(params, scenario, FuzzyController(sample_rate=100.0))
    v = r["voltage_cmd_front"]
    # 1 kHz record, 100 Hz controller: the command changes at most every 10th sample
    changes = np.nonzero(np.diff(v))[0] + 1
    assert len(changes) > 10 and np.all(changes % 10 == 0)


def test_voltage_is_clipped_to_limit(params, scenario):
    r = simulate(params, scenario, ConstantVoltage(voltage=9.0, v_limit=5.0))
    assert r["voltage_cmd_front"].max() == 5.0
    r = simulate(params, scenario, FuzzyController(x_scale=1e-3, v_scale=0.1, v_limit=2.0))
    assert r["voltage_cmd_front"].max() <= 2.0


def test_fuzzy_at_rest_is_centroid_of_ze(params, scenario):
    r = simulate(params, scenario, FuzzyController())
    assert r["voltage_cmd_front"][0] == pytest.approx(5 / 9, abs=1e-12)


def test_sample_period_must_fit_the_step():
    with pytest.raises(ControllerError, match="not a whole number of steps"):
        FuzzyController(sample_rate=300.0).steps_per_sample(5e-4)


def test_a_law_records_the_gains_file_it_was_built_from(tmp_path):
    """Provenance (issue 17 item 7): the file, the hash of its bytes and the table the law came from."""
    import hashlib

    from mrgear.sim.controllers import build
    from mrgear.sim.gains import load_gains
    from mrgear.sim.parameters import load_parameters

    model = load_parameters(None, "quarter_car").numeric()
    path = tmp_path / "g.toml"
    path.write_text("[pid]\n[pid.mr]\nKp = 1.0\nKi = 0.0\nKd = 0.0\nvmax = 5.0\n")
    gains = load_gains(path, model)
    pid = build("pid", model, gains).provenance()
    assert pid == {"gains_file": str(path), "gains_sha256": hashlib.sha256(path.read_bytes()).hexdigest(),
                   "gains_table": "[pid]"}
    assert build("skyhook", model, gains).provenance()["gains_table"] is None  # its defaults, from no table
    assert build("skyhook", model, None).provenance() == {}
