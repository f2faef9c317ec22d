"""Physics of the shipped aircraft model, measured on JSBSim itself (frozen-state evaluations).

Independent expectations: docs/design.md §3.1 calibration targets (stall 22 ± 1.5 m/s, static
margin 5–20 % MAC, level trim at 28 m/s inside ±10° of elevon with throttle < 1) and the sign
conventions of JSBSim (positive elevator = trailing edge down = nose down; positive aileron =
roll right).
"""

from __future__ import annotations

import json
import math

import pytest

from harness.common.paths import data_dir
from harness.model.jsbsim_adapter import G0, JSBSimAircraft
from harness.model.trim import trim_level

V_TEST = 25.0  # m/s, a speed comfortably above the stall


@pytest.fixture(scope="module")
def aircraft(study) -> JSBSimAircraft:
    return JSBSimAircraft(study.aircraft.folder, study.simulation.dt_s)


def pitch_trimmed_lift(ac: JSBSimAircraft, alpha_deg: float) -> float:
    """Lift (N) at V_TEST and α with the elevator that zeroes the pitch acceleration (secant)."""
    e0, e1 = -5.0, 5.0
    f0 = ac.frozen_flight(V_TEST, alpha_deg, e0, 0.5, 0.0).qdot_dps2
    for _ in range(20):
        f1 = ac.frozen_flight(V_TEST, alpha_deg, e1, 0.5, 0.0).qdot_dps2
        if abs(f1) < 1e-3 or f1 == f0:
            break
        e0, e1, f0 = e1, e1 - f1 * (e1 - e0) / (f1 - f0), f1
    return ac.frozen_flight(V_TEST, alpha_deg, e1, 0.5, 0.0).lift_n


def test_level_trim_at_28_mps(aircraft):
    trim = trim_level(aircraft, 28.0, altitude_m=0.0)
    assert abs(trim.elevator_deg) < 10.0
    assert 0.0 < trim.throttle < 1.0
    assert 0.0 < trim.alpha_deg < 10.0


def test_one_g_stall_speed(aircraft):
    lift_max = max(pitch_trimmed_lift(aircraft, a) for a in range(6, 19))
    mass = aircraft.frozen_flight(V_TEST, 5.0, 0.0, 0.5, 0.0).mass_kg
    stall = V_TEST * math.sqrt(mass * G0 / lift_max)  # lift ∝ V² at the same CL_max
    assert 20.5 <= stall <= 23.5


def test_static_margin_is_positive_and_as_documented(aircraft):
    lo, hi = (aircraft.frozen_flight(V_TEST, a, 0.0, 0.5, 0.0) for a in (2.0, 4.0))
    arm = -(hi.pitch_moment_nm - lo.pitch_moment_nm) / (hi.lift_n - lo.lift_n)  # x_np - x_cg
    chord = json.loads((data_dir() / "aero" / "geometry.json").read_text())["c_ref_m"]
    assert 0.05 <= arm / chord <= 0.20


def test_trailing_edge_up_elevons_pitch_the_nose_up(aircraft):
    up = aircraft.frozen_flight(V_TEST, 3.0, -5.0, 0.5, 0.0)
    down = aircraft.frozen_flight(V_TEST, 3.0, 5.0, 0.5, 0.0)
    assert up.elevon_left_deg < 0 and up.elevon_right_deg < 0  # both trailing edges up
    assert up.qdot_dps2 > down.qdot_dps2 + 50.0
    assert up.lift_n < down.lift_n  # trailing edge up lowers the wing's lift


def test_positive_aileron_rolls_right_by_the_left_elevon_going_down(aircraft):
    neutral = aircraft.frozen_flight(V_TEST, 3.0, 0.0, 0.5, 0.0)
    right = aircraft.frozen_flight(V_TEST, 3.0, 0.0, 0.5, 0.0, aileron_deg=5.0)
    assert right.elevon_left_deg == pytest.approx(5.0, abs=0.01)  # left trailing edge down
    assert right.elevon_right_deg == pytest.approx(-5.0, abs=0.01)
    assert right.roll_moment_nm > neutral.roll_moment_nm + 0.5
    assert right.pdot_dps2 > neutral.pdot_dps2
