"""The attitude hold: derived from its energies, integrated by the core like the reference solver, and a closed form.

``tests/data/pitch_rig.toml`` is a rigid body in heave and pitch on two lift-off tires
with an ``[attitude_hold]``: a torsional spring k and damper c from the pitch to a
prescribed reference attitude (sim/attitude.py).
"""

from pathlib import Path

import numpy as np
import pytest

import mrgear
from mrgear.sim import drop as D
from mrgear.sim.attitude import AttitudeError, AttitudeSchedule
from mrgear.sim.errors import MrgearError

DATA = Path(__file__).resolve().parent / "data"
MODEL, PARAMS = DATA / "pitch_rig.toml", DATA / "pitch_rig_params.toml"
K_ATT, C_ATT, J = 12800.0, 3200.0, 800.0


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    """The pitch rig, derived into a temporary generated directory."""
    mp = pytest.MonkeyPatch()
    mp.setenv("MRGEAR_GENERATED_DIR", str(tmp_path_factory.mktemp("gen")))
    mrgear.derive(MODEL)
    yield mrgear.load_model(MODEL, params=PARAMS)
    mp.undo()


def test_the_hold_enters_the_equations_as_a_spring_and_damper_to_the_reference(rig):
    m = rig.numeric
    j = m.index("phi")
    assert m.hold_on == "phi" and m.held == 1
    assert m.B_h[:, 0].tolist() == [0.0, K_ATT] and m.B_hd[:, 0].tolist() == [0.0, C_ATT]
    assert m.K_hh[0, 0] == K_ATT and m.C_hh[0, 0] == C_ATT
    # the tires are the model's only other elements (no linear springs): the pitch's stiffness and damping are the
    # hold's, and they scale with its parameters
    assert m.K[j, j] == K_ATT and m.C[j, j] == C_ATT
    stiffer = rig.params.with_values(k_att=2 * K_ATT, c_att=3 * C_ATT).numeric()
    assert stiffer.K[j, j] == 2 * K_ATT and stiffer.C[j, j] == 3 * C_ATT and stiffer.B_h[j, 0] == 2 * K_ATT


def test_the_schedule_holds_then_lowers_at_its_rate():
    hold = AttitudeSchedule(start=0.1, derotation_time=0.5, rate=0.2)
    t = np.array([0.0, 0.5, 0.75, 1.0, 2.0])
    r, rate = hold.values(t)
    assert r.tolist() == pytest.approx([0.1, 0.1, 0.05, 0.0, 0.0], abs=1e-15)
    assert rate.tolist() == [0.0, -0.2, -0.2, 0.0, 0.0]  # right side at the breakpoints
    assert hold.values(np.array([0.5, 1.0]), side=-1)[1].tolist() == [0.0, -0.2]
    assert hold.breakpoints() == [0.5, 1.0]
    assert AttitudeSchedule(0.1).values(t)[0].tolist() == [0.1] * 5 and AttitudeSchedule(0.1).breakpoints() == []
    with pytest.raises(AttitudeError, match="derotation rate"):
        AttitudeSchedule(0.1, 0.5, rate=0.0)
    with pytest.raises(AttitudeError, match="derotation time"):
        AttitudeSchedule(0.1, -1.0)


def _free_flight(rig, derotation_time, rate, pitch=0.05):
    setup = D.setup(rig.params)
    case = D.DropCase(0.0, pitch=pitch, clearance=0.2, derotation_time=derotation_time, derotation_rate=rate)
    [result] = D.run_drops(setup, [case], [D.law("passive", setup)], duration=0.8)
    return result


def _first_contact(result) -> float:
    return min(v["first_contact_s"] for v in result.tires_off_ground().values() if v["first_contact_s"] is not None)


def test_a_derotation_in_free_flight_follows_the_closed_form(rig):
    """Off the ground the pitch obeys J phi'' = k (r - phi) + c (r' - phi'); a ramp of r starting at t0 with rate
    rho gives the tracking error e = phi - r = -rho exp(-zeta w tau) sin(w_d tau) / w_d (tau = t - t0)."""
    t0, rho = 0.1, -0.1  # rad/s, toward level from +0.05 rad
    result = _free_flight(rig, t0, abs(rho))
    contact = _first_contact(result)
    assert contact > 0.5  # 0.2 m at (1 - L) g
    w = np.sqrt(K_ATT / J)
    zeta = C_ATT / (2 * J * w)
    wd = w * np.sqrt(1 - zeta ** 2)
    t1 = t0 + 0.05 / abs(rho)  # the reference reaches level: the closed form holds until then
    t = result.t[result.t < min(contact, t1) - 1e-3]
    tau = np.maximum(t - t0, 0.0)
    r = np.where(t <= t0, 0.05, 0.05 + rho * tau)
    expected = r - rho * np.exp(-zeta * w * tau) * np.sin(wd * tau) / wd
    phi = result["phi"][: len(t)]
    assert np.max(np.abs(phi - expected)) < 1e-9  # rad, point by point (RK4 at 0.5 ms, the ramp's start a breakpoint)
    assert np.max(np.abs(phi - expected)) / np.max(np.abs(expected - r)) < 1e-6
    moment = K_ATT * (r - phi) + C_ATT * (np.where(t < t0, 0.0, rho) - result["phi_vel"][: len(t)])
    assert np.allclose(result.hold_moment()[: len(t)], moment, rtol=0, atol=1e-9)  # N m
    assert result.summary()["hold_moment_max_Nm"] >= np.max(np.abs(moment)) > 0.9 * C_ATT * abs(rho)


