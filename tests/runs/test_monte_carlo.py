"""Monte Carlo: the draws, that each factor really acts on the flight, determinism across worker
counts, re-flying one sample alone, and the Table 9 statistics."""

from __future__ import annotations

import dataclasses
import json
import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

import harness.runs.monte_carlo as mc
from harness.cli import app
from harness.config.gains import PitchGains
from harness.flight.simulation import DropSetup, DropSimulator, case_scales
from harness.model.jsbsim_adapter import (
    SENSED,
    TRUTH_NAMES,
    InitialState,
    JSBSimAircraft,
    Scales,
    SensorNoise,
)
from harness.runs.monte_carlo import (
    MonteCarloJob,
    NoiseMode,
    run_monte_carlo,
    run_samples,
    summarise,
)
from harness.runs.samples import draw_sample, noise_levels

runner = CliRunner()


# -- the draws --------------------------------------------------------------------------------


def test_sample_is_a_pure_function_of_seed_and_index(study):
    noise = SensorNoise()
    first = draw_sample(study, noise, 7, 3)
    assert draw_sample(study, noise, 7, 3) == first
    assert draw_sample(study, noise, 7, 4) != first
    assert draw_sample(study, noise, 8, 3) != first
    assert first.index == 3


def test_draws_cover_their_ranges_independently(study):
    samples = [draw_sample(study, SensorNoise(), 1, i) for i in range(400)]
    table = pd.DataFrame([dataclasses.asdict(s) for s in samples])
    for column in ("aero_scale", "mass_inertia_scale", "thrust_scale", "deadzone_scale"):
        assert table[column].between(0.8, 1.2).all()
        assert table[column].min() < 0.82 and table[column].max() > 1.18
    assert table.release_theta_deg.between(-108.0, -72.0).all()
    assert table.wind_mps.between(0.0, 10.0).all() and table.wind_mps.max() > 9.8
    assert table.turbulence_mps.between(0.0, 10.0).all()
    assert table.turbulence_start_s.between(0.0, 15.0).all()
    assert table.turbulence_start_s.max() > 14.7
    assert 0.4 < (table.wind_from == "head").mean() < 0.6
    # independent: no two quantities share their draw
    scales = table[["aero_scale", "mass_inertia_scale", "thrust_scale", "deadzone_scale"]]
    correlation = np.corrcoef(scales.to_numpy().T)
    assert np.abs(correlation[np.triu_indices(4, 1)]).max() < 0.2


def test_a_sample_sets_every_factor_of_its_drop(study):
    sample = draw_sample(study, SensorNoise(theta_deg=0.2, q_dps=0.3, ias_mps=0.5), 2, 0)
    setup = sample.setup(study)
    assert setup.scales.aero == sample.aero_scale
    assert setup.scales.deadzone_deg == pytest.approx(0.5 * sample.deadzone_scale)
    assert setup.release_theta_deg == sample.release_theta_deg
    assert (setup.wind_speed_mps, setup.wind_from) == (sample.wind_mps, sample.wind_from)
    assert setup.turbulence_start_s == sample.turbulence_start_s
    assert (setup.noise.theta_deg, setup.noise.q_dps, setup.noise.ias_mps) == (0.2, 0.3, 0.5)
    assert setup.noise.ax_mps2 == setup.noise.az_mps2 == 0.0


def test_drawn_scales_fly_like_the_case_that_scales_them_together(study, simulator, default_gains):
    together = simulator.run(default_gains, DropSetup(factor=0.2)).summary()
    drawn = DropSetup(scales=case_scales(study, 0.2), release_theta_deg=-108.0)
    assert simulator.run(default_gains, drawn).summary() == together
    heavy = dataclasses.replace(drawn, scales=Scales(mass_inertia=1.2))
    simulator.run(default_gains, heavy)
    nominal_mass = simulator.aircraft.mass_kg()
    simulator.run(default_gains, DropSetup())
    assert nominal_mass == pytest.approx(1.2 * simulator.aircraft.mass_kg(), rel=1e-9)


