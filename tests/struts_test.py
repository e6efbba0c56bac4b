"""The strut and tire laws of issue 21.2: tire curves with a loss factor, the oleo's areas, atmosphere,
metering pin, recoil orifice and friction.

Closed forms for each term, the compiled laws (sim.force_elements) against the numpy reference
(sim.reference_elements) point by point, whole drops on the core against the scipy reference, the
energy balance with friction, recoil orifice and hysteresis counted as dissipated, and the one-line
errors of malformed [element.<name>] tables.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from mrgear.analysis.cli import main
from mrgear.sim import drop as D
from mrgear.sim import reference_elements as ref
from mrgear.sim.force_elements import element_force, element_params, element_row
from mrgear.sim.parameters import PARAMS_DIR, load_parameters
from mrgear.sim.reference import reference_drop

pytestmark = pytest.mark.slow  # compiles kernels of several models or runs long (make check skips it)

GAS = {"piston_area": 0.0113, "gas_pressure": 2.5e6, "gas_volume": 3.0e-3, "polytropic_index": 1.1,
       "stroke_max": 0.25, "stop_stiffness": 5.0e7}
OLEO = GAS | {"oil_density": 850.0, "discharge_coefficient": 0.7, "orifice_area": 3.0e-4}
SMILEY_HORNE = {"section_width": 0.1748, "diameter": 0.5517, "pressure": 413.7e3, "rated_pressure": 551.6e3,
                "vertical_force_coefficient": 0.03}
BASE = (PARAMS_DIR / "droprig.toml").read_text()
STRUT_END = "stop_stiffness = 5.0e7        # N/m"
TABLE = {"deflection": [0.0, 0.02, 0.05, 0.1], "force": [0.0, 1.5e4, 5.0e4, 1.2e5]}


def element(kind: str, **table):
    return element_params("test.toml", "e", kind, table, lambda group, t: None)


def compiled(kind, params, s, sd):
    """(F, stored, dissipating) of the compiled law at (s, sd)."""
    row = element_row(kind, params)
    f, _, _, _, stored, diss = element_force(float(s), float(sd), 0.0, 0.0, 0.0, row)
    return f, stored, diss


TIRES = {"linear": {"stiffness": 1.0e6, "damping": 0.0}, "table": {"force_table": TABLE},
         "smiley_horne": {"smiley_horne": SMILEY_HORNE}}


# ------------------------------------------------------------------ closed forms

@pytest.mark.parametrize("curve", sorted(TIRES))
@pytest.mark.parametrize("psi", [0.0, 0.1, 0.3])
def test_a_load_unload_cycle_dissipates_the_loss_factor_of_the_loading_work(curve, psi):
    """d = d_max sin(pi t / T): loading stores E_el(d_max), unloading on (1 - psi) P_el gives back (1 - psi) E_el."""
    tire = element("tire", **TIRES[curve], loss_factor=psi, hysteresis_velocity=1e-3)
    d_max, period = 0.05, 0.1
    t = np.linspace(0.0, period, 200001)
    d = d_max * np.sin(np.pi * t / period)
    dd = d_max * np.pi / period * np.cos(np.pi * t / period)
    stored_max = quad(lambda x: ref.tire_elastic(tire, x)[0], 0.0, d_max, limit=200)[0]
    for law in ("compiled", "reference"):
        if law == "compiled":
            push = np.array([-compiled("tire", tire, -a, -b)[0] for a, b in zip(d, dd)])
        else:
            push = -ref.tire(tire, -d, -dd)
        work = np.sum(0.5 * (push[1:] * dd[1:] + push[:-1] * dd[:-1]) * np.diff(t))  # net work done on the tire
        # the tanh^2 switch over v_h = 1 mm/s at the turning point costs psi P_el v_h^2 ln 2 / |d''|: 1e-6 of it
        assert work == pytest.approx(psi * stored_max, rel=1e-4, abs=1e-6 * stored_max), law


def test_smiley_horne_is_eq_24_with_its_slopes_and_energy():
    tire = element("tire", smiley_horne=SMILEY_HORNE)
    sh = SMILEY_HORNE
    w, d_tire, cz = sh["section_width"], sh["diameter"], sh["vertical_force_coefficient"]
    a = 2.4 * (sh["pressure"] + 0.08 * sh["rated_pressure"]) * w * math.sqrt(w * d_tire)
    for d in (1e-4, 0.01, 0.044, 0.08):
        expected = a * (d / w - cz * (1 - math.exp(-0.6 * d / (w * cz))))
        f, stored, _ = compiled("tire", tire, -d, 0.0)
        assert -f == pytest.approx(expected, rel=1e-12)
        assert stored == pytest.approx(quad(lambda x: a * (x / w - cz * (1 - math.exp(-0.6 * x / (w * cz)))), 0, d)[0],
                                       rel=1e-10)
        assert ref.tire_energy(tire, d) == pytest.approx(stored, rel=1e-10)
        h = 1e-7 * w
        assert ref.tire_elastic(tire, d)[1] == pytest.approx(
            (ref.tire_elastic(tire, d + h)[0] - ref.tire_elastic(tire, d - h)[0]) / (2 * h), rel=1e-6)
    # the slope from 0.96 (p + 0.08 p_r) sqrt(w d) at contact to 2.4 (...) at large deflection
    base = (sh["pressure"] + 0.08 * sh["rated_pressure"]) * math.sqrt(w * d_tire)
    assert ref.tire_elastic(tire, 0.0)[1] == pytest.approx(0.96 * base, rel=1e-12)
    assert tire.largest_slope == pytest.approx(2.4 * base, rel=1e-12)
    # the values NASA TM X-3561's tire gives with it (docs: 5.2 kN at 2 cm, 16.0 kN at 5.2 cm)
    assert -compiled("tire", tire, -0.02, 0.0)[0] == pytest.approx(5.2e3, rel=0.02)
    assert -compiled("tire", tire, -0.052, 0.0)[0] == pytest.approx(16.0e3, rel=0.02)


def test_a_force_table_is_linear_between_its_points_and_goes_on_with_its_last_slope():
    tire = element("tire", force_table=TABLE)
    for d, expected in ((0.01, 7.5e3), (0.02, 1.5e4), (0.035, 3.25e4), (0.1, 1.2e5), (0.12, 1.48e5)):
        assert -compiled("tire", tire, -d, 0.0)[0] == pytest.approx(expected, rel=1e-12)
    assert compiled("tire", tire, -0.12, 0.0)[1] == pytest.approx(
        0.5 * 0.02 * 1.5e4 + 0.5 * (1.5e4 + 5e4) * 0.03 + 0.5 * (5e4 + 1.2e5) * 0.05 + 0.5 * (1.2e5 + 1.48e5) * 0.02,
        rel=1e-12)
    assert tire.largest_slope == pytest.approx(1.4e6)


def test_a_metering_pin_held_constant_is_the_fixed_orifice_of_the_net_area():
    pin_area = 1.0e-4
    pinned = element("oleo", **OLEO, metering_pin={"stroke": [0.0, 0.1, 0.25], "pin_area": [pin_area] * 3})
    fixed = element("oleo", **(OLEO | {"orifice_area": OLEO["orifice_area"] - pin_area}))
    for c in (0.0, 0.05, 0.1, 0.2, 0.26):
        for cd in (-2.0, -0.1, 0.0, 0.3, 3.0):
            assert compiled("oleo", pinned, -c, -cd) == pytest.approx(compiled("oleo", fixed, -c, -cd), rel=1e-12)


def test_a_metering_pin_interpolates_its_table_and_holds_its_ends():
    pinned = element("oleo", **OLEO, metering_pin={"stroke": [0.05, 0.15], "pin_area": [0.0, 2.0e-4]})
    coefficient = OLEO["oil_density"] * OLEO["piston_area"] ** 3 / (2 * OLEO["discharge_coefficient"] ** 2)
    cd = 1.5
    gas = ref.gas_force(pinned, np.array([0.0, 0.1, 0.2]))
    for c, pin, g in zip((0.0, 0.1, 0.2), (0.0, 1.0e-4, 2.0e-4), gas):
        hydraulic = -compiled("oleo", pinned, -c, -cd)[0] - g
        assert hydraulic == pytest.approx(coefficient / (OLEO["orifice_area"] - pin) ** 2 * cd ** 2, rel=1e-10)


def test_recoil_flows_through_its_own_orifice_and_compression_through_the_other():
    oleo = element("oleo", **OLEO, hydraulic_area=0.009, recoil_orifice_area=1.0e-4, recoil_area=0.004,
                   recoil_discharge_coefficient=0.6)
    same = element("oleo", **OLEO, hydraulic_area=0.009, recoil_orifice_area=3.0e-4)
    plain = element("oleo", **OLEO, hydraulic_area=0.009)
    c = 0.1
    gas = float(ref.gas_force(oleo, c))
    compression = 850.0 * 0.009 ** 3 / (2 * 0.7 ** 2 * 3.0e-4 ** 2)
    recoil = 850.0 * 0.004 ** 3 / (2 * 0.6 ** 2 * 1.0e-4 ** 2)
    assert -compiled("oleo", oleo, -c, -2.0)[0] - gas == pytest.approx(compression * 4.0, rel=1e-12)
    assert -compiled("oleo", oleo, -c, 2.0)[0] - gas == pytest.approx(-recoil * 4.0, rel=1e-12)
    for cd in (-2.0, 2.0):  # a recoil orifice like the compression one is no recoil orifice
        assert compiled("oleo", same, -c, -cd) == pytest.approx(compiled("oleo", plain, -c, -cd), rel=1e-12)


def test_friction_opposes_the_stroke_rate_and_only_dissipates():
    rough = element("oleo", **OLEO, friction_force=500.0, friction_velocity=0.01)
    smooth = element("oleo", **OLEO)
    for cd in (-1.0, -0.01, 0.0, 0.005, 1.0):
        f_rough, stored, diss = compiled("oleo", rough, -0.1, -cd)
        f_smooth, stored_smooth, diss_smooth = compiled("oleo", smooth, -0.1, -cd)
        friction = -(f_rough - f_smooth)
        assert friction == pytest.approx(500.0 * math.tanh(cd / 0.01), rel=1e-12, abs=1e-9)
        assert stored == stored_smooth
        assert diss - diss_smooth == pytest.approx(friction * cd, rel=1e-12, abs=1e-12) and friction * cd >= 0


def test_atmospheric_pressure_acts_on_the_pneumatic_area_and_the_static_stroke_follows():
    oleo = element("oleo", **(OLEO | {"gas_pressure": 2.6e6}), atmospheric_pressure=1.0e5, hydraulic_area=0.009)
    assert oleo.preload == pytest.approx(2.5e6 * 0.0113)
    for c in (0.0, 0.1, 0.2):
        volume = 3.0e-3 - 0.0113 * c
        expected = 2.6e6 * 0.0113 * (3.0e-3 / volume) ** 1.1 - 1.0e5 * 0.0113
        f, stored, _ = compiled("oleo", oleo, -c, 0.0)
        assert -f == pytest.approx(expected, rel=1e-12)
        assert stored == pytest.approx(quad(lambda x: float(ref.gas_force(oleo, x)), 0.0, c)[0], rel=1e-10, abs=1e-9)
    load = 6.0e4
    assert float(ref.gas_force(oleo, oleo.static_compression(load))) == pytest.approx(load, rel=1e-12)


# ------------------------------------------------------------------ compiled against reference

FULL_OLEO = OLEO | {"hydraulic_area": 0.009, "atmospheric_pressure": 101325.0, "friction_force": 500.0,
                    "recoil_orifice_area": 1.5e-4, "metering_pin": {"stroke": [0.0, 0.1, 0.25],
                                                                     "pin_area": [0.0, 5.0e-5, 1.5e-4]}}


@pytest.mark.parametrize("kind,table", [
    ("oleo", FULL_OLEO),
    ("tire", {"force_table": TABLE, "loss_factor": 0.15, "damping": 1000.0}),
    ("tire", {"smiley_horne": SMILEY_HORNE, "loss_factor": 0.1, "hysteresis_velocity": 0.02}),
    ("tire", {"stiffness": 1.0e6, "damping": 1000.0, "loss_factor": 0.2}),
])
def test_compiled_laws_equal_the_reference_laws_point_by_point(kind, table):
    params = element(kind, **table)
    rng = np.random.default_rng(21)
    strokes = np.concatenate([rng.uniform(-0.26, 0.02, 300), [0.0, -0.1, -0.25, -0.02, -0.05]])
    rates = np.concatenate([rng.uniform(-3.0, 3.0, 300), [0.0, 1e-3, -1e-3, 0.0, 0.02]])
    law = ref.tire if kind == "tire" else ref.oleo
    for s, sd in zip(strokes, rates):
        expected = float(law(params, s, sd))
        assert compiled(kind, params, s, sd)[0] == pytest.approx(expected, rel=1e-12, abs=1e-9), (s, sd)
        if kind == "tire" and -s > 0:
            assert compiled(kind, params, s, sd)[1] == pytest.approx(float(ref.tire_energy(params, -s)), rel=1e-10)


@pytest.fixture(scope="module")
def full_rig(tmp_path_factory):
    """droprig with every new term: pin, recoil orifice, friction, atmosphere, hydraulic area, tire table + loss."""
    text = (PARAMS_DIR / "droprig.toml").read_text()
    text = text.replace(STRUT_END,
                        "stop_stiffness = 5.0e7\nhydraulic_area = 0.009\natmospheric_pressure = 101325.0\n"
                        "friction_force = 500.0\nrecoil_orifice_area = 1.5e-4")
    text = text.replace("stiffness = 1.0e6             # N/m\n", "loss_factor = 0.15\n")
    text += ("\n[element.strut.metering_pin]\nstroke = [0.0, 0.1, 0.25]\npin_area = [0.0, 5.0e-5, 1.5e-4]\n"
             "\n[element.tire.force_table]\ndeflection = [0.0, 0.02, 0.05, 0.1]\nforce = [0.0, 1.5e4, 5.0e4, 1.2e5]\n")
    path = tmp_path_factory.mktemp("rig") / "full.toml"
    path.write_text(text)
    drop = D.setup(load_parameters(path, "droprig"))
    assert drop.params.elements["strut"].metering_pin is not None and drop.params.elements["tire"].force_table
    return drop


def test_a_drop_with_every_term_agrees_with_the_reference_solver_and_balances_its_energy(full_rig):
    r = D.run_drops(full_rig, [D.DropCase(3.05)], [D.law("passive", full_rig)], duration=0.5, dt=5e-5)[0]
    t, q, _ = reference_drop(full_rig, D.DropCase(3.05), duration=0.5, t_eval=r.t)
    scale = np.max(r["compression_strut"])
    for j, c in enumerate(full_rig.coordinates):
        # 3e-6 of the stroke: the fixed 50 us step across the friction's tanh at the first instant (the
        # hub stops in about 10 us while the cage does not); the laws themselves agree to 1e-12 (above)
        assert np.max(np.abs(r[c] - q[:, j])) < 1e-5 * scale, c
    # friction, both orifices and the tire's hysteresis and damping are dissipated: the balance closes
    assert r.summary()["energy_balance_rel_err"] < 1e-4
    assert np.all(np.diff(r["energy_dissipated"]) >= -1e-12 * r["energy_dissipated"][-1])
    recoiling = np.diff(r["compression_strut"]) < 0
    assert recoiling.any()  # the recoil orifice was used


def test_the_tm_x_3561_drop_agrees_with_the_reference_solver_and_balances_its_energy():
    drop = D.setup(load_parameters(model="tm_x_3561"))
    r = D.run_drops(drop, [D.DropCase(1.8288)], [D.law("passive", drop)], duration=0.2, dt=5e-5)[0]
    t, q, _ = reference_drop(drop, D.DropCase(1.8288), duration=0.2, t_eval=r.t)
    for j, c in enumerate(drop.coordinates):
        assert np.max(np.abs(r[c] - q[:, j])) < 1e-8, c  # m, against a 0.1 m stroke
    assert r.summary()["energy_balance_rel_err"] < 1e-4
    assert np.all(np.diff(r["energy_dissipated"]) >= -1e-12 * r["energy_dissipated"][-1])


# ------------------------------------------------------------------ bad input



@pytest.mark.parametrize("extra,message", [
    ("\n[element.strut.metering_pin]\nstroke = [0.0, 0.2, 0.1]\npin_area = [0.0, 1e-5, 2e-5]\n",
     "[element.strut.metering_pin] stroke: not increasing at point 2 (0.1 after 0.2)"),
    ("\n[element.strut.metering_pin]\nstroke = [0.0, 0.1, 0.3]\npin_area = [0.0, 1e-5, 2e-5]\n",
     "[element.strut.metering_pin] stroke = [0.0, 0.1, 0.3]: 0.3 m leaves the stroke range [0, stroke_max = 0.25]"),
    ("\n[element.strut.metering_pin]\nstroke = [0.0, 0.1]\npin_area = [0.0, 3e-4]\n",
     "[element.strut.metering_pin] pin_area[1] = 0.0003: must be in [0, orifice_area = 0.0003)"),
    ("\n[element.strut.metering_pin]\nstroke = [0.0, 0.1, 0.2]\npin_area = [0.0, 1e-5]\n",
     "[element.strut.metering_pin]: stroke has 3 points and pin_area 2"),
    ("\n[element.strut.metering_pin]\nstroke = [0.0]\npin_area = [0.0]\n",
     "[element.strut.metering_pin] stroke: 1 point(s); a table has 2 to 32"),
    ("\n[element.tire.force_table]\ndeflection = [0.0, 0.02, 0.01]\nforce = [0.0, 1e4, 2e4]\n",
     "[element.tire.force_table] deflection: not increasing at point 2"),
    ("\n[element.tire.force_table]\ndeflection = [0.0, 0.01, 0.02]\nforce = [0.0, 2e4, 1e4]\n",
     "[element.tire.force_table] force: not increasing at point 2"),
    ("\n[element.tire.force_table]\ndeflection = [0.01, 0.02]\nforce = [0.0, 1e4]\n",
     "[element.tire.force_table]: the first point is (deflection 0.01, force 0.0)"),
    ("\n[element.tire.force_table]\ndeflection = [0.0, 0.02]\nforce = \"stiff\"\n",
     "[element.tire.force_table] force = 'stiff': must be a list of numbers"),
    ("\n[element.tire.force_table]\ndeflection = [0.0, 0.02]\nforce = [0.0, nan]\n",
     "[element.tire.force_table] force[1] = nan: not a finite number"),
    ("\n[element.tire.force_table]\ndeflection = [0.0, 0.02]\n", "[element.tire.force_table]: missing key(s) ['force']"),
    ("\n[element.tire.smiley_horne]\nsection_width = 0.2\n",
     "[element.tire] (tire): stiffness = 1000000.0 and a [smiley_horne] both give the elastic curve"),
    ("\n[element.tire.force_table]\ndeflection = [0.0, 0.02]\nforce = [0.0, 1e4]\n"
     "[element.tire.smiley_horne]\nsection_width = 0.2\n", "give one elastic curve, [force_table] or [smiley_horne]"),
])
def test_bad_tables_are_one_line_errors_naming_file_table_and_key(tmp_path, capsys, extra, message):
    text = BASE
    if "force_table" in extra:
        text = text.replace("stiffness = 1.0e6             # N/m\n", "")
    _refused(tmp_path, capsys, text + extra, message)


@pytest.mark.parametrize("edit,message", [
    (("[element.tire]\n", "[element.tire]\nloss_factor = 1.0\n"), "[element.tire] loss_factor = 1.0: must be in [0, 1)"),
    (("[element.tire]\n", "[element.tire]\nloss_factor = -0.1\n"), "[element.tire] loss_factor = -0.1: must be in [0, 1)"),
    ((STRUT_END, STRUT_END + "\nfriction_force = -5.0"), "[element.strut] friction_force = -5.0: must be >= 0"),
    ((STRUT_END, STRUT_END + "\nfriction_velocity = 0.0"), "[element.strut] friction_velocity = 0.0: must be > 0"),
    ((STRUT_END, STRUT_END + "\natmospheric_pressure = 3.0e6"), "[element.strut] atmospheric_pressure = 3000000.0 Pa"),
    ((STRUT_END, STRUT_END + "\nrecoil_area = 0.01"), "[element.strut] recoil_area = 0.01: describes a recoil orifice"),
    ((STRUT_END, STRUT_END + "\nhydraulic_area = -0.01"), "[element.strut] hydraulic_area = -0.01: must be > 0"),
])
def test_bad_strut_and_tire_values_are_one_line_errors(tmp_path, capsys, edit, message):
    assert edit[0] in BASE
    _refused(tmp_path, capsys, BASE.replace(edit[0], edit[1], 1), message)


def _refused(tmp_path, capsys, text, message):
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    assert main(["droptest", "--model", "droprig", "--params", str(bad), "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("mrgear droptest: error:") and str(bad) in err and message in err and "\n" not in err, err
    assert not (tmp_path / "o").exists()


def test_an_fmu_of_an_element_with_friction_carries_it_as_a_parameter(tmp_path):
    """The C runtime has every term of the laws (tests/fmu_*_test.py compare them): the FMU is built with it."""
    fmpy = pytest.importorskip("fmpy")
    rough = tmp_path / "rough.toml"
    rough.write_text(BASE.replace(STRUT_END, STRUT_END + "\nfriction_force = 50.0"))
    assert main(["fmu", "--model", "droprig", "--params", str(rough), "--out", str(tmp_path / "x.fmu")]) == 0
    variables = {v.name: v for v in fmpy.read_model_description(str(tmp_path / "x.fmu")).modelVariables}
    assert float(variables["element_strut_friction_force"].start) == 50.0
