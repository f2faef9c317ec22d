"""Known-answer calibrations: logs flown by the model with known factors and logged with
noise (harness/calibration/synthetic.py), fitted back through the farm. The tolerances are
the benchmark targets (scripts/bench_calibrate.py measures the errors reached)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from harness.calibration.fit import calibrate
from harness.calibration.series import SeriesProblem
from harness.calibration.spec import factor_spec
from harness.calibration.synthetic import LOG_NOISE, known_answer_log
from harness.config.study import load_study
from harness.flight.laws import load_gains

STUDY = load_study()
GAINS = load_gains()
TRUTH = {"lift": 1.15, "drag": 0.85, "pitch_static": 1.2, "pitch_damping": 0.8,
         "elevon_pitch": 1.1}  # fmt: skip
NEUTRAL = dict.fromkeys(TRUTH, 1.0)


def _calibrate(log, names, mode="open"):
    problem = SeriesProblem(log, STUDY, mode, GAINS, workers=1)
    try:
        spec = factor_spec(STUDY, names, NEUTRAL | {"thrust": 1.0, "windmill_drag": 1.0})
        return problem, calibrate(problem, spec, STUDY.calibration)
    finally:
        problem.close()


@pytest.fixture(scope="module")
def recovered():
    log = known_answer_log(STUDY, GAINS, TRUTH, duration_s=10.0, rate_hz=200.0, seed=1)
    return _calibrate(log, list(TRUTH))


def test_a_noisy_known_answer_log_gives_its_factors_back(recovered) -> None:
    """Lift and drag within 5 %, elevon_pitch within 10 %, pitch_damping within 20 % (the
    issue's targets), pitch_static within 5 %; every factor identifiable."""
    _, cal = recovered
    fitted, unc = cal.final
    found = dict(zip(fitted.spec.names, fitted.x, strict=True))
    error = {n: abs(found[n] / TRUTH[n] - 1.0) for n in TRUTH}
    assert all(unc.identifiable) and not cal.dropped
    assert error["lift"] < 0.05 and error["drag"] < 0.05 and error["pitch_static"] < 0.05
    assert error["elevon_pitch"] < 0.10 and error["pitch_damping"] < 0.20


def test_the_weights_are_the_logged_noise(recovered) -> None:
    """The noise sd estimated from the log's second differences is the noise it was given
    (within 10 %), and the fit leaves residuals at that level (weighted RMS about 1)."""
    problem, cal = recovered
    for channel, sd in problem.sd.items():
        assert sd == pytest.approx(LOG_NOISE[channel], rel=0.1)
    r = cal.final[0].residual
    assert np.sqrt(np.mean(r**2)) == pytest.approx(1.0, abs=0.1)


def test_a_log_of_the_unchanged_aircraft_gives_factors_near_one() -> None:
    log = known_answer_log(STUDY, GAINS, {}, duration_s=8.0, rate_hz=200.0, seed=2)
    _, cal = _calibrate(log, ["lift", "drag", "elevon_pitch"])
    fitted, unc = cal.final
    assert all(unc.identifiable)
    assert fitted.x == pytest.approx([1.0, 1.0, 1.0], abs=0.03)


def test_a_log_without_elevator_excitation_leaves_the_elevons_not_identifiable() -> None:
    """Elevator 0 and throttle 0 all along: the elevons' Cm never acts, so elevon_pitch is
    reported not identifiable and left out; lift still fits."""
    log = known_answer_log(STUDY, GAINS, {"lift": 1.1}, duration_s=6.0, rate_hz=200.0,
                           seed=3, commands=(0.0, 0.0, 0.0))  # fmt: skip
    _, cal = _calibrate(log, ["lift", "elevon_pitch"])
    assert "elevon_pitch" in cal.dropped
    assert "do not constrain" in cal.dropped["elevon_pitch"]
    assert cal.final[0].spec.names == ("lift",)


def test_closed_mode_flies_the_controller_that_flew_the_log() -> None:
    """A noise-free log flown by the controller: in closed mode the model with the true
    factors retraces it (weighted RMS residual below 0.05 sd) and the unchanged model does not
    (above 1). The fit itself is not tested here: a stage entry that moves by one step makes
    the closed-loop residual jump (docs/calibration.md, Limits)."""
    truth = {"lift": 1.1, "elevon_pitch": 0.9}
    log = known_answer_log(STUDY, GAINS, truth, duration_s=6.0, rate_hz=200.0, noise={})
    # a noise-free log needs no smoothing of its release state: the sample itself
    exact = dataclasses.replace(STUDY.calibration, release_window_s=0.0)
    study = dataclasses.replace(STUDY, calibration=exact)
    problem = SeriesProblem(log, study, "closed", GAINS, workers=1)
    try:
        at_truth, neutral = problem.residuals([tuple(truth.items()), ()])
    finally:
        problem.close()
    assert np.sqrt(np.mean(at_truth**2)) < 0.05
    assert np.sqrt(np.mean(neutral**2)) > 1.0
