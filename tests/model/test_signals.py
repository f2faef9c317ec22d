"""The declared signal table (harness/model/signals.py): the aircraft's sensors system is written
from it, each signal reads JSBSim's truth in SI, the q-dot estimate is the filtered derivative
it claims, extra signals are computed only when declared and, without noise of their own, never move
the frame's noise draws,
and a signal the aircraft lacks is one sentence."""

from __future__ import annotations

import dataclasses
import math
import shutil

import numpy as np
import pytest

from harness.common.paths import aircraft_dir, jsbsim_root
from harness.logs.schema import COLUMNS
from harness.model.jsbsim_adapter import InitialState, JSBSimAircraft, SensorNoise
from harness.model.signals import (
    EXTRA,
    FRAME,
    QDOT_FILTER_S,
    SIGNALS,
    SignalError,
    check_declared,
    sensors_xml,
)

NAME = "tandem_uav"
DT = 0.005
FLYING = InitialState(altitude_m=500.0, phi_deg=10.0, theta_deg=5.0, psi_deg=90.0,
                      u_mps=30.0, w_mps=2.0, q_dps=20.0, p_dps=-5.0, r_dps=3.0)  # fmt: skip

# Independent conversions (JSBSim works in ft, lbf, rad, g): NIST's exact factors.
M_PER_FT, PA_PER_PSF, G0 = 0.3048, 4.4482216152605 / 0.3048**2, 9.80665
TRUTH = {
    "ax_mps2": lambda a: a.get("accelerations/Nx") * G0,
    "az_mps2": lambda a: -a.get("accelerations/Nz") * G0,
    "ay_mps2": lambda a: a.get("accelerations/Ny") * G0,
    "theta_deg": lambda a: a.get("attitude/theta-deg"),
    "phi_deg": lambda a: a.get("attitude/phi-deg"),
    "psi_deg": lambda a: a.get("attitude/psi-deg"),
    "q_dps": lambda a: math.degrees(a.get("velocities/q-rad_sec")),
    "p_dps": lambda a: math.degrees(a.get("velocities/p-rad_sec")),
    "r_dps": lambda a: math.degrees(a.get("velocities/r-rad_sec")),
    "ias_mps": lambda a: a.get("velocities/vc-fps") * M_PER_FT,
    "tas_mps": lambda a: a.get("velocities/vt-fps") * M_PER_FT,
    "alpha_deg": lambda a: a.get("aero/alpha-deg"),
    "beta_deg": lambda a: a.get("aero/beta-deg"),
    "qbar_pa": lambda a: a.get("aero/qbar-psf") * PA_PER_PSF,
    "alt_m": lambda a: a.get("position/h-sl-ft") * M_PER_FT,
    "hagl_m": lambda a: a.get("position/h-agl-ft") * M_PER_FT,
    "elevator_deg": lambda a: 0.5 * (a.get("fcs/elevon-left-pos-deg")
                                     + a.get("fcs/elevon-right-pos-deg")),
    "aileron_deg": lambda a: 0.5 * (a.get("fcs/elevon-left-pos-deg")
                                    - a.get("fcs/elevon-right-pos-deg")),
    "throttle_norm": lambda a: a.get("fcs/throttle-pos-norm"),
}  # fmt: skip


QUIET = SensorNoise()


def fly(ac: JSBSimAircraft, steps: int, noise: SensorNoise = QUIET, seed: int = 4):
    """(sensed extras, frame sensed, truth before each step) of `steps` steps from FLYING
    with a moving elevator; the truth is read before the step whose FCS senses it."""
    ac.reset(FLYING, noise=noise, seed=seed)
    extras, frames, truths = [], [], []
    for k in range(steps):
        ac.set_commands(8.0 * math.sin(0.05 * k), 2.0, 0.6)
        truths.append({n: f(ac) for n, f in TRUTH.items()})
        ac.step()
        obs = ac.observe()
        frames.append(obs[4:10])
        extras.append(obs[10])
    return np.array(extras), np.array(frames), truths


@pytest.fixture(scope="module")
def aircraft() -> JSBSimAircraft:
    return JSBSimAircraft(aircraft_dir(NAME), DT)


@pytest.mark.parametrize("name", ["tandem_uav", "wingtail_uav"])
def test_every_aircraft_sensors_system_is_the_table_s_text(name: str) -> None:
    assert (aircraft_dir(name) / "Systems" / "sensors.xml").read_text("utf-8") == sensors_xml()


def test_every_signal_reads_jsbsim_s_truth_in_si(aircraft: JSBSimAircraft) -> None:
    names = ("az_mps2", *(s.name for s in EXTRA))  # a_z: a frame signal outside Sensed
    aircraft.read_signals(names, "a test")
    extras, frames, truths = fly(aircraft, 61)
    frame_names = [s.name for s in FRAME if s.name != "az_mps2"]
    for k in range(1, 60):
        got = dict(zip(names, extras[k])) | dict(zip(frame_names, frames[k]))
        for n, value in got.items():
            if n in TRUTH:  # JSBSim's state before the step (integrated states: after it)
                off = min(abs(value - truths[k][n]), abs(value - truths[k + 1][n]))
                assert off < 1e-9 * max(1.0, abs(value)), (n, k)
    assert np.ptp(extras[:, names.index("elevator_deg")]) > 5.0  # the elevator moved