def test_measured_snr_noise_is_the_nominal_rms_over_the_snr_amplitude_ratio(
    study, simulator, default_gains
):
    frame = simulator.run(default_gains, DropSetup(), record=True).timeseries
    after = frame[frame.t_s >= 0.0]
    noise = noise_levels(study, default_gains, NoiseMode.snr_measured)
    for channel in ("theta_deg", "q_dps", "ias_mps"):
        rms = math.sqrt((after[channel] ** 2).mean())
        assert getattr(noise, channel) == pytest.approx(rms / 10 ** (1.0 / 20.0), rel=1e-9)
    mems = noise_levels(study, default_gains, NoiseMode.mems)
    assert (mems.theta_deg, mems.q_dps, mems.ias_mps) == (0.2, 0.3, 0.5)
    assert noise_levels(study, default_gains, NoiseMode.off) == SensorNoise()


def test_awgn_noise_is_matlabs_awgn_of_a_0_dbw_signal(study, default_gains):
    """MATLAB awgn(x, 1) without 'measured' takes the signal power as 0 dBW (1 W = unit RMS),
    so the noise power is 10^(-1/10) = 0.794 and σ = 0.891 in the signal's unit; it does not
    depend on the gains (hand calculation)."""
    noise = noise_levels(study, default_gains, NoiseMode.awgn)
    assert (noise.theta_deg, noise.q_dps, noise.ias_mps) == pytest.approx((0.8913,) * 3, abs=1e-4)
    assert noise.theta_deg**2 == pytest.approx(10 ** (-study.monte_carlo.snr_db / 10), rel=1e-12)
    other = PitchGains.of("fixed-pid", {"kp": 1.0, "ki": 0.01, "kd": 0.01})
    assert noise == noise_levels(study, other, NoiseMode.awgn)
    assert noise.ax_mps2 == noise.az_mps2 == noise.phi_deg == noise.p_dps == 0.0


def test_awgn_sample_noise_reaches_the_sensors_at_0891_per_channel(study, default_gains):
    """Sensed − true on θ (deg), q (deg/s) and V_I (m/s) has σ within 5 % of 0.891."""
    noise = noise_levels(study, default_gains, NoiseMode.awgn)
    setup = draw_sample(study, noise, 0, 0).setup(study)
    residuals = _sensed_minus_true(study, setup.noise, steps=6000)
    for channel in ("theta_deg", "q_dps", "ias_mps"):
        assert np.std(residuals[channel]) == pytest.approx(0.891, rel=0.05), channel
        assert abs(np.mean(residuals[channel])) < 0.05, channel


# -- the factors act --------------------------------------------------------------------------


def _q(simulator, gains, turbulence_mps: float) -> np.ndarray:
    """Pitch rate after release of a drop from 300 m (below 1000 ft, where MIL-F-8785C scales
    the turbulence with the reference wind), turbulence from the release on."""
    setup = DropSetup(release_alt_m=300.0, turbulence_mps=turbulence_mps, seed=3)
    frame = simulator.run(gains, setup, record=True).timeseries
    return frame.q_dps.to_numpy()[frame.t_s.to_numpy() >= 0.0]


def test_turbulence_shakes_the_pitch_rate_and_more_with_a_stronger_wind(simulator, default_gains):
    calm, calm_again = _q(simulator, default_gains, 0.0), _q(simulator, default_gains, 0.0)
    light, strong = _q(simulator, default_gains, 3.0), _q(simulator, default_gains, 9.0)
    n = min(len(light), len(strong), len(calm))
    assert np.var(calm_again - calm) == 0.0
    light_var = np.var(light[:n] - calm[:n])
    strong_var = np.var(strong[:n] - calm[:n])
    assert light_var > 0.1  # (deg/s)²
    assert strong_var > 2.0 * light_var


def _ground_minus_air_speed(simulator, gains, wind_from: str) -> float:
    """Horizontal ground speed minus horizontal airspeed over the last second of a drop in a
    5 m/s wind (m/s): the along-track wind the aircraft flew in."""
    setup = DropSetup(wind_speed_mps=5.0, wind_from=wind_from)
    frame = simulator.run(gains, setup, record=True).timeseries
    last = frame[frame.t_s > frame.t_s.iloc[-1] - 1.0]
    air = np.sqrt(last.tas_mps**2 - last.climb_rate_mps**2)  # no vertical wind
    return float((last.ground_speed_mps - air).mean())


