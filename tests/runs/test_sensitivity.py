"""The sensitivity job: the Ishigami function through the job's code path (farm, batches,
checkpoint, analysis) recovers its analytic Sobol indices within their 95 % intervals; Monte
Carlo filtering against a hand-computed case; the problem from the study and a calibration
(calibration.json as `pullup-jsb calibrate` writes it);
the same outputs with 1 or 2 workers and on Dask; SIGKILL + resume ends identical to an
uninterrupted run; --from-mc reads a monte-carlo run."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from harness.config.study import load_study
from harness.model.jsbsim_adapter import SensorNoise
from harness.runs.farm import executor_factory
from harness.runs.monte_carlo import MonteCarloJob, NoiseMode, run_monte_carlo
from harness.runs.monte_carlo import write_outputs as write_mc_outputs
from harness.runs.samples import load_factor_draw
from harness.runs.sensitivity import ishigami
from harness.runs.sensitivity.job import (
    Model,
    SensitivityJob,
    SensitivityRun,
    run_sensitivity,
)
from harness.runs.sensitivity.methods import filtering
from harness.runs.sensitivity.problem import (
    SensitivityError,
    drop_problem,
    held_values,
    row_sample,
)

pytest.importorskip("SALib")
STUDY = load_study()
ISHIGAMI = Model(
    ishigami.PROBLEM, (ishigami.OUTPUT,), ishigami.ishigami_task, ishigami.fly_ishigami
)
CHEAP = ("--param", "aero_scale", "--param", "wind_mps", "--param", "release_theta_deg")
RANDOM = ("wind_mps", "turbulence_mps", "jsbsim_seed")


def _ishigami_run(tmp_path: Path, method: str, n: int, workers: int = 1):
    run = SensitivityRun(ISHIGAMI, method, n, 1, STUDY, tmp_path)
    return run.run(executor_factory(STUDY, workers), workers)


def test_ishigami_sobol_recovers_the_analytic_indices_within_their_intervals(tmp_path):
    findings = _ishigami_run(tmp_path, "sobol", 1024)
    truth = ishigami.analytic_indices()
    rows = {r["parameter"]: r for r in findings.analysis.rows}
    for k, name in enumerate(ishigami.PROBLEM.names):
        for index in ("S1", "ST"):
            estimate, half = rows[name][index], rows[name][f"{index}_conf"]
            assert abs(estimate - truth[index][k]) <= half, (name, index, estimate, half)
            assert half < 0.1  # an interval that says something
    assert len(findings.table) == 1024 * (3 + 2)  # N (D + 2) rows flown, in row order
    x = findings.table[list(ishigami.PROBLEM.names)].to_numpy(float)
    assert findings.table["y"].to_numpy() == pytest.approx([ishigami.ishigami(*r) for r in x])


def test_ishigami_morris_screens_x3_as_interacting(tmp_path):
    """x3 acts only through x3⁴ sin x1: its mean effect μ cancels, its μ* and σ do not; x2
    acts alone (sin² x2): its σ is smaller than x3's."""
    rows = {r["parameter"]: r for r in _ishigami_run(tmp_path, "morris", 50).analysis.rows}
    assert abs(rows["x3"]["mu"]) < 0.3 * rows["x3"]["mu_star"]
    assert rows["x3"]["sigma"] > rows["x2"]["sigma"]
    assert rows["x1"]["mu_star"] > 0.0


def test_filtering_of_a_threshold_on_one_parameter_is_a_ks_distance_of_one():
    rng = np.random.default_rng(3)
    X = rng.uniform(-1.0, 1.0, size=(400, 2))
    passed = (X[:, 0] > 0.0).astype(float)  # x0 decides alone: its two groups do not overlap
    found = filtering(X, passed)
    assert found["ks"][0] == 1.0 and found["ks_pvalue"][0] < 1e-10
    ok, bad = X[passed == 1.0, 1], X[passed == 0.0, 1]
    grid = np.sort(X[:, 1])  # the KS distance by hand: the largest gap of the two ECDFs
    by_hand = np.max(np.abs(np.searchsorted(np.sort(ok), grid, "right") / len(ok)
                            - np.searchsorted(np.sort(bad), grid, "right") / len(bad)))  # fmt: skip
    assert found["ks"][1] == pytest.approx(by_hand) and found["ks"][1] < 0.2


