"""FMUs run by other tools agree with mrgear point by point (issue 18): FMPy's Model Exchange (CVode) on
step and bump runways at FMPy's defaults and at the DefaultExperiment, its Co-Simulation, a parameter
changed in the importer, drops from touchdown, a voltage law closed around the FMU, and DNV's libcosim."""

from __future__ import annotations

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")

from mrgear.analysis.fmu_check import (agreement, closed_loop_cs, closed_loop_me, fmpy_response,  # noqa: E402
                                       fmpy_run, input_table, pointwise)
from mrgear.analysis.fmu_description import DEFAULT_STEP  # noqa: E402
from mrgear.sim.parameters import PARAMS_DIR, load_parameters  # noqa: E402
from mrgear.sim.road import load_scenario  # noqa: E402

from .fmu_support import (TIRE_TABLE_VARIANT, fmu, ride_run, scenario, worst, write_variant,  # noqa: E402
                          zero_signals)

pytestmark = pytest.mark.fmu

#: FMPy's own relative tolerance when an FMU's DefaultExperiment has none (fmpy.simulation.simulateME)
FMPY_RTOL = 1e-5
#: (rtol, output interval) of each setting: FMPy's defaults, and the FMU's DefaultExperiment (its tolerance
#: is what FMPy takes when none is given)
SETTINGS = {"fmpy_defaults": (FMPY_RTOL, None), "default_experiment": (None, DEFAULT_STEP)}
DURATION = {"quarter_car": 1.5, "aircraft10": 2.0}


def _fmpy_ride(model, kind, setting, fmi_type="ModelExchange"):
    numeric, ours = ride_run(model, scenario(kind, DURATION[model]))
    names = [v.name for v in fmpy.read_model_description(str(fmu(model))).modelVariables if v.causality == "input"]
    rtol, interval = SETTINGS[setting]
    t, theirs = fmpy_run(fmu(model, cosim=fmi_type == "CoSimulation"), input_table(ours, names, 1.0),
                         numeric.coordinates, float(ours.t[-1]), fmi_type, rtol=rtol, output_interval=interval)
    return numeric, ours, t, theirs


@pytest.mark.parametrize("setting", list(SETTINGS))
@pytest.mark.parametrize("kind", ["step", "bump"])
@pytest.mark.parametrize("model", ["quarter_car", "aircraft10"])
def test_fmpy_model_exchange_on_steps_and_bumps(model, kind, setting):
    numeric, ours, t, theirs = _fmpy_ride(model, kind, setting)
    assert t[-1] == pytest.approx(ours.t[-1]) and len(t) > 300  # ran to the end, no solver failure
    scores = pointwise(ours.t, {c: ours[c] for c in theirs}, t, theirs)
    quiet = zero_signals(ours, numeric.coordinates)  # roll on a symmetric runway: FMPy's must be ~0 too
    scale = max(np.sqrt(np.mean(ours[c] ** 2)) for c in numeric.coordinates)
    assert all(scores[c] < 1e-6 * scale for c in quiet), {c: scores[c] for c in quiet}
    name, value = worst({c: v for c, v in scores.items() if c not in quiet})
    assert value < 1e-3, (name, value, scores)


def test_the_comparison_sees_a_time_shift():
    """Item 2: a run delayed by 1 ms has the same RMS but differs point by point."""
    numeric, ours = ride_run("quarter_car", scenario("bump", DURATION["quarter_car"]))
    shifted = {c: np.interp(ours.t - 1e-3, ours.t, ours[c]) for c in numeric.coordinates}
    rms = lambda x: np.sqrt(np.mean(np.square(x)))
    assert abs(rms(shifted["zs"]) / rms(ours["zs"]) - 1) < 2e-3
    assert pointwise(ours.t, {c: ours[c] for c in shifted}, ours.t, shifted)["zs"] > 1e-2


