"""The drop simulation: physics of the release, the stage sequence, determinism, failures."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from harness.flight.controller import Stage
from harness.flight.simulation import DropSetup, DropSimulator, case_factor
from harness.model.jsbsim_adapter import G0, InitialState, SensorNoise


def test_first_half_second_after_release_is_free_fall(simulator, default_gains):
    ts = simulator.run(default_gains, DropSetup(), record=True).timeseries
    after = ts[(ts.t_s >= 0.0) & (ts.t_s <= 0.5)]
    drop_m = after.alt_m.iloc[0] - after.alt_m.iloc[-1]
    elapsed = after.t_s.iloc[-1] - after.t_s.iloc[0]
    assert drop_m == pytest.approx(0.5 * G0 * elapsed**2, rel=0.05)
    # and the accelerometer reads (almost) nothing in free fall
    assert np.abs(after.ax_mps2.iloc[5:]).max() < 0.5


def test_stages_in_order_and_release_detected_within_a_tenth(simulator, default_gains):
    result = simulator.run(default_gains, DropSetup(hang_time_s=2.0), record=True)
    ts = result.timeseries
    hang = ts[ts.t_s < 0.0]
    assert (hang.stage == Stage.RELEASE_STANDBY).all()  # hanging: ax reads about -g
    assert hang.ax_mps2.iloc[10:].max() < -9.0
    assert hang.alt_m.max() - hang.alt_m.min() < 0.01  # the fitting holds it still
    stages = ts.stage.to_numpy()
    assert (np.diff(stages) >= 0).all()
    assert list(np.unique(stages)) == [1, 2, 3, 4]
    times = result.metrics.stage_times_s
    assert 0.0 < times[2] <= 0.1  # released at t = 0, detected from the accelerometer
    assert times[2] < times[3] < times[4]


def test_nominal_drop_with_default_gains_is_paper_like(simulator, default_gains):
    result = simulator.run(default_gains, DropSetup())
    m = result.metrics
    assert result.success, result.reason
    assert 60.0 <= m.hd_max_m <= 200.0
    assert 30.0 <= m.vi_max_mps <= 55.0
    assert m.az_max_mps2 < 40.0
    assert m.alpha_max_deg < 10.0


@pytest.mark.parametrize("case", ["plus", "minus"])
def test_default_gains_pull_up_in_the_perturbed_cases(simulator, study, default_gains, case):
    result = simulator.run(default_gains, DropSetup(factor=case_factor(study, case)))
    assert result.success, result.reason


def test_perturbed_release_attitude_is_held_until_release(simulator, study, default_gains):
    factor = case_factor(study, "minus")
    ts = simulator.run(default_gains, DropSetup(factor=factor), record=True).timeseries
    at_release = ts[ts.t_s <= 0.0].iloc[-1]
    assert at_release.theta_deg == pytest.approx(study.release.theta_deg * (1 + factor), abs=0.1)


@pytest.mark.parametrize(
    "before",
    [
        DropSetup(factor=0.2),
        DropSetup(wind_speed_mps=6.0, turbulence_mps=3.0, seed=3),
        DropSetup(initial=InitialState(600.0, 2.0, -75.0, 80.0, u_mps=3.0, q_dps=5.0)),
    ],
    ids=["case", "weather", "moving-start"],
)
@pytest.mark.parametrize("wind_mps", [0.0, 4.0], ids=["calm", "windy"])
def test_reused_instance_flies_like_a_fresh_one(study, simulator, default_gains, before, wind_mps):
    noise = SensorNoise(theta_deg=0.5, q_dps=1.0, ias_mps=0.3)
    noisy = DropSetup(noise=noise, seed=7, wind_speed_mps=wind_mps, wind_from="tail")
    simulator.run(default_gains, before)  # leave other state behind
    reused = simulator.run(default_gains, noisy, record=True).timeseries
    fresh = DropSimulator(study).run(default_gains, noisy, record=True).timeseries
    # Every integrated step is bit-identical; the initial row, read before the first step, may
    # carry 1e-31 m/s of airspeed from JSBSim's initial-condition wind arithmetic.
    assert reused.iloc[1:].equals(fresh.iloc[1:])
    assert np.allclose(reused.iloc[0], fresh.iloc[0], rtol=0, atol=1e-12, equal_nan=True)


def test_seed_matters_only_with_noise(simulator, default_gains):
    quiet = [simulator.run(default_gains, DropSetup(seed=s)).summary() for s in (1, 2)]
    assert quiet[0] == quiet[1]
    noise = SensorNoise(theta_deg=1.0, q_dps=2.0)
    noisy = [simulator.run(default_gains, DropSetup(noise=noise, seed=s)).summary() for s in (1, 2)]
    assert noisy[0]["hd_max_m"] != noisy[1]["hd_max_m"]


@pytest.mark.parametrize("release_alt_m", [30.0, 100.0])
def test_a_low_release_hits_the_ground(simulator, default_gains, release_alt_m):
    result = simulator.run(default_gains, DropSetup(release_alt_m=release_alt_m))
    assert not result.success
    assert "hit the ground" in result.reason
    # No impact is flown (the structural contacts are not loaded): the load is that of a
    # pull-up cut short, inside the success limit (the contacts' springs read over 60 m/s²).
    assert result.metrics.az_max_mps2 < simulator.study.success.az_max_mps2


def test_a_nan_state_is_a_failed_run_not_an_exception(study, default_gains, monkeypatch):
    sim = DropSimulator(study)
    calls = {"n": 0}
    real = sim.aircraft.observe

    def poisoned() -> list[float]:
        calls["n"] += 1
        values = real()
        return [math.nan, *values[1:]] if calls["n"] > 300 else values

    monkeypatch.setattr(sim.aircraft, "observe", poisoned)
    result = sim.run(default_gains, DropSetup())
    assert not result.success
    assert result.reason.startswith("diverged: non-finite state")


def test_stop_when_decided_only_shortens_failing_runs(study, simulator, default_gains):
    full = simulator.run(default_gains, DropSetup(stop_when_decided=False))
    early = simulator.run(default_gains, DropSetup(stop_when_decided=True))
    assert full.summary() == early.summary()  # a passing run is never cut short
    strict = replace(study, success=replace(study.success, alpha_max_deg=3.0))
    cut = DropSimulator(strict).run(default_gains, DropSetup(stop_when_decided=True))
    assert not cut.success and cut.reason.startswith("α_max")
    assert cut.end_s < full.end_s


def test_steady_wind_blows_through_the_hanging_uav(simulator, default_gains):
    ts = simulator.run(default_gains, DropSetup(wind_speed_mps=5.0), record=True).timeseries
    hang = ts[(ts.t_s < 0.0) & (ts.t_s > -0.3)]
    assert hang.tas_mps.mean() == pytest.approx(5.0, rel=0.02)
    assert hang.ground_speed_mps.max() < 0.05


def test_the_elevon_travel_is_the_aircrafts_own(study, simulator):
    """The adapter reads the travel from the aircraft's elevons system (±30°, paper Fig. 2's
    servo limit); a study whose controller limit exceeds it is refused."""
    from harness.config.study import StudyError

    assert simulator.aircraft.surface_limit_deg == 30.0
    wider = replace(study, servo=replace(study.servo, elevon_limit_deg=35.0))
    with pytest.raises(StudyError, match=r"servo\.elevon_limit_deg = 35 exceeds the elevon travel"):
        DropSimulator(wider)
