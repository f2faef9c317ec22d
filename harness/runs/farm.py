"""The evaluation farm: drops flown on worker processes or a Dask cluster, cached and retried.

`Farm.run(tasks)` returns one `CaseOutcome` per task, in order, whatever executor flies them
(any `concurrent.futures.Executor`; a local process pool by default, `dask_pool(address)` for a
Dask cluster). Outcomes are cached by (law, genes, case), so elites and clones are never flown
twice.
Tasks are dispatched in chunks, `QUEUED_PER_WORKER` chunks per local worker in flight and the
other ready tasks waiting at home; each chunk takes 1 / (workers · `CHUNKS_PER_WORKER`) of the
tasks still waiting, so chunks shrink as a batch drains (guided self-scheduling): the study
crosses to a worker once per chunk, a worker always has its next chunk queued, and the workers
finish a batch together instead of one waiting for the other's last big chunk.
A task that raises, or whose worker dies (taking its chunk with it), is retried once, alone; a
second failure becomes a failed outcome with the reason, and the run goes on. This is the one
retry engine of the harness: the Monte Carlo (harness/runs/monte_carlo.py) flies its samples
through a farm too, with its own `fly`, `key` and `failed`. Results never
depend on the worker count, the chunks or the scheduling: each drop is a pure function of
(study, law, genes, case).
"""

from __future__ import annotations

import itertools
import math
import multiprocessing
import os
import threading
from collections import deque
from collections.abc import Callable, Hashable, Sequence
from concurrent.futures import (
    FIRST_COMPLETED,
    BrokenExecutor,
    Executor,
    Future,
    ProcessPoolExecutor,
    wait,
)
from dataclasses import asdict, dataclass, replace
from multiprocessing import forkserver
from typing import Any

from harness.common.errors import UserError
from harness.common.extras import require_extra
from harness.common.lifecycle import COMMAND_PID_ENV, adopt_worker
from harness.common.limits import MAX_WORKERS, limit_text
from harness.config.study import Study
from harness.flight.simulation import DropSetup, DropSimulator
from harness.runs.tasks import CaseOutcome, FollowUp, SimTask

Fly = Callable[[Study, SimTask], CaseOutcome]
Key = tuple[str, tuple[float, ...], str]

_LOCAL = threading.local()
CHUNKS_PER_WORKER = 4  # a chunk takes 1 / (workers · this) of the tasks waiting
QUEUED_PER_WORKER = 2  # chunks in flight per local worker: one flying, one queued


class FarmError(UserError):
    """A farm that cannot be set up as asked (Dask missing, scheduler unreachable)."""


def init_worker(study: Study) -> None:
    """Executor initializer: silence JSBSim's banner and build the worker's simulator."""
    os.environ["JSBSIM_DEBUG"] = "0"
    _LOCAL.simulator = DropSimulator(study)


def start_local_worker(study: Study, parent_pid: int) -> None:
    """Initializer of a local pool's worker: watch the command (see harness/common/lifecycle.py),
    then `init_worker`."""
    adopt_worker(parent_pid)
    init_worker(study)


def worker_simulator(study: Study) -> DropSimulator:
    """The worker's reused simulator (built here on executors without an initializer, such as
    Dask's). A reset instance flies bit-identically to a fresh one (tests/runs/test_farm.py), so
    results do not depend on which drops a worker flew before."""
    held = getattr(_LOCAL, "simulator", None)
    if held is None or held.study != study:
        init_worker(study)
    return _LOCAL.simulator


def fly(study: Study, task: SimTask) -> CaseOutcome:
    """Worker side: one drop, stopped as soon as its pass/fail is decided (a passing drop runs
    to its end, so its metrics are complete; a failed one only needs its reason)."""
    setup = task.setup if task.setup is not None else DropSetup(factor=task.factor)
    setup = replace(setup, stop_when_decided=True)
    return CaseOutcome.from_result(worker_simulator(study).run(task.gains(), setup))


def fly_chunk(
    fly: Fly, study: Study, tasks: Sequence[SimTask], alone: bool = False
) -> list[CaseOutcome | None]:
    """Worker side: `fly` each task of a chunk in turn; None for a task that raised (the farm
    retries it `alone`, when its exception is raised for the farm to report)."""
    if alone:
        return [fly(study, task) for task in tasks]
    out: list[CaseOutcome | None] = []
    for task in tasks:
        try:
            out.append(fly(study, task))
        except Exception:
            out.append(None)
    return out


@dataclass
class FarmStats:
    """Counters since the farm was made: drops flown, cache hits, retries, failed tasks."""

    simulations: int = 0
    cache_hits: int = 0
    retries: int = 0
    failures: int = 0

    def as_dict(self) -> dict[str, int]:
        return asdict(self)


