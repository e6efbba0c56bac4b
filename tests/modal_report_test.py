"""The mode-shape figure of analysis.modal_report: rotations as the displacement at their farthest force element."""

import numpy as np
import pytest

from mrgear.analysis import modal, modal_report
from mrgear.sim.linear import linear_view
from mrgear.sim.parameters import load_parameters


@pytest.fixture(scope="module")
def aircraft():
    params = load_parameters(None, "aircraft10")
    return params, linear_view(params)


def test_reference_lengths_are_the_longest_lever_arms(aircraft):
    params, model = aircraft
    v = params.values
    lengths = modal_report.reference_lengths(model)
    assert set(lengths) == {"theta", "beta"}  # the rotations (unit rad), nothing else
    # the pitch lever arms of the gears and seats are a, b, l, k; the roll ones d, e (the description's points)
    assert lengths["theta"] == pytest.approx(max(v["a"], v["b"], v["l"], v["k"]), rel=1e-12)
    assert lengths["beta"] == pytest.approx(max(v["d"], v["e"]), rel=1e-12)


def test_plotted_shapes_are_metres_normalised_per_mode(aircraft):
    params, model = aircraft
    modes = modal.natural_frequencies(model)
    shown = modal_report.plotted_shapes(modes, model)
    np.testing.assert_allclose(np.max(np.abs(shown), axis=0), 1.0, rtol=0, atol=1e-12)
    theta, x = model.coordinates.index("theta"), model.coordinates.index("x")
    lengths = modal_report.reference_lengths(model)
    for j in range(model.n):  # each column keeps the ratio of pitch times its lever arm to bounce
        if abs(modes.shapes[x, j]) > 1e-6 * np.max(np.abs(modes.shapes[:, j])):
            assert shown[theta, j] / shown[x, j] == pytest.approx(
                modes.shapes[theta, j] * lengths["theta"] / modes.shapes[x, j], rel=1e-9)


def test_a_model_without_rotations_has_no_reference_length():
    model = linear_view(load_parameters(None, "quarter_car"))
    assert modal_report.reference_lengths(model) == {}
    shown = modal_report.plotted_shapes(modal.natural_frequencies(model), model)
    assert np.max(np.abs(shown)) == pytest.approx(1.0)