def test_the_qdot_estimate_is_sensed_q_differentiated_through_the_lag(aircraft) -> None:
    names = ("qdot_dps2", "elevator_lag_deg", "elevator_deg")
    aircraft.read_signals(names, "a test")
    extras, frames, _ = fly(aircraft, 200, SensorNoise(q_dps=0.9), seed=11)
    q, qdot, lag, elevator = frames[:, 3], extras[:, 0], extras[:, 1], extras[:, 2]
    # JSBSim's lag_filter is Tustin's discretisation of 1/(tau s + 1): our own, from the sensed q
    c = DT / QDOT_FILTER_S
    ca, cb = c / (2 + c), (2 - c) / (2 + c)
    # from the filters' states after the first step (JSBSim also runs them in run_ic)
    q_lag, e_lag = q[1] - QDOT_FILTER_S * qdot[1], lag[1]
    for k in range(2, 200):
        q_lag = ca * (q[k] + q[k - 1]) + cb * q_lag
        e_lag = ca * (elevator[k] + elevator[k - 1]) + cb * e_lag
        assert qdot[k] == pytest.approx((q[k] - q_lag) / QDOT_FILTER_S, rel=1e-9, abs=1e-9)
        assert lag[k] == pytest.approx(e_lag, rel=1e-9, abs=1e-9)


def test_undeclared_signals_are_not_computed_and_declared_ones_keep_the_frame_s_draws(
    aircraft,
) -> None:
    aircraft.read_signals((), "a test")
    before = aircraft.get("sensors/alpha-deg")
    extras, frames_a, truths = fly(aircraft, 40, SensorNoise(theta_deg=1.0), seed=7)
    assert extras.size == 0 and aircraft.get("sensors/alpha-deg") == before  # never run
    assert truths[-1]["alpha_deg"] != before
    aircraft.read_signals(("alpha_deg",), "a test")
    _, frames_b, _ = fly(aircraft, 40, SensorNoise(theta_deg=1.0), seed=7)
    assert np.array_equal(frames_a, frames_b)  # the same draws on θ, step for step
    alpha, _, truths = fly(aircraft, 400, SensorNoise(theta_deg=1.0, alpha_deg=2.0), 7)
    error = alpha[1:, 0] - np.array([t["alpha_deg"] for t in truths[1:]])
    assert 1.7 < error.std() < 2.3 and abs(error.mean()) < 0.3  # σ = 2°, 399 draws


def test_a_declaration_names_known_extra_signals_once() -> None:
    assert check_declared(("alpha_deg", "az_mps2"), "law x") == ("alpha_deg", "az_mps2")
    with pytest.raises(SignalError, match="no sensed signal 'alfa_deg'; the signals are"):
        check_declared(("alfa_deg",), "law x")
    with pytest.raises(SignalError, match="law x declares theta_deg, a frame signal"):
        check_declared(("theta_deg",), "law x")
    with pytest.raises(SignalError, match="twice"):
        check_declared(("alpha_deg", "alpha_deg"), "law x")


def test_a_signal_the_aircraft_lacks_is_one_sentence(tmp_path) -> None:
    folder = tmp_path / "aircraft" / NAME
    shutil.copytree(jsbsim_root() / "aircraft" / NAME, folder)
    xml = folder / "Systems" / "sensors.xml"
    text = xml.read_text()
    start = text.index('  <channel name="alpha_deg"')
    text = text[:start] + text[text.index("</channel>", start) + len("</channel>\n") :]
    xml.write_text(text.replace('  <property value="0"> sensors/on/alpha-deg </property>\n', ""))
    ac = JSBSimAircraft(folder, DT)
    with pytest.raises(SignalError) as err:
        ac.read_signals(("qbar_pa", "alpha_deg"), "law indi")
    message = str(err.value)
    assert message.startswith("law indi reads alpha_deg (angle of attack")
    assert "does not sense" in message and "\n" not in message
    ac.read_signals(("qbar_pa",), "law indi")  # the others are there


def test_the_table_s_noise_channels_log_columns_and_names() -> None:
    fields = [f.name for f in dataclasses.fields(SensorNoise)]
    assert fields == [s.name for s in SIGNALS.values() if s.noise]
    assert {s.log_column for s in SIGNALS.values() if s.log_column} <= set(COLUMNS)
    assert SIGNALS["theta_deg"].prop == "sensors/theta-deg"
    assert SIGNALS["theta_deg"].noise_property == "sensors/noise/theta-sd-deg"
    assert SIGNALS["qbar_pa"].noise_property == "sensors/noise/qbar-sd-pa"
