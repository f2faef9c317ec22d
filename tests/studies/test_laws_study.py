"""`pullup-jsb study laws` on a tiny plan: every law tuned with the same seeds, the Monte Carlo
of each chosen gain set, a report whose statistics match an independent computation from the
sub-runs' own files, and a second run that skips every finished sub-run."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from harness.common.paths import data_dir
from harness.studies.framework import PlanError
from harness.studies.laws_report import write_laws_report
from harness.studies.laws_study import load_laws_plan, run_laws_study
from harness.tuning.job import HISTORY

PLAN = """
study = "{study}"
laws = ["variable-pid", "fixed-pid"]
strategy = "B"
priority = "paper"
[full]
seeds = [1, 2]
population = 6
generations = 2
mc_runs = 3
[quick]
seeds = [1]
population = 4
generations = 1
mc_runs = 1
[monte_carlo]
seed = {mc_seed}
noise = "awgn"
[findings]
alpha = 0.05
[shipped]
runs = 2
robust_study = "{robust}"
"""


def _plan(tmp_path, **change):
    values = {"study": data_dir() / "studies" / "paper.toml", "mc_seed": 7,
              "robust": data_dir() / "studies" / "robust.toml"} | change  # fmt: skip
    path = tmp_path / "laws.toml"
    path.write_text(PLAN.format(**values), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("laws")
    plan = load_laws_plan(_plan(tmp))
    study_run = run_laws_study(plan, tmp / "out", workers=1)
    return plan, study_run, write_laws_report(study_run)


def test_every_law_and_seed_is_tuned_and_its_gains_fly_the_monte_carlo(finished):
    plan, study_run, report = finished
    names = [f"tune-{law}-seed{s}" for s in (1, 2) for law in plan.laws]
    assert [n for n in study_run.markers if n.startswith("tune-")] == names
    for name in names:
        config = json.loads((study_run.folder(name) / "checkpoint.json").read_text())["config"]
        assert config["law"] == name.split("-seed")[0].removeprefix("tune-")
        assert (config["pop_size"], config["n_generations"]) == (6, 2)
        mc = name.replace("tune-", "mc-")
        passed = study_run.markers[name]["passed"]
        assert (mc in study_run.markers) == passed
        if passed:
            summary = json.loads((study_run.folder(mc) / "summary.json").read_text())
            assert summary["seed"] == 7 and summary["runs"] == 3
            assert summary["law"] == config["law"]
    assert "## Answer" in report.read_text(encoding="utf-8")


def test_the_reports_statistics_recomputed_from_the_sub_runs(finished):
    _, study_run, _ = finished
    out = study_run.out
    seeds = pd.read_csv(out / "seeds.csv")
    for row in seeds.itertuples():  # the final Ps means, from history.csv by hand
        history = pd.read_csv(study_run.folder(f"tune-{row.law}-seed{row.seed}") / HISTORY)
        last = history[history["generation"] == 1]
        ps = last[(last["ps_position"] >= 0) & (last["rp"] < 100.0)]
        expected = ps["hd_max_m"].mean() if len(ps) else np.nan
        assert row.ps_hd_max_m == pytest.approx(expected, nan_ok=True)
    final = pd.read_csv(out / "final_ps.csv")
    share = final[final["quantity"] == "rp = 1 share of the final Ps"].iloc[0]
    a = seeds.loc[seeds["law"] == "variable-pid", "ps_rp1_share"]
    b = seeds.loc[seeds["law"] == "fixed-pid", "ps_rp1_share"]
    if a.std() > 0 or b.std() > 0:
        expected = stats.ttest_ind(b, a, equal_var=False).pvalue
        assert share["p_fixed-pid"] == pytest.approx(expected)
    success = pd.read_csv(out / "mc_success.csv")
    for row in success[success["seed"] == "pooled"].itertuples():
        samples = [
            pd.read_csv(study_run.folder(f"mc-{row.law}-seed{s}") / "samples.csv")
            for s in (1, 2)
            if f"mc-{row.law}-seed{s}" in study_run.markers
        ]
        flown = pd.concat(samples)
        assert (row.successes, row.runs) == (int(flown["success"].sum()), len(flown))
        assert row.wilson_low <= row.rate <= row.wilson_high


def test_a_second_run_skips_every_finished_sub_run(finished):
    plan, study_run, _ = finished
    again = run_laws_study(plan, study_run.out, workers=1)
    assert sorted(again.skipped) == sorted(study_run.markers)


def test_plan_errors_name_their_key(tmp_path):
    with pytest.raises(PlanError, match=r"monte_carlo\.seed 1 is a tuning seed"):
        load_laws_plan(_plan(tmp_path, mc_seed=1))
    path = _plan(tmp_path)
    path.write_text(path.read_text().replace('"fixed-pid"]', '"lqr"]'))
    with pytest.raises(PlanError, match=r"laws\[1\] = 'lqr' must be one of variable-pid"):
        load_laws_plan(path)


def test_the_gains_figure_and_schedules_take_any_laws_genes(study):
    """A seeds table of three laws, one of them without kp/kd (INDI): the schedule table lists
    only the scheduled law, its lowest Kp·K(V) where Eq. 11 puts it (V = Kb inside the flown
    speeds), and the figure draws the two PIDs (three panels: Kp, Ki, Kd)."""
    from harness.studies.laws_report import gain_curves, gain_figure, schedule_rows

    pid = {"gain_kp": 0.05, "gain_ki": 0.002, "gain_kd": 0.01}
    seeds = pd.DataFrame([
        {"law": "variable-pid", "seed": 1, **pid, "gain_ka": 0.01, "gain_kb": 35.0, "gain_kc": 1.5},
        {"law": "fixed-pid", "seed": 1, **pid},
        {"law": "indi", "seed": 1, "gain_k_theta": 4.0, "gain_k_q": 20.0, "gain_q_max": 20.0},
    ])  # fmt: skip
    curves = gain_curves(seeds, study, (25.0, 45.0))
    rows = schedule_rows(curves)
    assert [(r["law"], r["gain"]) for r in rows] == [
        ("variable-pid", "Kp·k (deg elevator per deg)")
    ]
    assert rows[0]["v_min"] == pytest.approx(35.0, abs=0.2)
    assert rows[0]["k_min"] == pytest.approx(0.05 * 1.5)
    assert rows[0]["at_lo"] == pytest.approx((0.01 * 10.0**2 + 1.5) / 1.5)
    figure = gain_figure(curves, ("variable-pid", "fixed-pid", "indi"))
    assert len(figure.axes) == 3
    assert [len(ax.lines) for ax in figure.axes] == [2, 2, 2]
    v = figure.axes[0].lines[0].get_xdata()  # the figure reaches below and above the flown
    assert (v[0], v[-1]) == pytest.approx((0.6 * 25.0, 1.15 * 45.0))
    indi = gain_curves(seeds[seeds["law"] == "indi"], study, (25.0, 45.0))
    assert gain_figure(indi, ("indi",)) is None


def test_a_tuning_run_without_a_feasible_individual_is_named_not_counted():
    """A run whose final Ps is empty gives no rp = 1 share (NaN, not 0: it would pull its law's
    mean down) and one line of the answer naming it."""
    from harness.studies.laws_report import _infeasible_lines, compare_table

    seeds = pd.DataFrame([
        {"law": "variable-pid", "seed": 1, "n_ps_passed": 20, "ps_rp1_share": 0.5},
        {"law": "variable-pid", "seed": 2, "n_ps_passed": 20, "ps_rp1_share": 0.3},
        {"law": "protected-pid", "seed": 1, "n_ps_passed": 0, "ps_rp1_share": np.nan},
        {"law": "protected-pid", "seed": 2, "n_ps_passed": 20, "ps_rp1_share": 0.6},
    ])  # fmt: skip
    (line,) = _infeasible_lines(seeds)
    assert line.startswith("- protected-pid seed 1: no individual")
    table = compare_table(
        seeds, {"ps_rp1_share": "rp = 1 share"}, ("variable-pid", "protected-pid")
    )
    assert table.loc[0, "protected-pid_mean"] == 0.6 and table.loc[0, "protected-pid_n"] == 1
