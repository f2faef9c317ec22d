"""The evaluation farm: cache, retry-then-fail, dead workers, real drops, worker counts."""

from __future__ import annotations

import os
import threading
from concurrent.futures import Executor, Future, ThreadPoolExecutor

import numpy as np
import pytest

from harness.common.errors import UserError
from harness.config.study import load_study
from harness.flight.laws import load_gains
from harness.flight.simulation import DropSetup, DropSimulator
from harness.runs.farm import Farm, local_pool, make_farm
from harness.runs.tasks import CaseOutcome, SimTask
from harness.tuning.problem import DropProblem

STUDY = load_study()
DIE, RAISE, FLAKY = 666.0, 777.0, 888.0
_ATTEMPTS: dict[tuple[float, ...], int] = {}
_LOCK = threading.Lock()


def fake_fly(study, task: SimTask) -> CaseOutcome:
    """Stands in for a drop: kp = 666 kills its process, 777 always raises, 888 raises on its
    first attempt only (thread pools share _ATTEMPTS); anything else passes with az = kp."""
    kp = task.genes[0]
    if kp == DIE:
        os._exit(3)
    with _LOCK:
        _ATTEMPTS[task.genes] = _ATTEMPTS.get(task.genes, 0) + 1
        attempt = _ATTEMPTS[task.genes]
    if kp == RAISE or (kp == FLAKY and attempt == 1):
        raise RuntimeError(f"boom {kp:g}")
    return CaseOutcome(True, "", kp, 40.0, 100.0, 5.0)


def task(kp: float, case: str = "nominal") -> SimTask:
    return SimTask((kp, 0.01, 0.01, 0.0, 30.0, 1.0), case, STUDY.perturbation.cases[case])


def thread_farm() -> Farm:
    return Farm(STUDY, lambda: ThreadPoolExecutor(2), fly=fake_fly)


def test_cache_hits_for_repeats_and_elites():
    with thread_farm() as farm:
        first = farm.run([task(1), task(2), task(1), task(1, "plus")])
        assert (farm.stats.simulations, farm.stats.cache_hits) == (3, 1)
        again = farm.run([task(2), task(1, "plus"), task(3)])
        assert (farm.stats.simulations, farm.stats.cache_hits) == (4, 3)
        assert again[:2] == [first[1], first[3]]
        assert [o.az_max_mps2 for o in first] == [1, 2, 1, 1]


def test_staged_follow_ups_only_after_a_pass_and_counted_independently_of_timing():
    def follow(t: SimTask, outcome: CaseOutcome) -> list[SimTask]:
        return [task(t.genes[0], "plus")] if outcome.success else []

    _ATTEMPTS.clear()
    with thread_farm() as farm:
        chains = farm.run_staged([task(1), task(RAISE), task(1), task(2)], follow)
    assert [[o.success for o in chain] for chain in chains] == [
        [True, True],
        [False],
        [True, True],
        [True, True],
    ]
    assert set(_ATTEMPTS) == {task(k).genes for k in (1, RAISE, 2)}  # plus shares the genes
    # flown: 1, 777, 2 nominal + 1, 2 plus; asked: 4 first + 3 follow-ups
    assert (farm.stats.simulations, farm.stats.cache_hits) == (5, 2)


def test_a_raising_task_is_retried_once_then_recorded_as_failed():
    _ATTEMPTS.clear()
    with thread_farm() as farm:
        out = farm.run([task(1), task(RAISE), task(FLAKY), task(2)])
    assert [o.success for o in out] == [True, False, True, True]
    assert out[1].reason == "evaluation failed twice: RuntimeError: boom 777"
    assert _ATTEMPTS[task(RAISE).genes] == 2 and _ATTEMPTS[task(FLAKY).genes] == 2
    assert (farm.stats.retries, farm.stats.failures) == (2, 1)


def test_a_dying_worker_is_replaced_and_its_task_recorded_as_failed():
    with Farm(STUDY, local_pool(STUDY, 2), fly=fake_fly) as farm:
        out = farm.run([task(1), task(DIE), task(2), task(3)])
        assert [o.success for o in out] == [True, False, True, True]
        assert out[1].reason.startswith("evaluation failed twice: worker died")
        assert [o.az_max_mps2 for o in out if o.success] == [1, 2, 3]
        assert farm.stats.failures == 1
        assert farm.run([task(4)])[0].success  # the farm goes on on a fresh pool


class SyncExecutor(Executor):
    """Runs each chunk as it is submitted, so the farm's dispatch order is the only order, and
    records the cases of every chunk."""

    def __init__(self) -> None:
        self.chunks: list[list[str]] = []

    def submit(self, fn, /, *args, **kwargs):  # type: ignore[override]
        self.chunks.append([t.case for t in args[2]])
        future: Future = Future()
        future.set_result(fn(*args, **kwargs))
        return future


