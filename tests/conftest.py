"""Shared fixtures: the shipped parameters, numeric model, default scenario and gains."""

import pytest

from mrgear.sim.parameters import load_parameters
from mrgear.sim.road import load_scenario


@pytest.fixture(scope="session")
def params():
    return load_parameters()


@pytest.fixture(scope="session")
def model(params):
    return params.numeric()


@pytest.fixture(scope="session")
def scenario(model):
    return load_scenario(None, model)


@pytest.fixture(scope="session")
def gains(model):
    from mrgear.sim.gains import load_gains

    return load_gains(None, model)


@pytest.fixture(scope="session")
def pid(model, gains):
    """The paper's PID + Heaviside law: Table 2 gains and Vmax from params/aircraft10.gains.toml."""
    from mrgear.sim.controllers import build

    return build("pid", model, gains)


@pytest.fixture(scope="session")
def derived():
    from mrgear.derive.description import load_model
    from mrgear.derive.lagrange import derive

    return derive(load_model("aircraft10"))



@pytest.fixture(scope="session")
def rigs():
    """The drop rigs (sim.drop.setup) of the shipped oleo and MR drop models."""
    from mrgear.sim import drop as D

    return {m: D.setup(load_parameters(model=m)) for m in ("droprig", "droprig_mr")}
