"""The statistics module (harness/common/stats.py) against hand values and scipy."""

from __future__ import annotations

import math

import pytest

from harness.common.stats import Value, fisher_p, mean_sd, pm, wilson_interval


def test_wilson_interval_matches_hand_values():
    z2 = 1.959963984540054**2
    assert wilson_interval(100, 100) == pytest.approx((100 / (100 + z2), 1.0))
    assert wilson_interval(0, 100) == pytest.approx((0.0, z2 / (100 + z2)))
    low, high = wilson_interval(50, 100)
    assert (low, high) == pytest.approx((0.4038, 0.5962), abs=1e-4)  # textbook values


def test_mean_sd_and_pm_by_hand():
    assert mean_sd([1.0, 2.0, 3.0, math.nan]) == (2.0, 1.0)  # NaN left out, ddof 1
    assert mean_sd([4.0]) == (4.0, 0.0)
    assert all(math.isnan(x) for x in mean_sd([]))
    assert pm(2.0, 1.0) == "2.00 ± 1.00" and pm(2.0, None) == "2.00" and pm(math.nan, 1.0) == "—"
    assert Value(2.0, 0.0).text() == "2.00" and Value(2.0, 0.5, 3).text(1) == "2.0 ± 0.5"


def test_fisher_p_by_hand():
    """Tea tasting (Fisher 1935): 3 of 4 against 1 of 4, two-sided p = 34/70."""
    assert fisher_p(3, 4, 1, 4) == pytest.approx(34 / 70)
    assert fisher_p(5, 5, 5, 5) == pytest.approx(1.0)
