"""`mrgear bench`: its first-command timing runs the command a user runs first, in new processes; its machine line."""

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


def test_the_machine_line_names_the_processor_cores_and_python():
    import os
    import platform

    line = bench.machine()
    assert line.endswith(f", {os.cpu_count()} cores, Python {platform.python_version()}")
    if os.path.exists("/proc/cpuinfo"):  # Linux: the processor's own name, as the system gives it
        with open("/proc/cpuinfo", encoding="utf-8") as info:
            names = [ln.split(":", 1)[1].strip() for ln in info if ln.startswith("model name")]
        if names:
            assert line.startswith(names[0])
