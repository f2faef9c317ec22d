"""`--law` on run-drop, tune, monte-carlo and export-fcs: the fixed-gain law flies, tunes and
runs a Monte Carlo from the command line; an unknown law is a one-sentence exit 2."""

from __future__ import annotations

import json

import pandas as pd
import pytest
from typer.testing import CliRunner

from harness.cli import app
from harness.config.gains import PitchGains, save_gains
from harness.flight.laws import LAWS, load_gains

runner = CliRunner()
FIXED = PitchGains.of("fixed-pid", {"kp": 0.044, "ki": 0.009, "kd": 0.02})


@pytest.fixture
def fixed_gains(tmp_path):
    path = tmp_path / "fixed.json"
    save_gains(FIXED, path)
    return path


@pytest.mark.parametrize(
    "command",
    [["run-drop"], ["tune", "--pop", "4", "--gens", "1"], ["monte-carlo", "-n", "1"],
     ["export-fcs"]],
)  # fmt: skip
def test_an_unknown_law_is_a_user_error(tmp_path, command):
    result = runner.invoke(app, [*command, "--law", "lqr", "--out", str(tmp_path / "o")])
    assert result.exit_code == 2, result.output
    message = result.stderr.strip()
    assert message == f"error: unknown law 'lqr'; the laws are {', '.join(LAWS)}"
    assert not (tmp_path / "o").exists() or not any((tmp_path / "o").iterdir())


def test_run_drop_flies_the_fixed_law(tmp_path, fixed_gains):
    out = tmp_path / "drop"
    args = ["run-drop", "--law", "fixed-pid", "--gains", str(fixed_gains), "--json", "--out"]
    result = runner.invoke(app, [*args, str(out), "--no-plot"])
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["law"] == "fixed-pid" and summary["gains"] == FIXED.as_dict()
    assert json.loads(result.stdout)["success"] is True


def test_a_gains_file_of_another_law_is_refused(tmp_path, fixed_gains):
    args = ["run-drop", "--gains", str(fixed_gains), "--law", "variable-pid"]
    result = runner.invoke(app, [*args, "--out", str(tmp_path / "o")])
    assert result.exit_code == 2
    assert "holds law fixed-pid, not variable-pid" in result.stderr


def test_a_law_flies_its_shipped_gains_and_one_without_them_is_a_user_error(tmp_path, monkeypatch):
    args = ["run-drop", "--law", "fixed-pid", "--json", "--no-plot"]
    result = runner.invoke(app, [*args, "--out", str(tmp_path / "o")])
    assert result.exit_code == 0, result.output  # data/gains/fixed-pid.json
    shipped = load_gains(law="fixed-pid")
    assert json.loads((tmp_path / "o" / "summary.json").read_text())["gains"] == shipped.as_dict()
    import harness.flight.laws as laws

    monkeypatch.setattr(laws, "law_gains_path", lambda law: tmp_path / f"{law}.json")
    result = runner.invoke(app, [*args, "--out", str(tmp_path / "p")])
    assert result.exit_code == 2 and "law fixed-pid has no shipped gains" in result.stderr


def test_tune_the_fixed_law_writes_its_genes_and_its_name(tmp_path):
    out = tmp_path / "tune"
    args = ["tune", "--law", "fixed-pid", "--pop", "6", "--gens", "2", "--seed", "2"]
    result = runner.invoke(app, [*args, "--workers", "1", "--out", str(out)])
    assert result.exit_code in (0, 1), result.output
    history = pd.read_csv(out / "history.csv")
    genes = list(history.columns[7:10])
    assert genes == ["kp", "ki", "kd"] and "ka" not in history
    assert history.columns[10] == "rp"
    checkpoint = json.loads((out / "checkpoint.json").read_text())
    assert checkpoint["config"]["law"] == "fixed-pid"
    assert {e[0] for e in checkpoint["cache"]} == {"fixed-pid"}  # cache keys carry the law
    assert all(len(e[1]) == 3 for e in checkpoint["cache"])
    if result.exit_code == 0:
        best = load_gains(out / "best_gains.json")
        assert (
            best.law == "fixed-pid"
            and "--law fixed-pid" in json.loads((out / "best_gains.json").read_text())["source"]
        )
    resumed = runner.invoke(app, [*args, "--law", "variable-pid", "--resume", "--out", str(out)])
    assert resumed.exit_code == 2 and "law = 'fixed-pid'" in resumed.stderr


def test_monte_carlo_of_the_fixed_law(tmp_path, fixed_gains):
    out = tmp_path / "mc"
    args = ["monte-carlo", "--law", "fixed-pid", "--gains", str(fixed_gains), "-n", "3"]
    result = runner.invoke(app, [*args, "--workers", "1", "--seed", "5", "--out", str(out)])
    assert result.exit_code in (0, 1), result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["law"] == "fixed-pid" and summary["runs"] == 3
    assert summary["gains"] == FIXED.as_dict()
