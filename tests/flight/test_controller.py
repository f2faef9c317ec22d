"""The controller's parts against hand calculations: K(V), the command, the PID, the stages."""

from __future__ import annotations

import dataclasses
import math

import pytest

from harness.config.gains import PitchGains
from harness.flight.controller import (
    RecordedStages,
    Sensed,
    Stage,
    StageMachine,
    pitch_command,
)
from harness.flight.laws import LAWS
from harness.flight.laws.variable_pid import gain_schedule


def gains(**kw: float) -> PitchGains:
    base = {"kp": 1.0, "ki": 0.0, "kd": 0.0, "ka": 0.0, "kb": 30.0, "kc": 1.0}
    return PitchGains.of("variable-pid", {**base, **kw})


def pid_of(g: PitchGains, study):
    return LAWS["variable-pid"].pitch_loop(g, study)


@pytest.mark.parametrize(
    ("ka", "kc", "ias", "expected"),
    [
        (0.01, 0.5, 40.0, 0.01 * 10**2 + 0.5),  # inside the clamp
        (0.01, 0.5, 10.0, 0.01 * 8**2 + 0.5),  # below the stall speed: V = 22
        (0.01, 0.5, 80.0, 0.01 * 30**2 + 0.5),  # Ka >= 0: V clamped at 60
        (-0.01, 1.0, 35.0, -0.01 * 5**2 + 1.0),
        (-0.01, 1.0, 45.0, 0.0),  # past the parabola's zero at V = 40: floored
        (-0.01, 1.0, 80.0, 0.0),  # Ka < 0 is not clamped at 60, it stays at 0
    ],
)
def test_gain_schedule(ka, kc, ias, expected):
    assert gain_schedule(ias, ka, 30.0, kc, 22.0, 60.0) == pytest.approx(expected)


def test_half_cosine_command():
    w = 2 * math.pi / 6.0
    assert pitch_command(-60.0, 0.0, 6.0) == pytest.approx((-60.0, 0.0))
    cmd, rate = pitch_command(-60.0, 1.5, 6.0)  # a quarter period: half way, fastest
    assert cmd == pytest.approx(-30.0)
    assert rate == pytest.approx(30.0 * w)
    assert pitch_command(-60.0, 3.0, 6.0) == pytest.approx((0.0, 0.0), abs=1e-9)
    assert pitch_command(-60.0, 10.0, 6.0) == (0.0, 0.0)


def at(ias_mps: float, dt_s: float) -> Sensed:
    """A sensed record of a step `dt_s` at `ias_mps` (the PID reads no other signal)."""
    return Sensed(0.0, dt_s, 0.0, 0.0, 0.0, 0.0, 0.0, ias_mps)


def test_pid_sign_and_terms(study):
    pid = pid_of(gains(kp=0.5, ki=0.2, kd=0.1, ka=0.0, kc=2.0), study)
    # K = 2: δe = -2 (0.5·4 + 0.2·0 + 0.1·1) before integrating this sample
    assert pid.update(4.0, 1.0, at(30.0, 0.01)) == pytest.approx(-2 * (2.0 + 0.1))
    assert pid.integral == pytest.approx(0.04)


def test_pid_anti_windup_holds_the_integrator_while_saturated(study):
    pid = pid_of(gains(kp=1.0, ki=1.0), study)
    for _ in range(100):
        assert pid.update(100.0, 0.0, at(30.0, 0.01)) == -study.servo.elevon_limit_deg
    assert pid.integral == 0.0
    pid.update(-1.0, 0.0, at(30.0, 0.01))  # an error back out of the limit integrates again
    assert pid.integral == pytest.approx(-0.01)


def test_stage_machine_order_and_one_stage_per_sample(study):
    m = StageMachine(study)
    assert m.advance(0.0, -9.8, -90.0, 0.0) == Stage.RELEASE_STANDBY
    assert m.advance(0.1, 0.0, -60.0, 5.0) == Stage.PULLUP_PREPARATION  # not straight to 3
    assert m.advance(0.2, 0.0, -60.0, 5.0) == Stage.PULLUP_CONTROL
    assert m.theta0_deg == -60.0
    assert m.advance(0.3, 0.0, -3.0, 20.0) == Stage.PULLUP_CONTROL  # too slow for cruise
    assert m.advance(0.4, 0.0, -3.0, 26.0) == Stage.MISSION_CRUISE
    assert m.times == {2: 0.1, 3: 0.2, 4: 0.4}


