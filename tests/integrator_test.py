"""sim.core.integrator and one step of the kernel: the ETD-RK4 weights, the input interpolation, RK4's local error.

Each piece against an independent route: the weights' series against their closed
forms in extended precision (mpmath), the Hermite interpolation against cubics it
must reproduce exactly, and one kernel step of a mass on a spring against the
oscillator's closed-form solution (and against RK4's own amplification matrix).
"""

from __future__ import annotations

from math import factorial

import numpy as np
import pytest
from scipy.linalg import expm

from mrgear.sim.core import integrator
from mrgear.sim.core.kernel import structure
from mrgear.sim.parameters import load_parameters


@pytest.mark.parametrize("w", [-0.5 + 1e-12, -0.25, 0.3, 0.5 - 1e-12])
def test_etd_series_equal_their_closed_forms_where_both_are_accurate(w):
    """At |w| just under 0.5 the series are used; their closed forms (in extended precision) agree to 1e-15."""
    h = 1.0
    out = np.zeros((1, 5))
    integrator.etd_coefficients(w / h, h, out, 0)
    from mpmath import mp, mpf, exp
    mp.dps = 40
    wm = mpf(w)
    ew = exp(wm)
    closed = [exp(wm / 2), (exp(wm / 2) - 1) / wm, (-4 - wm + ew * (4 - 3 * wm + wm * wm)) / wm ** 3,
              (2 + wm + ew * (-2 + wm)) / wm ** 3, (-4 - 3 * wm - wm * wm + ew * (4 - wm)) / wm ** 3]
    for got, want in zip(out[0], closed):
        assert abs(got - float(want)) <= 1e-15 * abs(float(want))



def _etd_closed_forms(w: float) -> list[float]:
    from mpmath import exp, mp, mpf

    mp.dps = 40
    wm = mpf(w)
    ew = exp(wm)
    return [float(v) for v in (exp(wm / 2), (exp(wm / 2) - 1) / wm, (-4 - wm + ew * (4 - 3 * wm + wm * wm)) / wm ** 3,
                               (2 + wm + ew * (-2 + wm)) / wm ** 3, (-4 - 3 * wm - wm * wm + ew * (4 - wm)) / wm ** 3)]


@pytest.mark.parametrize("w", [-0.5, 0.5])
def test_etd_weights_at_the_switch_agree_on_both_sides(w):
    """At |w| = 0.5 the kernel switches from the series to the closed forms: the closed forms there agree with
    extended precision to 1e-13 (their cancellation costs a few digits, 1/w^3 ~ 8), and the series just inside
    the switch give the same weights (to the slope times the 1e-12 moved)."""
    h = 1.0
    closed, series = np.zeros((1, 5)), np.zeros((1, 5))
    integrator.etd_coefficients(w / h, h, closed, 0)
    inside = w * (1 - 2e-12)
    assert abs(inside) < integrator.ETD_SERIES_RADIUS <= abs(w)
    integrator.etd_coefficients(inside / h, h, series, 0)
    for got, want in zip(closed[0], _etd_closed_forms(w)):
        assert abs(got - want) <= 1e-13 * abs(want)
    # the weights' slopes in w are below 1 and w moved by 1e-12: no jump at the switch beyond that
    np.testing.assert_allclose(series[0], closed[0], rtol=0, atol=2e-12)


def test_etd_tends_to_rk4_weights():
    out = np.zeros((1, 5))
    integrator.etd_coefficients(0.0, 0.01, out, 0)
    np.testing.assert_allclose(out[0], [1.0, 0.005, 0.01 / 6, 0.01 / 6, 0.01 / 6], rtol=1e-15)
    series = integrator.etd_series()
    assert series[1, -1] == pytest.approx(4 / factorial(3) - 3 / factorial(2) + 1)


def test_runway_interpolation_is_exact_on_cubics():
    """Two cubic Hermite segments through values and rates reproduce any cubic exactly."""
    rng = np.random.default_rng(1)
    c = rng.normal(size=4)
    f = lambda t: c[0] + c[1] * t + c[2] * t ** 2 + c[3] * t ** 3  # noqa: E731
    df = lambda t: c[1] + 2 * c[2] * t + 3 * c[3] * t ** 2  # noqa: E731
    length = 0.37
    t = np.array([0.0, 0.5 * length, length])
    out, out_rate = np.zeros(1), np.zeros(1)
    for frac in np.linspace(0, 1, 17):
        integrator.hermite(np.array([f(t[0])]), np.array([df(t[0])]), np.array([f(t[1])]), np.array([df(t[1])]),
                           np.array([f(t[2])]), np.array([df(t[2])]), frac, length, out, out_rate)
        assert out[0] == pytest.approx(f(frac * length), abs=1e-14)
        assert out_rate[0] == pytest.approx(df(frac * length), abs=1e-13)


