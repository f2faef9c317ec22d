"""`pullup-jsb view` as a user runs it: the page, its line, and one-sentence errors (exit 2);
and the `pullup-jsb view DIR` line every long command ends with."""

from __future__ import annotations

import shutil

import pytest
from typer.testing import CliRunner

from harness.cli import app
from harness.common.paths import data_dir

runner = CliRunner()


def _error(args: list[str]) -> str:
    result = runner.invoke(app, ["view", *args])
    assert result.exit_code == 2, result.output
    message = result.stderr.strip()
    assert message.startswith("error:") and "\n" not in message and "Traceback" not in message
    return message


def test_view_writes_the_page_and_says_where(tmp_path):
    run = tmp_path / "drop"
    result = runner.invoke(app, ["run-drop", "--out", str(run)])
    assert result.exit_code == 0, result.output
    assert f"pullup-jsb view {run}" in result.output  # the line run-drop ends with
    result = runner.invoke(app, ["view", str(run)])
    assert result.exit_code == 0, result.output
    assert f"wrote {run / 'view.html'} (drop," in result.output
    assert (run / "view.html").stat().st_size > 1_000_000  # plotly's JavaScript is embedded


def test_bad_folders_exit_2_with_one_sentence(tmp_path):
    assert "does not exist" in _error([str(tmp_path / "nothing")])
    assert "is empty" in _error([str(tmp_path)])
    (tmp_path / "notes.txt").write_text("no run here")
    assert "holds no run that view knows" in _error([str(tmp_path)])


@pytest.fixture(scope="module")
def tiny_tune(tmp_path_factory):
    """A tuning run through the command (seed 3: its final Ps has members that pass)."""
    out = tmp_path_factory.mktemp("cli-tune") / "tune"
    args = ["tune", "--pop", "8", "--gens", "3", "--seed", "3", "--workers", "1"]
    result = runner.invoke(app, [*args, "--out", str(out)])
    assert result.exit_code == 0, result.output
    return out, result.output


def test_tune_ends_with_its_view_line(tiny_tune):
    out, output = tiny_tune
    assert output.rstrip().splitlines()[-1] == f"look at it in a browser: pullup-jsb view {out}"


def test_a_truncated_history_exits_2(tiny_tune, tmp_path):
    run = tmp_path / "tune"
    shutil.copytree(tiny_tune[0], run)
    history = run / "history.csv"
    history.write_text(history.read_text()[:-40])
    assert "truncated" in _error([str(run)])


def test_an_unwritable_out_exits_2(tmp_path):
    run = tmp_path / "replay"
    result = runner.invoke(
        app, ["replay", str(data_dir() / "logs" / "sample_drop.csv"), "--out", str(run)]
    )
    assert result.exit_code == 0, result.output
    assert f"pullup-jsb view {run}" in result.output  # the line replay ends with
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    assert "cannot use" in _error([str(run), "--out", str(blocker / "page.html")])
    assert not (run / "view.html").exists()


def test_monte_carlo_ends_with_its_view_line(tmp_path):
    out = tmp_path / "mc"
    args = ["monte-carlo", "-n", "1", "--noise", "off", "--workers", "1", "--out", str(out)]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert (
        result.output.rstrip().splitlines()[-1] == f"look at it in a browser: pullup-jsb view {out}"
    )
