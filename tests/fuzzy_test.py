"""The Mamdani controller: exact kernel law vs numpy inference vs scikit-fuzzy."""

import numpy as np
import pytest

from mrgear.sim.controllers import build
from mrgear.sim.controllers import fuzzy as fz

GRID = np.meshgrid(np.linspace(-1.0, 1.0, 41), np.linspace(-10.0, 10.0, 41), indexing="ij")


@pytest.fixture(scope="module")
def skfuzzy_grid():
    """The same sets, rules and centroid built with scikit-fuzzy's control API."""
    skfuzzy = pytest.importorskip("skfuzzy")
    from skfuzzy import control as ctrl

    def sets(var, lo, hi, names):
        c = np.linspace(lo, hi, len(names))
        w = c[1] - c[0]
        for name, ci in zip(names, c):
            var[name] = skfuzzy.trimf(var.universe, [max(lo, ci - w), ci, min(hi, ci + w)])

    # universes that contain every set's peak, so interpolation between points is exact
    x = ctrl.Antecedent(np.linspace(-1, 1, 601), "x")
    v = ctrl.Antecedent(np.linspace(-10, 10, 601), "v")
    u = ctrl.Consequent(np.linspace(0, 5, fz.OUTPUT_POINTS), "u", defuzzify_method="centroid")
    sets(x, -1, 1, fz.INPUT_SETS)
    sets(v, -10, 10, fz.INPUT_SETS)
    sets(u, 0, 5, fz.OUTPUT_SETS)
    rules = [ctrl.Rule(x[xs] & v[vs], u[fz.TABLE1[i][j]])
             for i, xs in enumerate(fz.INPUT_SETS) for j, vs in enumerate(fz.INPUT_SETS)]
    sim = ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules))
    out = np.empty(GRID[0].shape)
    for idx in np.ndindex(out.shape):
        sim.input["x"] = GRID[0][idx]
        sim.input["v"] = GRID[1][idx]
        sim.compute()
        out[idx] = sim.output["u"]
    return out


@pytest.mark.slow  # scikit-fuzzy's control API over the grid: minutes in pure Python
def test_numpy_inference_equals_scikit_fuzzy(skfuzzy_grid):
    np.testing.assert_allclose(fz.infer(*GRID), skfuzzy_grid, atol=1e-3)


@pytest.mark.slow  # the same grid; the kernel law against the NumPy inference stays fast
def test_kernel_law_equals_scikit_fuzzy(skfuzzy_grid):
    np.testing.assert_allclose(fz.exact_voltage(*GRID), skfuzzy_grid, atol=1e-3)


def test_kernel_law_equals_numpy_inference_everywhere():
    rng = np.random.default_rng(0)
    x, v = rng.uniform(-1.2, 1.2, 3000), rng.uniform(-12, 12, 3000)
    np.testing.assert_allclose(fz.exact_voltage(x, v), fz.infer(x, v), atol=1e-5)


def test_kernel_law_is_the_exact_centroid():
    """Against the centroid of the aggregated output sampled at 2 million points (numpy's memberships and
    strengths; the trapezoids err only in the cells with a kink, by less than 1e-11 V): the kernel's closed
    form between the output peaks leaves no error but rounding."""
    rng = np.random.default_rng(3)
    x, v = rng.uniform(-1.1, 1.1, 20), rng.uniform(-11.0, 11.0, 20)
    strength = fz.set_strengths(np.clip(x, -1, 1), np.clip(v, -10, 10))
    u = np.linspace(0.0, 5.0, 2_000_001)
    sets = fz.triangles(u, 0.0, 5.0, 4)
    for n in range(x.size):
        mu = np.max(np.minimum(strength[:, n, None], sets), axis=0)
        assert fz.exact_voltage(x[n], v[n]) == pytest.approx(fz.piecewise_linear_centroid(u, mu[None])[0], abs=1e-9)


def _kink_trapezoids(a, b):
    """Area and moment of max(min(a, 1 - t), min(b, t)) on [0, 1]: trapezoids between its kinks, sorted by numpy."""
    t = np.unique(np.clip([0.0, 1.0, 0.5, a, b, 1.0 - a, 1.0 - b], 0.0, 1.0))
    g = np.maximum(np.minimum(a, 1.0 - t), np.minimum(b, t))
    t0, t1, g0, g1 = t[:-1], t[1:], g[:-1], g[1:]
    return (np.sum(0.5 * (t1 - t0) * (g0 + g1)),
            np.sum((t1 - t0) * (g0 * (2.0 * t0 + t1) + g1 * (t0 + 2.0 * t1)) / 6.0))


