"""The generated simulation core: its order, breakpoints, and every element kind in every load case (its pieces: integrator_test)."""

from __future__ import annotations

import os

import numpy as np
import pytest

from mrgear.sim import drop as D
from mrgear.sim.controllers import ControllerError, FuzzyController, Passive, build
from mrgear.sim.core.inputs import RunwayAndLift, constant_lift, sample
from mrgear.sim.core.kernel import SUMMARY_COLUMNS, structure
from mrgear.sim.errors import MrgearError
from mrgear.sim.gains import load_gains
from mrgear.sim.parameters import load_parameters
from mrgear.sim.reference import integrate, outputs
from mrgear.sim.road import SCENARIOS_DIR, Runway, Scenario, Sine, TireProfile, load_scenario
from mrgear.sim.simulate import initial_state, simulate

pytestmark = pytest.mark.slow  # compiles kernels of several models or runs long (make check skips it)


# ------------------------------------------------------------------ order and breakpoints

def test_halving_the_step_shrinks_the_error_eight_times(params, scenario):
    """The paper's sine starts at each tire's onset with a jump in ground velocity: the step that ends there
    sees the left side, so the integrator keeps its order (at least 8x per halving, RK4's is 16x)."""
    reference = simulate(params, scenario, Passive(), solver="reference", rtol=1e-12, atol=1e-14)
    errors = []
    for dt in (1e-3, 5e-4, 2.5e-4):
        fast = simulate(params, scenario, Passive(), dt=dt)
        errors.append(max(np.max(np.abs(fast[s] - reference[s])) / np.max(np.abs(reference[s]))
                          for s in ("x", "theta", "beta", "xp1", "xk2", "xt3")))
    assert errors[0] / errors[1] >= 8 and errors[1] / errors[2] >= 8, errors


def test_a_breakpoint_inside_a_step_splits_it():
    """A sine starting between grid nodes: the step is split there and matches the sampled input on both sides."""
    runway = Runway((TireProfile((Sine(0.01, 3.0, 0.10003),)),))
    inputs = sample(RunwayAndLift(runway, 1, constant_lift(0.0)), 1e-3, 200)
    assert list(inputs.bp_step) == [100]
    (lo, hi), (lo2, hi2) = inputs.iv_span[inputs.bp_first[0]:inputs.bp_first[0] + 2]
    assert lo == 0 and hi == pytest.approx(0.03) and lo2 == hi and hi2 == 1.0
    first, second = inputs.iv_rate[inputs.bp_first[0]], inputs.iv_rate[inputs.bp_first[0] + 1]
    assert first[2, 0] == 0.0  # the left side of the onset: still at rest
    assert second[0, 0] == pytest.approx(0.01 * 2 * np.pi * 3.0)  # the right side: the sine's slope


# ------------------------------------------------------------------ every element kind in every load case

@pytest.fixture(scope="module")
def liftoff():
    params = load_parameters(None, "quarter_car_liftoff")
    scenario = load_scenario(SCENARIOS_DIR / "bump_10cm.toml", params.numeric())
    return params, scenario


def test_a_tire_leaves_the_road_over_a_bump_as_an_independent_radau_says(liftoff):
    params, scenario = liftoff
    fast = simulate(params, scenario, Passive(), dt=2.5e-4)
    off = fast.tires_off_ground()["tire"]
    st = structure(params.model)
    x0, _ = initial_state(params, st)
    run = integrate(params, x0, scenario.duration, scenario.runway, 0.0, rtol=1e-11, atol=1e-13)
    touches = [t for t, what in run.events if what == "tire contact"]
    assert len(touches) == 2 and off["lift_offs"] == 1, run.events  # off, then back on
    airborne = touches[1] - touches[0]
    assert off["airborne_s"] == pytest.approx(airborne, rel=1e-2)
    _, _, data = outputs(params, run, scenario.runway)
    names = [n for n, _ in __import__("mrgear.sim.records", fromlist=["x"]).signal_names(params.numeric())]
    peak_reference = np.max(-data[:, names.index("force_tire")])
    peak = -fast.summary[1][SUMMARY_COLUMNS.index("force_min")]
    assert peak == pytest.approx(peak_reference, rel=1e-2)
    assert airborne > 0.02 and peak > 2 * 285 * 9.81  # a real lift-off, a real impact


def test_a_taxi_run_with_gravity_starts_and_stays_at_its_static_equilibrium(liftoff):
    params, _ = liftoff
    flat = Scenario("flat", Runway((TireProfile(),)), 0.5, 10.0)
    r = simulate(params, flat, Passive())
    assert np.max(np.abs(r["zs_acc"])) < 1e-8 and np.max(np.abs(r["zs"] - r["zs"][0])) < 1e-10
    weight = 285.0 * 9.81
    assert -r["force_tire"][0] == pytest.approx(weight, rel=1e-9)


def test_touchdown_then_roll_out_on_a_rough_runway_balances_its_energy():
    params = load_parameters(None, "droprig_mr")
    drop = D.setup(params)
    scenario = load_scenario(SCENARIOS_DIR / "rough_c.toml", drop.model)
    result = D.run_drops(drop, [D.DropCase(3.05)], [D.law("passive", drop)], duration=2.0,
                         runway=scenario.runway)[0]
    balance = np.max(np.abs(result.energy_balance())) / result.summary()["impact_energy_J"]
    assert balance < 1e-4
    assert np.max(np.abs(result["ground_ground"])) > 1e-3  # it did roll over the roughness