def test_a_master_that_does_not_mark_where_the_runway_starts_moving_is_far_off():
    """Why input_table repeats those times: without, CVode steps past them at rest (FMPy never restarts it)
    and the run misses the tolerance the marked one keeps."""
    numeric, ours = ride_run("quarter_car", scenario("step", DURATION["quarter_car"]))
    names = [v.name for v in fmpy.read_model_description(str(fmu("quarter_car"))).modelVariables
             if v.causality == "input"]
    plain = np.zeros(len(ours.t), dtype=[("time", float)] + [(n, float) for n in names])
    plain["time"] = ours.t
    for n in names:
        plain[n] = 1.0 if n.startswith("voltage_cmd_") else ours[n]
    t, theirs = fmpy_run(fmu("quarter_car"), plain, numeric.coordinates, float(ours.t[-1]), rtol=FMPY_RTOL)
    assert pointwise(ours.t, {c: ours[c] for c in theirs}, t, theirs)["zs"] > 1e-3


@pytest.mark.parametrize("kind", ["step", "bump"])
def test_fmpy_co_simulation_on_steps_and_bumps(kind):
    numeric, ours, t, theirs = _fmpy_ride("aircraft10", kind, "default_experiment", "CoSimulation")
    name, value = worst(pointwise(ours.t, {c: ours[c] for c in theirs}, t, theirs))
    assert value < 1e-3, (name, value)


def test_fmpy_response_on_the_paper_runway(tmp_path):
    """The comparison `mrgear reproduce` shows: the paper's sine, on result's grid."""
    from .fmu_support import ROOT

    short = tmp_path / "paper3.toml"
    short.write_text((ROOT / "scenarios" / "paper.toml").read_text().replace("duration = 8.0", "duration = 3.0"))
    numeric, fine = ride_run("aircraft10", short)
    runway = load_scenario(short, numeric).runway  # the sines' onsets: ground_vel jumps there
    for given in (runway, None):  # the runway's breakpoints, or the jumps found in the record (reproduce's call)
        theirs = fmpy_response(fmu("aircraft10"), fine, 1.0, numeric.coordinates, runway=given)
        assert max(agreement(fine, theirs).values()) < 1e-3


def test_a_parameter_changed_in_the_fmu_is_the_same_change_as_in_params(tmp_path):
    changed = tmp_path / "heavy.toml"
    changed.write_text((PARAMS_DIR / "aircraft10.toml").read_text().replace("M = 22000.0", "M = 26000.0", 1)
                       .replace("kt1 = 1590000.0", "kt1 = 1200000.0", 1))
    path = scenario("bump", DURATION["aircraft10"])
    numeric, ours = ride_run("aircraft10", path, params=str(changed))
    _, nominal = ride_run("aircraft10", path)
    names = [v.name for v in fmpy.read_model_description(str(fmu("aircraft10"))).modelVariables
             if v.causality == "input"]
    t, theirs = fmpy_run(fmu("aircraft10"), input_table(ours, names, 1.0), numeric.coordinates, float(ours.t[-1]),
                         start_values={"M": 26000.0, "kt1": 1200000.0}, output_interval=DEFAULT_STEP)
    assert worst(pointwise(ours.t, {c: ours[c] for c in theirs}, t, theirs))[1] < 1e-3
    # and the change matters: far more than the agreement
    assert pointwise(nominal.t, {"x": nominal["x"]}, ours.t, {"x": ours["x"]})["x"] > 1e-2


# ------------------------------------------------------------------ drops

def _drop(model, sink=3.05, duration=0.4):
    from mrgear.sim import drop as D

    setup = D.setup(load_parameters(None, model))
    result = D.run_drops(setup, [D.DropCase(sink)], [D.law("passive", setup)], duration=duration)[0]
    return setup, result


