"""The study framework (harness/studies/framework.py): the one runner and done marker, the
study folder's claim, --report-only's refusal, and the CLI's checks before any folder is made.
Sub-runs here are tiny fakes: the runner is what is under test."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import pytest
from typer.testing import CliRunner

from harness.cli import app
from harness.common.files import MARKER, OutputError
from harness.common.stats import Value, close_seeds
from harness.studies.framework import (
    DONE,
    REPORT,
    RUNS_DIR,
    Context,
    PlanError,
    aircraft_identity,
    check_report_only,
    claim_study_output,
    planned_file,
    read_done,
    run_sub_runs,
)

KIND = "test sub-run"


@dataclass(frozen=True)
class Fake:
    """A sub-run that writes its name, blocked when `needs` did not return ok."""

    name: str
    needs: str = ""
    ok: bool = True

    def identity(self, ctx):
        return {"name": self.name, "study": "study.toml", "config": {"size": ctx.plan}}

    def command(self, ctx):
        return f"fake {self.name}"

    def total(self, ctx):
        return 2

    def blocked(self, ctx, markers):
        need = markers.get(self.needs)
        return "" if need is None or need["ok"] else f"{self.needs} was not ok"

    def execute(self, ctx, tick):
        ctx.folder(self.name).mkdir(parents=True, exist_ok=True)
        (ctx.folder(self.name) / "out.txt").write_text(self.name)
        tick(2)
        return {"ok": self.ok}


class Recorder:
    def __init__(self):
        self.ends = []

    def begin(self, name, total, index, count):
        pass

    def step(self, completed):
        pass

    def end(self, name, skipped, reason=""):
        self.ends.append((name, skipped, reason))


RUNS = (Fake("a", ok=False), Fake("b"), Fake("c", needs="a"), Fake("d", needs="b"))


def test_the_runner_runs_skips_and_says_why_a_sub_run_cannot_run(tmp_path):
    ctx, rec = Context(1, tmp_path), Recorder()
    book = run_sub_runs(RUNS, ctx, KIND, rec)
    assert list(book.markers) == ["a", "b", "d"] and book.blocked == {"c": "a was not ok"}
    assert rec.ends == [("a", False, ""), ("b", False, ""), ("c", False, "a was not ok"),
                        ("d", False, "")]  # fmt: skip
    marker = json.loads((tmp_path / RUNS_DIR / "b" / DONE).read_text())
    assert marker["format"] == KIND and marker["command"] == "fake b" and marker["ok"] is True
    (tmp_path / RUNS_DIR / "d" / DONE).unlink()
    again = run_sub_runs(RUNS, ctx, KIND, Recorder())
    assert again.skipped == ["a", "b"] and list(again.markers) == ["a", "b", "d"]
    only = run_sub_runs(RUNS, ctx, KIND, Recorder(), run=False)
    assert not only.missing and only.blocked == {"c": "a was not ok"}


def test_a_marker_of_another_plan_is_an_error_naming_what_differs(tmp_path):
    run_sub_runs(RUNS[:2], Context(1, tmp_path), KIND)
    again = Context(1, tmp_path, workers=7)  # the worker count decides nothing
    assert run_sub_runs(RUNS[:2], again, KIND).skipped == ["a", "b"]
    with pytest.raises(PlanError, match=r"another plan \(config\.size 1, not 2\)"):
        run_sub_runs(RUNS[:2], Context(2, tmp_path), KIND)


@pytest.mark.parametrize(
    ("theirs", "mine"),
    [
        ({"gains": "/a/data/robust.json"}, {"gains": "/b/data/robust.json"}),  # one name
        ({"law": "lab/pid"}, {"law": "field/pid"}),  # a text with a slash is no path
    ],
)
def test_identities_are_compared_as_they_are(tmp_path, theirs, mine):
    """Two files of one name in two folders, or two texts ending alike after a slash, are two
    sub-runs: the runner compares what the identity builders recorded, every character."""
    (tmp_path / DONE).write_text(json.dumps({"format": KIND, "name": "mc", **theirs}))
    with pytest.raises(PlanError, match="another plan"):
        read_done(tmp_path, KIND, {"name": "mc", **mine})
    assert read_done(tmp_path, KIND, {"name": "mc", **theirs}) is not None


def test_a_file_a_plan_names_counts_by_its_path_from_the_plan(tmp_path, monkeypatch):
    """The plan given by a relative or an absolute path, or the checkout moved: the same entry;
    a file of the same name in another folder: another."""
    for top in ("a", "b"):
        (tmp_path / top / "studies").mkdir(parents=True)
        (tmp_path / top / "studies" / "plan.toml").write_text("")
        (tmp_path / top / "gains").mkdir()
    plan, gains = tmp_path / "a/studies/plan.toml", tmp_path / "a/gains/robust.json"
    assert planned_file(gains, plan) == "../gains/robust.json"
    assert planned_file(plan.parent / "plan.toml", plan) == "plan.toml"
    monkeypatch.chdir(tmp_path)
    relative = planned_file(Path("a/studies/../gains/robust.json"), Path("a/studies/plan.toml"))
    assert relative == "../gains/robust.json"
    assert planned_file(tmp_path / "b/gains/robust.json", tmp_path / "b/studies/plan.toml") == (
        "../gains/robust.json"
    )  # the moved checkout
    assert planned_file(tmp_path / "b/gains/robust.json", plan) == "../../b/gains/robust.json"


def test_an_aircraft_counts_by_its_jsbsim_files_not_its_folder(tmp_path):
    """--aircraft: the shipped aircraft by name or as a copy anywhere is the same aircraft; a
    copy with one table changed is another."""
    import shutil

    from harness.common.paths import aircraft_dir

    shipped = aircraft_identity(Path("tandem_uav"))["aircraft"]
    assert shipped["name"] == "tandem_uav"
    copy = tmp_path / "x" / "tandem_uav"
    shutil.copytree(aircraft_dir("tandem_uav"), copy)
    (copy / "README.md").write_text("a note is not the aircraft")
    assert aircraft_identity(copy) == {"aircraft": shipped}
    xml = copy / "aerodynamics.xml"
    xml.write_text(xml.read_text().replace("<", " <", 1))
    assert aircraft_identity(copy)["aircraft"]["sha256"] != shipped["sha256"]
    assert aircraft_identity(None) == {}


def test_report_only_refuses_to_replace_a_report_with_fewer_sub_runs(tmp_path):
    book = run_sub_runs(RUNS, Context(1, tmp_path), KIND, run=False)
    assert list(book.missing) == ["a", "b", "c", "d"]
    check_report_only(tmp_path, book.missing)  # no report there: nothing to lose
    (tmp_path / REPORT).write_text("the committed report")
    with pytest.raises(PlanError, match=r"runs/a and 3 more not finished"):
        check_report_only(tmp_path, book.missing)
    check_report_only(tmp_path, {})


def test_the_study_folder_is_claimed_like_every_commands(tmp_path):
    mine = claim_study_output(tmp_path / "s", "study laws")
    assert json.loads((mine / MARKER).read_text()) == {"command": "study laws"}
    (mine / RUNS_DIR / "x").mkdir(parents=True)
    nested = mine / "inner"
    claim_study_output(nested, "study priority")
    claim_study_output(mine, "study laws")  # continues
    claim_study_output(mine, "study laws", force=True)
    assert not (mine / RUNS_DIR).exists() and (nested / MARKER).is_file()
    with pytest.raises(OutputError, match="holds a run of study laws"):
        claim_study_output(mine, "study paper")
    user = tmp_path / "mine"
    user.mkdir()
    (user / REPORT).write_text("my own notes")
    with pytest.raises(OutputError, match="holds no pullup-jsb run"):
        claim_study_output(user, "study laws")
    assert (user / REPORT).read_text() == "my own notes"
    tuned = tmp_path / "t"
    tuned.mkdir()
    (tuned / MARKER).write_text('{"command": "tune"}\n')
    with pytest.raises(OutputError, match="holds a run of tune"):
        claim_study_output(tuned, "study laws")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--workers", "-4"], "--workers must lie in [1, "),
        (["--seeds", "0"], "--seeds must be at least 1, not 0"),
        (["--force", "--report-only"], "--force and --report-only do not go together"),
    ],
)
@pytest.mark.parametrize("study", ["paper", "priority", "laws"])
def test_a_bad_option_leaves_no_folder(tmp_path, study, argv, message):
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["study", study, "--quick", "--out", str(out), *argv])
    assert result.exit_code == 2 and message in result.stderr.replace("\n", " ")
    assert not out.exists()


def test_a_verdict_on_one_seed_is_inconclusive():
    """The same mean: yes over three seeds inside the tolerance, inconclusive from one."""
    assert close_seeds(Value(10.0, 0.2, 3), 10.1, 0.05, 0.15) == "yes"
    assert close_seeds(Value(10.0, 0.0, 1), 10.1, 0.05, 0.15) == "inconclusive"


@pytest.mark.parametrize(
    ("folder", "argv"),
    [
        ("docs/reproduction", ["paper"]),
        ("docs/reproduction/priority", ["priority"]),
        ("docs/reproduction/laws-seeds", ["laws"]),
        ("docs/reproduction/laws", ["laws", "--shipped"]),
    ],
)
def test_report_only_keeps_every_committed_report(tmp_path, folder, argv):
    """The committed study folders hold their reports but not their sub-runs: --report-only on
    a copy of each (without a checkout's own uncommitted runs/) refuses (exit 2, naming a
    missing sub-run) and leaves REPORT.md as it was."""
    import shutil

    from tests.conftest import REPO

    copy = tmp_path / "study"
    shutil.copytree(REPO / folder, copy, ignore=shutil.ignore_patterns("*.png", "runs"))
    before = (copy / REPORT).read_bytes()
    result = CliRunner().invoke(app, ["study", *argv, "--report-only", "--out", str(copy)])
    assert result.exit_code == 2, result.output
    assert "not finished" in result.stderr and (copy / REPORT).read_bytes() == before
