"""ISO 2631-1 frequency weightings and comfort measures."""

import numpy as np
import pytest

from mrgear.analysis.comfort import WD, WK, comfort

# ISO 2631-1 Table 3: weighting factors at one-third-octave centre frequencies.
TABLE_WK = {0.5: 0.418, 1.0: 0.482, 2.0: 0.531, 4.0: 0.967, 6.3: 1.054, 8.0: 1.036, 16.0: 0.768, 31.5: 0.405, 63.0: 0.186}
TABLE_WD = {0.5: 0.853, 1.0: 1.011, 2.0: 0.890, 4.0: 0.512, 6.3: 0.323, 8.0: 0.253, 16.0: 0.125}


@pytest.mark.parametrize("weighting,table", [(WK, TABLE_WK), (WD, TABLE_WD)])
def test_weighting_matches_the_standards_table(weighting, table):
    """ISO 8041's tolerance on a weighting in its nominal band is of the order of
    +/-0.5 dB (6 %); the table's factors are rounded to 3 digits: we ask 1 %."""
    f = np.array(list(table))
    np.testing.assert_allclose(weighting.magnitude(f), list(table.values()), rtol=1e-2)


def test_digital_filter_follows_the_analogue_weighting():
    fs = 1000.0
    t = np.arange(0, 20, 1 / fs)
    for f in (1.0, 6.3, 16.0):
        out = WK.apply(np.sin(2 * np.pi * f * t), fs)[len(t) // 2:]
        assert np.sqrt(2) * np.std(out) == pytest.approx(WK.magnitude([f])[0], rel=0.02)


def test_measures_of_a_sine():
    """A 300 s sine with a 5 s cosine taper at its start (so the filter has no start-up overshoot)."""
    fs, f, amp, T = 1000.0, 6.3, 2.0, 300.0
    t = np.arange(0, T, 1 / fs)
    taper = np.where(t < 5.0, 0.5 * (1 - np.cos(np.pi * t / 5.0)), 1.0)
    c = comfort(amp * taper * np.sin(2 * np.pi * f * t), fs)
    w = WK.magnitude([f])[0]
    assert c.weighted_rms == pytest.approx(amp * w / np.sqrt(2), rel=0.01)
    assert c.crest_factor == pytest.approx(np.sqrt(2), rel=0.01)
    # VDV of a sine: (3/8)^(1/4) A_w T^(1/4)
    assert c.vdv == pytest.approx((3 / 8) ** 0.25 * amp * w * T ** 0.25, rel=0.01)
