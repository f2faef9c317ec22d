"""`pullup-jsb study laws --shipped` on a tiny plan: each law's shipped gains fly the same
Monte Carlo samples on the study they were tuned on; REPORT.md carries each set's success with
its Wilson interval, the pairwise Fisher test, the Table 2 extremes and where each law loses;
a missing gains file is reported, a second run skips the finished sets."""

from __future__ import annotations

import json
import math

import pandas as pd
import pytest
from scipy import stats

from harness.common.paths import data_dir
from harness.common.stats import wilson_interval
from harness.config.gains import PitchGains, save_gains
from harness.studies import laws_shipped
from harness.studies.laws_shipped import run_shipped_study
from harness.studies.laws_shipped_report import write_shipped_report
from harness.studies.laws_study import load_laws_plan
from tests.studies.test_laws_study import _plan

FIXED = PitchGains.of("fixed-pid", {"kp": 0.044, "ki": 0.009, "kd": 0.02})


@pytest.fixture(scope="module")
def shipped(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("shipped")
    gains = tmp / "gains"
    gains.mkdir()
    shipped_files = {
        ("variable-pid", "paper"): data_dir() / "gains" / "default.json",
        ("variable-pid", "robust"): data_dir() / "gains" / "robust.json",
    }
    save_gains(FIXED, gains / "fixed-pid.json")
    shipped_files[("fixed-pid", "paper")] = gains / "fixed-pid.json"
    mp = pytest.MonkeyPatch()
    mp.setattr(
        laws_shipped, "shipped_gains_path",
        lambda law, variant: shipped_files.get((law, variant), gains / "none.json"),
    )  # fmt: skip
    plan = load_laws_plan(_plan(tmp))
    first = run_shipped_study(plan, tmp / "out", workers=1)
    report = write_shipped_report(first)
    again = run_shipped_study(plan, tmp / "out", workers=1)
    yield plan, first, again, report
    mp.undo()


def test_every_set_with_gains_flies_and_a_missing_one_is_named(shipped):
    _, first, again, _ = shipped
    assert sorted(first.markers) == ["mc-fixed-pid-paper", "mc-variable-pid-paper",
                                     "mc-variable-pid-robust"]  # fmt: skip
    assert first.no_gains == ["mc-fixed-pid-robust"] and not first.missing
    assert sorted(again.skipped) == sorted(first.markers)  # finished: skipped


def test_the_report_s_numbers_are_the_samples(shipped):
    plan, first, _, report = shipped
    text = report.read_text()
    tables = {}
    for name in first.markers:
        frame = pd.read_csv(first.folder(name) / "samples.csv")
        assert len(frame) == plan.shipped_runs
        k = int(frame["success"].sum())
        low, high = wilson_interval(k, len(frame))
        assert f"{k}/{len(frame)} = {k / len(frame):.1%}" in text
        assert f"{low:.1%}–{high:.1%}" in text
        tables[name] = (k, len(frame))
    (ka, na), (kb, nb) = tables["mc-variable-pid-paper"], tables["mc-fixed-pid-paper"]
    p = stats.fisher_exact([[ka, na - ka], [kb, nb - kb]]).pvalue
    fisher = pd.read_csv(report.parent / "mc_fisher.csv")
    assert fisher["fisher_p"].iloc[0] == pytest.approx(p)
    assert "Not flown (no shipped gains file): mc-fixed-pid-robust." in text
    assert (report.parent / "success_map_variable-pid-robust.png").is_file()
    summary = json.loads((first.folder("mc-variable-pid-paper") / "summary.json").read_text())
    best = {e["metric"]: e["value"] for e in summary["extremes_successful"]}
    if best:
        assert f"{best['hd_max_m']:.2f}" in text
    assert not math.isnan(pd.read_csv(report.parent / "mc_success.csv")["rate"].iloc[0])


@pytest.mark.slow  # a whole study (the shipped laws' Monte Carlo, law and policy)
def test_a_policy_flies_beside_the_laws_on_their_samples(tmp_path, monkeypatch):
    """`--shipped --policy`: the paper's PID written as a policy (examples/pid_policy.py) flies
    the paper variant's samples exactly as the law does; the report names it."""
    from pathlib import Path

    policy = f"{Path(__file__).resolve().parents[2] / 'examples' / 'pid_policy.py'}:policy"
    default = data_dir() / "gains" / "default.json"
    monkeypatch.setattr(
        laws_shipped, "shipped_gains_path",
        lambda law, variant: default if (law, variant) == ("variable-pid", "paper")
        else tmp_path / "none.json",
    )  # fmt: skip
    plan = load_laws_plan(_plan(tmp_path))
    run = run_shipped_study(plan, tmp_path / "out", workers=1, policy=policy)
    assert sorted(run.markers) == ["mc-policy-paper", "mc-variable-pid-paper"]
    law, pol = (pd.read_csv(run.folder(n) / "samples.csv") for n in sorted(run.markers)[::-1])
    assert law.equals(pol)
    text = write_shipped_report(run).read_text(encoding="utf-8")
    assert "**policy**" in text and f"policy {policy}" in text
