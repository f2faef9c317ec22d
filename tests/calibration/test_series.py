"""Known-answer calibrations: logs flown by the model with known factors and logged with
noise (harness/calibration/synthetic.py), fitted back through the farm. The tolerances are
the benchmark targets (scripts/bench_calibrate.py measures the errors and the intervals'
coverage reached)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest

from harness.calibration.fit import calibrate, fit
from harness.calibration.series import (
    ENTRY_STAGES,
    SeriesProblem,
    corrected,
    interpolated_commands,
    on_steps,
    shifted,
)
from harness.calibration.spec import factor_spec
from harness.calibration.synthetic import LOG_NOISE, known_answer_log
from harness.common.stats import wilson_interval
from harness.config.study import STAGE_ENTRY_OFFSETS, load_study
from harness.flight.laws import load_gains
from harness.logs import COMMANDS
from harness.model.jsbsim_adapter import InitialState

STUDY = load_study()
GAINS = load_gains()
TRUTH = {"lift": 1.15, "drag": 0.85, "pitch_static": 1.2, "pitch_damping": 0.8,
         "elevon_pitch": 1.1}  # fmt: skip
NEUTRAL = dict.fromkeys(TRUTH, 1.0) | {"thrust": 1.0, "windmill_drag": 1.0}
# a noise-free log needs no smoothing of its release state: the sample itself
EXACT = dataclasses.replace(
    STUDY, calibration=dataclasses.replace(STUDY.calibration, release_window_s=0.0)
)


def _calibrate(log, names, mode="open", study=STUDY, initial=None):
    """(problem, calibration) of `names` fitted to `log`; `initial` replaces the release state
    the problem takes from the log."""
    problem = SeriesProblem(log, study, mode, GAINS, workers=1)
    if initial is not None:
        problem.case = dataclasses.replace(problem.case, initial=initial(problem.case.initial))
    try:
        spec = factor_spec(study, names, NEUTRAL)
        return problem, calibrate(problem, spec, study.calibration)
    finally:
        problem.close()


def _found(cal):
    fitted, unc = cal.final
    return fitted, unc, dict(zip(fitted.spec.names, fitted.x, strict=True))


@pytest.fixture(scope="module")
def recovered():
    """A 10 s noisy log of a system-identification flight: the controller's drop with the
    study's 3-2-1-1 elevator input in the pull-up (calibration.excitation)."""
    log = known_answer_log(STUDY, GAINS, TRUTH, duration_s=10.0, rate_hz=200.0, seed=1,
                           excitation=STUDY.calibration.excitation)  # fmt: skip
    return _calibrate(log, list(TRUTH))


def test_a_noisy_known_answer_log_gives_its_factors_back_inside_their_intervals(recovered):
    """At the study's identifiability thresholds (a correlation above 0.95 is not
    identifiable): lift and drag within 5 %, elevon_pitch within 10 %, pitch_damping within
    20 % (the issue's targets), pitch_static within 5 %; every factor identifiable, the
    estimates of pitch_static and elevon_pitch correlated below the threshold (a drop without
    the input mixes them: above 0.95 on most seeds, docs/calibration.md), and every factor
    within 3 of its sd from the truth (the intervals describe the error)."""
    _, cal = recovered
    fitted, unc, found = _found(cal)
    error = {n: abs(found[n] / TRUTH[n] - 1.0) for n in TRUTH}
    assert all(unc.identifiable) and not cal.dropped
    i, j = fitted.spec.names.index("pitch_static"), fitted.spec.names.index("elevon_pitch")
    assert abs(unc.correlation[i, j]) < STUDY.calibration.max_correlation
    assert error["lift"] < 0.05 and error["drag"] < 0.05 and error["pitch_static"] < 0.05
    assert error["elevon_pitch"] < 0.10 and error["pitch_damping"] < 0.20
    z = (fitted.x - np.array([TRUTH[n] for n in fitted.spec.names])) / unc.sd
    assert np.all(np.abs(z) < 3.0), dict(zip(fitted.spec.names, z, strict=True))


def test_the_weights_are_the_logged_noise(recovered) -> None:
    """The noise sd estimated from the log's second differences is the noise it was given
    (within 10 %), and the fit leaves residuals at that level (weighted RMS about 1)."""
    problem, cal = recovered
    for channel, sd in problem.sd.items():
        assert sd == pytest.approx(LOG_NOISE[channel], rel=0.1)
    r = cal.final[0].residual
    assert np.sqrt(np.mean(r**2)) == pytest.approx(1.0, abs=0.1)


