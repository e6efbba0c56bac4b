"""Drops and touchdowns (issue 11): energy balance, closed forms, the reference solver, the CLI."""

from __future__ import annotations

import csv
from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.optimize import brentq

from mrgear.analysis.cli import main
from mrgear.sim import drop as D
from mrgear.sim.reference import reference_drop
from mrgear.sim.gains import load_gains
from mrgear.sim.parameters import load_parameters

pytestmark = pytest.mark.slow  # compiles kernels of several models or runs long (make check skips it)

SINKS = [3.05, 3.66]


@pytest.fixture(scope="module")
def rigs():
    return {m: D.setup(load_parameters(model=m)) for m in ("droprig", "droprig_mr")}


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


@pytest.mark.parametrize("model,voltage", [("droprig", 0.0), ("droprig_mr", 2.0)])
def test_kernel_agrees_with_the_scipy_reference(rigs, model, voltage):
    drop = rigs[model]
    law = "passive" if voltage == 0 else f"constant:{voltage:g}"
    r = D.run_drops(drop, [D.DropCase(3.05)], [D.law(law, drop)], duration=0.5)[0]
    t, q, _ = reference_drop(drop, D.DropCase(3.05), voltage=voltage, duration=0.5, t_eval=r.t)
    # at the default 0.5 ms step: pointwise within 5e-5 m, the accuracy the default step is chosen by
    assert r.case.sink == 3.05 and D.DEFAULT_DT == 5e-4
    for j, c in enumerate(drop.coordinates):
        assert np.max(np.abs(r[c] - q[:, j])) < 5e-5, c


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


@pytest.mark.parametrize("edit,message", [
    (("gas_volume = 3.0e-3", "gas_volume = 1.0e-3"), "swept volume"),
    (("stiffness = 1.0e6", "stiffness = -1.0"), "[element.tire] stiffness"),
    (("polytropic_index = 1.1", "polytropic_index = 3.0"), "polytropic_index"),
    (("orifice_area = 3.0e-4", "orifce_area = 3.0e-4"), "missing key(s) ['orifice_area']"),
    (("[element.tire]", "[element.tyre]"), "missing table(s) ['element.tire']"),
    (("L = 1.0", "L = -1.0"), "ratio must not be negative"),
])
def test_bad_element_parameters_are_one_line_errors(tmp_path, capsys, edit, message):
    from mrgear.sim.parameters import PARAMS_DIR

    text = (PARAMS_DIR / "droprig.toml").read_text()
    assert edit[0] in text
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace(edit[0], edit[1], 1))
    assert main(["droptest", "--model", "droprig", "--params", str(bad), "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("mrgear droptest: error:") and message in err and "\n" not in err
    assert not (tmp_path / "o").exists()


def test_drop_models_taxi_and_ride_models_do_not_drop(tmp_path, capsys):
    """A drop rig taxis like any model (from its static equilibrium); a model without tires cannot be dropped."""
    from mrgear.sim.road import SCENARIOS_DIR

    bump = str(SCENARIOS_DIR / "bump.toml")
    assert main(["simulate", "--model", "droprig", "--scenario", bump, "--out", str(tmp_path / "s")]) == 0
    assert main(["droptest", "--model", "quarter_car", "--out", str(tmp_path / "d")]) == 1
    assert "not a drop model" in capsys.readouterr().err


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


@pytest.mark.parametrize("edit,message", [
    (('kind = "tire"', 'kind = "tyre"'), "kind = 'tyre': must be one of"),
    (('bottom = "ground"', 'bottom = "z1"'), "a tire's bottom must be a runway [[input]]"),
    (('lift_on = "z1"', 'lift_on = "z9"'), "[gravity] unknown coordinate(s) ['z9']"),
    (('acceleration = "g"', 'acceleration = "gee"'), "[gravity] acceleration = 'gee' is not a declared parameter"),
    (('bottom = "z2"', 'bottom = "ground"'), "only a kind = \"tire\" element may end on a runway input"),
])
def test_bad_drop_model_descriptions_are_one_line_errors(tmp_path, capsys, edit, message):
    from mrgear.derive.description import MODELS_DIR

    text = (MODELS_DIR / "droprig.toml").read_text()
    assert edit[0] in text
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace(edit[0], edit[1], 1))
    assert main(["--generated", str(tmp_path / "gen"), "derive", str(bad)]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("mrgear derive: error:") and message in err, err
    assert not (tmp_path / "gen").exists() or not any((tmp_path / "gen").iterdir())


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
