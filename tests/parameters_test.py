"""Parameter files: every malformed input stops with file, key and value."""

import re

import pytest

from mrgear.sim.parameters import ParameterError, default_parameter_file, load_parameters


def edited(tmp_path, old, new):
    text = default_parameter_file("aircraft10").read_text()
    assert old in text
    path = tmp_path / "p.toml"
    path.write_text(text.replace(old, new, 1))
    return path


def test_shipped_file_loads(params):
    assert params.values["M"] == 22000.0 and params.values["I_pitch"] == 100000.0
    assert list(params.force_scaling) == [8.0, 3.0, 3.0]
    assert params.damper.x0 == 0.0 and params.damper.n == 2.0


@pytest.mark.parametrize("old,new,message", [
    ("ks1 = 673000.0", "ks1 = -673000.0", r"\[gear\] ks1 = -673000.0: a stiffness must be positive"),
    ("M = 22000.0", "M = 0.0", r"\[airframe\] M = 0.0: a mass must be positive"),
    ("I_roll = 65000.0", "I_roll = -1.0", r"\[airframe\] I_roll = -1.0: a inertia must be positive"),
    ("ct1 = 4066.0", "ct1 = 0", r"\[tires\] ct1 = 0.0: a damping must be positive"),
    ("a = 7.76", "a = -7.76", r"\[geometry\] a = -7.76: a length must not be negative"),
    ("mt1 = 130.0", 'mt1 = "heavy"', r"\[gear\] mt1 = 'heavy': not a number"),
    ("mt1 = 130.0", "mt1 = true", r"\[gear\] mt1 = True: not a number"),
    ("mt1 = 130.0", "mt1 = nan", r"\[gear\] mt1 = nan: not finite"),
    ("mt1 = 130.0", "mt1 = 130.0\nmt4 = 1.0", r"\[gear\] unknown key\(s\) \['mt4'\]"),
    ("mt1 = 130.0", "# mt1 removed", r"\[gear\] missing key\(s\) \['mt1'\]"),
    ("eta = 190.0", "eta = -190.0", r"\[mr_damper\] eta = -190.0: must be positive"),
    ("front = 8.0", "front = 0.0", r"\[gear_force_scaling\] front = 0.0: must be positive"),
    ("[seats]", "[seat]", r"missing table \[seats\]"),
    ("k1 = 840.0", "k1 = 840.0\nk2 = 1.0", r"\[mr_damper\] unknown key\(s\) \['k2'\]"),
])
def test_bad_values_name_file_key_and_value(tmp_path, old, new, message):
    path = edited(tmp_path, old, new)
    with pytest.raises(ParameterError, match=message) as info:
        load_parameters(path)
    assert str(path) in str(info.value)


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(ParameterError, match="not found"):
        load_parameters(tmp_path / "none.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[gear\nmt1 = ")
    with pytest.raises(ParameterError, match=re.escape(str(bad)) + ": not valid TOML"):
        load_parameters(bad)


def test_negative_preload_is_allowed(tmp_path):
    p = load_parameters(edited(tmp_path, "x0 = 0.0", "x0 = -0.01"))
    assert p.damper.x0 == -0.01


def test_override_is_validated(params):
    assert params.with_values(M=23000.0).values["M"] == 23000.0
    with pytest.raises(ParameterError, match="a mass must be positive"):
        params.with_values(M=-1.0)
    with pytest.raises(ParameterError, match="unknown parameter"):
        params.with_values(mass=1.0)
