"""`pullup-jsb calibrate` as a user runs it: a short known-answer log fitted and written whole
(calibration.json, fit.csv, overlay.png, the calibrated aircraft and its study), a fit that runs
out of evaluations exits 1 with its best point written, and bad input exits 2 with one sentence."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from harness.calibration.synthetic import known_answer_log
from harness.cli import app
from harness.config.study import load_study
from harness.flight.laws import load_gains
from harness.flight.simulation import DropSimulator
from harness.logs import write_csv

runner = CliRunner()


@pytest.fixture(scope="module")
def log_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    log = known_answer_log(load_study(), load_gains(), {"lift": 1.2}, duration_s=5.0,
                           rate_hz=200.0, seed=4)  # fmt: skip
    return write_csv(log, tmp_path_factory.mktemp("logs") / "drop.csv")


def _run(*args: str):
    return runner.invoke(app, ["calibrate", *args])


@pytest.mark.slow
def test_a_calibration_writes_every_output_and_the_aircraft_flies_its_factors(
    log_file: Path, tmp_path: Path
) -> None:
    out = tmp_path / "cal"
    result = _run(str(log_file), "--factors", "lift,elevon_pitch", "--workers", "1",
                  "--out", str(out))  # fmt: skip
    assert result.exit_code == 0, result.output
    data = json.loads((out / "calibration.json").read_text())
    lift = data["factors"]["lift"]
    assert lift["identifiable"] and lift["value"] == pytest.approx(1.2, rel=0.03)
    assert lift["ci95"][0] < lift["value"] < lift["ci95"][1]
    assert data["converged"] and data["cost"]["final"] < data["cost"]["start"]
    assert set(data["noise_sd"]) == {"theta_deg", "q_dps", "ias_mps", "az_mps2", "alt_m"}
    assert data["log"]["sha256"] and data["model"]["aircraft"] == "tandem_uav"
    fit = pd.read_csv(out / "fit.csv")
    assert (fit["weighted_rms_after"] < fit["weighted_rms_before"]).all()
    assert (out / "overlay.png").stat().st_size > 10_000
    folder = out / "tandem_uav_calibrated"
    assert (folder / "tandem_uav_calibrated.xml").is_file()
    study = load_study(out / "study.toml")
    assert study.aircraft.folder == folder.absolute()
    factors = DropSimulator(study).aircraft.factors
    assert factors["lift"] == pytest.approx(lift["value"], rel=1e-12)
    assert factors["drag"] == 1.0  # not fitted: the aircraft's own
    flown = runner.invoke(app, ["run-drop", "--study", str(out / "study.toml"), "--json",
                                "--no-plot", "--out", str(tmp_path / "drop")])  # fmt: skip
    assert flown.exit_code in (0, 1), flown.output
    assert json.loads(flown.output.splitlines()[0])["vi_max_mps"] > 0


def test_a_fit_out_of_evaluations_exits_1_with_its_best_point_written(
    log_file: Path, tmp_path: Path
) -> None:
    study = tmp_path / "study.toml"
    study.write_text('extends = "paper.toml"\n[calibration]\nmax_evaluations = 1\n')
    out = tmp_path / "cal"
    result = _run(str(log_file), "--factors", "lift", "--study", str(study), "--workers", "1",
                  "--out", str(out))  # fmt: skip
    assert result.exit_code == 1, result.output
    assert "did not converge" in result.output
    data = json.loads((out / "calibration.json").read_text())
    assert not data["converged"] and math.isfinite(data["cost"]["final"])


@pytest.mark.parametrize(("args", "says"), [
    (["--factors", "lift,flaps"], "unknown calibration factor 'flaps'"),
    (["--factors", "lift,lift"], "twice"),
    (["--factors", "lift", "--bounds", "lift=1.5,0.8"], "min < max"),
    (["--factors", "lift", "--bounds", "drag=0.8,1.5"], "not fitted"),
    (["--factors", "lift", "--bounds", "lift=0.8"], "NAME=LO,HI"),
])  # fmt: skip
def test_bad_factors_and_bounds_exit_2_with_one_sentence(
    log_file: Path, tmp_path: Path, args: list[str], says: str
) -> None:
    result = _run(str(log_file), *args, "--out", str(tmp_path / "cal"))
    assert result.exit_code == 2, result.output
    assert says in result.output and "Traceback" not in result.output
    assert not (tmp_path / "cal").exists()


def test_a_log_without_the_commands_open_mode_needs_exits_2(log_file: Path, tmp_path: Path):
    frame = pd.read_csv(log_file).drop(columns=["elevator_cmd_deg"])
    bare = tmp_path / "bare.csv"
    frame.to_csv(bare, index=False)
    result = _run(str(bare), "--factors", "lift", "--out", str(tmp_path / "cal"))
    assert result.exit_code == 2, result.output
    assert "elevator_cmd_deg" in result.output


def test_neither_a_log_nor_targets_exits_2(tmp_path: Path) -> None:
    result = _run("--out", str(tmp_path / "cal"))
    assert result.exit_code == 2 and "either a flight LOG or --targets" in result.output


PAPER_SIM = Path(__file__).resolve().parents[2] / "data" / "calibration" / "paper-sim.toml"


@pytest.mark.parametrize(
    ("change", "says"),
    [
        (("[targets]", "[targets]\nv_max = [1.0, 1.0]"), "unknown metric 'v_max'"),
        (("[case]", "[case]\nrelease_speed = 3.0"), "unknown case key 'release_speed'"),
        (("vi_max_mps = [42.2, 0.5]", "vi_max_mps = [42.2, 0.0]"), "tolerance must be above 0"),
        (("vi_max_mps = [42.2, 0.5]", "vi_max_mps = 42.2"), "[value, tolerance]"),
        (("lift = [0.8, 1.3]", "lift = [1.3, 0.8]"), "min < max"),
        (("kp = 0.254", "kp = 9.0"), "kp"),
        (("fd_step = 0.01 ", "fd_step = 0.0 "), "fd_step must be a number in (0, 0.5]"),
    ],
)
def test_a_bad_targets_file_exits_2_with_one_sentence(tmp_path: Path, change, says) -> None:
    text = PAPER_SIM.read_text()
    assert change[0] in text
    bad = tmp_path / "targets.toml"
    bad.write_text(text.replace(change[0], change[1], 1))
    result = _run("--targets", str(bad), "--out", str(tmp_path / "cal"))
    assert result.exit_code == 2, result.output
    assert says in result.output and "Traceback" not in result.output


def test_the_shipped_targets_files_read() -> None:
    from harness.calibration.targets import read_targets

    study = load_study()
    for name in ("paper-sim", "flight-test"):
        targets = read_targets(PAPER_SIM.with_name(f"{name}.toml"), study)
        assert targets.gains["kp"] == 0.254 and targets.targets
        assert targets.fd_step == 0.01  # the step the shipped calibrations were made with