class Farm:
    """Flies `SimTask`s on executors made by `executor_factory` (rebuilt after a breakdown),
    in chunks sized for `workers` parallel workers (None: one task a chunk)."""

    def __init__(
        self,
        study: Study,
        executor_factory: Callable[[], Executor],
        fly: Fly = fly,
        workers: int | None = None,
        key: Callable[[Any], Hashable] | None = None,
        failed: Callable[[Any, str], Any] | None = None,
    ) -> None:
        """`fly(study, task)` flies one task on a worker (a module-level function); `key` a
        task's cache key (default: law, genes, case of a `SimTask`); `failed(task, reason)` the
        outcome of a task that failed twice (default: a failed `CaseOutcome`)."""
        self.study, self._factory, self._fly = study, executor_factory, fly
        self.workers = workers
        self._key = key or _key
        self._failed = failed or (lambda task, reason: CaseOutcome.failed(reason))
        self._executor: Executor | None = executor_factory()
        self._broken = False
        self.cache: dict[Key, CaseOutcome] = {}
        self.stats = FarmStats()

    def __enter__(self) -> Farm:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        if self._executor is not None:
            self._executor.shutdown(wait=True, cancel_futures=True)
            self._executor = None

    def run(
        self, tasks: Sequence[SimTask], on_done: Callable[[int], None] | None = None
    ) -> list[CaseOutcome]:
        """Outcomes of `tasks` in order; cached ones (and repeats within the batch) are hits."""
        return [chain[0] for chain in self.run_staged(tasks, _no_follow_up, on_done)]

    def run_staged(
        self,
        first: Sequence[SimTask],
        follow: FollowUp,
        on_done: Callable[[int], None] | None = None,
    ) -> list[list[CaseOutcome]]:
        """Per first task, its outcome and then those of the tasks `follow(task, outcome)` asks
        for. A follow-up is submitted as soon as its first task is done (no barrier between the
        stages). Each distinct key (law, genes, case) flies at most once; everything else is a
        cache hit, counted from the chains, so the counters do not depend on the timing.
        `on_done(k)`: k more tasks have their outcome."""
        done_count = on_done or (lambda n: None)
        _key = self._key
        flown_before = len(self.cache)
        inflight: dict[Future[list[CaseOutcome | None]], list[tuple[SimTask, int]]] = {}
        ready: deque[tuple[SimTask, int]] = deque()  # task, stage 0 or 1: to dispatch
        window = QUEUED_PER_WORKER * self.workers if self.workers else math.inf
        queued: set[Key] = set()  # submitted in this call (in flight, failed or cached)
        failed: list[tuple[SimTask, int]] = []

        def want(task: SimTask, stage: int) -> None:
            key = _key(task)
            if key in self.cache:
                if stage == 0:
                    for t in follow(task, self.cache[key]):
                        want(t, 1)
            elif key not in queued:
                queued.add(key)
                ready.append((task, stage))

        def dispatch() -> None:
            while ready and len(inflight) < window:
                chunk = [ready.popleft() for _ in range(self._chunk_size(len(ready)))]
                inflight[self._submit([t for t, _ in chunk])] = chunk

        for task in first:
            want(task, 0)
        dispatch()
        while inflight or failed:
            if not inflight:  # retries run alone: a second failure is the task's own
                task, stage = failed.pop(0)
                self.cache[_key(task)] = self._retry(task)
                done_count(1)
                want(task, stage)
                dispatch()
                continue
            done, _ = wait(inflight, return_when=FIRST_COMPLETED)
            for future in done:
                chunk = inflight.pop(future)
                outcomes = self._result(future) or [None] * len(chunk)
                for (task, stage), outcome in zip(chunk, outcomes):
                    if outcome is None:
                        failed.append((task, stage))
                        continue
                    self.cache[_key(task)] = outcome
                    want(task, stage)
                done_count(sum(o is not None for o in outcomes))
            dispatch()
        return self._chains(first, follow, len(self.cache) - flown_before)

    def _chunk_size(self, n_ready: int) -> int:
        """Tasks of the next chunk while `n_ready` wait: 1 / (workers · CHUNKS_PER_WORKER) of
        them, at least one (one on a Dask cluster)."""
        if not self.workers:
            return 1
        return max(1, math.ceil(n_ready / (self.workers * CHUNKS_PER_WORKER)))

    def _chains(self, first: Sequence[SimTask], follow: FollowUp, n_flown: int):
        chains = []
        key = self._key
        for task in first:
            outcome = self.cache[key(task)]
            chains.append([outcome, *(self.cache[key(t)] for t in follow(task, outcome))])
        self.stats.simulations += n_flown
        self.stats.cache_hits += sum(map(len, chains)) - n_flown
        return chains

    def _retry(self, task: SimTask) -> CaseOutcome:
        """Second and last attempt, alone on a healthy executor: a failure is the task's own."""
        self.stats.retries += 1
        self._heal()
        future = self._submit([task], alone=True)
        outcome = (self._result(future) or [None])[0]
        self._heal()
        if outcome is None:
            self.stats.failures += 1
            return self._failed(task, f"evaluation failed twice: {_describe(future.exception())}")
        return outcome

    def _result(self, future: Future[list[CaseOutcome | None]]) -> list[CaseOutcome | None] | None:
        """A chunk's outcomes (None for a task that raised), or None when the chunk raised or
        its worker died (noted for healing)."""
        try:
            return future.result()
        except Exception as exc:
            self._broken |= isinstance(exc, BrokenExecutor)
            return None

    def _submit(
        self, tasks: list[SimTask], alone: bool = False
    ) -> Future[list[CaseOutcome | None]]:
        if self._executor is None:
            self._executor = self._factory()
        try:
            return self._executor.submit(fly_chunk, self._fly, self.study, tasks, alone)
        except Exception as exc:  # a pool broken while submitting
            future: Future[list[CaseOutcome | None]] = Future()
            future.set_exception(exc)
            return future

    def _heal(self) -> None:
        """Replace an executor that a dead worker has broken."""
        if self._broken and self._executor is not None:
            self._executor.shutdown(wait=False, cancel_futures=True)
            self._executor = None
        self._broken = False

    def cache_entries(self, start: int = 0) -> list[list[Any]]:
        """The cache as plain data, [law, [genes...], case, outcome dict] per entry, from entry
        `start` on (entries are only ever appended, in a stable order)."""
        items = itertools.islice(self.cache.items(), start, None)
        return [[law, list(genes), case, o.to_dict()] for (law, genes, case), o in items]

    def load_cache(self, entries: list[list[Any]]) -> None:
        for law, genes, case, outcome in entries:
            key = (str(law), tuple(float(g) for g in genes), str(case))
            self.cache[key] = CaseOutcome.from_dict(outcome)