def test_headwind_lowers_the_ground_speed_against_a_tailwind_by_twice_the_wind(
    simulator, default_gains
):
    head = _ground_minus_air_speed(simulator, default_gains, "head")
    tail = _ground_minus_air_speed(simulator, default_gains, "tail")
    assert tail - head == pytest.approx(2 * 5.0, rel=0.1)
    assert head < 0.0 < tail


# Channels JSBSim computes after the FCS in a step (its accelerations and airspeed), so their
# sensors read the state before the step; attitude and rates are read after it.
READ_BEFORE_STEP = {"ax_mps2", "az_mps2", "ias_mps"}


def _sensed_minus_true(study, noise: SensorNoise, steps: int = 3000) -> dict[str, np.ndarray]:
    """Open-loop glide with fixed controls: each sensed channel minus the true value."""
    ac = JSBSimAircraft(study.aircraft.folder, study.simulation.dt_s)
    ac.reset(InitialState(600.0, 0.0, -20.0, 90.0, u_mps=30.0), noise=noise, seed=11)
    index = {name: i for i, name in enumerate(TRUTH_NAMES)}
    channels = [name.removeprefix("sensors/").replace("-", "_") for name in SENSED]
    rows = {c: [] for c in channels}
    for _ in range(steps):
        before = ac.truth()
        ac.set_commands(-2.0, 0.5, 0.5)
        ac.step()
        after, sensed = ac.truth(), [ac.fdm[name] for name in SENSED]
        for c, value in zip(channels, sensed):
            true = before if c in READ_BEFORE_STEP else after
            rows[c].append(value - true[index[c]])
    return {c: np.asarray(v[1:]) for c, v in rows.items()}


def test_noiseless_sensors_read_the_true_state(study):
    residuals = _sensed_minus_true(study, SensorNoise(), steps=300)
    for channel, residual in residuals.items():
        assert np.abs(residual).max() < 1e-9, channel


def test_sensor_noise_has_the_configured_sigma_on_every_channel(study):
    noise = SensorNoise(ax_mps2=0.3, az_mps2=0.5, theta_deg=0.2, phi_deg=0.4, q_dps=0.3,
                        p_dps=0.7, ias_mps=0.5)  # fmt: skip
    residuals = _sensed_minus_true(study, noise)
    for channel, residual in residuals.items():
        assert np.std(residual) == pytest.approx(getattr(noise, channel), rel=0.1), channel
        assert abs(np.mean(residual)) < 0.1 * getattr(noise, channel), channel


def test_measured_snr_sample_noise_reaches_the_sensors(study, default_gains):
    noise = noise_levels(study, default_gains, NoiseMode.snr_measured)
    setup = draw_sample(study, noise, 0, 0).setup(study)
    residuals = _sensed_minus_true(study, setup.noise)
    for channel in ("theta_deg", "q_dps", "ias_mps"):
        expected = getattr(noise, channel)
        assert expected > 1.0
        assert np.std(residuals[channel]) == pytest.approx(expected, rel=0.1), channel
    assert np.abs(residuals["ax_mps2"]).max() < 1e-9  # noise on θ, q, V_I only


# -- running ----------------------------------------------------------------------------------


@pytest.mark.slow
def test_same_seed_same_samples_and_results_with_one_or_two_workers():
    job = MonteCarloJob(runs=5, seed=4, noise=NoiseMode.mems, workers=1)
    one = run_monte_carlo(job).table
    two = run_monte_carlo(dataclasses.replace(job, workers=2)).table
    assert list(one["index"]) == list(range(5))
    pd.testing.assert_frame_equal(one, two)
    other = run_monte_carlo(dataclasses.replace(job, seed=5, runs=2)).table
    assert not other.aero_scale.equals(one.aero_scale.iloc[:2])


def test_a_dask_cluster_gives_the_samples_of_one_worker(dask_scheduler):
    job = MonteCarloJob(runs=3, seed=4, noise=NoiseMode.mems, workers=1)
    on_dask = run_monte_carlo(dataclasses.replace(job, scheduler=dask_scheduler))
    pd.testing.assert_frame_equal(on_dask.table, run_monte_carlo(job).table)


