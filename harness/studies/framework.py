"""The study framework: what every study (`pullup-jsb study NAME`) is made of, once.

A study is a plug-in (`StudyEntry`, registered in harness/studies/__init__.py): a plan file
read by the one plan loader (`read_plan`: the study file's validator, every mistake one
sentence), the plan's sub-runs (each a `SubRun`: a name, an identity, the equivalent command,
its steps, and `execute`), the study run its `run` returns (a `StudyResult`), and a report
read back from the sub-run folders. `run_sub_runs` is
the one runner: each sub-run runs in `OUT/runs/NAME` and leaves the one done marker
(`done.json`: the study's format, the sub-run's identity, its command, wall time and what
`execute` returned); a finished sub-run is skipped when the study runs again, an unfinished
tuning run resumes from its checkpoint, a sub-run that cannot run yet (`blocked`) says why.
`claim_study_output` claims the study's folder as every command claims its output.
docs/studies.md says how to add a study.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable, Collection, Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Protocol, TypeVar

from harness.common.errors import SEED_MAX, UserError
from harness.common.files import (
    MARKER,
    OutputError,
    check_writable,
    marked_command,
    write_json_atomic,
    write_text_atomic,
)
from harness.common.paths import tree_digest
from harness.config.gains import DEFAULT_LAW
from harness.config.study import aircraft_folder, read_toml_file, table_field

F = TypeVar("F")
P = TypeVar("P")
S = TypeVar("S")
RUNS_DIR = "runs"  # sub-run folders under --out (the top-level .gitignore ignores runs/)
DONE = "done.json"
REPORT = "REPORT.md"


class PlanError(UserError):
    """A plan file that cannot be used, or an output folder made with another plan."""


# -- the plan -----------------------------------------------------------------------------------
def seed_list() -> Any:
    """A plan's list of tuning seeds: distinct integers ≥ 0."""
    return table_field(0, SEED_MAX, distinct=True)


def share() -> Any:
    """A fraction in [0, 1]."""
    return table_field(0.0, 1.0)


def read_plan(path: Path, cls: type[F], build: Callable[[F], P]) -> P:
    """A plan file read into its file dataclass `cls` (the study file's one validator) and
    built by `build`; every mistake one PlanError sentence naming the file and the key."""
    raw = read_toml_file(path, cls, "plan file", PlanError)
    try:
        return build(raw)
    except PlanError as exc:
        raise PlanError(f"plan file {path}: {exc}") from None


def plan_sizes(full: S, quick_sizes: S, quick: bool, seeds: int | None) -> S:
    """A plan's sizes: its [quick] ones with `quick`, its [full] ones else; `seeds` N (the
    `--seeds` option) replaces its tuning seeds by 1..N."""
    sizes = quick_sizes if quick else full
    if seeds is None:
        return sizes
    if seeds < 1:
        raise PlanError(f"--seeds must be at least 1, not {seeds}")
    return replace(sizes, seeds=tuple(range(1, seeds + 1)))  # type: ignore[type-var]


def planned_file(path: Path, plan_file: Path) -> str:
    """A file a plan names, as a sub-run's identity records it: its path relative to the plan
    file's folder (as the plan says it), which neither a moved checkout nor a plan given by a
    relative or an absolute path changes, and which tells two files of one name apart."""
    folder = Path(plan_file).resolve().parent
    return Path(os.path.relpath(Path(path).resolve(), folder)).as_posix()


def aircraft_identity(aircraft: Path | None) -> dict[str, Any]:
    """The identity entry of a study flown with `--aircraft` (none without: the study's own):
    the aircraft by what it is, its folder's name and the SHA-256 of its JSBSim files (*.xml),
    wherever that folder is."""
    if aircraft is None:
        return {}
    folder = aircraft_folder(aircraft)
    return {"aircraft": {"name": folder.name, "sha256": tree_digest(folder, "*.xml")}}


def shown(path: Path) -> str:
    """A path as a command shows it: normalised, relative to the working folder when inside."""
    full = Path(os.path.normpath(Path(path).absolute()))
    try:
        return str(full.relative_to(Path.cwd()))
    except ValueError:
        return str(full)


# -- sub-runs and the runner ----------------------------------------------------------------------
Tick = Callable[[int], None]  # steps completed so far in the sub-run


