"""`mrgear bench`'s first-command timing runs the command a user runs first, in new processes."""

import pytest

from mrgear.analysis import bench
from mrgear.sim.parameters import load_parameters


@pytest.mark.slow
def test_first_command_runs_cold_then_warm():
    """The timed `mrgear simulate` succeeds with an empty cache and again with it warm (it once failed on the
    default scenario: a shortened run stopped before the rear tires' onset, which the scenario check refuses)."""
    times = bench.first_command(load_parameters(None, "aircraft10"), None)
    assert times["first_command_cold_s"] > times["first_command_warm_s"] > 0.0
    assert times["compile_s"] == pytest.approx(times["first_command_cold_s"] - times["first_command_warm_s"])
    # the floor under the warm command: a new process calling a one-line function from numba's cache
    assert 0.0 < times["numba_start_s"] < times["first_command_warm_s"]
