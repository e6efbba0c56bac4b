"""sim.drop (issue 11): drops of the rigs, energy balance, closed forms, bottoming, what may be dropped."""

from __future__ import annotations

import csv
from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.optimize import brentq

from mrgear.analysis.cli import main
from mrgear.sim import drop as D
from mrgear.sim.gains import load_gains
from mrgear.sim.parameters import load_parameters

pytestmark = pytest.mark.slow  # compiles kernels of several models or runs long (make check skips it)

SINKS = [3.05, 3.66]


@pytest.fixture(scope="module")
def drops(rigs):
    out = {}
    for name, drop in rigs.items():
        laws = ["passive"] if name == "droprig" else ["passive", "constant:5", "skyhook", "force-tracking"]
        gains = load_gains(None, drop.params.numeric())
        out[name] = D.run_drops(drop, [D.DropCase(s) for s in SINKS], [D.law(lw, drop, gains) for lw in laws])
    return out


def test_energy_balance_closes_and_tires_never_pull(drops):
    for results in drops.values():
        for r in results:
            s = r.summary()
            assert s["energy_balance_rel_err"] < 1e-2, (r.law, r.case)
            assert s["impact_energy_J"] > 0.5 * 7120 * r.case.sink ** 2 * 0.95
            assert np.min(r.tire_force()) >= 0.0
            if r.drop.name == "droprig":  # orifice and tire damping only dissipate (an MR valve's hysteretic
                # Bouc-Wen term gives back a little when its voltage drops: sim.force_elements)
                assert np.all(np.diff(r["energy_dissipated"]) >= -1e-9 * r["energy_dissipated"][-1])


def test_mr_strut_goal_efficiency_and_no_bottoming(drops):
    by = {(r.law, r.case.sink): r.summary() for r in drops["droprig_mr"]}
    tracked = by[("force-tracking", 3.05)]
    assert tracked["efficiency"] >= 0.85
    assert not by[("force-tracking", 3.66)]["bottomed"]
    # the MR valve's range: low efficiency at 0 V (Kang et al. 2023 measured 42 %), high under control
    assert by[("passive", 3.05)]["efficiency"] < 0.5
    assert tracked["strut_force_max_N"] < by[("constant:5", 3.05)]["strut_force_max_N"]


def test_bottoming_is_detected_and_reported(rigs, tmp_path, capsys):
    # the shipped gas spring (0.175 L left at full stroke) cannot bottom; a 3x larger gas volume can
    from mrgear.sim.parameters import PARAMS_DIR

    soft = tmp_path / "soft.toml"
    soft.write_text((PARAMS_DIR / "droprig.toml").read_text().replace("gas_volume = 3.0e-3", "gas_volume = 9.0e-3"))
    drop = D.setup(load_parameters(soft, "droprig"))
    r = D.run_drops(drop, [D.DropCase(5.0)], [D.law("passive", drop)], duration=0.4)[0]
    assert r.summary()["bottomed"] and r.summary()["s_max_m"] > 0.25
    assert main(["droptest", "--model", "droprig", "--params", str(soft), "--sink", "5", "--duration", "0.4",
                 "--out", str(tmp_path / "b")]) == 0
    assert "BOTTOMED" in capsys.readouterr().out
    rows = list(csv.DictReader(open(tmp_path / "b" / "summary.csv")))
    assert rows[0]["bottomed"] == "True"


def _linear_rig(drop):
    """The rig with C_h = 0 and a linear gas law (the tangent at full extension)."""
    strut = replace(drop.params.elements["strut"], gas_law="linear", oil_density=0.0)
    params = replace(drop.params, elements=dict(drop.params.elements, strut=strut))
    return D.setup(params), strut


def test_linear_rig_equals_two_mass_linear_solution(rigs):
    drop, strut = _linear_rig(rigs["droprig"])
    v = drop.params.values
    m1, m2, g, L = v["m1"], v["m2"], v["g"], v["L"]
    tire = drop.params.elements["tire"]
    k_gas = strut.polytropic_index * strut.preload * strut.piston_area / strut.gas_volume
    sink, duration, dt = 3.05, 0.05, 1e-5
    x0 = D.initial_state(drop, D.DropCase(sink))
    n_steps = int(round(duration / dt))
    run = D.run_drops(drop, [D.DropCase(sink)], [D.law("passive", drop)], duration=duration, dt=dt,
                      record_rate=1 / dt)[0]
    out = np.column_stack([run[c] for c in drop.coordinates])
    t = np.arange(n_steps + 1) * dt
    assert np.allclose(run.t, t)

    def system(stop: bool):
        # y = [z1, z2, v1, v2]; c = z2 - z1, d = -z2; P = p0 A + (k_gas + k_stop [c < 0]) c; T = kt d + ct d'
        k = k_gas + (strut.stop_stiffness if stop else 0.0)
        A = np.zeros((4, 4))
        A[0, 2] = A[1, 3] = 1.0
        A[2, :] = [-k / m1, k / m1, 0, 0]
        A[3, :] = [k / m2, (-k - tire.stiffness) / m2, 0, -tire.damping / m2]
        b = np.array([0, 0, (strut.preload - m1 * g + L * (m1 + m2) * g) / m1, (-strut.preload - m2 * g) / m2])
        return A, b

    def flow(A, b, y0, tau):
        big = np.zeros((5, 5))
        big[:4, :4], big[:4, 4] = A, b
        return (expm(big * tau) @ np.append(y0, 1.0))[:4]

    y0 = x0[[0, 1, 2, 3]]
    A1, b1 = system(True)
    # phase 1 on the top stop (c < 0), phase 2 off it: switch where c crosses 0
    c_of = lambda tau: (lambda y: y[1] - y[0])(flow(A1, b1, y0, tau))
    t_switch = brentq(c_of, 1e-7, 0.02)
    y_switch = flow(A1, b1, y0, t_switch)
    A2, b2 = system(False)
    exact = np.array([flow(A1, b1, y0, tau) if tau < t_switch else flow(A2, b2, y_switch, tau - t_switch) for tau in t])
    for j in range(2):
        # RK4 at 1e-5 s across the stop's switch: first order there, 1e-5 of the motion
        assert np.max(np.abs(out[:, j] - exact[:, j])) < 1e-5 * np.max(np.abs(exact[:, j]))
    assert np.all(-exact[1:, 1] > 0)  # the tire stayed on the ground: no lift-off in the window


