"""`mrgear landing-loads`: the spin-up model against its closed forms, the conditions' attitudes, the loads table
on the jet, a model without pitch, and the conditions file's one-line errors."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

import mrgear
from mrgear.analysis.cli import main
from mrgear.analysis.landing_conditions import LandingConditionsError, load_conditions
from mrgear.sim import spinup
from mrgear.sim.parameters import PARAMS_DIR
from mrgear.sim.spinup import SpinUpError, SpinUpGear, rigid_spin_up_time, spin_up

JET = "aircraft10_touchdown"
JET_CONDITIONS = PARAMS_DIR / f"{JET}.landing.toml"
MAIN = SpinUpGear(5.0, 0.35, 150.0, 2e6, 0.05, 0.8, 0.1)


# ------------------------------------------------------------------ the spin-up model

def test_rigid_gear_spins_up_as_the_closed_form_says():
    """Rigid gear, constant F: drag mu F while skidding, spin-up after I V / (mu F r^2) (exactly: the tanh law's
    integral), and the wheel then rolls at V / r."""
    gear = SpinUpGear(5.0, 0.35, 150.0, math.inf, 0.05, 0.8, 0.01)
    speed, force = 80.0, 2e5
    t = np.linspace(0.0, 0.05, 2001)
    run = spin_up(gear, speed, t, np.full_like(t, force))
    constant_drag = gear.wheel_inertia * speed / (gear.friction * force * gear.rolling_radius ** 2)  # 0.0204 s
    assert run.spin_up_time == pytest.approx(rigid_spin_up_time(gear, speed, force), rel=1e-4)
    assert run.spin_up_time == pytest.approx(constant_drag, rel=0.01)  # S_ref = 0.01 rounds the end off by 0.85 %
    skidding = t < 0.9 * constant_drag
    np.testing.assert_allclose(run.drag[skidding], gear.friction * force, rtol=1e-6)
    omega = gear.friction * force * gear.rolling_radius / gear.wheel_inertia * t  # constant angular acceleration
    np.testing.assert_allclose(run.omega[skidding], omega[skidding], rtol=1e-6, atol=1e-9)
    assert run.omega[-1] * gear.rolling_radius == pytest.approx(speed, rel=2e-3)
    assert run.peak_aft == pytest.approx(gear.friction * force, rel=1e-9) and run.spring_back == 0.0


def test_rigid_gear_under_a_linear_load_rise_gives_the_part_23_appendix_d_drag():
    """F rising linearly to F_max over t_s: D = sqrt(2 I V mu F_max / t_s) / r at spin-up (the NACA TN 863 formula
    of the old Part 23 Appendix D, a second route to the same physics)."""
    gear = SpinUpGear(5.0, 0.35, 150.0, math.inf, 0.05, 0.8, 0.001)  # S_ref -> 0: the constant-friction limit
    speed, f_max, t_s = 80.0, 2e5, 0.1
    t = np.linspace(0.0, 0.1, 4001)
    run = spin_up(gear, speed, t, f_max * t / t_s)
    t_su = math.sqrt(2 * gear.wheel_inertia * speed * t_s / (gear.friction * f_max * gear.rolling_radius ** 2))
    appendix_d = math.sqrt(2 * gear.wheel_inertia * speed * gear.friction * f_max / t_s) / gear.rolling_radius
    assert run.spin_up_time == pytest.approx(t_su, rel=0.01)
    assert run.peak_aft == pytest.approx(appendix_d, rel=0.005) and run.peak_aft < appendix_d


def test_flexible_gear_agrees_with_radau_and_balances_its_energy(monkeypatch):
    """The shipped integrator (LSODA) against Radau step by step; and the work of the ground drag at the landing
    speed equals the wheel's and axle's energy plus the skid and damper losses."""
    t = np.linspace(0.0, 0.3, 601)
    vertical = 2e5 * np.minimum(t / 0.05, 1.0) * (t < 0.2)
    run = spin_up(MAIN, 80.0, t, vertical)
    monkeypatch.setattr(spinup, "METHOD", "Radau")
    monkeypatch.setattr(spinup, "MAX_STEP_SAMPLES", 1)
    radau = spin_up(MAIN, 80.0, t, vertical)
    np.testing.assert_allclose(run.drag, radau.drag, rtol=0, atol=1e-5 * radau.peak_aft)
    assert run.spin_up_time == pytest.approx(radau.spin_up_time, abs=1e-6)
    assert run.spring_back > 0.5 * run.peak_aft > 0  # the drag collapses at spin-up: the gear springs forward
    # energy: D V = d/dt (I w^2/2 + m x'^2/2 + k x^2/2) + D v_s + c x'^2, v_s = slip V
    fine = np.linspace(0.0, 0.3, 6001)
    run = spin_up(MAIN, 80.0, fine, 2e5 * np.minimum(fine / 0.05, 1.0) * (fine < 0.2))
    k, c, m = MAIN.fore_aft_stiffness, MAIN.damping, MAIN.fore_aft_mass
    v = (80.0 * (1 - run.slip) - run.omega * MAIN.rolling_radius)  # x' from the slip's definition
    x = (run.drag - c * v) / k
    stored = MAIN.wheel_inertia * run.omega ** 2 / 2 + m * v ** 2 / 2 + k * x ** 2 / 2
    lost = np.trapezoid(run.ground_drag * run.slip * 80.0 + c * v ** 2, fine)
    work = np.trapezoid(run.ground_drag * 80.0, fine)
    assert stored[-1] + lost == pytest.approx(work, rel=1e-4)


def test_spin_up_refuses_non_physical_values():
    with pytest.raises(SpinUpError, match="wheel_inertia = -1.0: must be a positive"):
        SpinUpGear(-1.0, 0.35, 150.0, 2e6, 0.05, 0.8, 0.1)
    with pytest.raises(SpinUpError, match="friction = 2.0"):
        SpinUpGear(5.0, 0.35, 150.0, 2e6, 0.05, 2.0, 0.1)
    with pytest.raises(SpinUpError, match="landing speed 0.0"):
        spin_up(MAIN, 0.0, np.array([0.0, 1.0]), np.array([0.0, 1.0]))
    with pytest.raises(SpinUpError, match=">= 0 N"):
        spin_up(MAIN, 80.0, np.array([0.0, 1.0]), np.array([0.0, -1.0]))


# ------------------------------------------------------------------ conditions files

def test_the_jet_conditions_file_reads_with_its_assumptions():
    file = load_conditions(JET_CONDITIONS)
    assert file.sink == 3.048 and file.lift == 1.0 and file.drag_ratio == 0.25
    assert file.names() == ["level_nose_clear", "level_all_gears", "tail_down", "one_gear"]
    assert set(file.spin_up) == {"front gear", "rear-left gear", "rear-right gear"}
    status = {(t, k): s for t, k, _, _, s in file.assumptions()}
    assert status[("regulation", "sink")] == "given"
    assert status[("tail_down", "nose_up")] == "assumed, 10 to 15"


def _write(tmp_path, text: str):
    path = tmp_path / "bad.landing.toml"
    path.write_text("[regulation]\nsink = 3.048\nlift = 1.0\ndrag_ratio = 0.25\nfriction_max = 0.8\n" + text)
    return path


GEAR = ("wheel_inertia = 5.0\nrolling_radius = 0.34\nfore_aft_mass = 150.0\nfore_aft_stiffness = 2e6\n"
        "fore_aft_damping_ratio = 0.05\nfriction = 0.8\nslip_ref = 0.1\n")


@pytest.mark.parametrize("text, message", [
    ("[level_all_gears]\nlanding_speed = 80.0\nspeed = 3\n", r"\[level_all_gears\] unknown key\(s\) \['speed'\]"),
    ("[level_all_gears]\n", r"\[level_all_gears\] missing key\(s\) \['landing_speed'\]"),
    ("[level_all_gears]\nlanding_speed = 80.0\n[spin_up.main]\n" + GEAR.replace("5.0", "-5.0"),
     r'\[spin_up."main"\] wheel_inertia = -5.0: must be positive kg m\^2'),
    ("[level_all_gears]\nlanding_speed = 80.0\n[spin_up.main]\n" + GEAR.replace("friction = 0.8", "friction = 0.9"),
     r'\[spin_up."main"\] friction = 0.9: above \[regulation\] friction_max = 0.8'),
    ("[level_all_gears]\nlanding_speed = { value = 90.0, range = [60.0, 85.0] }\n",
     r"\[level_all_gears\] landing_speed = 90.0: outside its stated range"),
    ("[level_all_gears]\nlanding_speed = 'fast'\n", r"landing_speed = 'fast': not a number"),
    ("[tail_dwn]\nnose_up = 12.0\n", r"unknown table\(s\) \['tail_dwn'\]"),
    ("", "no condition table"),
    ("[one_gear]\n", r"\[one_gear\] takes the reactions of a level landing"),
])
def test_a_bad_conditions_file_is_one_line_naming_file_table_and_key(tmp_path, text, message):
    path = _write(tmp_path, text)
    with pytest.raises(LandingConditionsError, match=message) as err:
        load_conditions(path)
    assert str(err.value).startswith(str(path)) and "\n" not in str(err.value)


def test_the_regulation_numbers_are_checked(tmp_path):
    path = tmp_path / "reg.toml"
    path.write_text("[regulation]\nsink = 3.048\nlift = 1.2\ndrag_ratio = 0.25\nfriction_max = 0.8\n"
                    "[level_all_gears]\nlanding_speed = 80.0\n")
    with pytest.raises(LandingConditionsError, match=r"\[regulation\] lift = 1.2: must be at most 1 \(lift not"):
        load_conditions(path)
    path.write_text("[regulation]\nsink = 3.048\nlift = 1.0\ndrag_ratio = 0.2\nfriction_max = 0.8\n"
                    "[level_all_gears]\nlanding_speed = 80.0\n")
    with pytest.raises(LandingConditionsError, match=r"drag_ratio = 0.2: must be >= 0.25 \(at least 25 %"):
        load_conditions(path)


def test_the_command_prints_a_bad_file_as_one_line(tmp_path, capsys):
    path = _write(tmp_path, "[level_all_gears]\nlanding_speed = 80.0\n[spin_up.main]\n" + GEAR.replace("5.0", "-5.0"))
    assert main(["landing-loads", "--conditions", str(path), "--out", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"mrgear landing-loads: error: {path}: [spin_up.\"main\"] wheel_inertia = -5.0")
    assert "\n" not in err and not (tmp_path / "out").exists()


def test_a_model_without_a_conditions_file_is_told_where_one_goes(tmp_path):
    with pytest.raises(LandingConditionsError, match=r"droprig_mr.landing.toml: conditions file not found"):
        mrgear.load_model("droprig_mr").landing_loads()


# ------------------------------------------------------------------ attitudes from the geometry

def test_the_nose_clear_attitude_leaves_the_nose_tire_just_clear():
    """At the computed pitch the main tires touch and the nose tires sit the file's clearance above the ground;
    at the all-gears pitch every tire touches (heights of sim.equilibrium.touchdown_position)."""
    from mrgear.analysis.landing_loads import gear_groups, nose_clear_pitch
    from mrgear.sim import drop as D
    from mrgear.sim.equilibrium import touchdown_position

    drop = D.setup(mrgear.load_model(JET).params, 1.0)
    gears = gear_groups(drop)
    assert [g.nose for g in gears] == [True, False, False]
    for clearance in (0.01, 0.0):
        pitch = nose_clear_pitch(drop, clearance)
        heights = drop.S @ touchdown_position(drop.params, drop.model, pitch)
        nose = [heights[i] for g in gears if g.nose for i in g.tires]
        mains = [heights[i] for g in gears if not g.nose for i in g.tires]
        assert min(mains) == pytest.approx(0.0, abs=1e-12)
        assert min(nose) == pytest.approx(clearance, abs=1e-9)
    assert np.sign(nose_clear_pitch(drop, 0.01)) == np.sign(D.nose_up_pitch(drop, 1.0))


# ------------------------------------------------------------------ the jet's table (drops: slow lane)

@pytest.fixture(scope="module")
def jet_loads():
    return mrgear.load_model(JET).landing_loads(controllers=["passive", "constant:5"], spin_up=True, duration=0.8)


@pytest.mark.slow
def test_the_jet_nose_touches_after_the_mains_in_the_nose_clear_landing(jet_loads):
    clear = jet_loads.results[("level_nose_clear", "passive")].tires_off_ground()
    together = jet_loads.results[("level_all_gears", "passive")].tires_off_ground()
    assert clear["rear_left_tire"]["first_contact_s"] == 0.0 == clear["rear_right_tire"]["first_contact_s"]
    assert 0.0 < clear["front_tire"]["first_contact_s"] < 0.05  # 1 cm above, falling at 3 m/s: soon after
    assert together["front_tire"]["first_contact_s"] < 1e-3
    assert jet_loads.attitudes["level_nose_clear"] > jet_loads.attitudes["level_all_gears"]
    assert jet_loads.attitudes["tail_down"] == pytest.approx(12.0)


@pytest.mark.slow
def test_the_jet_table_has_positive_reactions_the_25_percent_drag_and_a_sizing_condition(jet_loads):
    rows = jet_loads.rows
    assert len(rows) == 2 * (3 * 3 + 2)  # laws x (three drops x three gears + one-gear on the two mains)
    for r in rows:
        assert r["vertical_max_N"] > 0 and r["load_factor"] > 1 and r["stroke_max_m"] > 0
        if r["condition"] == "tail_down":
            assert r["drag_rule_N"] is None  # 25.481 prescribes no fraction
        else:
            assert r["drag_rule_N"] == pytest.approx(0.25 * r["vertical_max_N"], rel=1e-12)
        assert r["spin_up_drag_N"] > 0 and r["spin_up_time_s"] > 0
        assert r["spin_up_drag_N"] <= 0.8 * 1.3 * r["vertical_max_N"]  # friction 0.8, some dynamic overshoot
    for law in ("passive", "constant:5"):
        one = [r for r in rows if r["condition"] == "one_gear" and r["controller"] == law]
        assert {r["gear"] for r in one} == {"rear-left gear", "rear-right gear"}
        for r in one:  # 25.483(a): the level landing's reactions on that side
            level = max((x for x in rows if x["condition"].startswith("level_") and x["controller"] == law
                         and x["gear"] == r["gear"]), key=lambda x: x["vertical_max_N"])
            assert r["vertical_max_N"] == level["vertical_max_N"] and r["source"] == level["condition"]
    sizing = {(s["controller"], s["gear"]): s for s in jet_loads.sizing}
    assert set(sizing) == {(w, g) for w in ("passive", "constant:5")
                           for g in ("front gear", "rear-left gear", "rear-right gear")}
    for (law, gear), s in sizing.items():
        own = [r for r in rows if r["controller"] == law and r["gear"] == gear and r["in_condition"]]
        assert s["vertical_max_N"] == max(r["vertical_max_N"] for r in own)
        assert s["drag_N"] >= 0.25 * s["vertical_max_N"]
    # the symmetric mains carry equal loads
    a, b = jet_loads.row("tail_down", "passive", "rear-left gear"), jet_loads.row("tail_down", "passive",
                                                                                 "rear-right gear")
    assert a["vertical_max_N"] == pytest.approx(b["vertical_max_N"], rel=1e-9)


@pytest.mark.slow
def test_the_jet_outputs(tmp_path):
    out = tmp_path / "ll"
    assert main(["landing-loads", "--controllers", "passive", "--spin-up", "--duration", "0.6",
                 "--out", str(out)]) == 0
    rows = list(csv.DictReader(open(out / "loads.csv")))
    assert len(rows) == 3 * 3 + 2 and all(float(r["vertical_max_N"]) > 0 for r in rows)
    for name in ("landing_loads.png", "landing_loads.csv", "spin_up.png", "spin_up.csv", "sizing.csv",
                 "summary.md", "summary.json", "mrgear.json", "histories/tail_down_passive.csv"):
        assert (out / name).stat().st_size > 0, name
    summary = (out / "summary.md").read_text()
    assert "The condition that sizes each gear" in summary and "assumed, 10 to 15" in summary
    assert "nan" not in (out / "loads.csv").read_text().lower()


@pytest.mark.slow
def test_a_model_without_pitch_lands_level_only(tmp_path):
    """droprig: one gear, no pitch coordinate: its shipped file runs the level landing; a tail-down table is one
    line naming the file and the table."""
    rig = mrgear.load_model("droprig")
    loads = rig.landing_loads(spin_up=True, duration=0.5)
    [row] = loads.rows
    assert row["condition"] == "level_all_gears" and row["gear"] == "main" and row["vertical_max_N"] > 0
    assert row["drag_rule_N"] == pytest.approx(0.25 * row["vertical_max_N"])
    assert loads.attitudes == {"level_all_gears": 0.0}
    path = tmp_path / "rig.landing.toml"
    path.write_text((PARAMS_DIR / "droprig.landing.toml").read_text() + "\n[tail_down]\nnose_up = 12.0\n"
                    "landing_speed = 65.0\n")
    with pytest.raises(LandingConditionsError, match=r"\[tail_down\] model 'droprig' has no pitch coordinate") as err:
        rig.landing_loads(path, duration=0.5)
    assert str(err.value).startswith(str(path)) and "\n" not in str(err.value)


def test_a_spin_up_table_for_a_gear_the_model_lacks_is_refused(tmp_path):
    path = _write(tmp_path, "[level_all_gears]\nlanding_speed = 80.0\n[spin_up.nose]\n" + GEAR)
    with pytest.raises(LandingConditionsError, match=r"\[spin_up.\"nose\"\] model 'droprig' has no gear 'nose' "
                                                     r"\(its gears: \['main'\]\)"):
        mrgear.load_model("droprig").landing_loads(path)


# ------------------------------------------------------------------ re-tuning over the conditions

def test_the_force_tracking_law_is_tuned_over_every_condition_at_once(tmp_path):
    """--tune runs one PSO whose fitness averages every condition's drop; the tuned law then runs the conditions,
    and its gains file reads back as gains."""
    from mrgear.sim.gains import load_gains

    rig = mrgear.load_model("droprig_mr")
    budget = {"particles": 4, "iterations": 2, "seed": 3}
    loads = rig.landing_loads_report(tmp_path / "ll", conditions=PARAMS_DIR / "droprig.landing.toml",
                                     controllers=["passive", "force-tracking"], duration=0.4, tune=budget)
    assert loads.tuned is not None and np.isfinite(loads.tuned.fitness) and loads.tune_budget == budget
    tuned = load_gains(tmp_path / "ll" / "gains.toml", rig.numeric)
    assert "tuned by PSO (4 x 2, seed 3)" in (tmp_path / "ll" / "summary.md").read_text()
    read = tuned.laws["force-tracking"]
    assert read.law_wide["stroke_fraction"] == pytest.approx(loads.tuned.gains.law_wide["stroke_fraction"], rel=1e-12)
    for force, values in loads.tuned.gains.per_force.items():
        assert read.per_force[force] == pytest.approx(values, rel=1e-12)
    with pytest.raises(mrgear.MrgearError, match="the force-tracking law cannot run on model 'droprig'"):
        mrgear.load_model("droprig").landing_loads(controllers=["passive"], duration=0.4, tune=budget)
