"""sim.reference: the compiled drop kernel against the independent SciPy solver."""

from __future__ import annotations

import numpy as np
import pytest

from mrgear.sim import drop as D
from mrgear.sim.reference import reference_drop

pytestmark = pytest.mark.slow  # compiles kernels of several models or runs long (make check skips it)


@pytest.mark.parametrize("model,voltage", [("droprig", 0.0), ("droprig_mr", 2.0)])
def test_kernel_agrees_with_the_scipy_reference(rigs, model, voltage):
    drop = rigs[model]
    law = "passive" if voltage == 0 else f"constant:{voltage:g}"
    r = D.run_drops(drop, [D.DropCase(3.05)], [D.law(law, drop)], duration=0.5)[0]
    t, q, _ = reference_drop(drop, D.DropCase(3.05), voltage=voltage, duration=0.5, t_eval=r.t)
    # at the default 0.5 ms step: pointwise within 5e-5 m, the accuracy the default step is chosen by
    assert r.case.sink == 3.05 and D.DEFAULT_DT == 5e-4
    for j, c in enumerate(drop.coordinates):
        assert np.max(np.abs(r[c] - q[:, j])) < 5e-5, c