def _threads():
    return ThreadPoolExecutor(max_workers=2)


def test_a_sample_whose_evaluation_raises_is_a_failed_sample(study, default_gains, monkeypatch):
    samples = [draw_sample(study, SensorNoise(), 0, i) for i in range(3)]

    class Flaky(DropSimulator):
        def run(self, gains, setup, *args, **kwargs):
            if setup.seed == samples[1].jsbsim_seed:
                raise RuntimeError("JSBSim exploded")
            return super().run(gains, setup, *args, **kwargs)

    monkeypatch.setattr(mc, "worker_simulator", Flaky)  # a fresh one per sample (threads)
    outcomes = run_samples(study, default_gains, samples, _threads)
    assert [o.row["index"] for o in outcomes] == [0, 1, 2]
    assert outcomes[1].row["success"] is False
    assert "RuntimeError: JSBSim exploded" in outcomes[1].row["reason"]
    assert outcomes[1].row["hd_max_m"] is None
    assert outcomes[0].row["hd_max_m"] > 0.0 and outcomes[2].row["hd_max_m"] > 0.0


def _dying_on(monkeypatch, index: int, times: int) -> list[int]:
    """Make the worker flying sample `index` raise its first `times` times (as a worker that
    dies does, to the farm); return the indices flown, in order of the attempts."""
    real, calls, flown = mc.fly_task, [0], []

    def dying(study, task):
        flown.append(task.sample.index)
        if task.sample.index == index and calls[0] < times:
            calls[0] += 1
            raise OSError("worker killed")
        return real(study, task)

    monkeypatch.setattr(mc, "fly_task", dying)
    return flown


def test_a_sample_whose_worker_died_is_flown_again_alone(study, default_gains, monkeypatch):
    """Monte Carlo flies through the farm's retry engine: the sample is flown again and its
    outcome is the one it would have had (the same as flying without the failure)."""
    samples = [draw_sample(study, SensorNoise(), 0, i) for i in range(4)]
    clean = run_samples(study, default_gains, samples, _threads, workers=1)
    flown = _dying_on(monkeypatch, 2, times=1)
    done = []
    outcomes = run_samples(study, default_gains, samples, _threads, 1, done.append)
    assert sum(done) == 4 and sorted(flown) == [0, 1, 2, 2, 3]
    assert [o.row for o in outcomes] == [o.row for o in clean]
    assert [o.row["index"] for o in outcomes] == [0, 1, 2, 3]


def test_a_sample_whose_worker_dies_twice_fails_alone(study, default_gains, monkeypatch):
    samples = [draw_sample(study, SensorNoise(), 0, i) for i in range(4)]
    _dying_on(monkeypatch, 2, times=2)
    done = []
    outcomes = run_samples(study, default_gains, samples, _threads, 2, done.append)
    assert sum(done) == 4
    reasons = [str(o.row["reason"]) for o in outcomes]
    assert reasons[2] == "evaluation failed twice: OSError: worker killed"
    assert outcomes[2].row["success"] is False and outcomes[2].row["hd_max_m"] is None
    assert all("failed twice" not in r for i, r in enumerate(reasons) if i != 2)


# -- Table 9 ----------------------------------------------------------------------------------


def test_summary_finds_each_extreme_its_run_and_the_failures():
    table = pd.DataFrame({
        "index": [0, 1, 2, 3],
        "success": [True, False, True, True],
        "reason": ["", "α_max 12.0 ° reached the limit 10 °", "", ""],
        "az_max_mps2": [20.0, 25.0, 31.0, 22.0],
        "vi_max_mps": [40.0, 41.0, 39.0, 45.5],
        "hd_max_m": [120.0, None, 110.0, 100.0],
        "alpha_max_deg": [5.0, 12.0, 6.0, 7.0],
    })  # fmt: skip
    s = summarise(table)
    extremes = {e.metric: (e.value, e.index) for e in s.extremes}
    assert extremes == {
        "az_max_mps2": (31.0, 2), "vi_max_mps": (45.5, 3),
        "hd_max_m": (120.0, 0), "alpha_max_deg": (12.0, 1),
    }  # fmt: skip
    successful = {e.metric: (e.value, e.index) for e in s.extremes_successful}
    assert successful["alpha_max_deg"] == (7.0, 3) and successful["hd_max_m"] == (120.0, 0)
    assert (s.runs, s.successes, s.rate) == (4, 3, 0.75)
    assert s.failures == ((1, "α_max 12.0 ° reached the limit 10 °"),)
    assert s.rate_low < 0.75 < s.rate_high


