"""The factors a calibration fits: names, bounds, and what the aircraft offers."""

from __future__ import annotations

import pytest

from harness.calibration.spec import CalibrationError, factor_spec, parse_names
from harness.config.study import load_study

STUDY = load_study()
OFFERED = {"lift": 1.0, "drag": 1.0, "pitch_offset": 0.0}


def test_the_study_gives_the_default_factors_and_the_bounds_by_kind() -> None:
    assert parse_names(None, STUDY) == STUDY.calibration.factors
    spec = factor_spec(STUDY, ["lift", "pitch_offset"], OFFERED)
    assert spec.lo == (STUDY.calibration.scale_bounds[0], STUDY.calibration.offset_bounds[0])
    assert spec.start == (1.0, 0.0)


def test_a_factor_the_aircraft_does_not_offer_is_one_sentence() -> None:
    with pytest.raises(CalibrationError, match="does not offer the calibration factor 'thrust'"):
        factor_spec(STUDY, ["lift", "thrust"], OFFERED)


def test_bounds_that_exclude_the_aircraft_value_start_at_the_nearest_bound() -> None:
    spec = factor_spec(STUDY, ["lift"], OFFERED, {"lift": (1.1, 1.5)})
    assert spec.start == (1.1,)


def test_a_factor_named_twice_is_one_sentence_naming_it() -> None:
    with pytest.raises(CalibrationError, match="--factors lists 'drag' twice"):
        parse_names("lift,drag,drag", STUDY)
