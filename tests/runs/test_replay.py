"""`pullup-jsb replay`: the log's release and stages, both modes, Table 10, fit statistics, the
shipped sample, and one clear sentence for every log that cannot be replayed.

The real fixture logs' parsing is tested in tests/logs/test_fixture_logs.py; here they only show
that replay names why a real non-drop log cannot be replayed.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from harness.cli import app
from harness.common.paths import aircraft_dir, data_dir
from harness.flight.controller import Sensed, Stage
from harness.flight.simulation import DropSetup, DropSimulator
from harness.logs import COLUMNS, FlightLog, read_log, write_csv
from harness.model.jsbsim_adapter import Atmosphere, InitialState, JSBSimAircraft
from harness.runs.drop import DropJob, run_drop_job, write_drop_outputs
from harness.runs.replay import (
    COMPARISON_COLUMNS,
    SIDE_COLUMNS,
    CommandPlayback,
    Flight,
    MetricRow,
    ReplayError,
    Wind,
    drop_end,
    find_stages,
    fit_statistics,
    flight_metrics,
    ned_to_body,
    read_replay_log,
    replay,
    stage_column,
)
from tests.logs.conftest import FIXTURE_DIR
from tests.logs.writers import synthetic_drop, write_dataflash, write_ulog

runner = CliRunner()
SAMPLE = data_dir() / "logs" / "sample_drop.csv"


# -- pieces -------------------------------------------------------------------------------------
def test_ned_to_body_hand_cases():
    # nose straight down: falling is flying forward
    assert ned_to_body(0, -90, 0, 0, 0, 10) == pytest.approx((10, 0, 0), abs=1e-12)
    # level, heading east: an east velocity is forward, a north one is to the left
    assert ned_to_body(0, 0, 90, 0, 5, 0) == pytest.approx((5, 0, 0), abs=1e-12)
    assert ned_to_body(0, 0, 90, 3, 0, 0) == pytest.approx((0, -3, 0), abs=1e-12)
    # right wing down 90°: a downward velocity points along the body y (right wing)
    assert ned_to_body(90, 0, 0, 0, 0, 2) == pytest.approx((0, 2, 0), abs=1e-12)


def _hand_log(study) -> pd.DataFrame:
    """On the ground (a_x 0), hanging (−9.8), then falling free and pulling up; 10 Hz."""
    t = np.arange(0, 8.0, 0.1)
    ax = np.where(t < 1.0, 0.0, np.where(t < 2.0, -9.8, 0.2))
    theta = np.where(t < 2.0, -80.0, -80.0 + 20.0 * (t - 2.0))  # −70° at 2.5 s, −5° at 5.75 s
    ias = np.where(t < 2.0, 0.0, 9.0 * (t - 2.0))  # 25 m/s at 4.78 s
    return pd.DataFrame({"t_s": t, "ax_mps2": ax, "theta_deg": theta, "ias_mps": ias})


def test_stages_are_found_from_the_hang_on(study):
    times = find_stages(_hand_log(study), study)
    # the ground samples (a_x 0 > −5) are no release: it is the crossing after the hang
    assert times[2] == pytest.approx(2.0)
    assert times[3] == pytest.approx(2.6)  # first sample above −70°
    assert times[4] == pytest.approx(5.8)  # first with θ > −5° and IAS > 25 m/s
    assert stage_column(np.array([0.0, 2.0, 2.59, 2.6, 9.0]), times).tolist() == [1, 2, 2, 3, 4]


def test_a_log_that_never_hangs_or_never_lets_go_has_no_release(study):
    log = _hand_log(study)
    with pytest.raises(ReplayError, match="never reads at or below -5"):
        find_stages(log.assign(ax_mps2=0.0), study)
    with pytest.raises(ReplayError, match="never rises above it"):
        find_stages(log.assign(ax_mps2=-9.8), study)


def test_playback_holds_the_latest_command(study):
    source = CommandPlayback(
        study, np.array([0.0, 1.0, 2.0]), np.array([[1, 0, 0], [2, 0, 0], [3, 0, 0.5]])
    )
    held = [
        source.update(Sensed(t, 0.005, -9.8, -90, 0, 0, 0, 0))[0] for t in (0.0, 0.99, 1.0, 7.0)
    ]
    assert held == [1, 1, 2, 3]
    assert source.stage == Stage.RELEASE_STANDBY and math.isnan(source.theta_cmd_deg)
    source.update(Sensed(8.0, 0.005, 0.0, -90, 0, 0, 0, 0))
    assert source.stage_times == {2: 8.0}


def _flight(t, **columns) -> Flight:
    frame = pd.DataFrame({"t_s": t, **columns})
    return Flight(frame, {2: 0.0, 3: 1.5, 4: 4.0}, float(t[-1]))


def test_flight_metrics_against_hand_values():
    t = np.linspace(0.0, 10.0, 101)
    flight = _flight(
        t,
        alt_m=600.0 - 100.0 * np.sin(np.pi * t / 12.0),  # lowest at t = 6 s: 100 m below
        ias_mps=40.0 * np.sin(np.pi * t / 10.0),  # 40 m/s at 5 s
        q_dps=np.interp(t, [0, 3, 7, 10], [0, 30, -10, 0]),
        az_mps2=np.interp(t, [0, 4, 10], [-9.8, -28.0, -9.8]),
        elevator_cmd_deg=np.interp(t, [0, 1, 2, 10], [0, -9, 2, 0]),
    )
    m = flight_metrics(flight)
    assert m["hd_max_m"] == pytest.approx((100.0, 6.0))
    assert m["vi_max_mps"] == pytest.approx((40.0, 5.0))
    assert m["q_min_dps"] == pytest.approx((-10.0, 7.0)) and m["q_max_dps"] == (30.0, 3.0)
    assert m["rq_dps"][0] == pytest.approx(40.0)
    assert m["az_max_mps2"] == pytest.approx((28.0, 4.0))
    assert m["rde_deg"][0] == pytest.approx(11.0)
    assert m["t_pullup_s"][0] == pytest.approx(1.5) and m["d_pullup_s"][0] == pytest.approx(2.5)


def test_bias_is_log_minus_sim_over_the_size_of_sim():
    """The paper's (log − sim)/sim for its positive metrics; an interval's negative end keeps
    the sign of log − sim: R_q min −14.46 in the log against −2.89 simulated is −400 %, the
    log below (it read +400 % with sim itself as the divisor)."""
    assert MetricRow("x", "x", sim=40.0, log=50.0).bias_pct == pytest.approx(25.0)
    assert MetricRow("x", "x", sim=-4.0, log=-2.0).bias_pct == pytest.approx(50.0)
    assert MetricRow("x", "x", sim=-2.89, log=-14.46).bias_pct == pytest.approx(-400.3, abs=0.1)
    assert math.isnan(MetricRow("x", "x", sim=0.0, log=1.0).bias_pct)


def test_fit_statistics_hand_values():
    t = np.arange(400) / 100.0  # four whole periods
    zeros = {
        c: np.zeros_like(t)
        for c in (
            "alt_m",
            "ias_mps",
            "q_dps",
            "theta_deg",
            "az_mps2",
            "elevator_cmd_deg",
            "throttle_cmd",
            "phi_deg",
        )
    }
    wave = np.sin(2 * np.pi * t)  # rms 1/√2, range 2
    log = _flight(t, **(zeros | {"q_dps": wave, "theta_deg": wave}))
    sim = _flight(t, **(zeros | {"q_dps": wave + 0.5, "theta_deg": wave}))
    fit = fit_statistics(sim, log).set_index("channel")
    assert fit.loc["theta_deg", ["rmse", "nrmse", "theil_u"]].tolist() == [0, 0, 0]
    q = fit.loc["q_dps"]
    assert q.rmse == pytest.approx(0.5) and q.nrmse == pytest.approx(0.25, rel=1e-3)
    # U = rmse / (rms(sim) + rms(log)), rms(sim) = sqrt(1/2 + 1/4)
    assert q.theil_u == pytest.approx(0.5 / (math.sqrt(0.75) + math.sqrt(0.5)), rel=1e-3)
    assert q.samples == len(t)


def test_drop_end_is_the_simulators_rule():
    t = np.arange(0.0, 12.0, 0.5)
    frame = pd.DataFrame({"t_s": t, "vd_mps": np.where(t < 9.0, 3.0, -1.0)})
    assert drop_end(frame, {4: 5.0}, hold_s=3.0) == 9.0  # held 3 s, then climbing
    assert drop_end(frame, {4: 10.0}, hold_s=3.0) == 11.5  # not held long enough: the end
    assert drop_end(frame, {3: 1.0}, hold_s=3.0) == 11.5  # never in cruise


def test_a_steady_wind_comes_from_its_direction():
    ac = JSBSimAircraft(aircraft_dir("tandem_uav"), 0.005)
    ac.reset(InitialState(620.0, 0.0, 0.0, 90.0), atmosphere=Atmosphere(5.0, 90.0))
    assert ac.get("velocities/u-aero-fps") * 0.3048 == pytest.approx(5.0)  # on the nose
    assert ac.get("atmosphere/total-wind-east-fps") * 0.3048 == pytest.approx(-5.0)


def test_a_release_without_hang_starts_with_the_propeller_idling(study, default_gains):
    # its own simulator: a reset after a release with a velocity keeps ~1e-15 m/s of it, and
    # the session's simulator must fly bit-identically to a fresh one (test_simulation.py)
    initial = InitialState(620.0, 0.0, -75.0, 90.0, u_mps=2.0, q_dps=3.0)
    setup = DropSetup(initial=initial, hang_time_s=0.0)
    result = DropSimulator(study).run(default_gains, setup, record=True)
    first = result.timeseries.iloc[0]
    assert first.prop_rpm > 100.0  # idled on the frozen state, as on the tether
    assert (first.t_s, first.alt_m, first.theta_deg) == pytest.approx((0.0, 620.0, -75.0))
    assert first.tas_mps == pytest.approx(2.0) and first.q_dps == pytest.approx(3.0)


# -- a simulated run replays like a flight ------------------------------------------------------
@pytest.fixture(scope="module")
def simulated_run(tmp_path_factory):
    """A run-drop run (with its hang) written as run-drop writes it."""
    out = tmp_path_factory.mktemp("run")
    outcome = run_drop_job(DropJob())
    write_drop_outputs(outcome, out, title="reference")
    return out / "timeseries.csv", outcome.result


def test_a_simulated_run_replays_within_2_percent(simulated_run, study, default_gains):
    path, _ = simulated_run
    log = read_log(path)
    assert log.metadata.aircraft == "tandem_uav" and log.missing_channels == ()
    rp = replay(log, study, default_gains, "closed")
    assert rp.result.success
    for row in rp.rows:
        assert abs(row.bias_pct) < 2.0, row
    fit = rp.fit.set_index("channel")
    assert (fit.loc[["alt_m", "ias_mps", "theta_deg", "q_dps", "az_mps2"], "theil_u"] < 0.02).all()


def test_a_windy_run_replays_with_its_wind(tmp_path, study, default_gains):
    setup = DropSetup(wind_speed_mps=4.0, wind_from="head", hang_time_s=1.0)
    outcome = run_drop_job(DropJob(setup=setup))
    write_drop_outputs(outcome, tmp_path, title="windy")
    log = read_log(tmp_path / "timeseries.csv")
    head = Wind(4.0, study.release.psi_deg)  # "head": from the release heading
    rp = replay(log, study, default_gains, "closed", head)
    assert max(abs(r.bias_pct) for r in rp.rows) < 2.0
    tail = replay(log, study, default_gains, "closed", Wind(4.0, study.release.psi_deg + 180))
    assert next(r for r in tail.rows if r.metric == "vi_max_mps").bias_pct < -5.0


def _at_50hz(path) -> pd.DataFrame:
    """A run's canonical columns at 50 Hz, time from the first sample (a logger's clock)."""
    frame = pd.read_csv(path)[list(COLUMNS)].iloc[::4].reset_index(drop=True)
    return frame.assign(t_s=frame.t_s - frame.t_s.iloc[0])


def _close(rp, tolerance_pct: float) -> None:
    for key in ("hd_max_m", "vi_max_mps", "az_max_mps2", "rq_dps", "t_pullup_s"):
        row = next(r for r in rp.rows if r.metric == key)
        assert abs(row.bias_pct) < tolerance_pct, row


def test_a_ulog_drop_replays_end_to_end_through_the_cli(simulated_run, tmp_path):
    path = write_ulog(_at_50hz(simulated_run[0]), tmp_path / "drop.ulg")
    out = tmp_path / "out"
    result = runner.invoke(app, ["replay", str(path), "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "H_d,max" in result.output and "Theil" in result.output
    table = pd.read_csv(out / "comparison.csv")
    assert tuple(table.columns) == COMPARISON_COLUMNS and len(table) == 11
    assert (table.set_index("metric").loc[["hd_max_m", "vi_max_mps"], "bias_pct"].abs() < 3).all()
    assert set(pd.read_csv(out / "fit.csv").columns) == {
        "channel",
        "samples",
        "rmse",
        "nrmse",
        "theil_u",
    }
    assert (out / "overlay.png").stat().st_size > 20_000
    for side in ("sim", "log"):  # the compared time series, from the release on
        frame = pd.read_csv(out / f"{side}.csv")
        assert tuple(frame.columns) == SIDE_COLUMNS and frame.t_s.min() <= 0.0 < frame.t_s.max()
    info = json.loads((out / "replay.json").read_text())
    assert info["mode"] == "closed" and info["stage_times_log_s"]["2"] == 0.0


def test_a_dataflash_drop_replays_in_open_loop(simulated_run, tmp_path, study, default_gains):
    # Logged at the simulation's own 200 Hz: the commands are then exactly those flown (a 50 Hz
    # log's 20 ms hold of the commands is an error of its own, of several % on the q range).
    messages = ("ATT", "IMU", "ARSP", "BARO", "XKF1", "AETR")
    frame = pd.read_csv(simulated_run[0])[list(COLUMNS)]
    frame = frame.assign(t_s=frame.t_s - frame.t_s.iloc[0])
    path = write_dataflash(frame, tmp_path / "drop.bin", messages=messages)
    log = read_log(path, rate_hz=200.0)
    assert log.metadata.source_format == "dataflash"
    rp = replay(log, study, default_gains, "open")
    _close(rp, 3.0)  # the same model flown by the logged commands


RCOU_30_DEG = {
    "elevator": {"source": "RCOU.C2", "kind": "pwm", "deflection_deg": [-30, 30]},
    "aileron": {"source": "RCOU.C1", "kind": "pwm", "deflection_deg": [-30, 30]},
    "throttle": {"source": "RCOU.C3", "kind": "pwm", "pwm_min": 1000, "pwm_max": 2000},
}


def test_a_surface_mapping_file_reaches_the_reader(simulated_run, tmp_path, study, default_gains):
    messages = ("ATT", "IMU", "ARSP", "BARO", "XKF1", "RCOU")  # servo PWM only, ±30° full scale
    frame = _at_50hz(simulated_run[0])
    path = write_dataflash(frame, tmp_path / "drop.bin", messages=messages, deflection_deg=30.0)
    mapping = tmp_path / "mapping.json"
    mapping.write_text(json.dumps(RCOU_30_DEG))
    logged = {}
    for name, file in (("mapped", mapping), ("default", None)):
        rp = replay(read_replay_log(path, "auto", file), study, default_gains, "open")
        logged[name] = next(r.log for r in rp.rows if r.metric == "de_min_deg")
    lowest = frame.elevator_cmd_deg.min()  # PWM steps are 30/400 deg
    assert logged["mapped"] == pytest.approx(lowest, abs=0.08)
    assert logged["default"] == pytest.approx(lowest * 20 / 30, abs=0.08)


def test_a_bad_mapping_file_is_one_sentence(simulated_run, tmp_path):
    path = write_ulog(_at_50hz(simulated_run[0]).iloc[:60], tmp_path / "drop.ulg")
    mapping = tmp_path / "mapping.json"
    mapping.write_text("{not json")
    assert "not valid JSON" in _error([str(path), "--mapping", str(mapping)])
    mapping.write_text(json.dumps({"elevator": {"source": "x", "gain": 2}}))
    assert "not a surface mapping" in _error([str(path), "--mapping", str(mapping)])


# -- the shipped sample -------------------------------------------------------------------------
def test_the_shipped_sample_is_small_labelled_and_replays(tmp_path):
    assert SAMPLE.stat().st_size < 1_000_000
    meta = json.loads(SAMPLE.with_name("sample_drop.meta.json").read_text())
    assert meta["notes"][0].startswith("SYNTHETIC")
    assert "scripts/make_sample_log.py" in meta["notes"][1]
    for mode in ("closed", "open"):
        result = runner.invoke(app, ["replay", str(SAMPLE), "--mode", mode,
                                     "--out", str(tmp_path / mode)])  # fmt: skip
        assert result.exit_code == 0, result.output
        table = pd.read_csv(tmp_path / mode / "comparison.csv").set_index("metric")
        assert table.loc["hd_max_m", "log"] > 50 and table.loc["t_pullup_s", "log"] > 0


def test_the_sample_releases_near_minus_75_degrees(study):
    log = read_log(SAMPLE)
    release = find_stages(log.data, study)[2]
    row = log.data.iloc[int(np.searchsorted(log.data.t_s, release))]
    assert row.theta_deg == pytest.approx(-75.0, abs=2.0)


# -- one clear sentence each --------------------------------------------------------------------
def _error(args: list[str]) -> str:
    result = runner.invoke(app, ["replay", *args])
    assert result.exit_code == 2, result.output
    message = result.stderr.strip()
    assert message.startswith("error:") and "\n" not in message and "Traceback" not in message
    assert message.endswith(".")
    return message


def test_truncated_ulog(simulated_run, tmp_path):
    path = write_ulog(_at_50hz(simulated_run[0]).iloc[:50], tmp_path / "drop.ulg")
    path.write_bytes(path.read_bytes()[:-7])
    assert "truncated" in _error([str(path)])


def test_corrupt_dataflash(tmp_path):
    path = tmp_path / "drop.bin"
    path.write_bytes(bytes(range(256)) * 8)
    assert "drop.bin" in _error([str(path), "--format", "dataflash"])


def test_no_release(tmp_path):
    path = write_ulog(synthetic_drop(), tmp_path / "flight.ulg")
    assert "no release" in _error([str(path)])


def test_missing_channel(simulated_run, tmp_path):
    messages = ("ATT", "IMU", "BARO", "XKF1", "AETR")  # no ARSP: no airspeed
    path = write_dataflash(_at_50hz(simulated_run[0]), tmp_path / "drop.bin", messages=messages)
    assert "'ias_mps'" in _error([str(path)])


def test_missing_command_in_open_mode(simulated_run, tmp_path):
    log = FlightLog(_at_50hz(simulated_run[0]).drop(columns="elevator_cmd_deg"))
    path = write_csv(log, tmp_path / "drop.csv")
    assert "'elevator_cmd_deg'" in _error([str(path), "--mode", "open"])
    assert runner.invoke(app, ["replay", str(path), "--out", str(tmp_path / "o")]).exit_code == 0


def test_real_logs_that_hold_no_drop_are_named(tmp_path):
    px4, ardupilot = (
        FIXTURE_DIR / "px4_vtol_sample_log_small.ulg",
        FIXTURE_DIR / ("ardupilot_plane_test.BIN"),
    )
    if not (px4.is_file() and ardupilot.is_file()):
        pytest.skip("fixture logs not available (../shared absent)")
    assert "no release" in _error([str(px4)])  # standing on the ground: a_x ≈ 0
    assert "'ias_mps'" in _error([str(ardupilot)])  # no ARSP messages in this log