# -- the commands -----------------------------------------------------------------------------


@pytest.mark.slow
def test_monte_carlo_command_and_run_drop_reflies_a_sample_exactly(tmp_path):
    out = tmp_path / "mc"
    result = runner.invoke(
        app, ["monte-carlo", "-n", "3", "--workers", "1", "--seed", "9", "--noise", "mems",
              "--out", str(out)],
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    assert "Table 9" in result.output and "37.3" in result.output
    table = pd.read_csv(out / "samples.csv", keep_default_na=False)
    assert list(table["index"]) == [0, 1, 2]
    assert (out / "envelope.png").stat().st_size > 20_000
    assert (out / "success_map.png").stat().st_size > 20_000
    # the true θ at stage-3 entry: just past the -70° threshold the sensed θ crossed (σ 0.2°)
    entered = table[table["t_pullup_s"].astype(str) != ""]
    assert len(entered) and (entered["pullup_theta_deg"].astype(float) + 70.0).abs().max() < 2.0
    trajectories = pd.read_csv(out / "trajectories.csv")
    for index, frame in trajectories.groupby("index"):  # each sample's own drop, at 50 Hz
        assert frame.t_s.diff().dropna().round(9).eq(0.02).all()
        assert frame.ias_mps.max() == pytest.approx(table.vi_max_mps[index], abs=0.3)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["runs"] == 3 and summary["noise"] == "mems"
    assert summary["noise_sd"] == {"theta_deg": 0.2, "q_dps": 0.3, "ias_mps": 0.5}
    flown = runner.invoke(
        app, ["run-drop", "--mc-seed", "9", "--mc-index", "2", "--mc-noise", "mems", "--json",
              "--out", str(tmp_path / "drop")],
    )  # fmt: skip
    assert flown.exit_code in (0, 1), flown.output
    metrics = json.loads(flown.stdout)  # stdout is the JSON object alone (sources: stderr)
    inputs = metrics.pop("inputs")
    assert inputs["monte_carlo"] == {"seed": 9, "index": 2, "noise": "mems"}
    assert inputs["wind_speed_mps"] == float(table.iloc[2]["wind_mps"])
    metrics.pop("law"), metrics.pop("gains")
    row = table.iloc[2]
    for key, value in metrics.items():
        if key == "success":
            assert value == bool(row[key])
        elif value is None or isinstance(value, str):
            assert str(row[key]) == (value or ""), key
        else:
            assert float(row[key]) == value, key  # exactly: floats round-trip in samples.csv


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["monte-carlo", "--seed", "-1"], "seed -1 must lie in [0, 2147483646]"),
        (["monte-carlo", "-n", "0"], "must lie in [1, 100000], not 0"),
        (["monte-carlo", "--workers", "0"], "--workers must lie in [1, 256], not 0"),
        (["run-drop", "--mc-index", "3"], "--mc-seed and --mc-index go together"),
    ],
)
def test_user_mistakes_are_one_sentence_and_exit_2(tmp_path, args, words):
    result = runner.invoke(app, [*args, "--out", str(tmp_path)])
    assert result.exit_code == 2, result.output
    assert words in result.output


@pytest.mark.parametrize(
    "command", [["monte-carlo"], ["run-drop", "--mc-seed", "0", "--mc-index", "1"]]
)
def test_an_unknown_noise_mode_is_exit_2(tmp_path, command):
    flag = "--noise" if command[0] == "monte-carlo" else "--mc-noise"
    result = runner.invoke(app, [*command, flag, "snr", "--out", str(tmp_path / "x")])
    assert result.exit_code == 2 and "Traceback" not in result.output
    text = " ".join(result.output.replace("│", " ").split())
    assert "'snr' is not one of 'awgn', 'snr-measured', 'mems', 'off'" in text
    assert not (tmp_path / "x").exists()
