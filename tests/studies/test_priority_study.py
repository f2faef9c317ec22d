"""The priority study: plan validation, readings written as study files, the statistics of
its report against hand calculations."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pandas as pd
import pytest

from harness.common.stats import Difference, combine, welch
from harness.common.stats import difference_verdict as verdict
from harness.config.study import load_study, resolved_toml
from harness.studies.priority_report import hypervolume
from harness.studies.priority_study import (
    PlanError,
    convergence_runs,
    default_priority_plan_path,
    load_priority_plan,
    sub_runs,
    variant_runs,
)


def test_the_shipped_plan_runs_every_reading_and_variant_over_five_seeds():
    plan = load_priority_plan()
    assert len(plan.sizes.seeds) >= 5
    assert len(convergence_runs(plan)) == 6 * len(plan.sizes.seeds)
    assert len(variant_runs(plan)) == 2 * 5 * len(plan.sizes.seeds)  # C-F + control
    names = [r.name for r in sub_runs(plan)]
    assert len(set(names)) == len(names) == 80
    assert plan.study.objectives.priorities[plan.control][1:] == (10.0,) * 4


def test_a_reading_becomes_a_study_file_with_its_keys(tmp_path: Path):
    """The reading's study, written as the resolved TOML a sub-run keeps: its three [ga] keys
    set, every other value the plan's study."""
    plan = load_priority_plan()
    reading = plan.readings["B-survival-constrained"]
    path = tmp_path / "study.toml"
    path.write_text(resolved_toml(reading.study(plan.study)))
    study = load_study(path)
    ga = study.ga
    assert (ga.fc_role, ga.segments, ga.failed_dominance) == ("survival", "range", "constrained")
    assert replace(study, ga=plan.study.ga, source="") == replace(plan.study, source="")


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ('variant_readings = ["B-survival", "B-parents"]', 'variant_readings = ["B-x"]', "B-x"),
        ('control = "equal"', 'control = "none"', "none"),
        ("alpha = 0.05", "alpha = 5", "findings.alpha"),
        ('fc_role = "survival", segments', 'fc_role = "elites", segments', "fc_role"),
    ],
)
def test_a_bad_plan_names_its_key(tmp_path: Path, old: str, new: str, message: str):
    text = default_priority_plan_path().read_text(encoding="utf-8")
    assert old in text
    plan_dir = default_priority_plan_path().parent
    path = plan_dir / f"_test_{tmp_path.name}.toml"  # beside the study it names
    try:
        path.write_text(text.replace(old, new, 1), encoding="utf-8")
        with pytest.raises(PlanError, match=message):
            load_priority_plan(path)
    finally:
        path.unlink(missing_ok=True)


def test_welch_against_a_hand_calculation():
    # a = 1, 2, 3 (mean 2, var 1); b = 4, 5, 6 (mean 5, var 1): t = −3 / sqrt(2/3) = −3.674,
    # Welch df = 4, two-sided p = 0.0213
    d = welch([1, 2, 3], [4, 5, 6], ("a", "b"))
    assert d.diff == -3.0 and d.t == pytest.approx(-3.6742, abs=1e-4)
    assert d.p == pytest.approx(0.02131, abs=1e-4)
    assert verdict(d, lower=True, alpha=0.05) == "yes"
    assert verdict(d, lower=False, alpha=0.05) == "no"
    assert verdict(d, lower=True, alpha=0.01) == "inconclusive"
    assert verdict(welch([1], [4, 5], ("a", "b")), True, 0.05) == "n/a"
    assert combine(["yes", "yes"]) == "yes" and combine(["yes", "no"]) == "no"
    assert combine(["yes", "inconclusive"]) == "inconclusive"
    assert "Welch t -3.67, p 0.021" in d.text()
    assert isinstance(d, Difference)


def test_hypervolume_of_one_robust_member_by_hand():
    limits = (40.0, 60.0, 200.0, 10.0)
    ps = pd.DataFrame(
        {
            "rp": [1.0, 1.5],
            "az_max_mps2": [20.0, 1.0],
            "vi_max_mps": [30.0, 1.0],
            "hd_max_m": [100.0, 1.0],
            "alpha_max_deg": [5.0, 0.1],
        }
    )
    # only the rp = 1 member counts: (0.5, 0.5, 0.5, 0.5) against the reference point 1
    assert hypervolume(ps, limits) == pytest.approx(0.5**4)
    assert hypervolume(ps[ps["rp"] > 1], limits) == 0.0