def test_the_release_state_is_fitted_with_the_factors() -> None:
    """A noise-free log whose release state the problem is given wrong by known offsets (0.3 m
    of altitude, 0.05 m/s along the body x and z, 0.3 °/s of pitch rate, 0.15° of pitch): the
    fit finds the factors as from the right state (within 0.1 %), and the offsets with the
    sign that undoes them, within a quarter of each (the prior pulls a correction the
    residuals see less toward 0)."""
    truth = {"lift": 1.1, "drag": 0.9}
    log = known_answer_log(STUDY, GAINS, truth, duration_s=6.0, rate_hz=200.0, noise={})
    wrong = {"altitude_m": 0.3, "u_mps": 0.05, "w_mps": -0.05, "q_dps": 0.3, "pitch_deg": 0.15}
    _, cal = _calibrate(log, list(truth), study=EXACT,
                        initial=lambda s: corrected(s, tuple(wrong.items())))  # fmt: skip
    fitted, _, found = _found(cal)
    assert found == pytest.approx(truth, rel=1e-3)
    for name, offset in wrong.items():
        assert fitted.nuisance[name] == pytest.approx(-offset, abs=0.25 * abs(offset)), name


def test_a_body_pitch_correction_pitches_even_where_euler_angles_are_degenerate() -> None:
    """Nose straight down (θ −90°, φ and ψ degenerate): a body pitch of +0.2° raises θ to
    −89.8° whatever φ; a body roll turns about the (vertical) nose and leaves θ; the other
    corrections add."""
    down = InitialState(altitude_m=600.0, phi_deg=89.86, theta_deg=-90.0, psi_deg=0.0)
    assert corrected(down, (("pitch_deg", 0.2),)).theta_deg == pytest.approx(-89.8, abs=1e-6)
    assert corrected(down, (("roll_deg", 0.2),)).theta_deg == pytest.approx(-90.0, abs=1e-6)
    moved = corrected(down, (("altitude_m", 0.3), ("u_mps", 0.05), ("q_dps", -0.2)))
    assert (moved.altitude_m, moved.u_mps, moved.q_dps) == pytest.approx((600.3, 0.05, -0.2))


def test_commands_on_the_log_samples_are_the_samples_and_linear_between() -> None:
    """A 100 Hz log of a throttle cut, its times off their grid by round-off: the 200 Hz
    steps on a sample take its value exactly (0, not 1e-17: the ESC brakes above 0), the
    steps between are the mean of their neighbours."""
    t = np.arange(0.0, 0.05, 0.01) + 1.005 - 1.005  # round-off, as a log rebased to its release
    after = pd.DataFrame({"t_s": t, COMMANDS[0]: [-1.0, -1.0, -2.0, -2.0, -2.0],
                          COMMANDS[1]: 0.0, COMMANDS[2]: [0.8, 0.8, 0.0, 0.0, 0.0]})  # fmt: skip
    steps, rows = interpolated_commands(after, 0.005)
    throttle = [row[2] for row in rows]
    assert steps[4] == pytest.approx(0.02) and throttle[4:] == [0.0] * (len(steps) - 4)
    assert throttle[3] == pytest.approx(0.4) and rows[3][0] == pytest.approx(-1.5)


def test_a_log_of_the_unchanged_aircraft_gives_factors_near_one() -> None:
    """A 6 s noisy system-identification flight of the unchanged aircraft (the study's 3-2-1-1
    in the pull-up): lift, drag and elevon_pitch identifiable, each within 0.01 of 1 (a 4 s
    plain drop leaves elevon_pitch not identifiable at the study's 0.95: correlated 0.96 with
    lift)."""
    log = known_answer_log(STUDY, GAINS, {}, duration_s=6.0, rate_hz=200.0, seed=2,
                           excitation=STUDY.calibration.excitation)  # fmt: skip
    _, cal = _calibrate(log, ["lift", "drag", "elevon_pitch"])
    fitted, unc, _ = _found(cal)
    assert all(unc.identifiable) and not cal.dropped
    assert fitted.x == pytest.approx([1.0, 1.0, 1.0], abs=0.01)


def test_a_log_without_elevator_excitation_leaves_the_elevons_not_identifiable() -> None:
    """Elevator 0 and throttle 0 all along: the elevons' Cm never acts, so elevon_pitch is
    reported not identifiable and left out; lift still fits."""
    log = known_answer_log(STUDY, GAINS, {"lift": 1.1}, duration_s=4.0, rate_hz=200.0,
                           seed=3, commands=(0.0, 0.0, 0.0))  # fmt: skip
    _, cal = _calibrate(log, ["lift", "elevon_pitch"])
    assert "elevon_pitch" in cal.dropped
    assert "do not constrain" in cal.dropped["elevon_pitch"]
    assert cal.final[0].spec.names == ("lift",)


def test_a_closed_mode_fit_converges_to_the_factors_that_flew_the_log() -> None:
    """A noise-free log flown by the controller, fitted in closed mode (the controller flies
    the model, its stages entered at the log's times): from the aircraft's own values the fit
    converges to the truth within 1e-4 (before the stages were the log's, a stage entry moved
    by one step as a factor moved and the fit stalled short of it: on a 6 s log at 1.104,
    0.930, 0.935)."""
    truth = {"lift": 1.1, "pitch_damping": 0.8, "elevon_pitch": 0.9}
    log = known_answer_log(STUDY, GAINS, truth, duration_s=4.0, rate_hz=200.0, noise={})
    problem = SeriesProblem(log, EXACT, "closed", GAINS, workers=1)
    try:
        result = fit(problem, factor_spec(EXACT, list(truth), NEUTRAL), EXACT.calibration)
    finally:
        problem.close()
    assert result.converged
    assert dict(zip(result.spec.names, result.x, strict=True)) == pytest.approx(truth, abs=1e-4)
    assert np.sqrt(np.mean(result.residual**2)) < 0.05


