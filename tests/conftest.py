"""Shared fixtures: the paper's study, the shipped gains, one reused simulator, one Dask
cluster and small run folders of every kind per session; which tests are `slow`."""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

from harness.common.paths import data_dir
from harness.config.gains import PitchGains
from harness.config.study import Study, load_study
from harness.flight.laws import load_gains
from harness.flight.simulation import DropSimulator
from harness.runs.drop import DropJob, run_drop_job, write_drop_outputs
from harness.runs.farm import make_farm
from harness.runs.monte_carlo import MonteCarloJob, NoiseMode, run_monte_carlo
from harness.runs.monte_carlo import write_outputs as write_mc_outputs
from harness.runs.replay import read_replay_log, replay
from harness.runs.replay import write_outputs as write_replay_outputs
from harness.tuning.job import TuneConfig, TuneJob

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"


@pytest.fixture(scope="session")
def study() -> Study:
    return load_study()


@pytest.fixture(scope="session")
def default_gains() -> PitchGains:
    return load_gains()


@pytest.fixture(scope="session")
def simulator(study: Study) -> DropSimulator:
    return DropSimulator(study)


@pytest.fixture(scope="session")
def dask_scheduler() -> Iterator[str]:
    """The address of one local Dask cluster (two one-thread workers) that every Dask test of
    the session shares: starting one takes seconds, and a worker's earlier drops must not
    change a result (harness/runs/farm.py, `worker_simulator`)."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        yield cluster.scheduler_address


TUNE = TuneConfig("B", "paper", 8, 3, 3)  # seed 3: four final Ps members pass
MC_RUNS = 4
SAMPLE_LOG = data_dir() / "logs" / "sample_drop.csv"


@dataclass(frozen=True)
class Runs:
    drop: Path
    tune: Path
    monte_carlo: Path
    replay: Path
    study: Path


@pytest.fixture(scope="session")
def runs(tmp_path_factory, study) -> Runs:
    """Small run folders of every kind, made once per session through the library API of each
    command (for `view` and its tests, tests/view/, tests/cli/): a drop, a tiny tune
    (population 8, 3 generations, a seed whose final Ps holds members that pass), a Monte Carlo
    of 4 samples, the replay of the shipped sample log and a study folder laid out as
    `study paper` lays it out."""
    root = tmp_path_factory.mktemp("runs")
    drop = root / "drop"
    write_drop_outputs(run_drop_job(DropJob()), drop, title="drop")
    tune = root / "tune"
    with make_farm(study, 1) as farm:
        TuneJob(study, TUNE, farm, tune).run()
    mc = root / "monte-carlo"
    result = run_monte_carlo(MonteCarloJob(runs=MC_RUNS, noise=NoiseMode.mems, workers=1))
    write_mc_outputs(result, mc)
    rp = root / "replay"
    gains = load_gains()
    write_replay_outputs(replay(read_replay_log(SAMPLE_LOG), study, gains), rp)
    paper = root / "study"
    for name, folder in (("tune-B-paper-seed3", tune), ("monte-carlo-mems", mc),
                         ("replay-closed", rp)):  # fmt: skip
        shutil.copytree(folder, paper / "runs" / name)
    (paper / "runs" / "replay-open").mkdir()  # a sub-run that has not written anything yet
    (paper / "REPORT.md").write_text("# report\n", encoding="utf-8")
    return Runs(drop, tune, mc, rp, paper)


SLOW_FIXTURES = {"quick_out", "finished", "shipped", "installed", "browser", "dask_scheduler"}
"""Fixtures of a whole study run, an installed wheel, a headless Chromium (tests/view/) or a
Dask cluster."""


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Mark `slow` (the rule: pyproject.toml's marker, docs/design.md §1) the tests on a fixture
    of `SLOW_FIXTURES` and the aircraft regenerations (`aerogen`); the others (a kill, Ctrl-C
    or resume of a real command, a chain of commands, one worker against two, a many-seed
    comparison with pymoo, a notebook in a fresh kernel, the propeller tables' regeneration)
    carry the mark themselves."""
    for item in items:
        heavy = SLOW_FIXTURES & set(getattr(item, "fixturenames", ()))
        if heavy or item.get_closest_marker("aerogen"):
            item.add_marker(pytest.mark.slow)