def test_chunks_shrink_as_a_batch_drains():
    """16 tasks on a farm sized for one worker (CHUNKS_PER_WORKER = 4): each chunk takes a
    quarter of the tasks still waiting, rounded up: 16 → 4, 12 → 3, 9 → 3, 6 → 2, then ones."""
    executor = SyncExecutor()
    with Farm(STUDY, lambda: executor, fly=fake_fly, workers=1) as farm:
        out = farm.run([task(float(k)) for k in range(1, 17)])
    assert [o.az_max_mps2 for o in out] == list(range(1, 17))
    assert [len(c) for c in executor.chunks] == [4, 3, 3, 2, 1, 1, 1, 1]


def test_at_most_two_chunks_per_worker_are_in_flight():
    """Six first tasks, each passing one asks for its 'plus' case; one worker, so at most
    QUEUED_PER_WORKER = 2 chunks in flight. By hand: [N N] (a quarter of 6, rounded up) and
    [N] go; once both are done, their follow-ups queue behind N4-N6, which go as [N N] and
    [N]; then the six follow-ups: [P P], [P], then one by one."""

    def follow(t: SimTask, outcome: CaseOutcome) -> list[SimTask]:
        return [task(t.genes[0], "plus")]

    executor = SyncExecutor()
    with Farm(STUDY, lambda: executor, fly=fake_fly, workers=1) as farm:
        chains = farm.run_staged([task(float(k)) for k in range(1, 7)], follow)
    assert [[o.az_max_mps2 for o in chain] for chain in chains] == [[k, k] for k in range(1, 7)]
    kinds = [" ".join(case[0].upper() for case in chunk) for chunk in executor.chunks]
    assert kinds == ["N N", "N", "N N", "N", "P P", "P", "P", "P", "P"]


def test_a_dead_chunk_is_retried_task_by_task():
    """The chunk whose worker dies takes its siblings down (and every chunk the broken pool had
    not finished: how many depends on timing), and each of their tasks is retried alone: the
    siblings pass, the dying one is the only failure."""
    kps = [float(k) for k in range(1, 16)]
    with Farm(STUDY, local_pool(STUDY, 2), fly=fake_fly, workers=1) as farm:
        out = farm.run([task(k) for k in kps[:5]] + [task(DIE)] + [task(k) for k in kps[5:]])
    assert [o.success for o in out] == [True] * 5 + [False] + [True] * 10
    assert [o.az_max_mps2 for o in out if o.success] == kps
    # the dying task is the 6th: in the second chunk, of 3 (16 → 4, then 12 → 3)
    assert farm.stats.retries >= 3 and farm.stats.failures == 1


def test_farm_flies_what_a_fresh_simulator_flies():
    """The worker's reused instance gives a fresh instance's outcome; a passing early-stopping
    drop has the metrics of the full drop run-drop flies."""
    gains = load_gains()
    problem = DropProblem(STUDY)
    with make_farm(STUDY, workers=1) as farm:
        out = farm.run([problem.task(gains.as_tuple(), case) for case in problem.cases])
    for outcome, case in zip(out, problem.cases):
        factor = STUDY.perturbation.cases[case]
        early = DropSimulator(STUDY).run(gains, DropSetup(factor=factor, stop_when_decided=True))
        assert outcome == CaseOutcome.from_result(early), case
        full = DropSimulator(STUDY).run(gains, DropSetup(factor=factor, stop_when_decided=False))
        assert full.success == outcome.success
        if outcome.success:
            assert outcome == CaseOutcome.from_result(full), case
    assert out[0].success


def test_outcomes_do_not_depend_on_the_worker_count():
    problem = DropProblem(STUDY)
    X = np.random.default_rng(5).uniform(problem.lower, problem.upper, (10, 6))
    X[:, 0] = 0.05 + 0.3 * X[:, 0] / problem.upper[0]  # small Kp: some drops pass
    tasks = [problem.task(x, case) for x in X for case in ("nominal", "minus")]
    results = []
    for workers in (1, 2):
        with make_farm(STUDY, workers=workers) as farm:
            results.append(farm.run(tasks))
    assert results[0] == results[1]
    assert any(o.success for o in results[0]) and not all(o.success for o in results[0])


@pytest.mark.parametrize("workers", [0, -1])
def test_bad_worker_count_is_a_user_error(workers):
    with pytest.raises(UserError, match=r"--workers must lie in \[1, 256\]"):
        make_farm(STUDY, workers=workers)