def test_recorded_stages_enter_at_the_recorded_times_whatever_the_signals(study):
    """A recorded flight's machine: stage 2 at 0.1 s on signals that would hold stage 1, stage
    3 at the first sample at or after 0.25 s (θ0 the sensed pitch there) on signals the
    signals' machine would hold in stage 2, stage 4 at 0.4 s; one stage per sample."""
    m = RecordedStages(study, {2: 0.1, 3: 0.25, 4: 0.3})
    assert m.advance(0.0, 0.0, -60.0, 30.0) == Stage.RELEASE_STANDBY  # a_x says: released
    assert m.advance(0.1, -9.8, -90.0, 0.0) == Stage.PULLUP_PREPARATION  # a_x says: hanging
    assert m.advance(0.2, 0.0, -3.0, 30.0) == Stage.PULLUP_PREPARATION  # θ says: pull up
    assert m.advance(0.26, 0.0, -80.0, 5.0) == Stage.PULLUP_CONTROL
    assert m.theta0_deg == -80.0
    assert m.advance(0.35, 0.0, -80.0, 5.0) == Stage.MISSION_CRUISE
    assert m.times == {2: 0.1, 3: 0.26, 4: 0.35}


def test_stage_3_airspeed_minimum_is_off_by_default_and_gates_the_pull_up_when_set(study):
    paper = StageMachine(study)  # pullup_min_ias_mps = 0: θ alone, even at a negative IAS
    paper.advance(0.0, 0.0, -90.0, 0.0)
    assert paper.advance(0.1, 0.0, -60.0, -0.5) == Stage.PULLUP_CONTROL
    gated = dataclasses.replace(
        study, stages=dataclasses.replace(study.stages, pullup_min_ias_mps=22.0)
    )
    m = StageMachine(gated)
    m.advance(0.0, 0.0, -90.0, 0.0)
    assert m.advance(0.1, 0.0, -60.0, 10.0) == Stage.PULLUP_PREPARATION  # θ passed, too slow
    assert m.advance(0.2, 0.0, -50.0, 21.99) == Stage.PULLUP_PREPARATION
    assert m.advance(0.3, 0.0, -45.0, 22.0) == Stage.PULLUP_CONTROL
    assert m.theta0_deg == -45.0 and m.times[3] == 0.3  # the command starts from here


def test_stage_3_on_airspeed_alone_when_the_study_sets_it(study):
    stages = dataclasses.replace(
        study.stages, pullup_min_ias_mps=22.0, pullup_any_theta_ias_mps=30.0
    )
    m = StageMachine(dataclasses.replace(study, stages=stages))
    m.advance(0.0, 0.0, -90.0, 0.0)
    assert m.advance(0.1, 0.0, -85.0, 29.9) == Stage.PULLUP_PREPARATION
    assert m.advance(0.2, 0.0, -85.0, 30.0) == Stage.PULLUP_CONTROL  # θ still below -70°
    assert m.theta0_deg == -85.0


def test_controller_signs_by_stage(study):
    c = LAWS["variable-pid"].source(gains(kc=1.0), study)
    assert c.update(Sensed(0.0, 0.005, -9.8, -90, 0, 0, 0, 0)) == (
        0, 0, study.stages.standby_throttle
    )  # fmt: skip
    elevator, aileron, throttle = c.update(Sensed(0.1, 0.005, 0.0, -90, 0, 0, 0, 0))
    # stage 2: nose-up rate demand -> trailing edge up (negative), throttle of the stage
    assert elevator == pytest.approx(-study.rate_loop.q_kp_deg_per_dps * 15.0)
    assert throttle == study.stages.prep_throttle
    c.update(Sensed(0.2, 0.005, 0.0, -65, 0, 0, 0, 25))  # stage 3, theta0 = -65
    elevator, _, throttle = c.update(Sensed(1.7, 0.005, 0.0, -65, 0, 0, 0, 25))
    assert c.theta_cmd_deg > -65  # the command rises towards 0
    assert elevator < 0 and throttle == study.stages.pullup_throttle
    _, aileron, _ = c.update(Sensed(1.8, 0.005, 0.0, -60, 10.0, 0, 0, 25))
    assert aileron < 0  # right wing down -> roll left
