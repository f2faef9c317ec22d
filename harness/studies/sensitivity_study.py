"""Which parameters decide the pull-up, per gain set (`pullup-jsb study sensitivity`,
docs/sensitivity.md): one `pullup-jsb sensitivity` run (harness/runs/sensitivity/) per set of
the plan (data/studies/sensitivity.toml: the paper-mode and the robust gains of the paper's
law, the best law of `study laws --shipped`, the paper's gains on the calibrated aircraft),
each on the study it flies, with the same method, N, seed and noise.

Sub-runs in `OUT/runs/<method>-<set>`, each finished one with its `done.json` (skipped when
the study runs again); an unfinished one resumes from its checkpoint (a killed study loses at
most one batch of drops). `harness.studies.sensitivity_report` reads the folders back.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from harness.common.errors import SEED_MAX
from harness.common.files import read_user_file
from harness.config.study import load_study, study_digest, table_field
from harness.flight.laws import load_gains
from harness.runs.sensitivity.job import (
    CHECKPOINT,
    SensitivityJob,
    read_checkpoint,
    run_sensitivity,
)
from harness.runs.sensitivity.methods import METHODS, check_size, rows_per_unit
from harness.runs.sensitivity.problem import SensitivityError, drop_problem
from harness.studies.framework import (
    RUNS_DIR,
    Context,
    PlanError,
    Progress,
    Tick,
    aircraft_identity,
    planned_file,
    read_plan,
    run_sub_runs,
    shown,
)
from harness.studies.laws_shipped import gains_digest
from harness.studies.reproduction import NOISE_MODES

DONE_FORMAT = "pullup-jsb study sensitivity sub-run"
SET_KEYS = {"study", "gains", "law"}


def default_sensitivity_plan_path() -> Path:
    from harness.common.paths import data_dir

    return data_dir() / "studies" / "sensitivity.toml"


@dataclass(frozen=True)
class SensitivitySize:
    """The method's N (Sobol base samples, Morris trajectories, rsa rows)."""

    n: int = table_field(2, 1_000_000)


@dataclass(frozen=True)
class SensitivityPlanFile:
    """A sensitivity plan file as written (data/studies/sensitivity.toml)."""

    full: SensitivitySize
    quick: SensitivitySize
    sets: dict[str, dict]
    method: str = table_field(choices=METHODS)
    seed: int = table_field(0, SEED_MAX)
    noise: str = table_field(choices=NOISE_MODES)


@dataclass(frozen=True)
class GainSet:
    """One set of the plan: its name, the study it flies, its gains file (None: the law's
    shipped ones) and law (None: the gains file's)."""

    name: str
    study: Path
    gains: Path | None
    law: str | None


@dataclass(frozen=True)
class SensitivityPlan:
    """A loaded plan: the method, N (full or quick), seed, noise and the gain sets."""

    source: Path
    method: str
    n: int
    seed: int
    noise: str
    quick: bool
    sets: tuple[GainSet, ...]
    aircraft: Path | None = None  # --aircraft: flown instead of each study's

    @property
    def study(self):
        """The first set's study (the one the study command names as its source)."""
        return load_study(self.sets[0].study, self.aircraft)


def load_sensitivity_plan(
    path: Path | None = None,
    quick: bool = False,
    seeds: int | None = None,
    aircraft: Path | None = None,
) -> SensitivityPlan:
    """Read and validate a plan; `quick` takes its [quick] N. (`seeds` is no option of this
    study: one sample seed serves every set.)"""
    if seeds is not None:
        raise PlanError("study sensitivity has one sample seed (the plan's): drop --seeds")
    path = Path(path) if path is not None else default_sensitivity_plan_path()
    return read_plan(path, SensitivityPlanFile, lambda raw: _build(path, raw, quick, aircraft))


def _build(
    path: Path, raw: SensitivityPlanFile, quick: bool, aircraft: Path | None
) -> SensitivityPlan:
    n = (raw.quick if quick else raw.full).n
    try:
        check_size(raw.method, n)
    except SensitivityError as exc:
        raise PlanError(str(exc)) from None
    if not raw.sets:
        raise PlanError("sets needs at least one gain set")
    sets = []
    for name, entry in raw.sets.items():
        unknown = sorted(set(entry) - SET_KEYS)
        if unknown or "study" not in entry:
            raise PlanError(f"sets.{name} takes study, gains and law (study required)")
        study = (path.parent / entry["study"]).resolve()
        gains = (path.parent / entry["gains"]).resolve() if "gains" in entry else None
        load_study(study, aircraft)  # a bad study is said now, not after the first set
        if gains is not None:
            read_user_file(gains, f"sets.{name}.gains", PlanError)
        sets.append(GainSet(name, study, gains, entry.get("law")))
    return SensitivityPlan(path, raw.method, n, raw.seed, raw.noise, quick, tuple(sets),
                           aircraft)  # fmt: skip


