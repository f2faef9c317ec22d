"""The tune job: determinism over worker counts and Dask, SIGKILL + resume, checkpoint errors,
elites never re-flown, outputs, the best-gains rule."""

from __future__ import annotations

import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from harness.cli import app
from harness.common.paths import default_study_path
from harness.config.study import NoiseMode, RobustConfig, load_study
from harness.flight.laws import LAWS, load_gains
from harness.runs.farm import make_farm
from harness.runs.monte_carlo import fly_sample
from harness.runs.samples import draw_samples
from harness.tuning.job import TuneConfig, TuneError, TuneJob, choose_best, read_history

CONFIG = TuneConfig("B", "paper", pop_size=8, n_generations=6, seed=3)
KILL_CONFIG = TuneConfig("B", "paper", pop_size=8, n_generations=12, seed=4)
ROBUST = RobustConfig(scenarios=2, scenario_seed=4, noise="awgn", metrics="nominal")
ROBUST_CONFIG = TuneConfig("B", "paper", pop_size=8, n_generations=6, seed=3, robust=ROBUST)
ROBUST_KILL = TuneConfig("B", "paper", pop_size=8, n_generations=12, seed=4, robust=ROBUST)


@pytest.fixture(scope="module")
def study_file(tmp_path_factory) -> Path:
    """The paper's study with a 20 s time limit (a passing drop ends ~10 s after release)."""
    text = default_study_path().read_text(encoding="utf-8")
    path = tmp_path_factory.mktemp("study") / "short.toml"
    path.write_text(text.replace("time_limit_s = 40.0", "time_limit_s = 20.0"), encoding="utf-8")
    return path


def tune(study_file: Path, out: Path, config=CONFIG, resume=False, **farm_options):
    study = load_study(study_file)
    with make_farm(study, **farm_options) as farm:
        return TuneJob(study, config, farm, out).run(resume)


