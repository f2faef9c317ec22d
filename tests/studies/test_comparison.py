"""The reproduction report's model column: findings of one plan under two models side by side,
the plan's `compare` entries and overlays, and what a wrong comparison says."""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from harness.cli import app
from harness.common.paths import data_dir
from harness.studies.comparison import ModelFindings, rows, verdict_counts
from harness.studies.findings import Finding
from harness.studies.framework import DONE, RUNS_DIR, PlanError
from harness.studies.markdown import VERDICT_MARK, findings_section
from harness.studies.reproduction import (
    DONE_FORMAT,
    Context,
    compared_runs,
    load_plan,
    plan_difference,
    sub_runs,
)

PLANS = data_dir() / "studies"


def _finding(claim: str, verdict: str, ours: str = "1", section: str = "Table 6") -> Finding:
    return Finding(section, claim, "paper 1", ours, verdict, "" if verdict == "yes" else "why")


def _models(tmp_path: Path) -> list[ModelFindings]:
    """Generated: a yes, a no, an inconclusive; calibrated: the same claims yes, yes,
    inconclusive, and a claim of its own (partly)."""
    generated = (
        _finding("a", "yes", "g-a"),
        _finding("b", "no", "g-b"),
        _finding("c", "inconclusive", "g-c", "Table 9"),
    )
    calibrated = (
        _finding("a", "yes", "c-a"),
        _finding("b", "yes", "c-b"),
        _finding("c", "inconclusive", "c-c", "Table 9"),
        _finding("d", "partly", "c-d"),
    )
    return [
        ModelFindings("generated", "paper.toml", tmp_path, tmp_path / "p.toml", generated),
        ModelFindings("calibrated", "sim.toml", tmp_path / "sim", tmp_path / "q.toml", calibrated),
    ]


def test_findings_are_matched_per_claim_and_counted_per_model(tmp_path):
    models = _models(tmp_path)
    table = rows(models)
    assert [(r.number, r.claim) for r in table] == [(1, "a"), (2, "b"), (3, "c"), (4, "d")]
    assert [r.changes for r in table] == [False, True, False, False]  # d: one model only
    assert table[3].per_model[0] is None and table[3].per_model[1].ours == "c-d"
    counts = verdict_counts(models, list(VERDICT_MARK))
    assert counts == {
        "yes": [1, 2],
        "partly": [0, 1],
        "inconclusive": [1, 1],
        "no": [1, 0],
        "all": [3, 4],
    }


def test_the_findings_section_puts_the_models_side_by_side(tmp_path):
    text = findings_section(_models(tmp_path), tmp_path)
    lines = text.splitlines()
    assert "| **yes** | 1 | 2 |" in lines and "| **no** | 1 | 0 |" in lines
    assert "| all | 3 | 4 |" in lines and not any(line.startswith("| n/a |") for line in lines)
    assert "1 of 4 findings change their verdict between the models:" in text
    assert "| 2 | Table 6 | b | **no**: g-b; why not: why | **yes**: c-b |" in lines
    assert "| 2 | Table 6 | b | paper 1 | g-b | **no** | c-b | **yes** | why |" in lines
    assert "| 4 | Table 6 | d | paper 1 | — | — | c-d | partly |  |" in lines
    assert "[sim/REPORT.md](sim/REPORT.md)" in text  # the compared report, relative to this


def test_a_model_not_compared_says_why_and_leaves_the_single_table(tmp_path):
    own, other = _models(tmp_path)
    other = dataclasses.replace(other, items=None, note="model calibrated not compared: because")
    text = findings_section([own, other], tmp_path)
    assert "3 findings: 1 yes, 1 inconclusive, 1 no." in text
    assert "\n\n*model calibrated not compared: because.*" in text
    assert "reproduced: calibrated" not in text


# -- the plans ----------------------------------------------------------------------------------
def test_the_calibrated_plan_is_the_shipped_plan_but_its_study():
    plan, other = load_plan(), load_plan(PLANS / "reproduction-paper-sim.toml")
    assert plan.model == "generated" and other.model == "calibrated"
    assert [(c.model, c.plan.name, str(c.out)) for c in plan.compare] == [
        ("calibrated", "reproduction-paper-sim.toml", "paper-sim")
    ]
    assert other.compare == () and other.study_path.name == "paper-sim.toml"
    assert plan_difference(plan, other) == ""
    changed = dataclasses.replace(other, runs=dataclasses.replace(other.runs, mc_seed=7))
    assert plan_difference(plan, changed) == "runs.mc_seed"