@pytest.fixture(scope="module")
def oleo_nose(tmp_path_factory):
    """The jet at touchdown with an oleo-pneumatic nose gear and MR mains, derived from its description."""
    from mrgear.analysis.cli import main
    from mrgear.derive.description import MODELS_DIR
    from mrgear.sim.parameters import PARAMS_DIR

    tmp = tmp_path_factory.mktemp("oleo_nose")
    text = (MODELS_DIR / "aircraft10_touchdown.toml").read_text().replace(
        'name = "aircraft10_touchdown"', 'name = "jet_oleo_nose"')
    head, rest = text.split('name = "front"', 1)
    text = head + 'name = "front"' + rest.replace('kind = "mr_strut"', 'kind = "oleo"', 1)
    (tmp / "jet.toml").write_text(text)
    params = (PARAMS_DIR / "aircraft10_touchdown.toml").read_text()
    start = params.index("[element.front.valve]")
    end = params.index("[element.rear_left]")
    params = params[:start] + "oil_density = 850.0\ndischarge_coefficient = 0.7\norifice_area = 2.0e-4\n\n" + params[end:]
    params = params.replace("L = 1.0 ", "L = 0.0 ")
    (tmp / "jet.toml.params").write_text(params)
    gen = tmp / "gen"
    before = os.environ.get("MRGEAR_GENERATED_DIR")
    assert main(["--generated", str(gen), "derive", str(tmp / "jet.toml")]) == 0
    if before is None:
        os.environ.pop("MRGEAR_GENERATED_DIR", None)
    return tmp, gen


def test_a_model_with_an_oleo_nose_and_mr_mains_runs_simulate_compare_and_tune(oleo_nose, monkeypatch):
    from mrgear.analysis.cli import main

    monkeypatch.delenv("MRGEAR_GENERATED_DIR", raising=False)
    tmp, gen = oleo_nose
    common = ["--generated", str(gen)]
    model = ["--model", str(tmp / "jet.toml"), "--params", str(tmp / "jet.toml.params")]
    bump = ["--scenario", str(SCENARIOS_DIR / "bump.toml")]
    assert main(common + ["simulate", *model, *bump, "--controller", "skyhook", "--out", str(tmp / "sim")]) == 0
    assert main(common + ["compare", *model, *bump, "--controllers", "passive,skyhook,force-tracking",
                          "--out", str(tmp / "cmp")]) == 0
    rough = ["--scenario", str(SCENARIOS_DIR / "rough_c.toml")]  # the bump is symmetric: no roll to tune on
    assert main(common + ["tune", *model, *rough, "--law", "skyhook-continuous", "--particles", "4", "--iterations",
                          "2", "--no-de", "--quiet", "--out", str(tmp / "tune")]) == 0
    header = open(tmp / "sim" / "signals.csv").readline()
    assert "voltage_cmd_rear_left" in header and "voltage_cmd_front " not in header  # the oleo takes no voltage


def test_skyhook_and_fuzzy_in_a_drop_and_force_tracking_in_a_taxi_run():
    drop = D.setup(load_parameters(None, "droprig_mr"))
    sky, fuzzy = D.run_drops(drop, [D.DropCase(3.05)], [D.law("skyhook", drop), D.law("fuzzy", drop)],
                             duration=0.5)
    for r in (sky, fuzzy):
        assert r.summary()["energy_balance_rel_err"] < 1e-4
        assert np.ptp(r["voltage_cmd_strut"]) > 1.0  # the law switched the valve during the impact
    params = load_parameters(None, "aircraft10_touchdown").with_values(L=0.0)
    model = params.numeric()
    law = build("force-tracking", model, load_gains(None, model), params)
    scenario = load_scenario(SCENARIOS_DIR / "bump.toml", model)
    r = simulate(params, scenario, law)
    assert np.ptp(r["voltage_cmd_rear_left"]) > 0.5


def test_laws_the_model_cannot_run_are_refused_in_one_line():
    model = load_parameters(None, "aircraft10").numeric()
    with pytest.raises(ControllerError, match="kind mr_damper, which has no stroke limit"):
        build("force-tracking", model)
    rig = load_parameters(None, "droprig").numeric()
    for name in ("skyhook", "constant:2", "fuzzy"):
        with pytest.raises(ControllerError, match="has no MR element"):
            build(name, rig)
    assert build("passive", rig).name == "passive"


def test_a_sink_speed_needs_gravity():
    drop = D.setup(load_parameters(None, "droprig"))
    assert D.run_drops(drop, [D.DropCase(1.0)], [D.law("passive", drop)], duration=0.1)
    with pytest.raises(MrgearError, match="not a drop model"):
        D.setup(load_parameters(None, "quarter_car"))


def test_a_fuzzy_law_without_scales_is_sized_from_a_passive_run(params, scenario):
    model = params.numeric()
    sized = __import__("mrgear.sim.simulate", fromlist=["sized"]).sized(FuzzyController(), params, scenario)
    passive = simulate(params, scenario, Passive())
    assert sized.x_scale[0] == pytest.approx(np.max(np.abs(passive["top_front"])))
    assert sized.v_scale[2] == pytest.approx(np.max(np.abs(passive["top_vel_rear_right"])))
    assert len(sized.x_scale) == len(model.forces)