@pytest.fixture(scope="module")
def reference(study_file, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("reference")
    tune(study_file, out, workers=1)
    return out


@pytest.mark.slow
def test_two_workers_give_the_history_of_one(study_file, reference, tmp_path):
    passing = read_history(reference / "history.csv")["rp"] < 100
    assert passing.sum() >= 5, "pick a seed whose run has passing drops (their metrics differ)"
    tune(study_file, tmp_path, workers=2)
    assert (tmp_path / "history.csv").read_bytes() == (reference / "history.csv").read_bytes()


def test_dask_gives_the_history_of_one_worker(study_file, reference, tmp_path, dask_scheduler):
    tune(study_file, tmp_path, scheduler=dask_scheduler)
    assert (tmp_path / "history.csv").read_bytes() == (reference / "history.csv").read_bytes()


def test_elites_and_clones_are_never_flown_twice(study_file, reference):
    """Drops flown = distinct (chromosome, case) pairs the history calls for, counted here from
    the rows alone: nominal for everyone, ±20 % for nominal passes once all cases run."""
    history = read_history(reference / "history.csv")
    n_nominal = round(load_study(study_file).ga.nominal_only_fraction * CONFIG.n_generations)
    needed = {(b, "nominal") for b in history["bits"]}
    late_passes = history[(history["generation"] >= n_nominal) & (history["rp"] < 100)]
    needed |= {(b, c) for b in late_passes["bits"] for c in ("plus", "minus")}
    runtime = pd.read_csv(reference / "runtime.csv")
    assert runtime["simulations"].iloc[-1] == len(needed)
    asked = runtime["simulations"].iloc[-1] + runtime["cache_hits"].iloc[-1]
    assert runtime["cache_hits"].iloc[-1] > 0 and asked > len(needed)


def test_outputs(reference):
    history = read_history(reference / "history.csv")
    assert len(history) == CONFIG.pop_size * CONFIG.n_generations
    assert set(history["mode"]) <= {"normal", "priority"}
    last = history[history["generation"] == CONFIG.n_generations - 1]
    pareto = pd.read_csv(reference / "pareto.csv", dtype={"bits": str})
    assert set(pareto["bits"]) == set(last.loc[last["rank"] == 0, "bits"])
    assert set(pareto["law"]) == {CONFIG.law}  # the law its genes belong to
    runtime = pd.read_csv(reference / "runtime.csv")
    assert list(runtime["generation"]) == list(range(CONFIG.n_generations))
    assert (runtime[[c for c in runtime if c.startswith("t_")]] >= 0).all().all()
    for name in ("fig7_rp_counts.png", "fig8_final_ps.png", "fig10_objectives.png"):
        assert (reference / name).stat().st_size > 10_000
    if last["rp"].min() < 100:  # someone passed its nominal drop: the gains must be written
        gains = load_gains(reference / "best_gains.json")
        genes = ["kp", "ki", "kd", "ka", "kb", "kc"]
        rows = {tuple(r) for r in pareto[genes].itertuples(index=False)}
        assert any(
            all(abs(a - b) <= 1e-9 * max(1.0, abs(b)) for a, b in zip(gains.as_tuple(), r))
            for r in rows
        )
    else:
        assert not (reference / "best_gains.json").exists()


def test_best_gains_rule():
    F = np.array([
        [1.0, 30.0, 40.0, 100.0, 5.0],
        [1.0, 20.0, 40.0, 150.0, 5.0],   # lower a_z (I = 100) outweighs higher H_d (I = 1)
        [1.5, 10.0, 30.0, 80.0, 2.0],    # better metrics, but fails a perturbed case
        [1.0, 20.0, 40.0, 150.0, 5.0],   # tie with row 1: the lower index wins
        [1.0, 15.0, 40.0, 100.0, 5.0],   # not on the first front
    ])  # fmt: skip
    rank = np.array([0, 0, 0, 0, 1])
    limits, importance = (40.0, 60.0, 200.0, 10.0), (1000.0, 100.0, 10.0, 1.0, 100.0)
    assert choose_best(F, rank, importance, limits, 100.0) == 1
    assert choose_best(np.full((3, 5), 100.0), np.zeros(3, int), importance, limits, 100.0) is None


def _checkpoint_generation(out: Path) -> int:
    try:
        return json.loads((out / "checkpoint.json").read_text())["state"]["generation"]
    except (OSError, ValueError):
        return -1


@pytest.mark.slow  # kills a real command
@pytest.mark.parametrize(
    ("c", "options"),
    [
        (KILL_CONFIG, ()),
        (ROBUST_KILL, ("--robust", "--scenarios", "2", "--scenario-seed", "4")),
    ],
    ids=["paper", "robust"],
)
def test_sigkill_mid_run_then_resume_ends_identical(study_file, tmp_path, c, options):
    killed, whole = tmp_path / "killed", tmp_path / "whole"
    command = [
        sys.executable, "-c", "from harness.cli import app; app()", "tune",
        "--study", str(study_file), "--pop", str(c.pop_size), "--gens", str(c.n_generations),
        "--seed", str(c.seed), "--workers", "2", "--out", str(killed), *options,
    ]  # fmt: skip
    process = subprocess.Popen(command, start_new_session=True, stdout=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while _checkpoint_generation(killed) < 3 and process.poll() is None:
        assert time.monotonic() < deadline
        time.sleep(0.005)
    seen = _checkpoint_generation(killed)
    os.killpg(process.pid, signal.SIGKILL)  # the CLI and its worker processes
    process.wait()
    at_kill = _checkpoint_generation(killed)
    assert 3 <= seen <= at_kill < c.n_generations - 1, "killed too late to test a resume"
    written = read_history(killed / "history.csv")["generation"].max()
    assert written in (at_kill, at_kill + 1)  # at most the generation in flight is lost

    result = tune(study_file, killed, c, resume=True, workers=2)
    assert result.resumed_from == at_kill
    tune(study_file, whole, c, workers=1)
    assert (killed / "history.csv").read_bytes() == (whole / "history.csv").read_bytes()
    assert (killed / "pareto.csv").read_bytes() == (whole / "pareto.csv").read_bytes()
    counters = ["generation", "simulations", "cache_hits"]
    assert pd.read_csv(killed / "runtime.csv")[counters].equals(
        pd.read_csv(whole / "runtime.csv")[counters]
    )


def test_resuming_a_finished_run_changes_nothing(study_file, reference, tmp_path):
    for name in ("history.csv", "runtime.csv", "checkpoint.json"):
        (tmp_path / name).write_bytes((reference / name).read_bytes())
    result = tune(study_file, tmp_path, resume=True, workers=1)
    assert result.resumed_from == CONFIG.n_generations - 1
    assert (
        result.counters["simulations"]
        == json.loads((reference / "checkpoint.json").read_text())["counters"]["simulations"]
    )
    assert (tmp_path / "history.csv").read_bytes() == (reference / "history.csv").read_bytes()


def _copy_run(reference: Path, out: Path) -> Path:
    for name in ("history.csv", "runtime.csv", "checkpoint.json"):
        (out / name).write_bytes((reference / name).read_bytes())
    return out


def cli(*args: str):
    return CliRunner().invoke(app, ["tune", *args])


def test_corrupt_checkpoint_is_a_clear_error(study_file, reference, tmp_path):
    out = _copy_run(reference, tmp_path)
    text = (out / "checkpoint.json").read_text()
    (out / "checkpoint.json").write_text(text[: len(text) // 2])
    r = cli(
        "--study",
        str(study_file),
        "--pop",
        "8",
        "--gens",
        "6",
        "--seed",
        "3",
        "--out",
        str(out),
        "--resume",
        "--workers",
        "1",
    )
    assert r.exit_code == 2
    assert "is corrupt" in r.output and "Traceback" not in r.output


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (("--pop", "10", "--gens", "6", "--seed", "3"), "was made with pop_size = 8, not 10"),
        (("--pop", "8", "--gens", "6", "--seed", "9"), "was made with seed = 3, not 9"),
        (("--pop", "8", "--gens", "6", "--seed", "3", "--strategy", "A"), "strategy = 'B'"),
    ],
)
def test_mismatched_checkpoint_is_a_clear_error(study_file, reference, tmp_path, options, message):
    out = _copy_run(reference, tmp_path)
    r = cli("--study", str(study_file), *options, "--out", str(out), "--resume", "--workers", "1")
    assert r.exit_code == 2 and message in r.output.replace("\n", " ")


def test_checkpoint_of_another_study_is_a_clear_error(study_file, reference, tmp_path):
    other = tmp_path / "other.toml"
    other.write_text(study_file.read_text().replace("period_s = 6.0", "period_s = 5.0"))
    out = _copy_run(reference, tmp_path)
    with pytest.raises(TuneError, match="another study"):
        tune(other, out, resume=True, workers=1)


def test_existing_run_without_resume_and_resume_without_run_are_errors(
    reference, tmp_path, study_file
):
    with pytest.raises(TuneError, match="already holds a tuning run"):
        tune(study_file, reference, workers=1)
    with pytest.raises(TuneError, match="nothing to resume"):
        tune(study_file, tmp_path / "empty", resume=True, workers=1)


# -- robust tuning --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def robust_reference(study_file, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("robust")
    tune(study_file, out, ROBUST_CONFIG, workers=1)
    return out


def test_robust_run_records_its_scenario_seed_everywhere(robust_reference):
    history = read_history(robust_reference / "history.csv")
    assert list(history.columns)[-1] == "scenario_seed" and set(history["scenario_seed"]) == {4}
    checkpoint = json.loads((robust_reference / "checkpoint.json").read_text())
    assert checkpoint["config"]["robust"] == dataclasses.asdict(ROBUST)
    best = json.loads((robust_reference / "best_gains.json").read_text())
    assert "--robust --scenarios 2 --scenario-seed 4" in best["source"]
    assert load_gains(robust_reference / "best_gains.json")  # still a valid gains file


def test_robust_rp_counts_cases_and_scenarios_and_flies_each_pair_once(
    study_file, robust_reference
):
    """rp = 5 / N_pass after the nominal-only epoch; drops flown = the distinct (chromosome,
    case) pairs the history calls for, counted from its rows alone."""
    history = read_history(robust_reference / "history.csv")
    n_nominal = round(load_study(study_file).ga.nominal_only_fraction * CONFIG.n_generations)
    late = history[history["generation"] >= n_nominal]
    allowed = {100.0} | {5.0 / n for n in range(1, 6)}
    assert all(any(abs(v - a) < 1e-12 for a in allowed) for v in late["rp"])
    assert (late["rp"] < 100).sum() >= 5, "pick a seed whose robust run has passing drops"
    needed = {(b, "nominal") for b in history["bits"]}
    cases = ("plus", "minus", "scenario-0", "scenario-1")
    needed |= {(b, c) for b in late.loc[late["rp"] < 100, "bits"] for c in cases}
    runtime = pd.read_csv(robust_reference / "runtime.csv")
    assert runtime["simulations"].iloc[-1] == len(needed)


def test_robust_scenarios_are_the_monte_carlo_samples_of_the_scenario_seed(
    study_file, robust_reference
):
    """Common random numbers: scenario k of every individual is Monte Carlo sample k of the
    scenario seed; a scenario the farm flew (stopped once decided) has the pass/fail of the
    Monte Carlo run of that sample, and, when it passed, exactly its metrics."""
    study = load_study(study_file)
    checkpoint = json.loads((robust_reference / "checkpoint.json").read_text())
    flown = [e for e in checkpoint["cache"] if e[2].startswith("scenario-")]
    law, genes, case, outcome = next(e for e in flown if e[3]["success"])
    k = int(case.split("-")[1])
    sample = draw_samples(study, None, ROBUST.scenario_seed, k + 1, NoiseMode.awgn)[k]
    row = fly_sample(study, LAWS[law].gains(genes), sample).row
    assert row["success"] is True
    for name in ("az_max_mps2", "vi_max_mps", "hd_max_m", "alpha_max_deg"):
        assert row[name] == outcome[name], name


@pytest.mark.slow
def test_robust_two_workers_give_the_history_of_one(study_file, robust_reference, tmp_path):
    tune(study_file, tmp_path, ROBUST_CONFIG, workers=2)
    assert (tmp_path / "history.csv").read_bytes() == (
        robust_reference / "history.csv"
    ).read_bytes()


def test_robust_dask_gives_the_history_of_one_worker(
    study_file, robust_reference, tmp_path, dask_scheduler
):
    tune(study_file, tmp_path, ROBUST_CONFIG, scheduler=dask_scheduler)
    assert (tmp_path / "history.csv").read_bytes() == (
        robust_reference / "history.csv"
    ).read_bytes()


def test_resuming_a_robust_run_with_other_scenarios_is_a_clear_error(
    study_file, robust_reference, tmp_path
):
    out = _copy_run(robust_reference, tmp_path)
    r = cli(
        "--study", str(study_file), "--pop", "8", "--gens", "6", "--seed", "3", "--robust",
        "--scenarios", "3", "--scenario-seed", "4", "--out", str(out), "--resume",
        "--workers", "1",
    )  # fmt: skip
    assert r.exit_code == 2 and "checkpointed run has --scenarios" in r.output.replace("\n", " ")


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (("--robust", "--scenarios", "0"), "--scenarios = 0 must be >= 1"),
        (("--robust", "--scenarios", "-3"), "--scenarios = -3 must be >= 1"),
        (("--robust", "--scenarios", "10001"), "--scenarios = 10001 must be <= 10000"),
        (("--robust", "--scenario-seed", "-1"), "--scenario-seed -1 must lie in [0, 2147483646]"),
        (("--scenarios", "4"), "--scenarios and --scenario-seed need --robust"),
    ],
)
def test_bad_robust_options_exit_2_with_one_sentence(tmp_path, options, message):
    r = cli(*options, "--pop", "8", "--gens", "2", "--out", str(tmp_path / "t"))
    assert r.exit_code == 2 and "Traceback" not in r.output
    assert message in r.output.replace("\n", " ")
    assert not (tmp_path / "t").exists()
