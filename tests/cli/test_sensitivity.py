"""`pullup-jsb sensitivity` on bad input: exit 2 with one sentence naming the problem, no
traceback, before any drop is flown and with OUT untouched (a missing SALib: tests/cli/
test_extras.py)."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from harness.cli import app

runner = CliRunner()
pytest.importorskip("SALib")


@pytest.mark.parametrize(
    ("options", "says"),
    [
        (["--param", "wingspan"], "unknown parameter 'wingspan'; the parameters are aero_scale"),
        (["--param", "wind_mps=10:0"], "the range of wind_mps must be [low, high] with low < high"),
        (["--param", "wind_mps=fast"], "a range is written LOW:HIGH"),
        (["--param", "wind_mps", "--param", "wind_mps"], "parameter wind_mps is named twice"),
        (["--method", "morris", "-n", "1"], "morris needs -n of at least 2 trajectories"),
        (["--method", "sobol", "-n", "8"], "sobol needs -n of at least 16 base samples"),
        (["--method", "sobol", "-n", "100"], "sobol's -n must be a power of two"),
        (["--method", "rsa", "-n", "50"], "rsa needs -n of at least 100 rows"),
        (["--second-order"], "--second-order is a sobol option"),
        (["--from-mc", "nowhere", "--method", "sobol"], "--from-mc analyses given samples"),
        (["--from-mc", "nowhere"], "--from-mc nowhere is not a monte-carlo run folder"),
        (["--seed", "-1"], "--seed -1 must lie in"),
        (["--method", "fast"], "'fast' is not one of"),
    ],
)
def test_bad_input_is_one_sentence_and_exit_2(tmp_path, options, says):
    out = tmp_path / "out"
    result = runner.invoke(app, ["sensitivity", "--out", str(out), *options])
    assert result.exit_code == 2, result.output
    assert says in result.stderr.replace("\n", " ")
    assert "Traceback" not in result.output + result.stderr
    assert len(result.stderr.strip().splitlines()) <= 2  # one sentence (wrapped at most once)
    assert not out.exists()


def test_a_calibration_that_is_not_one_is_named(tmp_path):
    path = tmp_path / "calibration.json"
    path.write_text(json.dumps({"factors": {"lift": {"value": 1.2}}}))
    result = runner.invoke(app, ["sensitivity", "--calibration", str(path), "--out",
                                 str(tmp_path / "out")])  # fmt: skip
    assert result.exit_code == 2
    assert "is not a calibration.json of pullup-jsb calibrate" in result.stderr.replace("\n", " ")
    assert not (tmp_path / "out").exists()


def test_an_occupied_out_is_refused_before_any_work(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    result = runner.invoke(app, ["sensitivity", "--out", str(tmp_path)])
    assert result.exit_code == 2 and "holds no pullup-jsb run" in result.stderr
    assert [p.name for p in tmp_path.iterdir()] == ["notes.txt"]


def test_resume_without_a_run_is_one_sentence(tmp_path):
    result = runner.invoke(app, ["sensitivity", "--out", str(tmp_path / "none"), "--resume"])
    assert result.exit_code == 2 and "checkpoint" in result.stderr


def test_help_names_the_methods():
    result = runner.invoke(app, ["sensitivity", "--help"])
    assert result.exit_code == 0 and "morris" in result.output and "sobol" in result.output