def _calibration(tmp_path: Path, factors: dict, order: list[str]) -> Path:
    """A calibration.json as `pullup-jsb calibrate` writes it (the keys the reader needs)."""
    n = len(order)
    matrix = [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]
    path = tmp_path / "calibration.json"
    path.write_text(json.dumps({"factors": factors,
                                "correlation": {"factors": order, "matrix": matrix}}))  # fmt: skip
    return path


def test_the_problem_reads_the_study_and_a_calibration(tmp_path):
    problem = drop_problem(STUDY)
    assert problem.names == (
        "aero_scale", "mass_inertia_scale", "thrust_scale", "deadzone_scale",
        "release_theta_deg", "wind_mps", "wind_from", "turbulence_mps", "turbulence_start_s",
        "jsbsim_seed",
    )  # fmt: skip
    bounds = dict(zip(problem.names, problem.salib()["bounds"]))
    assert bounds["aero_scale"] == pytest.approx([0.8, 1.2])
    assert bounds["release_theta_deg"] == pytest.approx([-108.0, -72.0])
    assert bounds["turbulence_start_s"] == [0.0, 15.0]
    path = _calibration(tmp_path, {
        "lift": {"value": 1.1, "sd": 0.02, "identifiable": True, "bounds": [0.5, 2.0]},
        "drag": {"value": 0.55, "sd": 0.05, "identifiable": True, "bounds": [0.5, 2.0]},
        "elevon_pitch": {"value": None, "identifiable": False, "bounds": [0.5, 2.0]},
    }, ["lift", "drag"])  # fmt: skip
    factors = load_factor_draw(path)
    problem = drop_problem(STUDY, factors)
    bounds = dict(zip(problem.names, problem.salib()["bounds"]))
    assert "aero_scale" not in bounds and "thrust_scale" in bounds  # the fit replaces the aero
    assert bounds["factor_lift"] == pytest.approx([1.1 - 1.96 * 0.02, 1.1 + 1.96 * 0.02], abs=1e-4)
    assert bounds["factor_drag"] == pytest.approx([0.5, 0.55 + 1.96 * 0.05], abs=1e-4)  # bounded
    assert "factor_elevon_pitch" not in bounds  # not identified: not drawn
    held = held_values(STUDY, factors)
    assert held["factor_lift"] == 1.1 and held["aero_scale"] == 1.0
    sample = row_sample(STUDY, SensorNoise(), held | {"factor_drag": 0.7}, 3)
    assert dict(sample.factors) == {"lift": 1.1, "drag": 0.7}


def test_a_calibration_factor_the_interface_lacks_is_one_sentence(tmp_path):
    path = _calibration(tmp_path, {
        "wingspan": {"value": 1.1, "sd": 0.02, "identifiable": True, "bounds": [0.5, 2.0]},
    }, ["wingspan"])  # fmt: skip
    with pytest.raises(SensitivityError, match="'wingspan' is not a calibration factor"):
        drop_problem(STUDY, load_factor_draw(path))


def _cli(out: Path, *options: str, workers: int = 1) -> list[str]:
    return [
        sys.executable, "-c", "from harness.cli import app; app()", "sensitivity",
        "--workers", str(workers), "--out", str(out), *options,
    ]  # fmt: skip


def test_one_or_two_workers_and_dask_give_the_same_outputs(tmp_path, dask_scheduler):
    """The draws a worker's random numbers decide (turbulence, JSBSim's seed) and the wind."""
    job = SensitivityJob(method="morris", n=3, params=RANDOM)
    one = run_sensitivity(job, tmp_path / "one", workers=1)
    two = run_sensitivity(job, tmp_path / "two", workers=2)
    for name in ("samples.csv", "indices.csv", "convergence.csv"):
        assert (tmp_path / "one" / name).read_bytes() == (tmp_path / "two" / name).read_bytes()
    assert len(one.findings.table) == 3 * (3 + 1) and two.findings.flown == 12
    run_sensitivity(job, tmp_path / "dask", scheduler=dask_scheduler)
    for name in ("samples.csv", "indices.csv"):
        assert (tmp_path / "one" / name).read_bytes() == (tmp_path / "dask" / name).read_bytes()


