"""`monte-carlo --calibration`: the factors drawn from a calibration's intervals."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from harness.config.study import load_study
from harness.model.jsbsim_adapter import SensorNoise
from harness.runs.samples import MonteCarloError, draw_sample, load_factor_draw

STUDY = load_study()


def _calibration(tmp_path: Path) -> Path:
    """A calibration.json: lift 1.1 ± 1.96·0.02, drag 0.9 ± 1.96·0.05 (correlation -0.5), and
    elevon_pitch not identifiable."""
    data = {
        "factors": {
            "lift": {"value": 1.1, "sd": 0.02, "identifiable": True, "bounds": [0.5, 2.0]},
            "drag": {"value": 0.9, "sd": 0.05, "identifiable": True, "bounds": [0.5, 2.0]},
            "elevon_pitch": {"value": None, "identifiable": False, "bounds": [0.5, 2.0]},
        },
        "correlation": {"factors": ["lift", "drag"], "matrix": [[1.0, -0.5], [-0.5, 1.0]]},
    }
    path = tmp_path / "calibration.json"
    path.write_text(json.dumps(data))
    return path


def test_the_draws_have_the_calibrations_mean_spread_and_correlation(tmp_path: Path) -> None:
    """Over 4000 samples: means within 3 standard errors, sds within 5 %, correlation within
    0.05 of the calibration's."""
    draw = load_factor_draw(_calibration(tmp_path))
    assert draw.names == ("lift", "drag") and not draw.replaces_thrust
    x = np.array([[v for _, v in draw_sample(STUDY, SensorNoise(), 7, i, draw).factors]
                  for i in range(4000)])  # fmt: skip
    sd = np.array([0.02, 0.05])
    assert np.abs(x.mean(axis=0) - [1.1, 0.9]) == pytest.approx([0, 0], abs=3 * 0.05 / 63)
    assert x.std(axis=0) == pytest.approx(sd, rel=0.05)
    assert np.corrcoef(x.T)[0, 1] == pytest.approx(-0.5, abs=0.05)


def test_the_factors_replace_the_aero_scale_and_leave_every_other_draw(tmp_path: Path) -> None:
    draw = load_factor_draw(_calibration(tmp_path))
    plain = draw_sample(STUDY, SensorNoise(), 3, 5)
    calibrated = draw_sample(STUDY, SensorNoise(), 3, 5, draw)
    assert plain.aero_scale != 1.0 and calibrated.aero_scale == 1.0
    assert dataclasses.replace(calibrated, aero_scale=plain.aero_scale, factors=()) == plain
    assert "factor_lift" in calibrated.row() and "factors" not in plain.row()
    assert calibrated == draw_sample(STUDY, SensorNoise(), 3, 5, draw)  # a pure function


def test_a_file_that_is_not_a_calibration_is_one_sentence(tmp_path: Path) -> None:
    path = tmp_path / "other.json"
    path.write_text('{"factors": 3}')
    with pytest.raises(MonteCarloError, match=r"not a calibration\.json"):
        load_factor_draw(path)


def test_a_calibration_without_an_identifiable_factor_says_so(tmp_path: Path) -> None:
    """A calibration whose only factor ended on its bound (identifiable false, as the paper's
    simulation gives drag) names that, not a malformed file."""
    data = {
        "factors": {"drag": {"value": 0.6, "identifiable": False, "bounds": [0.6, 1.6]}},
        "correlation": {"factors": ["drag"], "matrix": [[1.0]]},
    }
    path = tmp_path / "calibration.json"
    path.write_text(json.dumps(data))
    with pytest.raises(MonteCarloError, match="has no identifiable factor to draw"):
        load_factor_draw(path)
