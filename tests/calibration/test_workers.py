"""A calibration is the same whatever flies its drops: one local worker, two, or a Dask
cluster (the farm's cache and ordering, harness/runs/farm.py)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from harness.calibration.fit import calibrate
from harness.calibration.series import SeriesProblem
from harness.calibration.spec import factor_spec
from harness.calibration.synthetic import known_answer_log
from harness.config.study import load_study
from harness.flight.laws import load_gains

# one release-state correction: its flights go through the farm like the factors' (the
# study's nine would make the test longer, not different)
_PAPER = load_study()
STUDY = dataclasses.replace(_PAPER, calibration=dataclasses.replace(
    _PAPER.calibration, release_state={"u_mps": 0.1}))  # fmt: skip
GAINS = load_gains()
NAMES = ["lift", "elevon_pitch"]


@pytest.fixture(scope="module")
def log():
    return known_answer_log(STUDY, GAINS, {"lift": 1.1, "elevon_pitch": 0.9}, duration_s=3.0,
                            rate_hz=100.0, seed=6)  # fmt: skip


def _fit(log, **farm) -> tuple[np.ndarray, np.ndarray]:
    problem = SeriesProblem(log, STUDY, "open", GAINS, **farm)
    try:
        spec = factor_spec(STUDY, NAMES, dict.fromkeys(NAMES, 1.0))
        fitted, _ = calibrate(problem, spec, STUDY.calibration).final
        return fitted.x, fitted.residual
    finally:
        problem.close()


@pytest.fixture(scope="module")
def one_worker(log):
    return _fit(log, workers=1)


@pytest.mark.slow
def test_two_workers_give_the_fit_of_one(log, one_worker) -> None:
    x, r = _fit(log, workers=2)
    assert np.array_equal(x, one_worker[0]) and np.array_equal(r, one_worker[1])


def test_dask_gives_the_fit_of_one_worker(log, one_worker, dask_scheduler) -> None:
    x, r = _fit(log, scheduler=dask_scheduler)
    assert np.array_equal(x, one_worker[0]) and np.array_equal(r, one_worker[1])