@dataclass(frozen=True)
class SensitivitySub:
    """One gain set's `pullup-jsb sensitivity` run."""

    gain_set: GainSet
    method: str

    @property
    def name(self) -> str:
        return f"{self.method}-{self.gain_set.name}"

    def job(self, ctx: Context) -> SensitivityJob:
        plan, s = ctx.plan, self.gain_set
        gains = str(s.gains) if s.gains else None
        aircraft = str(plan.aircraft) if plan.aircraft else None
        return SensitivityJob(
            plan.method, plan.n, plan.seed, noise=plan.noise, law=s.law, gains_path=gains,
            study_path=str(s.study), aircraft_path=aircraft,
        )  # fmt: skip

    def identity(self, ctx: Context) -> dict[str, Any]:
        plan, s = ctx.plan, self.gain_set
        return {
            "name": self.name, "study": planned_file(s.study, plan.source), "law": s.law,
            "gains_sha256": gains_digest(s.gains) if s.gains else "",
            "method": plan.method, "n": plan.n, "seed": plan.seed, "noise": plan.noise,
            **aircraft_identity(plan.aircraft),
        }  # fmt: skip

    def command(self, ctx: Context) -> str:
        plan, s = ctx.plan, self.gain_set
        gains = f" --gains {shown(s.gains)}" if s.gains else ""
        law = f" --law {s.law}" if s.law else ""
        return (
            f"pullup-jsb sensitivity --method {plan.method} -n {plan.n} --seed {plan.seed} "
            f"--noise {plan.noise} --study {shown(s.study)}{gains}{law} --out "
            f"{shown(ctx.folder(self.name))}"
        )

    def total(self, ctx: Context) -> int:
        plan = ctx.plan
        d = len(drop_problem(load_study(self.gain_set.study, plan.aircraft)).names)
        return plan.n * rows_per_unit(plan.method, d)

    def blocked(self, ctx: Context, markers: Mapping[str, dict[str, Any]]) -> str:
        g = self.gain_set.gains
        return "" if g is None or g.is_file() else f"no gains file {shown(g)}"

    def execute(self, ctx: Context, tick: Tick) -> dict[str, Any]:
        """Fly (or resume) the set's analysis and write its outputs."""
        folder = ctx.folder(self.name)
        done = [0]

        def advance(k: int) -> None:
            done[0] += k
            tick(done[0])

        job = self.job(ctx)
        resume = (folder / CHECKPOINT).exists()
        if resume:  # its request read back, its inputs checked to be the set's
            self._check_resumable(ctx, folder)
            job = SensitivityJob(job.method, job.n, job.seed, noise=job.noise)
        # no checkpoint: nothing was flown there yet (a kill before the first batch)
        result = run_sensitivity(
            job, folder, force=not resume, resume=resume, workers=ctx.workers,
            on_start=lambda total, at: advance(at), on_done=advance,
        )  # fmt: skip
        return {"set": self.gain_set.name, "rows": len(result.findings.table)}

    def _check_resumable(self, ctx: Context, folder: Path) -> None:
        """A checkpointed run in the set's folder must fly the set's study and gains (the run
        checks the rest: method, N, seed, noise, problem)."""
        s = self.gain_set
        identity = read_checkpoint(folder / CHECKPOINT).get("identity") or {}
        study = load_study(s.study, ctx.plan.aircraft)
        gains = load_gains(s.gains, s.law)
        if (
            identity.get("study_sha256") != study_digest(study)
            or identity.get("gains") != gains.as_dict()
        ):
            raise PlanError(f"{folder} holds a sensitivity run of other inputs than set "
                            f"{s.name}; choose another --out")  # fmt: skip


def sub_runs(plan: SensitivityPlan) -> list[SensitivitySub]:
    return [SensitivitySub(s, plan.method) for s in plan.sets]


@dataclass
class SensitivityStudyRun:
    """A sensitivity study run: the plan, its folder, the finished sets' markers (by name),
    the names skipped as finished, the unfinished ones, the wall time (s)."""

    plan: SensitivityPlan
    out: Path
    markers: dict[str, dict[str, Any]]
    skipped: list[str]
    missing: dict[str, str]
    wall_s: float
    notes: tuple[str, ...] = ()  # nothing besides the report (`StudyResult`)

    def folder(self, name: str) -> Path:
        return self.out / RUNS_DIR / name


def run_sensitivity_study(
    plan: SensitivityPlan,
    out: Path,
    workers: int | None = None,
    progress: Progress | None = None,
    run: bool = True,
) -> SensitivityStudyRun:
    """Run every set that has not finished (none with `run` False: only read the finished)."""
    ctx = Context(plan, Path(out), workers)
    book = run_sub_runs(sub_runs(plan), ctx, DONE_FORMAT, progress, run)
    missing = book.missing | book.blocked
    return SensitivityStudyRun(plan, Path(out), book.markers, book.skipped, missing, book.wall_s)