def _plan(tmp_path: Path, text: str, name: str = "plan.toml") -> Path:
    """An overlay of the shipped plan beside a copy of it (a plan extends a plan beside it)."""
    base = (PLANS / "reproduction.toml").read_text(encoding="utf-8")
    for path in ('"paper.toml"', '"robust.toml"', '"../gains/robust.json"',
                 '"../logs/sample_drop.csv"', '"reproduction-paper-sim.toml"'):  # fmt: skip
        base = base.replace(path, json.dumps(str((PLANS / path.strip('"')).resolve())))
    (tmp_path / "reproduction.toml").write_text(base, encoding="utf-8")
    path = tmp_path / name
    path.write_text(f'extends = "reproduction.toml"\n{text}', encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('compare = [{ model = "x", plan = "none.toml", out = "x" }]\n',
         "compare[0].plan: {tmp}/none.toml is not a file"),
        ('compare = [{ model = "x", plan = "plan.toml", out = "x" }]\n',
         "compare[0].plan names this plan itself"),
        ('model = "calibrated"\n', "compare: model 'calibrated' is named twice"),
        ('model = "a b"\n', "model must be a name of letters, digits"),
        ('compare = [{ model = "x", plan = "plan.toml" }]\n', "missing key compare[0].out"),
        ('compare = { x = 1 }\n', "compare must be an array of tables (plan, out, model)"),
        ("[full]\nmc_runs = 0\n", "full.mc_runs"),
    ],
)  # fmt: skip
def test_a_bad_comparison_is_one_sentence(tmp_path, text, message):
    with pytest.raises(PlanError) as info:
        load_plan(_plan(tmp_path, text))
    assert message.format(tmp=tmp_path) in str(info.value) and "\n" not in str(info.value)


def test_a_plan_extends_only_a_plan_beside_it(tmp_path):
    (tmp_path / "sub").mkdir()
    path = _plan(tmp_path, "")
    overlay = tmp_path / "sub" / "mine.toml"
    overlay.write_text('extends = "../reproduction.toml"\n', encoding="utf-8")
    with pytest.raises(PlanError, match=r"must name a plan file in the same folder"):
        load_plan(overlay)
    assert plan_difference(load_plan(path), load_plan()) == ""  # beside: the same files


def test_a_comparison_that_differs_in_more_than_its_study_is_refused_on_the_command_line(
    tmp_path,
):
    _plan(tmp_path, "compare = []\n[runs]\nmc_seed = 9\n", "other.toml")
    path = _plan(tmp_path, 'compare = [{ model = "x", plan = "other.toml", out = "x" }]\n')
    argv = ["study", "paper", "--quick", "--report-only", "--plan", str(path)]
    out = tmp_path / "out"
    out.mkdir()
    result = CliRunner().invoke(app, [*argv, "--out", str(out)])
    assert result.exit_code == 2
    sentence = " ".join(result.stderr.split())
    assert "differs from" in sentence and "in runs.mc_seed, not only in its study" in sentence


def _mark_done(plan, folder: Path, study: str | None = None) -> None:
    """Done markers of every sub-run of `plan` in study folder `folder`, those that fly the
    plan's study flown with `study` instead (None: the plan's)."""
    ctx = Context(plan, folder)
    for sub in sub_runs(plan):
        marker = {"format": DONE_FORMAT, **sub.identity(ctx)}
        if study is not None and marker["study"] == plan.study_path.name:
            marker["study"] = study
        (folder / RUNS_DIR / sub.name).mkdir(parents=True)
        (folder / RUNS_DIR / sub.name / DONE).write_text(json.dumps(marker))


def test_the_compared_folder_must_be_finished_and_flown_with_its_study(tmp_path):
    plan = load_plan(quick=True)
    other = load_plan(PLANS / "reproduction-paper-sim.toml", quick=True)
    (missing,) = compared_runs(plan, tmp_path)
    assert missing.run is None
    assert f"{tmp_path / 'paper-sim'} holds 0 of {len(sub_runs(other))} finished" in missing.note
    assert "pullup-jsb study paper --plan" in missing.note and "--quick" in missing.note
    _mark_done(other, tmp_path / "paper-sim")
    (found,) = compared_runs(plan, tmp_path)
    assert found.run is not None and found.note == ""
    assert len(found.run.markers) == len(sub_runs(other))
    wrong = tmp_path / "wrong"
    _mark_done(other, wrong / "paper-sim", "paper.toml")
    flown = "made with another plan (study 'paper.toml', not 'paper-sim.toml')"
    with pytest.raises(PlanError, match=re.escape(flown)):
        compared_runs(plan, wrong)
