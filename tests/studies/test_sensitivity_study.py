"""`pullup-jsb study sensitivity`: the shipped plan loads (every set's study and gains), a quick
study of one set runs through the framework (also where a kill before the set's first batch
left its folder) (its sub-run is the `sensitivity` command's
folder, with its done marker), its report regenerates identically with --report-only, and a
bad plan is one sentence."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from harness.cli import app
from harness.common.files import MARKER
from harness.common.paths import data_dir
from harness.studies.framework import PlanError
from harness.studies.sensitivity_report import _output_table
from harness.studies.sensitivity_study import load_sensitivity_plan

pytest.importorskip("SALib")
runner = CliRunner()
STUDIES = data_dir() / "studies"


def test_the_shipped_plan_names_four_sets_on_their_studies():
    plan = load_sensitivity_plan()
    assert [s.name for s in plan.sets] == ["paper", "robust", "protected-pid-robust", "paper-sim"]
    assert plan.method == "sobol" and plan.n == 1024
    assert load_sensitivity_plan(quick=True).n == 16
    assert {s.study.name for s in plan.sets} == {"paper.toml", "robust.toml", "paper-sim.toml"}


def _plan(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "plan.toml"
    path.write_text(
        'method = "sobol"\nseed = 0\nnoise = "awgn"\n[full]\nn = 16\n[quick]\nn = 16\n'
        f'[sets.paper]\nstudy = "{STUDIES / "paper.toml"}"\n{body}'
    )
    return path


@pytest.mark.slow  # a whole study
def test_a_quick_study_runs_and_reports_again_identically(tmp_path):
    plan, out = _plan(tmp_path, ""), tmp_path / "study"
    options = ["study", "sensitivity", "--plan", str(plan), "--out", str(out), "--workers", "2"]
    killed = out / "runs" / "sobol-paper"  # a study killed before the set's first batch
    killed.mkdir(parents=True)
    (out / MARKER).write_text('{"command": "study sensitivity"}')
    (killed / MARKER).write_text('{"command": "sensitivity"}')
    result = runner.invoke(app, options)
    assert result.exit_code == 0, result.output + result.stderr
    folder = out / "runs" / "sobol-paper"
    assert (folder / "done.json").exists() and (folder / "indices.csv").exists()
    report = (out / "REPORT.md").read_text()
    assert "## paper" in report and "**α_max (°)**" in report and "pullup-jsb sensitivity" in report
    assert f"/{16 * 2} = " in report  # success over the 2N independent rows
    again = runner.invoke(app, [*options, "--report-only"])
    assert again.exit_code == 0 and (out / "REPORT.md").read_text() == report
    assert "1 sub-runs already finished, 0 run now" in again.output


@pytest.mark.parametrize(
    ("body", "says"),
    [('size = 3\n', "sets.paper takes study, gains and law"),
     ('gains = "nowhere.json"\n', "sets.paper.gains")],
)  # fmt: skip
def test_a_bad_plan_is_one_sentence(tmp_path, body, says):
    with pytest.raises(PlanError, match=says):
        load_sensitivity_plan(_plan(tmp_path, body))


def test_the_interaction_share_stays_within_0_and_100_percent():
    """ΣS1 is an estimate: below 0 (a rare, nearly constant output) it is scatter, and the
    share of interaction is all of the variance, not more."""
    rows = pd.DataFrame({"parameter": ["wind_mps", "wind_from"], "S1": [0.03, -0.16],
                         "S1_conf": [0.08, 0.06], "ST": [0.54, 0.44], "ST_conf": [0.1, 0.1],
                         "ks": [0.66, 0.07], "note": [None, None]})  # fmt: skip
    head = _output_table(rows, "success")[0]
    assert "ΣS1 = -0.13 (below 0 by the estimator's scatter), so 100% of the variance" in head
    rows["S1"] = [0.5, 0.2]
    assert "ΣS1 = 0.70, so 30% of the variance" in _output_table(rows, "success")[0]
