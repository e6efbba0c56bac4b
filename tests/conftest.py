"""Shared fixtures: the shipped parameters, numeric model and default scenario."""

import pytest

from sim.parameters import load_parameters
from sim.road import load_scenario


@pytest.fixture(scope="session")
def params():
    return load_parameters()


@pytest.fixture(scope="session")
def model(params):
    return params.numeric()


@pytest.fixture(scope="session")
def scenario(params):
    return load_scenario(None, params.values, 3)


@pytest.fixture(scope="session")
def derived():
    from derive.description import load_model
    from derive.lagrange import derive

    return derive(load_model("aircraft10"))