@pytest.mark.parametrize("setting", list(SETTINGS))
@pytest.mark.parametrize("model", ["droprig", "droprig_mr"])
def test_a_drop_fmu_started_at_touchdown_matches_the_drop_kernel(model, setting):
    """`mrgear fmu --sink 3.05`: the FMU starts from droptest's initial state; FMPy runs it (no runway, 0 V)."""
    setup, result = _drop(model)
    rtol, interval = SETTINGS[setting]
    t, theirs = fmpy_run(fmu(model, sink=3.05), None, setup.coordinates, float(result.t[-1]), rtol=rtol,
                         output_interval=interval)
    assert t[-1] == pytest.approx(result.t[-1])
    name, value = worst(pointwise(result.t, {c: result[c] for c in setup.coordinates}, t, theirs))
    assert value < 1e-3, (name, value)


@pytest.mark.parametrize("kind", ["step", "bump"])
def test_a_drop_rig_on_a_runway(kind):
    """The rig at rest on its tire (its static equilibrium, where both mrgear and the FMU start), meeting a step
    and a bump: FMPy's Model Exchange against mrgear's run."""
    numeric, ours = ride_run("droprig_mr", scenario(kind, 1.5), controller="passive")
    names = [v.name for v in fmpy.read_model_description(str(fmu("droprig_mr"))).modelVariables
             if v.causality == "input"]
    for setting, (rtol, interval) in SETTINGS.items():
        t, theirs = fmpy_run(fmu("droprig_mr"), input_table(ours, names, 0.0), numeric.coordinates,
                             float(ours.t[-1]), rtol=rtol, output_interval=interval)
        assert worst(pointwise(ours.t, {c: ours[c] for c in theirs}, t, theirs))[1] < 1e-3, setting


# ------------------------------------------------------------------ drops with every term of the element laws

#: (model, parameter file variant, sink m/s, nose up deg, duration s) of each drop
TERM_DROPS = {
    # metering pins, recoil orifices, seal friction (and the attitude hold)
    "aircraft10_oleo": ("aircraft10_oleo", None, 3.05, 6.0, 0.5),
    # Smiley-Horne tire with a loss factor; hydraulic area, atmospheric pressure, friction (TM X-3561, 5 ft/s)
    "tm_x_3561": ("tm_x_3561", None, 1.524, 0.0, 0.3),
    # a tire force table with a loss factor
    "droprig_tire_table": ("droprig", TIRE_TABLE_VARIANT, 3.05, 0.0, 0.4),
}
#: s: the core's step here.  At its default 0.5 ms the core's own error is the larger (on the hysteretic table
#: tire, v_h = 0.01 m/s, 1.5e-2 of its force RMS; on the pinned nose strut 8e-4); at 0.1 ms it has converged
#: (the same numbers at 20 us) and what is left is the FMU's, run by FMPy at its DefaultExperiment tolerance
CORE_STEP = 1e-4


def _term_drop(key):
    """The core's drop (every element's stroke and force) and FMPy's run of the FMU started at its touchdown,
    both at the core's record times (FMPy's extra outputs at events are left out: the core's record is not
    interpolated across a kink)."""
    from mrgear.sim import drop as D

    model, variant, sink, nose, duration = TERM_DROPS[key]
    params = str(write_variant(model, *variant)) if variant else None
    setup = D.setup(load_parameters(params, model))
    case = D.DropCase(sink, pitch=D.nose_up_pitch(setup, nose))
    result = D.run_drops(setup, [case], [D.law("passive", setup)], duration=duration, dt=CORE_STEP)[0]
    elements = [f for f, k in zip(setup.forces, setup.force_kinds) if k in ("tire", "oleo", "mr_strut")]
    ours = {c: result[c] for c in setup.coordinates}
    ours |= {f"stroke_{f}": -result[f"compression_{f}"] for f in elements}
    ours |= {f"force_{f}": -result[f"push_{f}"] for f in elements}
    rate = D.DEFAULT_RECORD_RATE
    t, theirs = fmpy_run(fmu(model, params=params, sink=sink, nose_up=nose), None, list(ours), float(result.t[-1]),
                         output_interval=1.0 / rate)
    assert t[-1] == pytest.approx(result.t[-1])
    index = np.rint(t * rate).astype(int)
    on_grid = np.abs(t * rate - index) < 1e-6
    assert on_grid.sum() == len(result.t)
    return {n: v[index[on_grid]] for n, v in ours.items()}, {n: v[on_grid] for n, v in theirs.items()}