def test_every_stage_entry_correction_the_study_accepts_moves_a_stage() -> None:
    assert set(ENTRY_STAGES) == set(STAGE_ENTRY_OFFSETS)


def test_stage_entries_move_by_whole_steps_and_keep_their_order() -> None:
    """A due time enters at the first step at or after it (round-off of a step's time is the
    step); a correction moves an entry by whole steps, never to or before the entry before."""
    dt = 0.005
    assert on_steps(2.2505, dt) == pytest.approx(2.255)
    assert on_steps(450 * dt + 1e-12, dt) == pytest.approx(2.25)
    times = ((2, 0.0), (3, 2.25), (4, 7.62))
    assert shifted(times, [("pullup_s", -0.0049)], dt) == pytest.approx({2: 0.0, 3: 2.245,
                                                                          4: 7.62})  # fmt: skip
    assert shifted(times, [("cruise_s", -6.0)], dt)[4] == pytest.approx(2.25 + dt)


def test_a_stage_entry_given_wrong_is_corrected_with_the_factors() -> None:
    """A noise-free closed-mode log whose pull-up entry the problem is given two steps late
    (the stage machine on a noise-free log at the simulation's rate finds the step the flight
    entered at): the fit finds the factors as from the right entry (within 0.1 %) and the
    entry's correction, two steps back, within half a step."""
    truth = {"lift": 1.1, "elevon_pitch": 0.9}
    log = known_answer_log(STUDY, GAINS, truth, duration_s=4.0, rate_hz=200.0, noise={})
    problem = SeriesProblem(log, EXACT, "closed", GAINS, workers=1)
    dt = STUDY.simulation.dt_s
    late = tuple((k, t + 2 * dt * (k == 3)) for k, t in sorted(problem.log.stage_times.items()))
    problem.case = dataclasses.replace(problem.case, stage_times=late)
    try:
        result = fit(problem, factor_spec(EXACT, list(truth), NEUTRAL), EXACT.calibration)
    finally:
        problem.close()
    assert dict(zip(result.spec.names, result.x, strict=True)) == pytest.approx(truth, rel=1e-3)
    assert result.nuisance["pullup_s"] == pytest.approx(-2 * dt, abs=dt / 2)


def test_closed_mode_flies_the_logged_throttle_and_its_residual_is_smooth() -> None:
    """On a noisy 10 s log (its cruise holds the airspeed near zero throttle, where the ESC
    switches between freewheeling and braking) the closed-mode cost along a line of
    elevon_pitch is a parabola: equal second differences within 5 %. Without the log's throttle
    the model's own airspeed hold switches the ESC at other steps and the cost jumps (measured:
    second differences from -6.3 to 15.3 where the parabola's are 0.82)."""
    log = known_answer_log(STUDY, GAINS, TRUTH, duration_s=10.0, rate_hz=200.0, seed=1)
    without = dataclasses.replace(log, data=log.data.drop(columns=["throttle_cmd"]))
    line = [tuple((k, v + d * (k == "elevon_pitch")) for k, v in TRUTH.items())
            for d in np.linspace(0.0, 0.002, 9)]  # fmt: skip
    costs = {}
    for name, flown in (("logged", log), ("own", without)):
        problem = SeriesProblem(flown, STUDY, "closed", GAINS, workers=1)
        try:
            costs[name] = np.array([r @ r for r in problem.residuals(line)])
            assert problem.logged_throttle == (name == "logged")
        finally:
            problem.close()
    d2 = np.diff(costs["logged"], 2)
    assert d2.min() > 0 and d2.max() / d2.min() < 1.05
    assert np.ptp(np.diff(costs["own"], 2)) > 10 * np.ptp(d2)


@pytest.mark.slow
def test_the_95_percent_intervals_cover_the_truth_about_95_times_in_100() -> None:
    """Coverage over 20 noise seeds (4 s plain logs, three factors, the first round's
    intervals: every factor fitted, whatever the drop rule then leaves out): each factor's
    interval holds the truth at least 16 times (a binomial(20, 0.95) falls below 16 with
    probability 0.003; at 0.81, the rate of intervals 1.5 times too narrow, with probability
    0.33 only: the bench's 20 seeds of 10 s logs measure the rate, docs/calibration.md)."""
    truth = {"lift": 1.15, "pitch_static": 1.2, "elevon_pitch": 1.1}
    inside = dict.fromkeys(truth, 0)
    for seed in range(20):
        log = known_answer_log(STUDY, GAINS, truth, duration_s=4.0, rate_hz=200.0, seed=seed)
        fitted, unc = _calibrate(log, list(truth))[1].rounds[0]
        for i, name in enumerate(fitted.spec.names):
            inside[name] += unc.ci95[i][0] <= truth[name] <= unc.ci95[i][1]
    for name, k in inside.items():
        assert k >= 16, (name, k, wilson_interval(k, 20))
