"""What calibration.json says of each round (harness/calibration/outputs.py): a factor the
round found not identifiable is given no number, one on a bound is (it is flown there)."""

from __future__ import annotations

import numpy as np
import pytest

from harness.calibration.fit import calibrate
from harness.calibration.outputs import round_record
from tests.calibration.test_fit import SETTINGS, SPEC, Linear


def test_a_round_gives_no_number_for_a_factor_it_found_not_identifiable() -> None:
    """drag has no effect on the data (v = 0): the first round fits both, finds drag not
    identifiable, and its record holds lift's value (1.3 within the noise) and null for drag,
    with the reason; the second round, without drag, holds lift alone."""
    t = np.linspace(0.0, 10.0, 400)
    u = np.sin(t)
    y = 1.3 * u + np.random.default_rng(0).normal(0.0, 0.05, len(t))
    cal = calibrate(Linear(u, np.zeros_like(t), y, 0.05), SPEC, SETTINGS)
    first, second = (round_record(f, unc) for f, unc in cal.rounds)
    assert first["factors"] == ["lift", "drag"]
    assert first["values"][0] == pytest.approx(1.3, abs=0.02) and first["values"][1] is None
    assert "do not constrain" in first["not_identifiable"]["drag"]
    assert second["factors"] == ["lift"] and second["values"][0] == pytest.approx(1.3, abs=0.02)


def test_a_factor_on_its_bound_keeps_the_value_it_is_flown_at() -> None:
    """lift's truth 2.6 lies past its upper bound 2: the record gives 2 (flown there) and the
    bound as the reason."""
    t = np.linspace(0.0, 10.0, 400)
    u, v = np.sin(t), np.cos(t)
    y = 2.6 * u + 0.8 * v + np.random.default_rng(1).normal(0.0, 0.05, len(t))
    record = round_record(*calibrate(Linear(u, v, y, 0.05), SPEC, SETTINGS).rounds[0])
    assert record["values"][0] == pytest.approx(2.0)
    assert "upper bound 2" in record["not_identifiable"]["lift"]
    assert record["values"][1] == pytest.approx(0.8, abs=0.02)