def _key(task: SimTask) -> Key:
    return (task.law, task.genes, task.case)


def _no_follow_up(task: SimTask, outcome: CaseOutcome) -> tuple[SimTask, ...]:
    return ()


def _describe(exc: BaseException | None) -> str:
    kind = "worker died" if isinstance(exc, BrokenExecutor) else type(exc).__name__
    return f"{kind}: {exc}" if str(exc) else kind


def local_pool(study: Study, workers: int) -> Callable[[], Executor]:
    """Factory of a process pool of `workers` processes (forkserver: safe beside threads)."""
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(["harness.common.forkserver_guard", "harness.runs.farm"])

    def make() -> Executor:
        os.environ[COMMAND_PID_ENV] = str(os.getpid())  # read by the forkserver's guard
        forkserver.ensure_running()  # from this thread: the guard watches the command
        return ProcessPoolExecutor(
            max_workers=workers,
            mp_context=context,
            initializer=start_local_worker,
            initargs=(study, os.getpid()),
        )

    return make


class _DaskPool(Executor):
    """A Dask client as an Executor; shutting it down closes the client."""

    def __init__(self, address: str) -> None:
        from distributed import Client  # installed: dask_pool checked it

        try:
            self._client = Client(address, timeout="10s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise FarmError(f"cannot reach the Dask scheduler at {address}: {exc}") from None
        self._executor = self._client.get_executor(pure=False)

    def submit(self, fn, /, *args, **kwargs):  # type: ignore[override]
        return self._executor.submit(fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self._executor.shutdown(wait=wait)
        self._client.close()


def dask_pool(address: str) -> Callable[[], Executor]:
    """Factory of an executor on the Dask scheduler at `address` (workers need harness); a
    malformed address or a missing `dask` extra is refused here, before any work."""
    require_extra("dask", "--scheduler", ("distributed",))
    from distributed.comm import get_address_host_port

    try:
        get_address_host_port(address)
    except ValueError as exc:
        raise FarmError(f"--scheduler {address} is not a Dask address ({exc})") from None
    return lambda: _DaskPool(address)


def executor_factory(
    study: Study, workers: int | None = None, scheduler: str | None = None
) -> Callable[[], Executor]:
    """Executors on the Dask scheduler `scheduler`, else on `workers` local processes (default:
    all cores)."""
    if scheduler:
        return dask_pool(scheduler)
    check_workers(workers)
    return local_pool(
        study, workers if workers is not None else min(os.cpu_count() or 1, MAX_WORKERS)
    )


def check_workers(workers: int | None) -> None:
    """FarmError unless the local worker count (None: all cores, at most MAX_WORKERS) lies in
    [1, MAX_WORKERS]: said before any output folder is touched."""
    problem = None if workers is None else limit_text("--workers", workers, 1, MAX_WORKERS)
    if problem:
        raise FarmError(problem)


def local_workers(workers: int | None, scheduler: str | None) -> int | None:
    """The worker count chunks are sized for: the local one (default all cores); None on a
    Dask cluster, whose size may change (one task a chunk)."""
    default = min(os.cpu_count() or 1, MAX_WORKERS)
    return None if scheduler else (workers if workers is not None else default)


def make_farm(
    study: Study, workers: int | None = None, scheduler: str | None = None, fly: Fly = fly
) -> Farm:
    """A farm on the executors of `executor_factory`, chunked for the local worker count, whose
    workers fly each task with `fly` (a module-level function)."""
    factory = executor_factory(study, workers, scheduler)
    return Farm(study, factory, fly=fly, workers=local_workers(workers, scheduler))