OSCILLATOR = """
[model]
name = "oscillator"
[[parameter]]
name = "m"
group = "body"
kind = "mass"
unit = "kg"
[[parameter]]
name = "k"
group = "body"
kind = "stiffness"
unit = "N/m"
[[coordinate]]
name = "z"
inertia = "m"
[[input]]
name = "ground"
[[spring]]
name = "spring"
stiffness = "k"
between = ["z", "ground"]
"""


@pytest.fixture(scope="module")
def oscillator(tmp_path_factory):
    """The oscillator derived into a directory of its own: (structure, plant values, omega [rad/s])."""
    from mrgear.derive.codegen import generate
    from mrgear.sim.core import kernel as core

    tmp = tmp_path_factory.mktemp("oscillator")
    (tmp / "oscillator.toml").write_text(OSCILLATOR)
    (tmp / "params.toml").write_text("[body]\nm = 2.0\nk = 800.0\n")
    mp = pytest.MonkeyPatch()
    mp.setenv("MRGEAR_GENERATED_DIR", str(tmp / "gen"))
    generate(tmp / "oscillator.toml")
    params = load_parameters(tmp / "params.toml", "oscillator")
    st = structure("oscillator")
    yield st, core.plant_values(st, params), (800.0 / 2.0) ** 0.5
    mp.undo()


def _one_step(oscillator, dt: float, y0) -> np.ndarray:
    """[z, zdot] after one kernel step of dt from y0 (no force element, no input, no law)."""
    from mrgear.sim.core import kernel as core
    from mrgear.sim.core.inputs import inputs_for

    st, plant, _ = oscillator
    out = core.run_batch(st, [plant], [inputs_for(None, 1, 0.0, dt, 1)], core.Steps(dt, 1, 1, 1),
                         [core.Law(0, np.zeros(0), np.zeros((2, 2)), 5.0)], np.asarray(y0, float)[None],
                         energy=False, record=True)[0]
    assert out.ok and out.records.shape[0] == 2
    return out.records[-1, :2]


def test_one_step_of_a_linear_oscillator_against_its_exact_solution(oscillator):
    """A mass on a spring (omega = 20 rad/s), no force element: one step is RK4 exactly, and its error against
    the closed form z(t) = z0 cos(wt) + v0/w sin(wt) is RK4's local error, O(dt^5).

    For y' = A y RK4's step is the degree-4 Taylor polynomial of exp(dt A), so the error is
    -(dt A)^5 y0 / 5! + O(dt^6): with A^2 = -w^2, that is -dt^5 w^4 [v0, -w^2 z0] / 120, within (w dt)/2 of it
    (the next terms), and it shrinks 2^5 = 32 times when dt halves."""
    _, _, omega = oscillator
    A = np.array([[0.0, 1.0], [-omega ** 2, 0.0]])
    y0 = np.array([0.01, 0.3])  # m, m/s: both components' leading errors nonzero
    errors = []
    for dt in (2e-3, 1e-3):
        got = _one_step(oscillator, dt, y0)
        taylor4 = sum(np.linalg.matrix_power(dt * A, k) @ y0 / factorial(k) for k in range(5))
        np.testing.assert_allclose(got, taylor4, rtol=1e-14, atol=0)  # RK4, to rounding
        th = omega * dt
        exact = np.array([y0[0] * np.cos(th) + y0[1] / omega * np.sin(th),
                          -y0[0] * omega * np.sin(th) + y0[1] * np.cos(th)])
        np.testing.assert_allclose(exact, expm(dt * A) @ y0, rtol=1e-14)  # two routes to the exact solution
        leading = -np.linalg.matrix_power(dt * A, 5) @ y0 / factorial(5)  # the first term RK4 leaves out
        error = got - exact
        assert np.all(np.abs(error - leading) <= th / 2 * np.abs(leading)), (dt, error, leading)
        errors.append(np.abs(error))
    ratio = errors[0] / errors[1]
    assert np.all((30 < ratio) & (ratio < 34)), ratio  # 2^5 (1 + O(w dt))
