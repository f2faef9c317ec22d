"""`pullup-jsb study paper`: the quick plan end to end, resume, the plan file, the findings."""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from harness.cli import app
from harness.common.paths import data_dir
from harness.common.stats import Value, extreme, groups_lower, lower
from harness.runs.replay import bias_pct
from harness.runs.tasks import METRIC_NAMES
from harness.studies.findings import close, findings
from harness.studies.framework import DONE, RUNS_DIR, PlanError
from harness.studies.markdown import table9_overview
from harness.studies.report import REPORT, write_report
from harness.studies.reproduction import (
    Context,
    Tables,
    load_plan,
    paper_table10,
    run_study,
    stable_generation,
    sub_runs,
)


# -- the quick plan end to end ------------------------------------------------------------------
@pytest.fixture(scope="module")
def quick_out(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The quick study, run once through the CLI."""
    out = tmp_path_factory.mktemp("study") / "reproduction"
    result = CliRunner().invoke(
        app, ["study", "paper", "--quick", "--workers", "2", "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    return out


def test_quick_study_writes_tables_figures_and_report(quick_out: Path):
    text = (quick_out / REPORT).read_text(encoding="utf-8")
    for heading in (
        "## Findings",
        "## Table 6",
        "## Table 8",
        "## Table 5",
        "## Table 9",
        "## Table 10",
        "## Commands, seeds and wall time",
    ):
        assert heading in text
    assert "QUICK PLAN" in text and "Wall time of the whole study" in text
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert len(links) >= 10
    for link in links:  # relative links to PNGs next to the report
        assert not link.startswith("/") and (quick_out / link).is_file(), link
    for name in (
        "table5.csv",
        "table6.csv",
        "table8.csv",
        "table9_awgn.csv",
        "table9_mems.csv",
        "table9_snr-measured.csv",
        "table9_robust-awgn.csv",
        "table9_robust-mems.csv",
        "table10_closed.csv",
        "table10_open.csv",
        "findings.csv",
        "convergence.csv",
    ):
        assert (quick_out / name).is_file(), name
    table6 = pd.read_csv(quick_out / "table6.csv")
    assert set(table6["strategy"]) == {"A", "B"} and set(table6["metric"]) == set(METRIC_NAMES)
    verdicts = set(pd.read_csv(quick_out / "findings.csv", keep_default_na=False)["verdict"])
    assert verdicts <= {"yes", "partly", "inconclusive", "no", "n/a", "n/a (synthetic log)"}
    text = (quick_out / REPORT).read_text(encoding="utf-8")
    assert "nan s" not in text and "×nan" not in text
    assert "differ beyond the scatter" not in text


def test_every_sub_run_has_its_folder_and_marker(quick_out: Path):
    plan = load_plan(quick=True)
    names = [run.name for run in sub_runs(plan)]
    # A, B; C-F; Monte Carlo awgn, mems, snr-measured, robust gains awgn, mems; replay x2
    assert len(names) == 2 + 4 + 3 + 2 + 2
    for name in names:
        assert (quick_out / RUNS_DIR / name / DONE).is_file(), name


def test_resume_skips_finished_sub_runs(quick_out: Path):
    plan = load_plan(quick=True)
    markers = {p: p.stat().st_mtime_ns for p in (quick_out / RUNS_DIR).glob(f"*/{DONE}")}
    history = quick_out / RUNS_DIR / "tune-B-F-seed1" / "history.csv"
    before = history.read_bytes()
    again = run_study(plan, quick_out, workers=1)
    assert again.skipped == [run.name for run in sub_runs(plan)]
    assert {p: p.stat().st_mtime_ns for p in markers} == markers
    # a tuning run without its marker (killed after its last checkpoint) resumes, flies
    # nothing new and gives the same history; the others are still skipped
    (history.parent / DONE).unlink()
    third = run_study(plan, quick_out, workers=1)
    assert "tune-B-F-seed1" not in third.skipped and len(third.skipped) == len(markers) - 1
    assert history.read_bytes() == before
    assert write_report(third).is_file()


def test_a_folder_of_another_plan_is_refused(quick_out: Path):
    plan = load_plan(quick=True)
    sizes = dataclasses.replace(plan.sizes, generations=6)
    # without its comparison, whose plan would differ first (test_comparison.py)
    bigger = dataclasses.replace(plan, sizes=sizes, compare=())
    with pytest.raises(PlanError, match="another plan"):
        run_study(bigger, quick_out, workers=1)


def _identities(plan_path: Path) -> list[dict]:
    plan = load_plan(plan_path)
    ctx = Context(plan, Path("out"))
    return [sub.identity(ctx) for sub in sub_runs(plan)]


def _texts(value: object) -> list[str]:
    if isinstance(value, dict):
        return [t for v in value.values() for t in _texts(v)]
    return [value] if isinstance(value, str) else []


def test_sub_run_identities_name_files_from_the_plan(tmp_path: Path, monkeypatch):
    """Every sub-run's identity is the same for the plan given by an absolute or a relative
    path and for a moved checkout (a copy of data/), records the files as the plan names them
    (the robust Monte Carlo its own study and gains), and holds no absolute path."""
    import shutil

    shipped = _identities(data_dir() / "studies" / "reproduction.toml")
    monkeypatch.chdir(data_dir().parent)
    assert _identities(Path("data/studies/reproduction.toml")) == shipped
    shutil.copytree(data_dir(), tmp_path / "moved" / "data")
    assert _identities(tmp_path / "moved/data/studies/reproduction.toml") == shipped
    robust = next(i for i in shipped if i["name"] == "monte-carlo-robust-awgn")
    assert (robust["study"], robust["config"]["gains"]) == ("robust.toml", "../gains/robust.json")
    replay = next(i for i in shipped if i["name"] == "replay-closed")
    assert (replay["study"], replay["config"]["log"]) == ("paper.toml", "../logs/sample_drop.csv")
    assert not [t for i in shipped for t in _texts(i) if Path(t).is_absolute()]


# -- the plan file ------------------------------------------------------------------------------
def test_the_shipped_plan_is_paper_scale():
    plan = load_plan()
    assert len(plan.sizes.seeds) >= 3 and plan.sizes.mc_runs == 100
    assert plan.sizes.population == plan.study.ga.population == 40
    assert plan.sizes.generations == plan.study.ga.generations == 90
    assert plan.runs.variants == ("C", "D", "E", "F")
    assert load_plan(seeds=3).sizes.seeds == (1, 2, 3)


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("mc_runs = 100", "mc_runs = 100\nextra = 1", "unknown key full.extra"),
        ("mc_runs = 100", "mc_runs = 0", "full.mc_runs"),
        ('variant_strategy = "B"', 'variant_strategy = "Z"', "runs.variant_strategy"),
        ('variants = ["C", "D", "E", "F"]', 'variants = ["C", "X"]', "X is not in the study"),
        ("A_mean = [29.217, 41.885, 116.504, 4.052]", "A_mean = [29.217]", "needs 4 values"),
        ("seeds = [1, 2, 3, 4, 5]", "seeds = [1, 1]", "lists a value twice"),
        ("population = 40", 'population = "40"', "full.population must be an integer, not '40'"),
        ("mc_seed = 0", "mc_seed = -1", "runs.mc_seed = -1 must be >= 0"),
        ('mc_gains = "tuned"', 'mc_gains = "best"', "runs.mc_gains = 'best' must be one of"),
        ("alpha = 0.05", "alpha = 1.5", "findings.alpha = 1.5 must be <= 1.0"),
    ],
)
def test_a_bad_plan_names_its_key(tmp_path: Path, old: str, new: str, message: str):
    plan = load_plan()
    text = plan.source.read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / "plan.toml"
    text = text.replace(old, new, 1).replace(
        'study = "paper.toml"', f'study = "{plan.study_path.as_posix()}"'
    )
    text = text.replace('replay_log = "../logs/', f'replay_log = "{plan.source.parent}/../logs/')
    text = text.replace('"../gains/robust.json"', f'"{plan.source.parent}/../gains/robust.json"')
    text = text.replace('"robust.toml"', f'"{plan.source.parent}/robust.toml"')
    text = text.replace('"reproduction-', f'"{plan.source.parent}/reproduction-')
    path.write_text(text, encoding="utf-8")
    with pytest.raises(PlanError, match=re.escape(message)):
        load_plan(path)


# -- the findings logic -------------------------------------------------------------------------
def test_verdict_rules():
    alpha = 0.05
    apart = Value(1.0, 0.1, 5), Value(2.0, 0.1, 5)
    assert lower(*apart, alpha) == "yes" and lower(apart[1], apart[0], alpha) == "no"
    assert lower(Value(1.0, 0.8, 5), Value(1.5, 0.2, 5), alpha) == "inconclusive"  # < sd
    assert lower(Value(1.0, 0.4, 3), Value(1.5, 0.4, 3), alpha) == "inconclusive"  # p 0.2
    assert lower(Value(1.0), Value(2.0), alpha) == "inconclusive"  # one seed: no scatter
    assert lower(Value(math.nan), Value(1.0), alpha) == "n/a"
    crit = load_plan().criteria
    assert close(105.0, 100.0, crit) == "yes"
    assert close(120.0, 100.0, crit) == "partly"
    assert close(200.0, 100.0, crit) == "no"
    assert close(105.0, 100.0, crit, sd=4.0) == "yes"  # 5 % and 1.25 sd
    assert close(107.0, 100.0, crit, sd=1.6) == "partly"  # 7 % but 4.4 sd: finding 9's case
    assert close(118.0, 100.0, crit, sd=2.4) == "no"  # 18 % and 7.5 sd: finding 8's case
    values = {"C": Value(3.0, 0.1, 5), "D": Value(1.0, 0.1, 5), "E": Value(2.0, 0.1, 5)}
    assert extreme(values, "D", True, alpha) == "yes"
    assert extreme(values, "C", False, alpha) == "yes"
    assert extreme(values, "E", True, alpha) == "no"
    wide = {"C": Value(1.0, 0.5, 5), "D": Value(1.2, 0.5, 5), "E": Value(3.0, 0.5, 5)}
    assert extreme(wide, "C", True, alpha) == "partly"  # beats E, not D
    assert extreme({"C": Value(1.0, 0.1, 5), "D": Value(1.0, 0.1, 5)}, "C", True, alpha) == (
        "inconclusive"
    )  # a tie
    assert groups_lower(values, ["D", "E"], ["C"], alpha) == "yes"
    mixed = {k: Value(m, 0.1, 5) for k, m in {"C": 1, "F": 4, "D": 3, "E": 3}.items()}
    assert groups_lower(mixed, ["C", "F"], ["D", "E"], alpha) == "no"  # F above D and E
    assert groups_lower(values, ["C"], ["D", "E"], alpha) == "no"
    loose = {"C": Value(1.0, 5.0, 5), "D": Value(2.0, 5.0, 5)}
    assert groups_lower(loose, ["C"], ["D"], alpha) == "inconclusive"


def _aggregated(
    group: str, stats: tuple[str, ...], values: dict[str, dict[str, tuple]], sd: float
) -> pd.DataFrame:
    """An aggregated Table 6/8 frame with ours = the given values (and the paper's too)."""
    rows = [
        {
            group: key,
            "statistic": stat,
            "metric": metric,
            "ours_mean": v[stat][i],
            "ours_sd": sd,
            "n_seeds": 3,
            "paper": v[stat][i],
        }
        for key, v in values.items()
        for stat in stats
        for i, metric in enumerate(METRIC_NAMES)
    ]
    return pd.DataFrame(rows)


N_SEEDS = 3


def paper_tables(sd: float = 0.0, swap_ab: bool = False) -> Tables:
    """Hand-made tables whose 'ours' are the paper's own numbers, over N_SEEDS seeds; with
    `swap_ab` every Strategy A number is B's and vice versa."""
    paper = load_plan().paper
    t6, t8, t5, t10 = (paper[k] for k in ("table6", "table8", "table5", "table10"))
    ab = {s: {"mean": t6[f"{s}_mean"], "min": t6[f"{s}_min"]} for s in "AB"}
    per_strategy = {
        "A": {"n_ps_distinct": 1, "final_rp1_share": 0.9, "stable_generation": 27},
        "B": {"n_ps_distinct": 18, "final_rp1_share": 0.8, "stable_generation": 62},
    }
    if swap_ab:
        ab = {"A": ab["B"], "B": ab["A"]}
        per_strategy = {"A": per_strategy["B"], "B": per_strategy["A"]}
    seeds = pd.DataFrame(
        [
            {"strategy": s, "seed": seed, "n_ps": 20, **per_strategy[s]}
            for s in "AB"
            for seed in range(1, N_SEEDS + 1)
        ]
    )
    convergence = pd.DataFrame(
        [
            {
                "strategy": s,
                "ours_mean": per_strategy[s]["stable_generation"],
                "ours_sd": sd,
                "never": 0,
                "n_seeds": N_SEEDS,
                "per_seed": str(per_strategy[s]["stable_generation"]),
                "paper": g,
            }
            for s, g in (("A", 27), ("B", 62))
        ]
    )
    variants = {v: {"mean": t8[f"{v}_mean"], "range": t8[f"{v}_range"]} for v in "CDEF"}
    table5 = pd.DataFrame(
        [{"step": k, "ours_mean_s": v, "ours_sd_s": 0.0, "paper_s": v} for k, v in t5.items()]
    )
    mc = load_plan().study.monte_carlo.paper
    table9 = pd.DataFrame(
        [
            {
                "metric": m,
                "max_all": getattr(mc, m),
                "max_successful": getattr(mc, m),
                "run_all": 0,
                "paper": getattr(mc, m),
            }
            for m in METRIC_NAMES
        ]
        + [
            {
                "metric": "success_rate",
                "max_all": 1.0,
                "run_all": 100,
                "paper": 1.0,
                "runs": 100,
                "rate_low": 0.963,
                "rate_high": 1.0,
            }
        ]
    )
    ref = paper_table10(t10)
    sim_log = {k: (s, g) for k, (s, g, _) in ref.items()}
    sim_log["hd_max_m"] = (150.0, 150.0 * (1 + t10["hd_bias_pct"] / 100))
    sim_log["t_pullup_s"] = (2.7, 1.0)
    table10 = pd.DataFrame(
        [
            {
                "metric": k,
                "sim": s,
                "log": g,
                "bias_pct": bias_pct(s, g),
                "paper_sim": ref[k][0],
                "paper_log": ref[k][1],
                "paper_bias_pct": ref[k][2],
            }
            for k, (s, g) in sim_log.items()
        ]
    )
    return Tables(
        seeds,
        _aggregated("strategy", ("mean", "min"), ab, sd),
        convergence,
        pd.DataFrame(),
        _aggregated("priority", ("mean", "range"), variants, sd),
        table5,
        {"awgn": table9, "snr-measured": table9, "mems": table9},
        {"closed": table10},
        {},
    )


def test_the_papers_own_tables_reproduce_every_finding():
    items = findings(paper_tables(), load_plan().criteria)
    assert len(items) >= 25
    assert [f.claim for f in items if f.verdict != "yes"] == []


def _a_against_b(items) -> dict[str, str]:
    """The findings that compare Strategy B with A: Table 6 directions and Fig. 7."""
    return {f.claim: f.verdict for f in items if f.claim.startswith("B ")}


@pytest.mark.parametrize("sd", [0.0, 0.01])
def test_swapping_a_and_b_flips_the_verdicts(sd: float):
    crit = load_plan().criteria
    normal = _a_against_b(findings(paper_tables(sd), crit))
    swapped = findings(paper_tables(sd, swap_ab=True), crit)
    flipped = _a_against_b(swapped)
    directions = list(normal)  # 4 directions of Table 6, convergence and final share (Fig. 7)
    assert len(directions) == 6 and all(normal[c] == "yes" for c in directions)
    assert all(flipped[c] == "no" for c in directions), flipped
    reasons = [f.reason for f in swapped if f.claim in directions]
    assert all("the opposite order beyond the seed scatter" in r for r in reasons)


def test_directions_inside_the_scatter_are_inconclusive():
    items = findings(paper_tables(sd=50.0), load_plan().criteria)
    by_claim = {f.claim: f for f in items}
    for claim in (
        "B ends with a lower α_max (°) than A (final Ps mean)",
        "D gives the lowest V_I,max",
        "C and F: larger H_d,max than D and E",
    ):
        assert by_claim[claim].verdict == "inconclusive"
        assert "seed sd" in by_claim[claim].reason and "Welch p" in by_claim[claim].reason


def test_shuffled_variants_give_no_yes():
    """The committed Table 8 seeds with their variant labels shuffled across seeds: no label
    carries information, so no variant finding may be `yes`."""
    from harness.studies.reproduction import aggregate

    seeds = pd.read_csv(Path(__file__).parents[2] / "docs" / "reproduction" / "table8_seeds.csv")
    plan = load_plan()
    rng = np.random.default_rng(0)
    for _ in range(10):
        shuffled = seeds.assign(priority=rng.permutation(seeds["priority"].to_numpy()))
        t = dataclasses.replace(
            paper_tables(),
            variant_seeds=shuffled,
            table8=aggregate(shuffled, "priority", ("mean", "range"), plan.paper["table8"]),
        )
        verdicts = [f.verdict for f in findings(t, plan.criteria) if f.section == "Table 8"]
        assert len(verdicts) == 7 and "yes" not in verdicts


def test_a_synthetic_log_gives_no_direction():
    items = findings(paper_tables(), load_plan().criteria, synthetic_log=True)
    replay = [f for f in items if f.section.startswith("Table 10")]
    assert len(replay) == 7 and all(f.verdict == "n/a (synthetic log)" for f in replay)
    assert all("log − sim" in f.reason for f in replay)


def test_every_reason_states_numbers():
    items = findings(paper_tables(sd=50.0, swap_ab=True), load_plan().criteria)
    assert any(f.reason for f in items)
    assert all(any(ch.isdigit() for ch in f.reason) for f in items if f.reason)


def _mc_samples(failed_entry_ias: float) -> pd.DataFrame:
    """Four Monte Carlo samples: sample 2 fails after entering stage 3 slowly."""
    return pd.DataFrame(
        {
            "index": [0, 1, 2, 3],
            "success": [True, True, False, True],
            "pullup_ias_mps": [20.0, 24.0, failed_entry_ias, 30.0],
            "pullup_alpha_deg": [2.0, 3.0, 15.0, 1.0],
            "az_max_mps2": [30.0, 31.0, 45.0, 29.0],
            "vi_max_mps": [40.0, 41.0, 38.0, 42.0],
            "hd_max_m": [120.0, 130.0, 200.0, 125.0],
            "alpha_max_deg": [6.0, 8.5, 20.0, 5.0],
        }
    )


def _mc_tables(samples: pd.DataFrame) -> Tables:
    """paper_tables() whose `awgn` Monte Carlo holds `samples` (3 of 4 successful)."""
    from harness.studies.reproduction import entry_states

    ok = samples["success"]
    info = entry_states(samples, ok) | {
        "kinds": {"α_max": 1},
        "theta_sd_deg": 0.891,
        "ias_sd_mps": 0.891,
        "t_pullup_failed_s": 0.6,
        "t_pullup_ok_s": 1.4,
        "early_entry_s": 1.0,
        "early_runs": 1,
        "early_ok": 0,
        "wind_mid_mps": 5.0,
        "ok_calm": 1.0,
        "ok_windy": 0.5,
    }
    t = paper_tables()
    table9 = t.table9["awgn"].copy().set_index("metric")
    table9.loc["success_rate", ["max_all", "run_all", "runs"]] = [0.75, 3, 4]
    table9.loc[list(METRIC_NAMES), "max_successful"] = samples[ok][list(METRIC_NAMES)].max()
    table9.loc[list(METRIC_NAMES), "run_all"] = 3
    return dataclasses.replace(t, table9={"awgn": table9.reset_index()}, mc_failures={"awgn": info})


def test_monte_carlo_reasons_are_computed_from_the_samples():
    """The stage-3 entry medians (successful 20, 24, 30 -> 24 m/s; failed 8 m/s) and the run
    that set the worst α (sample 1: entered at α 3°, α_max 8.5°: +5.5°) are in the
    reasons, and follow the samples."""
    crit = load_plan().criteria
    by_claim = {f.claim: f for f in findings(_mc_tables(_mc_samples(8.0)), crit)}
    failed = by_claim["every Monte Carlo run pulls up successfully"]
    assert failed.verdict == "no"
    assert "V_I 8.0 m/s, α 15.0° by the failed runs" in failed.reason
    assert "at 24.0 m/s, 2.0° by the successful ones" in failed.reason
    alpha = by_claim["the worst α_max (°) over the successful runs matches the paper's"]
    assert alpha.verdict == "no"
    assert "sample 1" in alpha.reason and "its α_max − α at entry = +5.5°" in alpha.reason
    assert "ours 8.50 vs 5.77: +2.73 (+47%)" in alpha.reason
    slower = {f.claim: f for f in findings(_mc_tables(_mc_samples(11.0)), crit)}
    assert "V_I 11.0 m/s" in slower["every Monte Carlo run pulls up successfully"].reason


def test_stable_generation():
    share = pd.Series([0.0, 1.0, 0.3, 0.9, 0.5, 0.9, 0.85, 0.9, 0.88, 0.9])
    assert stable_generation(share, start=2, band=0.1, window=0.2) == 5
    assert stable_generation(pd.Series([0.0, 1.0] * 5), start=2, band=0.1, window=0.2) is None


def test_table9_overview_puts_paper_paper_mode_and_robust_gains_side_by_side():
    """The paper's row first, then `awgn` (paper-mode, then robust gains), then the other
    noise modes; success with its Wilson interval, the successful runs' extremes."""
    base = paper_tables().table9["awgn"]
    robust = base.copy()
    rate = robust["metric"] == "success_rate"
    columns = ["max_all", "run_all", "runs", "rate_low", "rate_high"]
    robust.loc[rate, columns] = [0.95, 950, 1000, 0.9346, 0.9616]
    robust.loc[robust["metric"] == "hd_max_m", "max_successful"] = 180.25
    tables = dataclasses.replace(
        paper_tables(), table9={"mems": base, "robust-awgn": robust, "awgn": base}
    )
    lines = table9_overview(tables, 100).splitlines()
    rows = [line for line in lines if line.startswith("|") and "---" not in line][1:]
    assert [r.split("|")[1].strip() for r in rows] == [
        "paper (Table 9)",
        "paper-mode gains, `awgn` noise",
        "robust gains, `awgn` noise",
        "paper-mode gains, `mems` noise",
    ]
    assert "950/1000 = 95.0% (93.5%–96.2%)" in rows[2] and "180.25" in rows[2]
    assert "100% of 100" in rows[0] and "151.3" in rows[0]


def test_report_only_runs_nothing(tmp_path: Path):
    """`--report-only` flies nothing: on a missing folder it says so and leaves nothing; on a
    folder of the study without finished sub-runs it names the first missing one (exit 2)."""
    out = tmp_path / "study"
    argv = ["study", "paper", "--quick", "--report-only", "--out", str(out)]
    result = CliRunner().invoke(app, argv)
    assert result.exit_code == 2
    assert f"{out} holds no run of study paper" in result.stderr.replace("\n", "")
    assert not out.exists()
    out.mkdir()
    result = CliRunner().invoke(app, argv)
    assert result.exit_code == 2
    assert "sub-run tune-A-paper-seed1" in result.stderr and "has not finished" in result.stderr
    assert not (out / RUNS_DIR / "tune-A-paper-seed1").exists()


# -- the model column, end to end (after every other test of the quick study) -------------------
def test_the_quick_report_gains_the_calibrated_column(quick_out: Path):
    """The quick study of the calibrated plan flown into the quick study's `paper-sim` folder:
    the report written again carries both models, and findings.csv both models' rows."""
    runner = CliRunner()
    sim = quick_out / "paper-sim"
    plan = data_dir() / "studies" / "reproduction-paper-sim.toml"
    again = ["study", "paper", "--quick", "--report-only", "--out", str(quick_out)]
    result = runner.invoke(
        app, ["study", "paper", "--quick", "--plan", str(plan), "--out", str(sim)]
    )
    assert result.exit_code == 0, result.output
    result = runner.invoke(app, again)
    assert result.exit_code == 0, result.output
    text = (quick_out / REPORT).read_text(encoding="utf-8")
    assert "| reproduced | generated | calibrated |" in text
    frame = pd.read_csv(quick_out / "findings.csv", keep_default_na=False)
    own = pd.read_csv(sim / "findings.csv", keep_default_na=False)
    assert list(dict.fromkeys(frame["model"])) == ["generated", "calibrated"]
    calibrated = frame[frame["model"] == "calibrated"].reset_index(drop=True)
    assert calibrated.equals(own)  # the same findings as the calibrated study's own report
    first = (quick_out / REPORT).read_bytes()
    runner.invoke(app, again)
    assert (quick_out / REPORT).read_bytes() == first