def test_slow_drop_without_lift_settles_at_the_static_stroke_of_the_gas_law(rigs):
    drop = D.setup(rigs["droprig"].params, lift=0.0)
    r = D.run_drops(drop, [D.DropCase(0.1)], [D.law("passive", drop)], duration=10.0, record_rate=100)[0]
    strut = drop.params.elements["strut"]
    static = strut.static_compression(drop.params.values["m1"] * drop.params.values["g"])
    settled = r["compression_strut"][-200:].mean()  # the quadratic orifice leaves a slow small oscillation
    assert settled == pytest.approx(static, abs=1e-3)


def test_drop_models_taxi_and_ride_models_do_not_drop(tmp_path, capsys):
    """A drop rig taxis like any model (from its static equilibrium); a model without tires cannot be dropped."""
    from mrgear.sim.road import SCENARIOS_DIR

    bump = str(SCENARIOS_DIR / "bump.toml")
    assert main(["simulate", "--model", "droprig", "--scenario", bump, "--out", str(tmp_path / "s")]) == 0
    assert main(["droptest", "--model", "quarter_car", "--out", str(tmp_path / "d")]) == 1
    assert "not a drop model" in capsys.readouterr().err


def test_lift_that_follows_the_speed_moves_the_centre_of_mass_as_its_closed_form():
    """Lift factor L(t) = L0 (V(t)/V0)^2 with V = V0 + a t (issue 21 part 1): in free flight the rig's centre of
    mass accelerates at g (L(t) - 1) whatever its strut does, so z_cm(t) = z_cm(0) + g (c t^3 / 3 + c^2 t^4 / 12)
    for L0 = 1 and c = a / V0.  RK4 integrates that quartic exactly: the match is to round-off."""
    from mrgear.sim.drop import DropCase, law, run_drops, setup
    from mrgear.sim.parameters import load_parameters

    params = load_parameters(None, "droprig")
    drop = setup(params, 1.0)
    v0, a = 60.0, -6.0
    # from 0.25 m up the tire meets the ground at about 0.92 s: free flight before 0.85 s (0.20 m down)
    [r] = run_drops(drop, [DropCase(0.0, clearance=0.25)], [law("passive", drop)], duration=1.0, lift_speed=(v0, a))
    m1, m2, g = (params.values[k] for k in ("m1", "m2", "g"))
    zc = (m1 * r["z1"] + m2 * r["z2"]) / (m1 + m2)
    c = a / v0
    expected = zc[0] + g * (c * r.t ** 3 / 3 + c * c * r.t ** 4 / 12)
    free = r.t < 0.85
    assert np.max(np.abs(zc - expected)[free]) < 1e-9
    assert np.max(np.abs(zc - zc[0])[free]) > 0.19  # the schedule acted: constant lift would not move it


def test_lift_that_follows_the_speed_agrees_with_the_reference_solver():
    """The reference solver's own lift schedule (sim/reference.py), through the touchdown, and to a stop within
    the run (V = 0 at 0.75 s: the lift is gone, and stays gone)."""
    from mrgear.sim.drop import DropCase, law, run_drops, setup
    from mrgear.sim.parameters import load_parameters
    from mrgear.sim.reference import reference_drop

    drop = setup(load_parameters(None, "droprig"), 1.0)
    case = DropCase(1.0, clearance=0.05)
    for v0, a in ((60.0, -6.0), (6.0, -8.0)):
        [r] = run_drops(drop, [case], [law("passive", drop)], duration=1.0, lift_speed=(v0, a))
        t, q, _ = reference_drop(drop, case, duration=1.0, t_eval=r.t, lift_speed=(v0, a))
        for j, name in enumerate(drop.coordinates):
            assert np.max(np.abs(r[name] - q[:, j])) < 5e-6, (v0, a, name)  # m (2.3e-6 measured), of 0.3 m motions
    [steady] = run_drops(drop, [case], [law("passive", drop)], duration=1.0)
    assert np.max(np.abs(steady["z1"] - r["z1"])) > 0.01  # the stopping lift moved the body 500x the tolerance
