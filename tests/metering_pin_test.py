"""A metering pin sized by sim.metering_pin gives the nearly constant strut force it was sized for."""

from pathlib import Path

import numpy as np
import pytest

from mrgear.sim import drop as D
from mrgear.sim.metering_pin import PinDesignError, design, size_in_drops, with_pins
from mrgear.sim.parameters import load_parameters

ROOT = Path(__file__).resolve().parent.parent


def _rig_with(tmp_path, extra: str, orifice: float):
    text = (ROOT / "params" / "droprig.toml").read_text().replace("orifice_area = 3.0e-4", f"orifice_area = {orifice!r}")
    path = tmp_path / "droprig_pin.toml"
    path.write_text(text + extra)
    return load_parameters(path, "droprig")


def _drop(params, sink=3.05):
    setup = D.setup(params)
    [result] = D.run_drops(setup, [D.DropCase(sink)], [D.law("passive", setup)], duration=0.6)
    return result.summary()


def test_a_designed_pin_holds_the_strut_force_near_its_design_value(tmp_path):
    plain = _rig_with(tmp_path, "", 4.0e-4)
    strut = plain.elements["strut"]
    mass = plain.values["m1"]  # the cage: the mass the strut stops
    pin = design(strut, mass, 3.05, plain.values["L"], plain.values["g"])
    table = (f"\n[element.strut.metering_pin]\nstroke = {list(pin.stroke)!r}\npin_area = {list(pin.pin_area)!r}\n")
    pinned = _rig_with(tmp_path, table, 4.0e-4)
    without, withpin = _drop(plain), _drop(pinned)
    # sized on the cage alone at 85 % of the stroke: the tire takes some of the energy, so the strut uses less
    assert 0.7 * pin.design_stroke < withpin["s_max_m"] < pin.design_stroke
    assert withpin["strut_force_max_N"] < 1.1 * pin.force        # the peak stays near the design force
    assert withpin["efficiency"] > 0.7 > 0.6 > without["efficiency"]  # 0.72 against 0.54: the closed form alone
    assert withpin["strut_force_max_N"] < 0.9 * without["strut_force_max_N"]
    assert not withpin["bottomed"]


def test_pins_refined_in_drops_reach_the_efficiency_of_a_good_passive_gear(tmp_path):
    """The closed form leaves out the tire, which takes the first of the impact: refined in drops of the rig itself
    the pin reaches 0.89 (passive struts with metering pins reach 0.8-0.9), against 0.54 for the plain orifice."""
    plain = _rig_with(tmp_path, "", 4.0e-4)
    pins = size_in_drops(plain, D.DropCase(3.05), iterations=6)
    refined, without = _drop(with_pins(plain, pins)), _drop(plain)
    assert refined["efficiency"] > 0.88 and without["efficiency"] < 0.6
    assert refined["strut_force_max_N"] < 0.85 * without["strut_force_max_N"]
    assert not refined["bottomed"] and refined["s_max_m"] > 0.75 * plain.elements["strut"].stroke_max
    # the pin's table is the strut's: every area in [0, the orifice) (the parameter file's own rule)
    assert all(0.0 <= a < plain.elements["strut"].orifice_area for a in pins["strut"].pin_area)


def test_a_pin_that_cannot_be_sized_is_refused_in_one_line(tmp_path):
    strut = _rig_with(tmp_path, "", 1.0e-5).elements["strut"]
    with pytest.raises(PinDesignError, match="orifice .* is smaller than the design drop needs"):
        design(strut, 7000.0, 3.05, 1.0, 9.81)
    with pytest.raises(PinDesignError, match="lift factor"):
        design(strut, 7000.0, 3.05, 1.5, 9.81)
    with pytest.raises(PinDesignError, match="gas preload"):
        design(strut, 10.0, 0.1, 1.0, 9.81)
    assert np.isfinite(strut.orifice_area)


@pytest.mark.slow  # compiles the jet's kernel and runs nine touchdowns
def test_the_shipped_jet_oleo_pins_are_the_sized_ones_and_reach_0_89():
    """params/aircraft10_oleo.toml's pins are what size_in_drops gives (so anyone can re-size them), and with them
    the passive gear absorbs the 3.05 m/s, 6 deg nose-up touchdown at an efficiency near 0.9 without bottoming."""
    params = load_parameters(None, "aircraft10_oleo")
    setup = D.setup(params)
    case = D.DropCase(3.05, pitch=D.nose_up_pitch(setup, 6.0))
    empty = with_pins(params, {})
    resized = size_in_drops(_without_pins(empty), case, iterations=8)
    for name, pin in resized.items():
        shipped = params.elements[name].metering_pin
        assert np.allclose(shipped.pin_area, pin.pin_area, rtol=1e-5, atol=1e-10), name
        assert np.allclose(shipped.stroke, pin.stroke, rtol=1e-5)
    [result] = D.run_drops(setup, [case], [D.law("passive", setup)], duration=1.0)
    summary = result.summary()
    assert summary["efficiency"] > 0.88 and not summary["bottomed"]


def _without_pins(params):
    from dataclasses import replace

    return replace(params, elements={name: (replace(el, metering_pin=None) if hasattr(el, "metering_pin") else el)
                                     for name, el in params.elements.items()})
