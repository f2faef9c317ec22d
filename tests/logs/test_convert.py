"""Every unit, sign and frame conversion the readers use, against hand-worked cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.logs import convert
from harness.logs.mapping import (
    ARDUPILOT_AETR,
    PX4_ACTUATOR_CONTROLS,
    SurfaceChannel,
    SurfaceMapping,
)
from harness.logs.schema import LogError

S = math.sqrt(0.5)


@pytest.mark.parametrize(
    ("q", "euler"),
    [
        ((1, 0, 0, 0), (0, 0, 0)),
        ((S, 0, 0, S), (0, 0, 90)),  # yaw 90 deg: nose east
        ((S, 0, 0, -S), (0, 0, 270)),  # yaw -90 deg wraps to 270
        ((math.cos(math.radians(15)), 0, math.sin(math.radians(15)), 0), (0, 30, 0)),  # nose up
        ((math.cos(math.radians(-37.5)), 0, math.sin(math.radians(-37.5)), 0), (0, -75, 0)),
        (
            (math.cos(math.radians(22.5)), math.sin(math.radians(22.5)), 0, 0),
            (45, 0, 0),
        ),  # right down
    ],
)
def test_quaternion_to_euler_hand_cases(q, euler):
    phi, theta, psi = convert.quat_to_euler_deg(np.array([q], dtype=float))
    assert (phi[0], theta[0], psi[0]) == pytest.approx(euler, abs=1e-9)


def test_quaternion_euler_round_trip_and_normalisation():
    rng = np.random.default_rng(1)
    phi, theta, psi = rng.uniform(-170, 170, 50), rng.uniform(-85, 85, 50), rng.uniform(0, 359, 50)
    q = 3.0 * convert.euler_deg_to_quat(phi, theta, psi)  # unnormalised on purpose
    back = convert.quat_to_euler_deg(q)
    np.testing.assert_allclose(back[0], phi, atol=1e-9)
    np.testing.assert_allclose(back[1], theta, atol=1e-9)
    np.testing.assert_allclose(back[2], psi, atol=1e-9)


def test_heading_wrap():
    np.testing.assert_allclose(convert.wrap_heading_deg([-10.0, 360.0, 725.0]), [350, 0, 5])


def test_ground_track_to_ned():
    vn, ve = convert.ground_track_to_ned(np.array([10.0, 10.0, 2.0]), np.array([0.0, 90.0, 225.0]))
    np.testing.assert_allclose(vn, [10, 0, -math.sqrt(2)], atol=1e-12)
    np.testing.assert_allclose(ve, [0, 10, -math.sqrt(2)], atol=1e-12)


def test_pwm_to_unit_with_asymmetric_trim():
    u = convert.pwm_to_unit(np.array([1000, 1100, 1300, 1520, 1710, 1900, 2100]), 1100, 1520, 1900)
    np.testing.assert_allclose(u, [-1, -1, -220 / 420, 0, 0.5, 1, 1])


def test_pwm_to_throttle():
    np.testing.assert_allclose(
        convert.pwm_to_throttle([900, 1000, 1250, 2000, 2100], 1000, 2000), [0, 0, 0.25, 1, 1]
    )


def test_unit_to_deg_asymmetric_range():
    np.testing.assert_allclose(
        convert.unit_to_deg([-1, -0.5, 0, 0.5, 1], (-10.0, 25.0)), [-10, -5, 0, 12.5, 25]
    )


def test_pwm_channel_to_degrees_with_sign():
    ch = SurfaceChannel(
        "RCOU.C2",
        kind="pwm",
        sign=-1.0,
        pwm_min=1000,
        pwm_trim=1500,
        pwm_max=2000,
        deflection_deg=(-15.0, 30.0),
    )
    # 1750 us -> +0.5 -> reversed -0.5 -> half of the -15 deg side
    np.testing.assert_allclose(ch.to_deg([1500, 1750, 1250, 2000]), [0, -7.5, 15, -15])


def test_centi_units_and_percent_throttle_ardupilot():
    m = ARDUPILOT_AETR
    # Elev +4500 is full nose-up in ArduPlane -> JSBSim elevator -20 deg (trailing edge up)
    np.testing.assert_allclose(m.elevator.to_deg([4500, -2250, 0]), [-20, 10, 0])
    np.testing.assert_allclose(m.aileron.to_deg([4500, -4500]), [20, -20])
    np.testing.assert_allclose(m.throttle.to_throttle([0, 55, 100, 120]), [0, 0.55, 1, 1])


def test_px4_normalised_controls():
    m = PX4_ACTUATOR_CONTROLS
    np.testing.assert_allclose(m.elevator.to_deg([1.0, -0.5]), [-20, 10])  # +pitch = nose up
    np.testing.assert_allclose(m.aileron.to_deg([0.25]), [5])
    np.testing.assert_allclose(m.throttle.to_throttle([-0.1, 0.4, 1.2]), [0, 0.4, 1])


def test_degree_channel_and_pwm_throttle():
    assert SurfaceChannel("x", kind="deg", sign=-1.0).to_deg([3.0])[0] == -3.0
    thr = SurfaceChannel("RCOU.C3", kind="pwm", pwm_min=1000, pwm_max=2000)
    assert thr.to_throttle([1500])[0] == pytest.approx(0.5)


def test_unknown_kind_is_a_log_error():
    with pytest.raises(LogError, match="kind 'volts'"):
        SurfaceChannel("x", kind="volts")


def test_mapping_dict_round_trip():
    m = SurfaceMapping(elevator=SurfaceChannel("RCOU.C2", kind="pwm", deflection_deg=(-5, 9)))
    assert SurfaceMapping.from_dict(m.to_dict()) == m