def _rows_done(folder: Path) -> int:
    try:
        return json.loads((folder / "checkpoint.json").read_text())["rows_done"]
    except (OSError, ValueError, KeyError):
        return -1


@pytest.mark.slow  # kills a real command
def test_sigkill_mid_run_then_resume_ends_identical(tmp_path):
    killed, whole = tmp_path / "killed", tmp_path / "whole"
    options = ("--method", "morris", "-n", "80", *CHEAP)  # 320 rows: two batches
    process = subprocess.Popen(
        _cli(killed, *options, workers=2), start_new_session=True, stdout=subprocess.DEVNULL
    )
    deadline = time.monotonic() + 300
    while _rows_done(killed) < 256 and process.poll() is None:
        assert time.monotonic() < deadline
        time.sleep(0.005)
    os.killpg(process.pid, signal.SIGKILL)  # the command and its workers
    process.wait()
    at_kill = _rows_done(killed)
    assert at_kill == 256, "killed too late to test a resume"
    assert not (killed / "indices.csv").exists()
    resumed = run_sensitivity(SensitivityJob(), killed, resume=True, workers=1)
    assert resumed.findings.resumed_at == 256 and resumed.findings.flown == 320 - 256
    subprocess.run(_cli(whole, *options), check=True, stdout=subprocess.DEVNULL)
    for name in ("samples.csv", "indices.csv", "convergence.csv"):
        assert (killed / name).read_bytes() == (whole / name).read_bytes()


def test_from_mc_analyses_a_monte_carlo_run(tmp_path):
    mc = tmp_path / "mc"
    result = run_monte_carlo(MonteCarloJob(runs=100, seed=2, noise=NoiseMode.awgn, workers=2))
    mc.mkdir()
    write_mc_outputs(result, mc)
    picks = ("wind_mps", "wind_from")  # the wind (its KS by hand) and a draw stored as a label
    found = run_sensitivity(SensitivityJob(from_mc=str(mc), params=picks), tmp_path / "sa")
    indices = pd.read_csv(tmp_path / "sa" / "indices.csv")
    assert set(indices["method"]) == {"rsa"} and found.findings.flown == 0
    assert set(indices["parameter"]) == set(picks)
    assert set(indices["output"]) == {"success", "az_max_mps2", "vi_max_mps", "hd_max_m",
                                      "alpha_max_deg"}  # fmt: skip
    alpha = indices[indices["output"] == "alpha_max_deg"]
    assert alpha["delta"].notna().all() and (alpha["delta"] > 0).all()
    table = result.table
    ok = table["success"].astype(bool).to_numpy()
    wind = indices[(indices["output"] == "success") & (indices["parameter"] == "wind_mps")]
    if ok.all() or not ok.any():
        assert math.isnan(wind["ks"].iloc[0])
    else:  # the distance of the two groups' wind, by hand: the largest ECDF gap
        w = table["wind_mps"].to_numpy(float)
        grid = np.sort(w)
        gap = np.abs(np.searchsorted(np.sort(w[ok]), grid, "right") / ok.sum()
                     - np.searchsorted(np.sort(w[~ok]), grid, "right") / (~ok).sum())  # fmt: skip
        assert wind["ks"].iloc[0] == pytest.approx(gap.max(), abs=1e-6)


def test_ishigami_second_order_recovers_the_x1_x3_interaction(tmp_path):
    """S2 of (x1, x3) = VT3 / V (x3 acts only with x1); the other pairs have none."""
    run = SensitivityRun(ISHIGAMI, "sobol", 1024, 1, STUDY, tmp_path, second_order=True)
    findings = run.run(executor_factory(STUDY, 1), 1)
    assert len(findings.table) == 1024 * (2 * 3 + 2)
    truth = ishigami.analytic_indices()["ST"][2]  # VT3 / V: all of x3's effect is with x1
    s2 = {(r["parameter"], r["other"]): r for r in findings.analysis.s2_rows}
    for pair, expected in ((("x1", "x3"), truth), (("x1", "x2"), 0.0), (("x2", "x3"), 0.0)):
        assert abs(s2[pair]["S2"] - expected) <= s2[pair]["S2_conf"], (pair, s2[pair])