def test_the_hold_keeps_the_attitude_when_nothing_disturbs_it(rig):
    result = _free_flight(rig, None, 0.1)
    before = result.t < _first_contact(result)
    assert np.max(np.abs(result["phi"][before] - 0.05)) < 1e-12


def test_the_core_agrees_with_the_reference_solver_through_the_impact_and_the_derotation(rig):
    from mrgear.sim.reference import reference_drop

    setup = D.setup(rig.params)
    case = D.DropCase(1.5, pitch=D.nose_up_pitch(setup, 5.0), derotation_time=0.15, derotation_rate=0.3)
    [result] = D.run_drops(setup, [case], [D.law("passive", setup)], duration=0.6)
    t, q, qd = reference_drop(setup, case, duration=0.6, t_eval=result.t)
    # 5.0e-8 m and 4.7e-8 rad measured.  It was 4.6e-6 before the core's cut at a damped tire's touchdown told each
    # side of the cut its side (the push jumps to c_t d' there: one RK4 stage on the wrong side of it was a
    # first-order error) and a compressed tire's push reaching zero became a switch of its own (a kink).
    assert np.max(np.abs(result["z"] - q[:, 0])) < 2e-7       # m, of a 0.35 m rebound
    assert np.max(np.abs(result["phi"] - q[:, 1])) < 2e-7     # rad
    assert np.max(np.abs(result["phi_vel"] - qd[:, 1])) < 2e-6  # rad/s (4.6e-7 measured)
    summary = result.summary()
    assert summary["energy_balance_rel_err"] < 1e-6  # the hold's work counted as external work
    assert summary["hold_moment_max_Nm"] > 0


def test_the_lift_follows_the_held_attitude_and_the_energy_still_balances(rig):
    """With a zero-lift attitude a0 the lift factor is L0 (a(t) - a0) / (a(0) - a0), a(t) the held nose-up attitude."""
    from mrgear.sim.core.inputs import constant_lift, lift_following_attitude

    hold = AttitudeSchedule(0.08, derotation_time=0.1, rate=0.2)
    lift = lift_following_attitude(constant_lift(0.9), hold, zero_lift=-0.02)
    value, rate = lift(np.array([0.0, 0.2, 0.6]))
    assert value.tolist() == pytest.approx([0.9, 0.9 * 0.08 / 0.1, 0.9 * 0.02 / 0.1], rel=1e-12)
    assert rate.tolist() == pytest.approx([0.0, -0.9 * 0.2 / 0.1, 0.0], rel=1e-12)
    setup = D.setup(rig.params)
    case = D.DropCase(1.5, pitch=0.08, derotation_time=0.1, derotation_rate=0.2, zero_lift=-0.02)
    [result] = D.run_drops(setup, [case], [D.law("passive", setup)], duration=0.8)
    assert result.summary()["energy_balance_rel_err"] < 1e-6  # the lift's work, now varying, still accounted
    with pytest.raises(MrgearError, match="zero-lift attitude .* must lie below the touchdown attitude"):
        D.run_drops(setup, [D.DropCase(1.5, pitch=0.08, zero_lift=0.1)], [D.law("passive", setup)], duration=0.2)


def test_bad_input_on_the_hold_is_one_line(rig, tmp_path):
    text = MODEL.read_text().replace('[attitude_hold]\non = "phi"', '[attitude_hold]\non = "z"')
    bad = tmp_path / "bad_hold.toml"
    bad.write_text(text.replace('name = "pitch_rig"', 'name = "bad_hold"'))
    with pytest.raises(MrgearError, match=r"\[attitude_hold\] on = 'z': must be a rotation coordinate"):
        mrgear.derive(bad)
    with pytest.raises(MrgearError, match="derotation_time"):
        rig.touchdown(sink=1.0, nose_up=5.0, derotation_time=-1.0, duration=0.2)
    no_hold = mrgear.load_model("droprig")
    with pytest.raises(MrgearError, match="has no attitude hold"):
        no_hold.touchdown(sink=1.0, nose_up=0.0, derotation_time=0.1, duration=0.2)


