"""The library API (harness/api/): its doctests, the same inputs in every form, nothing
written without `out=`, the commands' files and error sentences with it."""

from __future__ import annotations

import doctest
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import harness
from harness import api
from harness.common.errors import UserError
from harness.common.paths import default_gains_path, default_study_path
from harness.config.study import load_study

ROOT = Path(__file__).resolve().parents[2]
PAPER_GAINS = {"kp": 0.254, "ki": 0.00058, "kd": 0.0137, "ka": 0.01932, "kb": 36.22, "kc": 0.9214}


def test_the_docstring_examples_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    failed, tried = doctest.testmod(api, optionflags=doctest.ELLIPSIS)
    assert tried >= 8 and failed == 0
    assert list(tmp_path.iterdir()) == []  # the examples wrote nothing


def test_harness_re_exports_the_api() -> None:
    assert harness.fly is api.fly and harness.monte_carlo is api.monte_carlo
    with pytest.raises(AttributeError):
        harness.no_such_function  # noqa: B018


def test_a_study_and_gains_in_every_form_fly_the_same_drop(tmp_path: Path) -> None:
    gains_file = tmp_path / "paper.json"
    gains_file.write_text(json.dumps(PAPER_GAINS))
    by_path = api.fly(default_study_path(), gains_file)
    by_object = api.fly(load_study(), PAPER_GAINS)
    by_gains = api.fly(None, by_path.gains)
    assert by_path.metrics == by_object.metrics == by_gains.metrics
    assert by_path.timeseries.equals(by_object.timeseries)


def test_fly_matches_run_drop_json(tmp_path: Path) -> None:
    """The API's metrics are the command's `--json` object, key for key and bit for bit, and
    its summary the whole object (metrics, law, gains and the drop's inputs)."""
    cmd = [sys.executable, "-m", "harness.cli", "run-drop", "--case", "plus", "--json",
           "--no-plot", "--out", str(tmp_path / "cli")]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, check=True)
    printed = json.loads(done.stdout)
    drop = api.fly(case="plus")
    assert drop.summary == printed
    printed = {k: v for k, v in printed.items() if k not in ("law", "gains", "inputs")}
    assert {"success": drop.success, "reason": drop.reason, **drop.metrics} == printed
    assert drop.stage_times_s == {2: printed["t_prep_s"], 3: printed["t_pullup_s"],
                                  4: printed["t_cruise_s"]}  # fmt: skip


def test_out_writes_the_commands_files_and_refuses_to_overwrite(tmp_path: Path) -> None:
    out = tmp_path / "drop"
    drop = api.fly(out=out, plot=False)
    assert sorted(p.name for p in drop.paths) == [
        "study.resolved.toml",
        "summary.json",
        "timeseries.csv",
        "timeseries.meta.json",
    ]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["hd_max_m"] == drop.metrics["hd_max_m"]
    with pytest.raises(UserError, match="--force"):
        api.fly(out=out, plot=False)
    assert api.fly(out=out, plot=False, force=True).paths == drop.paths


def test_errors_are_the_commands_sentences(tmp_path: Path) -> None:
    missing = tmp_path / "nope.toml"
    cmd = [sys.executable, "-m", "harness.cli", "run-drop", "--study", str(missing), "--json"]
    env = {**os.environ, "PYTHONPATH": str(ROOT), "COLUMNS": "300"}
    done = subprocess.run(cmd, capture_output=True, text=True, env=env)
    assert done.returncode == 2
    with pytest.raises(UserError) as caught:
        api.fly(missing)
    assert done.stderr.strip() == f"error: {caught.value}"
    with pytest.raises(UserError, match="gain kp = 9 is outside its bounds"):
        api.fly(gains={**PAPER_GAINS, "kp": 9.0})
    with pytest.raises(UserError, match="missing gain kc"):
        api.fly(gains={k: v for k, v in PAPER_GAINS.items() if k != "kc"})


def test_monte_carlo_sample_is_the_drop_fly_refiles() -> None:
    mc = api.monte_carlo(runs=3, seed=5, workers=1)
    again = api.fly(mc_seed=5, mc_index=2)
    row = mc.samples.iloc[2]
    assert row["hd_max_m"] == again.metrics["hd_max_m"]
    assert bool(row["success"]) == again.success
    assert set(mc.trajectories["index"]) == {0, 1, 2}


def test_tune_history_reads_a_runs_folder(tmp_path: Path) -> None:
    run = api.tune(pop=4, gens=1, seed=2, workers=1, out=tmp_path / "tune")
    assert (tmp_path / "tune" / "history.csv") in run.paths
    assert api.tune_history(tmp_path / "tune").equals(run.history)
    with pytest.raises(UserError, match="holds no tune history"):
        api.tune_history(tmp_path)


def test_shipped_gains_are_the_default() -> None:
    assert api.as_gains(None) == api.as_gains(default_gains_path())


def test_replay_of_a_simulated_run_matches_itself(tmp_path: Path) -> None:
    """A run-drop's timeseries.csv replays like a flight log: closed loop from its own release,
    the same law, so the simulation meets the log (the CSV's rounding aside)."""
    drop = api.fly(out=tmp_path / "drop", plot=False)
    rp = api.replay(tmp_path / "drop" / "timeseries.csv")
    assert rp.success and rp.paths == ()
    table = rp.table10.set_index("metric")
    for key in ("hd_max_m", "vi_max_mps", "az_max_mps2"):
        assert table.loc[key, "log"] == pytest.approx(drop.metrics[key], rel=1e-5)
        assert abs(table.loc[key, "bias_pct"]) < 0.01
    assert {"t_s", "alt_m"} <= set(rp.sim.columns) and len(rp.log) > 100


def test_calibrate_fits_a_log_and_writes_only_with_out(tmp_path: Path) -> None:
    """A run-drop's own timeseries.csv, open loop: the unchanged aircraft flies it back, so the
    fitted lift factor is 1 (the CSV's rounding aside) and the fit is near perfect."""
    api.fly(out=tmp_path / "drop", plot=False)
    cal = api.calibrate(tmp_path / "drop" / "timeseries.csv", factors="lift")
    assert cal.converged and cal.paths == ()
    assert cal.factors["lift"] == pytest.approx(1.0, abs=2e-3)
    fit = cal.fit.set_index("channel")
    assert fit.loc["theta_deg", "rmse_before"] < 0.5  # the log is the model's own flight
    with pytest.raises(UserError, match="give either a flight LOG or --targets FILE"):
        api.calibrate()
