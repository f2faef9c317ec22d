"""What the resumable studies (`study priority`, `study laws`) share beside the plan reading
and done markers of harness/studies/reproduction.py: the visit of each sub-run (skipped when
finished) and one worker pool for all of them."""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any

from harness.studies.reproduction import Progress


@dataclass
class SubRunBook:
    """The markers of a study's finished sub-runs (by name), the names skipped as finished, and
    the progress of `count` sub-runs."""

    markers: dict[str, dict[str, Any]]
    skipped: list[str]
    progress: Progress
    count: int

    def visit(
        self,
        name: str,
        marker: dict[str, Any] | None,
        index: int,
        steps: int,
        go: Callable[[], dict[str, Any]] | None,
    ) -> None:
        """Record sub-run `name`: its marker when finished (skipped), else run `go` for its
        marker (in `steps` progress steps); nothing when unfinished and `go` is None."""
        if marker is None and go is None:
            return
        self.progress.begin(name, steps, index, self.count)
        if marker is None:
            marker = go()  # type: ignore[misc]
        else:
            self.skipped.append(name)
        self.progress.end(name, name in self.skipped)
        self.markers[name] = marker


class SharedPool(Executor):
    """One worker pool for every sub-run, started at the first task: starting workers costs
    seconds each on a loaded machine, and the sub-runs differ in nothing the workers see (they
    fly the plan's study). A farm that heals a broken pool shuts it down: a fresh one replaces
    it at the next task. Leaving the `with` block closes it."""

    def __init__(self, make: Callable[[], Executor]) -> None:
        self._make = make
        self._pool: Executor | None = None

    def submit(self, fn, /, *args, **kwargs):  # type: ignore[override]
        if self._pool is None:
            self._pool = self._make()
        return self._pool.submit(fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=wait, cancel_futures=cancel_futures)
            self._pool = None

    def __exit__(self, *exc: object) -> None:
        self.shutdown(wait=True, cancel_futures=True)