class Progress(Protocol):
    """What a study reports while it runs (the CLI draws it as a progress bar)."""

    def begin(self, name: str, total: int, index: int, count: int) -> None: ...

    def step(self, completed: int) -> None: ...

    def end(self, name: str, skipped: bool, reason: str = "") -> None: ...


class NoProgress:
    def begin(self, name: str, total: int, index: int, count: int) -> None:
        pass

    def step(self, completed: int) -> None:
        pass

    def end(self, name: str, skipped: bool, reason: str = "") -> None:
        pass


@dataclass(frozen=True)
class Context:
    """What every sub-run of one invocation shares: the plan, the study folder, the worker
    count and one worker pool (`SharedPool`, started at its first task)."""

    plan: Any
    out: Path
    workers: int | None = None
    pool: Executor | None = None

    def folder(self, name: str) -> Path:
        return self.out / RUNS_DIR / name


class SubRun(Protocol):
    """One sub-run of a study: `name` (its folder under OUT/runs), `identity` (what decides its
    result: a marker with another identity belongs to another plan), `command` (the
    equivalent `pullup-jsb` command), `total` progress steps, `blocked` (why it can never
    run, given the finished sub-runs before it; "" when it can) and `execute` (run it,
    reporting steps to `tick`; return what its done marker keeps)."""

    @property
    def name(self) -> str: ...

    def identity(self, ctx: Context) -> dict[str, Any]: ...

    def command(self, ctx: Context) -> str: ...

    def total(self, ctx: Context) -> int: ...

    def blocked(self, ctx: Context, markers: Mapping[str, dict[str, Any]]) -> str: ...

    def execute(self, ctx: Context, tick: Tick) -> dict[str, Any]: ...


@dataclass
class Book:
    """The sub-runs of one invocation: the finished ones' markers (by name, in the plan's
    order), the names skipped as finished, the unfinished ones that could run (`missing`) and
    those that cannot (`blocked`), each with why."""

    markers: dict[str, dict[str, Any]] = field(default_factory=dict)
    skipped: list[str] = field(default_factory=list)
    missing: dict[str, str] = field(default_factory=dict)
    blocked: dict[str, str] = field(default_factory=dict)
    started: float = field(default_factory=time.perf_counter)
    wall_s: float = 0.0


def run_sub_runs(
    runs: Sequence[SubRun],
    ctx: Context,
    kind: str,
    progress: Progress | None = None,
    run: bool = True,
    after: Callable[[Book], None] = lambda book: None,
) -> Book:
    """Visit every sub-run in order: a finished one (its done marker of format `kind`) is
    skipped, an unfinished one runs (`run` False: it is only listed as missing), a blocked one
    is listed with its reason; `after(book)` follows each."""
    progress = progress or NoProgress()
    book = Book()
    for index, sub in enumerate(runs):
        marker = read_done(ctx.folder(sub.name), kind, sub.identity(ctx))
        reason = "" if marker is not None else sub.blocked(ctx, book.markers)
        if marker is None and (reason or not run):
            if reason:
                book.blocked[sub.name] = reason
            else:
                book.missing[sub.name] = "not finished"
            if reason and run:
                progress.begin(sub.name, 1, index, len(runs))
                progress.end(sub.name, False, reason)
            continue
        progress.begin(sub.name, sub.total(ctx), index, len(runs))
        if marker is None:
            marker = _run_one(sub, ctx, kind, progress.step)
        else:
            book.skipped.append(sub.name)
        progress.end(sub.name, sub.name in book.skipped)
        book.markers[sub.name] = marker
        after(book)
    book.wall_s = time.perf_counter() - book.started
    return book


def finished_utc(folders: Sequence[Path]) -> str:
    """When the last of the sub-runs in `folders` finished (its done marker's time, UTC): the
    date a report gives, so that regenerating it from the same sub-runs writes the same text."""
    times = [(f / DONE).stat().st_mtime for f in folders if (f / DONE).exists()]
    if not times:
        return "—"
    from datetime import datetime, timezone

    return datetime.fromtimestamp(max(times), timezone.utc).strftime("%Y-%m-%d %H:%M UTC")


def _run_one(sub: SubRun, ctx: Context, kind: str, tick: Tick) -> dict[str, Any]:
    """Run one sub-run to its end and write its done marker."""
    started = time.perf_counter()
    kept = sub.execute(ctx, tick)
    marker = {
        "format": kind,
        **sub.identity(ctx),
        "command": sub.command(ctx),
        "wall_s": time.perf_counter() - started,
        **kept,
    }
    write_json_atomic(ctx.folder(sub.name) / DONE, marker)
    return marker


