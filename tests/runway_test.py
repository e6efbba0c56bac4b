"""ISO 8608 roughness, discrete events and speed profiles."""

import numpy as np
import pytest

from mrgear.sim.road import ISO8608_GD_N0, Event, Roughness, ScenarioError, SpatialRunway, TireLayout, load_scenario


@pytest.mark.slow  # long ISO 8608 tracks for the variance
def test_roughness_variance_follows_the_psd():
    """Gd(n) = Gd(n0) (n/n0)^-2: the variance in [n1, n2] is Gd(n0) n0^2 (1/n1 - 1/n2)."""
    r = Roughness("B", seed=3, n_min=0.05, n_max=10.0, components=400)
    s = np.linspace(0, 4000, 400001)
    h, _ = r.exact(s, "left")
    expected = ISO8608_GD_N0["B"] * 0.1 ** 2 * (1 / 0.05 - 1 / 10.0)
    assert np.var(h) == pytest.approx(expected, rel=0.05)


def test_interpolated_profile_equals_the_exact_sum():
    r = Roughness("C", seed=1)
    s = np.linspace(3.0, 90.0, 20001)
    h, dh = r.height_and_slope(s, "right")
    he, dhe = r.exact(s, "right")
    assert np.abs(h - he).max() < 1e-5 * he.std()
    assert np.abs(dh - dhe).max() < 1e-3 * dhe.std()


def test_same_seed_same_runway_and_tracks_differ():
    a, b = Roughness("C", 7), Roughness("C", 7)
    s = np.linspace(0, 50, 1000)
    np.testing.assert_array_equal(a.exact(s, "left")[0], b.exact(s, "left")[0])
    assert not np.allclose(a.exact(s, "left")[0], a.exact(s, "right")[0])
    assert not np.allclose(a.exact(s, "left")[0], Roughness("C", 8).exact(s, "left")[0])


@pytest.mark.slow  # an aircraft run on a rough runway
def test_rear_tire_sees_the_nose_bumps_a_wheelbase_later(params, model):
    layout = TireLayout.of(model)
    assert layout.offsets == pytest.approx((0.0, 9.7, 9.7))  # a + b behind the nose gear
    offsets, tracks = layout.offsets, layout.spatial_tracks("left")
    assert tracks == ("left", "left", "right")
    rw = SpatialRunway(offsets, tracks, speed=12.0, roughness=Roughness("B", 2))
    delay = offsets[1] / 12.0
    t = np.linspace(1.0, 5.0, 400)
    np.testing.assert_allclose(rw.displacement(t + delay)[:, 1], rw.displacement(t)[:, 0], atol=1e-9)
    # velocity is the slope times the speed, i.e. the time derivative
    tt = np.linspace(1.0, 2.0, 200001)
    num = np.gradient(rw.displacement(tt)[:, 2], tt)
    np.testing.assert_allclose(rw.velocity(tt)[1:-1, 2], num[1:-1], atol=2e-3 * np.abs(num).max())


def test_events_and_ramped_speed():
    bump = Event("bump", position=10.0, length=2.0, height=0.03)
    pothole = Event("pothole", position=20.0, length=1.0, height=0.02, track="right")
    step = Event("step", position=30.0, length=0.1, height=0.01)
    rw = SpatialRunway((0.0, 5.0, 5.0), ("left", "left", "right"), speed=5.0, acceleration=1.0,
                       events=(bump, pothole, step))
    # nose at 11 m when 5 t + t^2/2 = 11
    t = (-5 + np.sqrt(25 + 22)) / 1.0
    assert rw.displacement(t)[0, 0] == pytest.approx(0.03)
    t_pot = (-5 + np.sqrt(25 + 2 * 25.5)) / 1.0  # rear tires at 20.5 m
    d = rw.displacement(t_pot)[0]
    assert d[1] == pytest.approx(0.0) and d[2] == pytest.approx(-0.02)
    assert rw.displacement(20.0)[0, 0] == pytest.approx(0.01)  # past the step


@pytest.mark.parametrize("extra,message", [
    ("[runway]\ntype = 'iso8608'\nclass = 'Z'\n", r"class = 'Z': unknown ISO 8608 class"),
    ("[runway]\ntype = 'smooth'\n[[event]]\ntype = 'bump'\nposition = 5\nlength = -2\nheight = 0.01\n", r"length = -2: must be positive"),
    ("[runway]\ntype = 'smooth'\n[[event]]\ntype = 'ramp'\nposition = 5\nlength = 2\nheight = 0.01\n", r"type = 'ramp': unknown"),
    ("[runway]\ntype = 'iso8608'\nclass = 'B'\nnose_track = 'middle'\n", r"nose_track = 'middle'"),
])
def test_bad_runway_files(tmp_path, params, extra, message):
    path = tmp_path / "r.toml"
    path.write_text("[scenario]\nduration = 4\ntaxi_speed = 10\n" + extra)
    with pytest.raises(ScenarioError, match=message):
        load_scenario(path, params.numeric())


def test_reversing_taxi_is_refused(tmp_path, params):
    path = tmp_path / "r.toml"
    path.write_text("[scenario]\nduration = 4\ntaxi_speed = 2\ntaxi_acceleration = -1\n[runway]\ntype = 'smooth'\n")
    with pytest.raises(ScenarioError, match="stop and reverse"):
        load_scenario(path, params.numeric())


@pytest.mark.slow  # an aircraft run on the shipped rough runway
def test_shipped_rough_scenario_runs(params):
    from mrgear.sim.road import SCENARIOS_DIR
    from mrgear.sim.simulate import simulate
    sc = load_scenario(SCENARIOS_DIR / "rough_c.toml", params.numeric())
    r = simulate(params, sc)
    assert r.metrics()["xp1_acc"]["rms"] > 0.5