def test_the_closed_form_between_peaks_is_the_sum_of_trapezoids_between_the_kinks():
    """Between two output peaks the aggregated output is linear between its kinks: the closed form
    (fuzzy._between_peaks) is their trapezoids' area and moment, on a grid of strengths and at its corners."""
    levels = np.concatenate([np.linspace(0.0, 1.0, 41), [0.5 - 1e-12, 0.5 + 1e-12, 1e-15]])
    for a in levels:
        for b in levels:
            area, moment = fz._between_peaks(a, b)
            want_area, want_moment = _kink_trapezoids(a, b)
            assert abs(area - want_area) < 1e-15 and abs(moment - want_moment) < 1e-15, (a, b)
    assert fz._between_peaks(0.0, 0.0) == (0.0, 0.0)  # neither set fires
    assert fz._between_peaks(1.0, 1.0) == pytest.approx((0.75, 0.375), abs=1e-16)


def test_zero_inputs_give_centroid_of_ze():
    """paper.md §5: the ZE triangle on [0, 5/3] has its centroid at 5/9 V."""
    assert fz.exact_voltage(0.0, 0.0) == pytest.approx(5 / 9, abs=1e-12)


def test_rule_table_reading():
    """paper.md §2.6 (PK -> PS, PO -> PM) and rows = displacement: at the set peaks the output is that rule's set."""
    peaks_x, peaks_v = np.linspace(-1, 1, 7), np.linspace(-10, 10, 7)
    centroid = {"ZE": 5 / 9, "PS": 5 / 3, "PM": 10 / 3, "PB": 5 - 5 / 9}
    for i, xv in enumerate(peaks_x):
        for j, vv in enumerate(peaks_v):
            assert fz.exact_voltage(xv, vv) == pytest.approx(centroid[fz.TABLE1[i][j]], abs=1e-9)
    assert fz.TABLE1[3][2] == "PS" and fz.TABLE1[4][0] == "PM"  # the paper's PK and PO


def test_input_gains_scale_the_inputs():
    assert fz.exact_voltage(0.01, 0.1, gain_x=10, gain_v=10) == pytest.approx(fz.exact_voltage(0.1, 1.0))


def test_fuzzy_on_a_vehicle_that_is_not_the_papers_is_sized_by_it(tmp_path, capsys):
    """Issue 17: with the paper's universes fixed, a small vehicle's gear commanded a near-constant 0.56-0.8 V.
    Sized from a passive run of the scenario, the quarter car's voltage varies (std over mean 0.5 on ISO 8608
    class C), and `tune --law fuzzy` reaches J <= 1 (it may keep the valve passive, J = 1: on a short bump above
    the body's resonance damping only adds acceleration)."""
    from mrgear.analysis.cli import main
    from mrgear.sim.gains import load_gains
    from mrgear.sim.parameters import load_parameters
    from mrgear.sim.road import SCENARIOS_DIR, load_scenario
    from mrgear.sim.simulate import simulate

    params = load_parameters(None, "quarter_car")
    model = params.numeric()
    law = build("fuzzy", model, load_gains(None, model), params)
    assert not law.sized  # quarter_car.gains.toml gives no universes: they come from the run
    voltage = simulate(params, load_scenario(SCENARIOS_DIR / "rough_c.toml", model), law)["voltage_mr"]
    assert voltage.std() >= 0.1 * voltage.mean() > 0
    scenario = tmp_path / "bump.toml"
    scenario.write_text((SCENARIOS_DIR / "bump.toml").read_text().replace("duration = 5.0", "duration = 2.0"))
    out = tmp_path / "tune"
    assert main(["tune", "--model", "quarter_car", "--law", "fuzzy", "--scenario", str(scenario), "--particles", "6",
                 "--iterations", "4", "--quiet", "--out", str(out)]) == 0
    import json

    assert json.loads((out / "tune.json").read_text())["best_fitness"] <= 1.0