def _scores(ours, theirs) -> dict[str, tuple[float, float]]:
    """Per signal: RMS of the difference over the RMS of the core's signal, and the largest difference over
    the core's largest magnitude."""
    rms = lambda x: float(np.sqrt(np.mean(np.square(x))))
    return {n: (rms(theirs[n] - ours[n]) / rms(ours[n]), float(np.max(np.abs(theirs[n] - ours[n])) /
                                                                 np.max(np.abs(ours[n])))) for n in ours}


@pytest.mark.parametrize("key", list(TERM_DROPS))
def test_a_drop_with_every_element_term_matches_the_core(key):
    """FMPy (CVode at the DefaultExperiment's 1e-6) against the core at 0.1 ms, point by point: every coordinate
    and every element's stroke to 1e-4 RMS and 2e-4 at the worst point (relative to the signal's RMS and largest
    magnitude), every element's force to 1e-3 RMS and 5e-3 at its worst point.

    Measured (RMS, worst point): strokes and coordinates 3.6e-5, 8.1e-5 (aircraft10_oleo's pinned nose strut),
    8.1e-6, 6.9e-5 (tm_x_3561), 2.0e-5, 4.4e-5 (the table tire); forces 2.9e-4, 2.1e-3 (the nose strut), 1.8e-4,
    1.5e-3 (tm_x_3561's strut), 3.2e-5, 1.6e-4.  What is left is CVode's: at rtol 1e-8 aircraft10_oleo's strokes
    agree to 9e-6 and its forces to 4e-5 RMS.  Not better on tm_x_3561 (2.7e-5): FMPy hands most of the
    solver's sign changes over at its output points, so a stiff branch (the 5e7 N/m top stop) runs a few
    microseconds past its switch; the forces with fast terms (friction tanh(c'/0.01), the tire's
    tanh^2(d'/0.01)) turn such shifts into their larger share.  The element laws themselves agree to 1e-13
    (tests/fmu_calls_test.py).
    """
    ours, theirs = _term_drop(key)
    quiet = [n for n in ours if not np.any(ours[n])]  # roll in a level, symmetric drop: FMPy's must be ~0 too
    assert all(np.max(np.abs(theirs[n])) < 1e-9 for n in quiet), quiet
    scores = _scores({n: v for n, v in ours.items() if n not in quiet}, theirs)
    motion = {n: v for n, v in scores.items() if not n.startswith("force_")}
    forces = {n: v for n, v in scores.items() if n.startswith("force_")}
    assert max(rms for rms, _ in motion.values()) < 1e-4, motion
    assert max(peak for _, peak in motion.values()) < 2e-4, motion
    assert max(rms for rms, _ in forces.values()) < 1e-3, forces
    assert max(peak for _, peak in forces.values()) < 5e-3, forces


def test_the_terms_are_in_the_fmu_and_matter():
    """The tm_x_3561 FMU with its loss factor and friction set to zero in the importer runs far from the core's
    drop (which has them), so the agreement above is not one of runs the terms do not touch."""
    model, _, sink, nose, duration = TERM_DROPS["tm_x_3561"]
    ours, _ = _term_drop("tm_x_3561")
    t, plain = fmpy_run(fmu(model, sink=sink), None, ["stroke_strut", "force_tire"], duration,
                        output_interval=5e-4, start_values={"element_tire_loss_factor": 0.0,
                                                            "element_strut_friction_force": 0.0})
    off = np.interp(np.arange(len(ours["stroke_strut"])) * 5e-4, t, plain["stroke_strut"]) - ours["stroke_strut"]
    assert np.max(np.abs(off)) / np.max(np.abs(ours["stroke_strut"])) > 1e-2