@pytest.mark.slow  # two jet models' kernels
@pytest.mark.parametrize("model_name, law", [("aircraft10_oleo", "passive"), ("aircraft10_touchdown", "force-tracking")])
def test_the_jet_lands_and_stays_down_when_the_nose_comes_down(model_name, law):
    """The level landing the issue asks for: 3.05 m/s, 6 deg nose up, lift equal to weight at touchdown; the pilot
    lowers the nose from touchdown at 10 deg/s and the lift follows the attitude (zero lift at 2 deg nose down).
    No tire leaves the ground for more than 0.1 s, no strut bottoms (the passive one sized by its metering pins),
    the pitch stays between the touchdown attitude and level (less the nose strut's stroke), and the energy
    balance closes with friction and the recoil orifices counted as dissipated."""
    model = mrgear.load_model(model_name)
    [run] = model.touchdown(3.05, 6.0, controllers=[law], duration=3.0, derotation_time=0.0, derotation_rate=10.0,
                            zero_lift_attitude=-2.0)
    summary = run.summary()
    assert max(v["airborne_s"] for v in run.tires_off_ground().values()) < 0.1  # s, of 3 s (0.06 s and 0.02 s)
    assert not summary["bottomed"]
    setup = run.drop
    sense = np.sign(D.nose_up_pitch(setup, 1.0))
    nose_up = np.degrees(sense * run[setup.model.hold_on])
    assert nose_up.max() <= 6.0 + 1e-9 and nose_up.min() > -1.2  # deg: the nose strut compresses 0.2 m on 9.7 m
    assert summary["energy_balance_rel_err"] < 1e-4


def test_the_lift_that_follows_the_attitude_agrees_with_the_reference_solver(rig):
    """The reference solver has its own lift schedule (sim/reference.py): through the impact and the derotation,
    with the lift falling as the nose comes down, the core follows it point by point."""
    from dataclasses import replace

    from mrgear.sim.reference import reference_drop

    setup = D.setup(rig.params)
    case = D.DropCase(1.5, pitch=0.08, derotation_time=0.1, derotation_rate=0.2, zero_lift=-0.02)
    # 1.8e-8 m and rad measured at the default step, 5.5e-10 at 0.1 ms (1.5e-5 and 3e-6 before the touchdown sides
    # and the zero-push switch of the test above)
    for dt, tolerance in ((D.DEFAULT_DT, 1e-7), (1e-4, 5e-9)):
        [result] = D.run_drops(setup, [case], [D.law("passive", setup)], duration=0.6, dt=dt)
        t, q, _ = reference_drop(setup, case, duration=0.6, t_eval=result.t)
        assert np.max(np.abs(result["z"] - q[:, 0])) < tolerance    # m
        assert np.max(np.abs(result["phi"] - q[:, 1])) < tolerance  # rad
    _, held_lift, _ = reference_drop(setup, replace(case, zero_lift=None), duration=0.6, t_eval=result.t)
    assert np.max(np.abs(held_lift[:, 0] - q[:, 0])) > 1e-3  # the falling lift moved the body 1e4 x the tolerance
    with pytest.raises(MrgearError, match="zero-lift attitude"):
        reference_drop(setup, replace(case, zero_lift=0.1), duration=0.1)


def test_a_damped_tire_touchdown_is_integrated_on_each_side_of_its_jump(rig):
    """The nose tire lands at 1.6 m/s with c_t = 500 N s/m: its push jumps from 0 to 800 N.  The core cuts the
    step there and tells the stage at the cut which side it is on (before: off the ground, after: on it); with
    the stage left to the round-off sign of the compression there, the body's heave rate was off by
    (h/6) 800 N / 1000 kg = 6e-6 m/s whatever the step (the cut 46 us into a step at 0.1 and at 0.05 ms)."""
    from mrgear.sim.reference import reference_drop

    setup = D.setup(rig.params)
    case = D.DropCase(1.5, pitch=0.08, derotation_time=0.13, derotation_rate=0.2)
    for dt in (1e-4, 5e-5):
        [r] = D.run_drops(setup, [case], [D.law("passive", setup)], duration=0.13, dt=dt, record_rate=1 / dt)
        landed = r.tires_off_ground()["nose_tire"]["first_contact_s"]
        assert 0.1221 < landed < 0.1222
        _, _, qd = reference_drop(setup, case, duration=0.13, t_eval=r.t)
        after = np.searchsorted(r.t, landed + 5e-4)
        assert abs(r["z_vel"][after] - qd[after, 0]) < 3e-8     # m/s (7.5e-9 and 4.2e-10 measured)
        assert abs(r["phi_vel"][after] - qd[after, 1]) < 7e-8   # rad/s
