"""The static state a run with gravity starts from (sim.equilibrium), and the lifts that have none."""

import numpy as np
import pytest

from mrgear.sim import equilibrium
from mrgear.sim.parameters import load_parameters


@pytest.fixture(scope="module")
def touchdown():
    return load_parameters(None, "aircraft10_touchdown")


@pytest.mark.parametrize("lift", [0.0, 0.5, 0.99, 1.0])
def test_the_state_at_rest_balances_weight_less_lift(touchdown, lift):
    params = touchdown.with_values(L=lift)
    model = params.numeric()
    rest = equilibrium.at_rest(params, model)
    # the equations of motion at rest, without the solver's regularisation: K q - Q0 - B_F F = 0
    residual = model.K @ rest.q - model.Q0 - model.B_F @ rest.forces
    assert np.max(np.abs(residual)) < 1e-6 * np.max(np.abs(model.Q0))


def test_at_lift_equal_to_weight_the_attitude_hold_balances_the_gear_masses(touchdown):
    """With lift equal to weight on the fuselage, the gear masses' weight pitches the aircraft; the pilot's attitude
    hold takes that moment, and the aircraft rests with its tires just touching."""
    params = touchdown.with_values(L=1.0)
    model = params.numeric()
    rest = equilibrium.at_rest(params, model)
    tires = model.of_kind("tire")
    assert np.max(np.abs(rest.forces[tires])) < 1e-2  # N, of a 2.2e5 N weight
    j = model.index(model.hold_on)
    hold_moment = model.B_h[j, 0] * (0.0 - rest.q[j])  # the reference is level in a ride run
    assert abs(hold_moment) > 1e3  # N m: the hold is what balances the pitch


@pytest.mark.parametrize("model_name, lift", [("aircraft10_touchdown", 1.2), ("tm_x_3561", None)])
def test_lift_that_leaves_nothing_on_the_ground_is_refused_in_one_line(model_name, lift):
    """Lift above the weight (the aircraft at 1.2, the NASA rig's honeycomb force) leaves no state at rest on the
    ground: the regularisation would hold it."""
    params = load_parameters(None, model_name)
    if lift is not None:
        params = params.with_values(L=lift)
    with pytest.raises(equilibrium.EquilibriumError, match=r"no static state on the ground: .* run it as a drop") as err:
        equilibrium.at_rest(params, params.numeric())
    assert "\n" not in str(err.value)


def test_a_drop_rig_at_lift_equal_to_weight_rests_on_its_stops():
    """The rig's lift is the whole weight on the cage: nothing is left for the tire, the strut holds the wheel."""
    params = load_parameters(None, "droprig")
    model = params.numeric()
    rest = equilibrium.at_rest(params, model)
    tire = model.forces.index(next(f for f, k in zip(model.forces, model.force_kinds) if k == "tire"))
    assert rest.forces[tire] == pytest.approx(0.0, abs=1e-6)