# ------------------------------------------------------------------ a voltage law closed around the FMU

def _skyhook(forces, vmax=5.0):
    """mrgear's on-off skyhook (sim.controllers.skyhook): Vmax when the body's velocity at the damper's
    top and the stroke rate agree, else 0."""
    def law(values):
        return {f: vmax if values[f"top_vel_{f}"] * values[f"stroke_rate_{f}"] > 0 else 0.0 for f in forces}
    return law


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_skyhook_closed_around_the_fmu_matches_mrgear_simulate(fmi_type):
    model = "quarter_car"
    numeric, ours = ride_run(model, scenario("bump", DURATION[model]), controller="skyhook")
    forces = list(numeric.forces)
    measured = [f"{p}_{f}" for f in forces for p in ("top_vel", "stroke_rate")]
    outputs = list(numeric.coordinates) + [f"voltage_{f}" for f in forces]
    rate = 1000.0  # Hz: the law's sample rate (sim.controllers' default)
    if fmi_type == "ModelExchange":
        t, theirs = closed_loop_me(fmu(model), ours, _skyhook(forces), measured, rate, float(ours.t[-1]), outputs)
    else:
        t, theirs = closed_loop_cs(fmu(model, cosim=True), ours, _skyhook(forces), measured, rate,
                                   float(ours.t[-1]), outputs)
    scores = pointwise(ours.t, {c: ours[c] for c in outputs}, t, theirs)
    assert max(np.max(theirs[f"voltage_{f}"]) for f in forces) > 1.0  # the law switched on
    name, value = worst(scores)
    assert value < 1e-3, (name, value, scores)


# ------------------------------------------------------------------ a second importer: DNV's libcosim

def test_libcosim_runs_the_co_simulation_fmus_like_mrgear():
    """Inputs set at each communication point (the FMU's hold carries them across the step); a parameter set
    as libcosim's initial value is the same change as in --params."""
    try:
        import libcosimpy.CosimExecution  # noqa: F401
    except Exception as err:  # noqa: BLE001  (not installed, or its native library does not load here)
        pytest.skip(f"libcosimpy cannot be imported ({err}); pip install 'mrgear[fmu-check]'")
    from mrgear.analysis.fmu_check import libcosim_run

    for model in ("quarter_car", "aircraft10"):
        numeric, ours = ride_run(model, scenario("bump", DURATION[model]))
        t, theirs = libcosim_run(fmu(model, cosim=True), ours, list(numeric.coordinates), 1.0, 1e-3)
        name, value = worst(pointwise(ours.t, {c: ours[c] for c in theirs}, t, theirs))
        assert value < 1e-3, (model, name, value)


def test_libcosim_parameter_change_matches_params(tmp_path):
    try:
        import libcosimpy.CosimExecution  # noqa: F401
    except Exception as err:  # noqa: BLE001
        pytest.skip(f"libcosimpy cannot be imported ({err}); pip install 'mrgear[fmu-check]'")
    from mrgear.analysis.fmu_check import libcosim_run

    changed = tmp_path / "stiff.toml"
    changed.write_text((PARAMS_DIR / "quarter_car.toml").read_text().replace("ks = 16000.0", "ks = 24000.0", 1))
    numeric, ours = ride_run("quarter_car", scenario("bump", DURATION["quarter_car"]), params=str(changed))
    t, theirs = libcosim_run(fmu("quarter_car", cosim=True), ours, list(numeric.coordinates), 1.0, 1e-3,
                             start_values={"ks": 24000.0})
    assert worst(pointwise(ours.t, {c: ours[c] for c in theirs}, t, theirs))[1] < 1e-3
