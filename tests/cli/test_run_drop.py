"""`pullup-jsb run-drop` as a user runs it: outputs, --json, and one-sentence errors."""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile

import pandas as pd
import pytest
from typer.testing import CliRunner

from harness.cli import app
from harness.common.paths import default_study_path

REQUIRED_COLUMNS = {
    "t_s", "stage", "alt_m", "ias_mps", "theta_deg", "theta_cmd_deg", "q_dps", "alpha_deg",
    "az_mps2", "elevator_cmd_deg", "elevon_left_deg", "elevon_right_deg", "throttle_cmd",
}  # fmt: skip
REQUIRED_KEYS = {
    "az_max_mps2", "vi_max_mps", "hd_max_m", "alpha_max_deg", "success", "reason",
    "t_prep_s", "t_pullup_s", "t_cruise_s",
}  # fmt: skip

runner = CliRunner()


def test_run_drop_writes_its_files_and_prints_the_table(tmp_path):
    result = runner.invoke(app, ["run-drop", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    assert "success" in result.output and "H_d,max" in result.output
    frame = pd.read_csv(tmp_path / "timeseries.csv")
    assert set(frame.columns) >= REQUIRED_COLUMNS
    assert (tmp_path / "drop.png").stat().st_size > 10_000
    assert json.loads((tmp_path / "summary.json").read_text())["success"] is True


def test_json_prints_exactly_one_object(tmp_path):
    result = runner.invoke(app, ["run-drop", "--json", "--case", "minus", "--out", str(tmp_path)])
    assert result.exit_code == 0
    summary = json.loads(result.stdout)
    assert set(summary) >= REQUIRED_KEYS
    assert summary["t_prep_s"] < summary["t_pullup_s"] < summary["t_cruise_s"]


def test_hang_and_wind_options_reach_the_simulation(tmp_path):
    args = ["run-drop", "--json", "--hang-time", "2", "--wind-speed", "4", "--out", str(tmp_path)]
    assert runner.invoke(app, args).exit_code == 0
    frame = pd.read_csv(tmp_path / "timeseries.csv")
    assert frame.t_s.iloc[0] == pytest.approx(-2.0)
    assert frame[frame.t_s < 0].tas_mps.iloc[-1] == pytest.approx(4.0, rel=0.03)


def test_excitation_flies_the_studys_3211_on_top_of_the_controller(tmp_path):
    """--excitation: summary.json records the study's input, and timeseries.csv's elevator
    command jumps by the amplitude on the step where it starts and by twice the amplitude back
    where its first pulse (3 base widths) ends (within 5 % of it: the controller's own command
    moves little in one 5 ms step)."""
    args = ["run-drop", "--json", "--excitation", "--out", str(tmp_path)]
    assert runner.invoke(app, args).exit_code == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    given = summary["inputs"]["excitation"]
    a, w, t0 = given["amplitude_deg"], given["pulse_s"], given["start_s"]
    frame = pd.read_csv(tmp_path / "timeseries.csv")
    t, elevator = frame.t_s.to_numpy(), frame.elevator_cmd_deg.to_numpy()
    for edge_s, step in ((t0, a), (t0 + 3 * w, -2 * a)):
        k = int(t.searchsorted(edge_s - 1e-9))
        assert elevator[k] - elevator[k - 1] == pytest.approx(step, abs=0.05 * abs(a)), edge_s


_ERRORS = tempfile.TemporaryDirectory(prefix="run-drop-error-")  # removed when the tests end


def _error(args: list[str]) -> str:
    out = tempfile.mkdtemp(dir=_ERRORS.name)  # never the checkout's runs/drop
    result = runner.invoke(app, ["run-drop", "--out", out, *args])
    assert result.exit_code == 2, result.output
    message = result.stderr.strip()
    assert message.startswith("error:") and "\n" not in message and "Traceback" not in message
    return message


def test_bad_input_is_one_sentence_and_exit_code_2(tmp_path):
    assert "does not exist" in _error(["--gains", str(tmp_path / "none.json")])
    bad = tmp_path / "bad.json"
    bad.write_text("{oops")
    assert "not valid JSON" in _error(["--gains", str(bad)])
    far = tmp_path / "far.json"
    far.write_text(json.dumps({"kp": 9, "ki": 0.001, "kd": 0.01, "ka": 0, "kb": 30, "kc": 1}))
    assert "gain kp = 9 is outside" in _error(["--gains", str(far)])
    assert "unknown case 'sideways'" in _error(["--case", "sideways"])
    study = tmp_path / "study.toml"
    paper = default_study_path().read_text()
    study.write_text(paper.replace("[laws.fixed-pid]", "[laws.fixed-pid]\nkq = [0, 1]"))
    assert "unknown key laws.fixed-pid.kq" in _error(["--study", str(study)])
    bounds = tmp_path / "bounds.toml"
    bounds.write_text(default_study_path().read_text().replace("kp = [0.01, 5.0]", "kp = [5, 1]"))
    assert _error(["--study", str(bounds)]).endswith(
        "laws.variable-pid.kp must be [min, max] with min < max"
    )
    assert "hang time -1 s must be 0 or within [0.25, 600] s" in _error(["--hang-time", "-1"])
    assert "wind speed -5 m/s must be within [0, 100] m/s" in _error(["--wind-speed", "-5"])
    assert "release altitude nan m must be above the ground" in _error(["--release-alt", "nan"])
    a_file = tmp_path / "a_file"
    a_file.write_text("")
    assert "it is a file" in _error(["--out", str(a_file)])


def test_the_installed_command_runs_from_any_directory(tmp_path):
    cmd = [sys.executable, "-m", "harness.cli", "run-drop", "--json", "--out", "here"]
    done = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["success"] is True
    assert (tmp_path / "here" / "timeseries.csv").exists()