def read_done(folder: Path, kind: str, mine: dict[str, Any]) -> dict[str, Any] | None:
    """The done marker (format `kind`) in a sub-run's folder; None when there is none or it
    cannot be read (the sub-run runs or resumes again). A marker whose identity differs from
    `mine` (the identities record files where nothing but their place changed as equal:
    `planned_file`, `aircraft_identity`) is PlanError naming the first entry that differs: the
    folder belongs to another plan."""
    path = folder / DONE
    if not path.exists():
        return None
    try:
        marker = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    theirs = {"format": marker.get("format"), **{k: marker.get(k) for k in mine}}
    if "law" in mine.get("config", {}) and isinstance(theirs.get("config"), dict):
        theirs["config"] = {"law": DEFAULT_LAW, **theirs["config"]}  # from before control laws
    differs = _difference(theirs, {"format": kind, **mine})
    if differs:
        raise PlanError(f"{folder} holds a sub-run made with another plan ({differs}); choose "
                        "another --out")  # fmt: skip
    return marker


def _difference(theirs: object, mine: object, key: str = "") -> str:
    """The first entry of identity `mine` that `theirs` has otherwise, as "KEY THEIRS, not
    MINE" (tables compared entry by entry); "" when they agree."""
    if isinstance(theirs, dict) and isinstance(mine, dict) and theirs.keys() == mine.keys():
        inner = (_difference(theirs[k], v, f"{key}.{k}" if key else k) for k, v in mine.items())
        return next((d for d in inner if d), "")
    return "" if theirs == mine else f"{key} {theirs!r}, not {mine!r}"


def check_report_only(out: Path, missing: Mapping[str, str]) -> None:
    """`--report-only` refuses to replace a report with one of fewer sub-runs: PlanError naming
    the unfinished sub-runs (`missing`: name -> why) when OUT/REPORT.md exists."""
    if not missing or not (Path(out) / REPORT).exists():
        return
    names = list(missing)
    more = f" and {len(names) - 1} more" if len(names) > 1 else ""
    raise PlanError(
        f"--report-only would replace {Path(out) / REPORT} with a report of fewer sub-runs: "
        f"{Path(out) / RUNS_DIR / names[0]}{more} not finished; run the study without "
        "--report-only first"
    )


def claim_study_output(out: Path, command: str, force: bool = False) -> Path:
    """Claim OUT for study `command` ("study paper", ...) before any work: a missing or empty
    folder, or one holding this study (its runs continue), is taken; with `force` this
    study's earlier folder is emptied first (but for other studies' folders inside it); another
    command's run folder or a non-empty folder of no pullup-jsb run (a user's REPORT.md) never
    (OutputError, one sentence)."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise OutputError(f"cannot use {out} as an output folder: it is a file")
    owner = marked_command(out) if out.is_dir() else None
    if owner is None and out.is_dir() and any(out.glob(f"{RUNS_DIR}/*/{DONE}")):
        owner = command  # a study folder of a version before the marker: its runs continue
    if out.is_dir() and any(out.iterdir()) and owner != command:
        what = f"a run of {owner}" if owner else "no pullup-jsb run"
        raise OutputError(f"{out} is not empty and holds {what}; choose another --out")
    if force and owner == command:
        import shutil

        for entry in out.iterdir():
            if entry.is_dir() and not entry.is_symlink():
                if marked_command(entry) is None:  # another study's folder inside is kept
                    shutil.rmtree(entry)
            else:
                entry.unlink()
    check_writable(out)
    if marked_command(out) != command or force:
        write_text_atomic(out / MARKER, json.dumps({"command": command}) + "\n")
    return out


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


# -- the study run ------------------------------------------------------------------------------
class StudyResult(Protocol):
    """What a study's `run` returns and `pullup-jsb study NAME` reads (harness/cli/study.py):
    the finished sub-runs' markers, the names this invocation skipped as finished, the
    unfinished ones (`missing`: name -> why) and `notes`, what the command says besides its
    report (the paper study's comparisons it could not make; none for the others)."""

    @property
    def markers(self) -> Collection[Any]: ...

    @property
    def skipped(self) -> Sequence[str]: ...

    @property
    def missing(self) -> Mapping[str, str]: ...

    @property
    def notes(self) -> Sequence[str]: ...
