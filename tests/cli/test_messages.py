"""What the commands print: which study and aircraft they used (and when an installed copy
hides the checkout's edits), the tune progress count, readable gains, help text markup, and
--resume taking its options from the checkpoint."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from harness.cli import app
from harness.cli.tune import _advance
from harness.common import paths
from harness.config.gains import gains_text
from harness.flight.laws import load_gains
from harness.tuning.job import CHECKPOINT, GenerationReport, TuneConfig, TuneError, resumed_options
from tests.conftest import REPO

runner = CliRunner()


def test_every_command_says_which_study_and_aircraft_it_used(tmp_path: Path) -> None:
    result = runner.invoke(app, ["aircraft", "check"])
    first = result.stdout.splitlines()[0]
    assert first == f"study {paths.default_study_path()}, aircraft {paths.aircraft_dir()}"
    drop = runner.invoke(app, ["run-drop", "--out", str(tmp_path / "d")])
    assert drop.stdout.splitlines()[0] == first


def _fake_install(tmp_path: Path) -> tuple[Path, Path]:
    """An installed copy of the data (a wheel's _resources) and a checkout beside it."""
    installed = tmp_path / "site" / "_resources"
    checkout = tmp_path / "checkout"
    for root in (installed, checkout):
        shutil.copytree(REPO / "data", root / "data")
        shutil.copytree(REPO / "aircraft", root / "aircraft")
    shutil.copy(REPO / "pyproject.toml", checkout / "pyproject.toml")
    (checkout / "harness").mkdir()
    return installed, checkout


def test_an_installed_copy_that_hides_the_checkouts_edits_is_said(tmp_path, monkeypatch) -> None:
    installed, checkout = _fake_install(tmp_path)
    monkeypatch.setattr(paths, "_INSTALLED_RESOURCES", installed)
    study = paths.default_study_path()
    assert study == installed / "data" / "studies" / "paper.toml"
    assert paths.shadowed_checkout_note(study, cwd=checkout / "data") is None  # same files
    edited = checkout / "data" / "studies" / "paper.toml"
    edited.write_text(edited.read_text().replace("altitude_m = 620", "altitude_m = 600"))
    note = paths.shadowed_checkout_note(study, cwd=checkout)
    assert note is not None and "data/ differs" in note and f"--study {edited}" in note
    assert "pip install -e" in note
    assert paths.shadowed_checkout_note(edited, cwd=checkout) is None  # the user chose it
    assert paths.shadowed_checkout_note(study, cwd=tmp_path) is None  # not in a checkout


def test_the_progress_bar_counts_generations_from_one() -> None:
    seen = {}

    class Bar:
        def update(self, task, **fields):
            seen.update(fields)

    _advance(Bar(), 0, GenerationReport(9, 10, "normal", 40, 3, 5, 1.0, 2.0))
    assert seen["gen"] == "10/10" and seen["completed"] == 10


def test_gains_print_as_six_named_numbers() -> None:
    text = gains_text(load_gains())
    assert text.startswith("kp ") and "PitchGains" not in text and text.count(", ") == 5


def test_help_text_keeps_its_brackets() -> None:
    help_text = runner.invoke(app, ["study", "paper", "--help"], terminal_width=200).stdout
    assert "[quick]" in help_text


def test_the_docs_say_what_tunes_exit_1_means() -> None:
    for page in ("README.md", "docs/tuning.md"):
        text = " ".join((REPO / page).read_text(encoding="utf-8").split())
        assert "Exit 1 when no individual passed its nominal drop" in text, page


def _checkpoint(folder: Path, **config: object) -> Path:
    folder.mkdir()
    data = {"format": "pullup-jsb tune checkpoint", "version": 2, "study_source": "s.toml",
            "config": {"strategy": "A", "priority": "D", "pop_size": 8, "n_generations": 5,
                       "seed": 4, "law": "fixed-pid"} | config}  # fmt: skip
    (folder / CHECKPOINT).write_text(json.dumps(data))
    return folder


def test_resume_reads_the_runs_options_and_refuses_a_different_one(tmp_path: Path) -> None:
    out = _checkpoint(tmp_path / "t")
    none = dict.fromkeys(("strategy", "priority", "pop_size", "n_generations", "seed", "law"))
    config, study = resumed_options(out, none)
    assert config == TuneConfig("A", "D", 8, 5, 4, law="fixed-pid") and study == "s.toml"
    with pytest.raises(TuneError, match="made with law = 'fixed-pid', not 'variable-pid'"):
        resumed_options(out, none | {"law": "variable-pid"})
    assert resumed_options(out, none | {"seed": 4})[0] == config  # the same value is fine
    with pytest.raises(TuneError, match="made with pop_size = 8, not 10; drop the option"):
        resumed_options(out, none | {"pop_size": 10})
    with pytest.raises(TuneError, match="corrupt"):
        resumed_options(_checkpoint(tmp_path / "u", seed="4"), none)


def test_tune_outside_a_terminal_prints_whole_lines_and_says_what_fc_is(tmp_path: Path) -> None:
    """A log file or a pipe gets one whole line per generation (a progress bar there was
    cut at 80 columns) and the legend naming fc, the comprehensive fitness of Eq. 19."""
    from typer.testing import CliRunner

    args = ["tune", "--pop", "8", "--gens", "2", "--seed", "3", "--workers", "1"]
    result = CliRunner().invoke(app, [*args, "--out", str(tmp_path / "t")])
    lines = result.stdout.splitlines()
    assert "comprehensive fitness of the paper's Eq. 19" in result.stdout
    generations = [line for line in lines if line.startswith("generation ")]
    assert [line.split(":")[0] for line in generations] == ["generation 1/2", "generation 2/2"]
    assert all("best fc" in line and line.endswith(" mode") for line in generations)
