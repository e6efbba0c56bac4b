"""Which outputs `mrgear freq` compares: by the model's roles, or as the caller names them (--outputs)."""

import pytest

from mrgear.analysis import freq_report
from mrgear.sim.errors import MrgearError
from mrgear.sim.linear import linear_view
from mrgear.sim.parameters import load_parameters


def view(name):
    return linear_view(load_parameters(None, name))


def test_default_outputs_follow_the_roles():
    # the paper's aircraft rolls and has two occupants: heave, pitch, roll, both pilots, the first one's acceleration
    assert freq_report.default_outputs(view("aircraft10")) == ["x", "theta", "beta", "xp1", "xp2", "xp1_acc"]
    # a quarter car: its heave and the heave's acceleration (no occupant)
    assert freq_report.default_outputs(view("quarter_car")) == ["zs", "zs_acc"]


def test_named_outputs_are_checked_against_the_model():
    model = view("aircraft10")
    rows = freq_report.compare_outputs(model, ["beta", "xk2_acc", "beta"])
    assert [o for o, _ in rows] == ["beta", "xk2_acc"]  # once each, in the order given
    assert rows[1][1] == "seat 2 acc. [(m/s$^2$)/m]"
    with pytest.raises(MrgearError, match=r"--outputs zeta: model 'aircraft10' has no such output; choose from x.*xt1"):
        freq_report.compare_outputs(model, ["zeta"])


def test_an_acceleration_needs_no_ground_damper_on_its_coordinate():
    model = view("quarter_car")  # its wheel has a damper to the road: no wheel acceleration output
    assert "zu_acc" not in freq_report.output_choices(model)
    with pytest.raises(MrgearError, match="zu_acc"):
        freq_report.compare_outputs(model, ["zu_acc"])
