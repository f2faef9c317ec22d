"""The readings of §3.5 on the drop problem, in one resumable run (`pullup-jsb study priority`).

A plan (`data/studies/priority.toml`, validated on load) names readings — a strategy and the
study's [ga] reading keys `fc_role`, `segments`, `failed_dominance` (docs/nsga2.md) — and runs:
every convergence reading with the paper's importance vector (rp = 1 share per generation,
Fig. 7; hypervolume of the final Ps), and every variant of Table 7 plus a control under each
variant reading (Table 8), each over the plan's seeds.

Each sub-run is a `pullup-jsb tune` into `OUT/runs/NAME` (git-ignored) with the reading's study
written beside it as `study.toml`; a finished one leaves `done.json` and is skipped when the
study runs again, an unfinished one resumes from its checkpoint. `harness.studies.priority_report`
reads the folders back.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from harness.common.files import write_text_atomic
from harness.config.study import Study, load_study, resolved_toml, table_field
from harness.runs.farm import Farm, executor_factory
from harness.studies.framework import (
    RUNS_DIR,
    Context,
    PlanError,
    Progress,
    SharedPool,
    Tick,
    aircraft_identity,
    plan_sizes,
    planned_file,
    read_plan,
    run_sub_runs,
    seed_list,
    share,
)
from harness.studies.reproduction import load_plan, run_tune_job, tune_command
from harness.tuning.job import TuneConfig, TuneJob

DONE_FORMAT = "pullup-jsb study priority sub-run"
STUDY_FILE = "study.toml"  # the reading's study beside its tuning run
READING_KEYS = {
    "fc_role": ("parents", "survival"),
    "segments": ("range", "rank"),
    "failed_dominance": ("paper", "constrained"),
}
"""The [ga] keys a reading sets, and their values (harness/config/study.py validates them too)."""


def default_priority_plan_path() -> Path:
    from harness.common.paths import data_dir

    return data_dir() / "studies" / "priority.toml"


@dataclass(frozen=True)
class Reading:
    """A strategy ("A" or "B") and the [ga] reading keys it runs with; `name` is its key in
    the plan's [readings]."""

    strategy: str = table_field(choices=("A", "B"))
    fc_role: str = table_field(choices=READING_KEYS["fc_role"])
    segments: str = table_field(choices=READING_KEYS["segments"])
    failed_dominance: str = table_field(choices=READING_KEYS["failed_dominance"])
    name: str = table_field(internal=True)

    def keys(self) -> dict[str, str]:
        return {k: getattr(self, k) for k in READING_KEYS}

    def study(self, base: Study) -> Study:
        """The base study with this reading's [ga] keys set."""
        return replace(base, ga=replace(base.ga, **self.keys()))


@dataclass(frozen=True)
class PrioritySizes:
    seeds: tuple[int, ...] = seed_list()
    population: int = table_field(4, 100000, even=True)  # as the study's [ga] population
    generations: int = table_field(1, 100000)


@dataclass(frozen=True)
class PriorityCriteria:
    """Welch's t level, Fig. 7's "no less than 85 %" share, the stable-share rule."""

    alpha: float = share()
    share_high: float = share()
    stable_band: float = share()
    final_window: float = share()


@dataclass(frozen=True)
class PriorityRuns:
    """[runs]: the convergence readings and their importance vector, the variant readings, the
    variants of Table 7 and the control (names of [readings] and of the study's priorities)."""

    convergence: tuple[str, ...] = table_field(distinct=True)
    convergence_priority: str
    variant_readings: tuple[str, ...] = table_field(distinct=True)
    variants: tuple[str, ...] = table_field(distinct=True)
    control: str


@dataclass(frozen=True)
class PriorityPlanFile:
    """A priority plan file as written (data/studies/priority.toml)."""

    study: Path
    paper: Path
    full: PrioritySizes
    quick: PrioritySizes
    readings: dict[str, Reading]
    runs: PriorityRuns
    findings: PriorityCriteria


@dataclass(frozen=True)
class PriorityPlan:
    """A loaded plan: sizes (full or quick), readings, the runs, the verdict criteria and the
    paper's values (`paper[table][key]`, from the reproduction plan it names)."""

    source: Path
    study_path: Path
    study: Study
    quick: bool
    sizes: PrioritySizes
    readings: dict[str, Reading]
    convergence: tuple[str, ...]
    convergence_priority: str
    variant_readings: tuple[str, ...]
    variants: tuple[str, ...]
    control: str
    criteria: PriorityCriteria
    paper: dict[str, dict[str, Any]]
    aircraft: Path | None = None  # --aircraft: flown instead of the study's


def load_priority_plan(
    path: Path | None = None,
    quick: bool = False,
    seeds: int | None = None,
    aircraft: Path | None = None,
) -> PriorityPlan:
    """Read and validate a plan; `quick` takes its [quick] sizes, `seeds` N the seeds 1..N,
    `aircraft` flies that folder instead of the study's."""
    path = Path(path) if path is not None else default_priority_plan_path()
    return read_plan(path, PriorityPlanFile, lambda raw: _build(path, raw, quick, seeds, aircraft))


def _build(
    path: Path, raw: PriorityPlanFile, quick: bool, seeds: int | None, aircraft: Path | None
) -> PriorityPlan:
    readings = {name: replace(r, name=name) for name, r in raw.readings.items()}
    runs = raw.runs
    for key in ("convergence", "variant_readings"):
        unknown = [r for r in getattr(runs, key) if r not in readings]
        if unknown:
            raise PlanError(f"runs.{key}: {unknown[0]} is not in [readings]")
    study_path = path.parent / raw.study
    study = load_study(study_path, aircraft)
    priorities = (runs.convergence_priority, runs.control, *runs.variants)
    unknown = [p for p in priorities if p not in study.objectives.priorities]
    if unknown:
        raise PlanError(f"runs: {unknown[0]} is not in the study's [objectives.priorities]")
    return PriorityPlan(
        path,
        study_path,
        study,
        quick,
        plan_sizes(raw.full, raw.quick, quick, seeds),
        readings,
        runs.convergence,
        runs.convergence_priority,
        runs.variant_readings,
        runs.variants,
        runs.control,
        raw.findings,
        load_plan(path.parent / raw.paper).paper,
        aircraft,
    )


@dataclass(frozen=True)
class ReadingRun:
    """One tuning run: a reading, a priority vector of the study, a seed."""

    reading: Reading
    priority: str
    seed: int

    @property
    def name(self) -> str:
        return f"tune-{self.reading.name}-{self.priority}-seed{self.seed}"

    def config(self, plan: PriorityPlan) -> TuneConfig:
        s = plan.sizes
        strategy = self.reading.strategy
        return TuneConfig(strategy, self.priority, s.population, s.generations, self.seed)

    def identity(self, ctx: Context) -> dict[str, Any]:
        """What decides the run's result (a marker with another identity is another run)."""
        return {
            "name": self.name,
            "study": planned_file(ctx.plan.study_path, ctx.plan.source),
            "config": asdict(self.config(ctx.plan)),
            "reading": self.reading.keys(),
            **aircraft_identity(ctx.plan.aircraft),
        }

    def command(self, ctx: Context) -> str:
        """The equivalent `pullup-jsb tune` command."""
        folder = ctx.folder(self.name)
        return tune_command(folder / STUDY_FILE, self.config(ctx.plan), folder)

    def total(self, ctx: Context) -> int:
        return ctx.plan.sizes.generations

    def blocked(self, ctx: Context, markers: Mapping[str, dict[str, Any]]) -> str:
        return ""

    def execute(self, ctx: Context, tick: Tick) -> dict[str, Any]:
        """Run (or resume) the tuning run on the shared pool with the reading's study, written
        beside it as study.toml (the resolved study: `tune --study` flies it again)."""
        plan, folder = ctx.plan, ctx.folder(self.name)
        study = self.reading.study(plan.study)
        if not (folder / STUDY_FILE).exists():
            write_text_atomic(folder / STUDY_FILE, resolved_toml(study))
        study = replace(study, source=str(folder / STUDY_FILE))
        farm = Farm(plan.study, lambda: ctx.pool)  # a fresh cache and counters per run
        job = TuneJob(study, self.config(plan), farm, folder, figures=False)
        result = run_tune_job(job, tick)
        return {"tune_elapsed_s": result.elapsed_s, "counters": result.counters}


def convergence_runs(plan: PriorityPlan) -> list[ReadingRun]:
    """Each convergence reading with the paper's importance vector, over the seeds."""
    return [
        ReadingRun(plan.readings[r], plan.convergence_priority, seed)
        for r in plan.convergence
        for seed in plan.sizes.seeds
    ]


def variant_runs(plan: PriorityPlan, readings: tuple[str, ...] | None = None) -> list[ReadingRun]:
    """Each variant and the control under each variant reading, over the seeds."""
    return [
        ReadingRun(plan.readings[r], v, seed)
        for r in (plan.variant_readings if readings is None else readings)
        for v in (*plan.variants, plan.control)
        for seed in plan.sizes.seeds
    ]


def sub_runs(plan: PriorityPlan) -> list[ReadingRun]:
    """In the order they run: the first variant reading's runs (the plan lists the reading in
    question first), the convergence runs, then the other variant readings' runs — so that a
    study stopped early has whole blocks of seeds to compare."""
    first, *rest = plan.variant_readings
    later = variant_runs(plan, tuple(rest))
    return [*variant_runs(plan, (first,)), *convergence_runs(plan), *later]


@dataclass
class PriorityRun:
    """A study run: the plan, its folder, the finished sub-runs' markers (by name), the names
    this invocation skipped as finished, the unfinished ones, and this invocation's wall time
    (s)."""

    plan: PriorityPlan
    out: Path
    markers: dict[str, dict[str, Any]]
    skipped: list[str]
    wall_s: float
    missing: dict[str, str] = field(default_factory=dict)
    notes: tuple[str, ...] = ()  # nothing besides the report (`StudyResult`)

    def folder(self, run: ReadingRun) -> Path:
        return self.out / RUNS_DIR / run.name


def run_priority_study(
    plan: PriorityPlan,
    out: Path,
    workers: int | None = None,
    progress: Progress | None = None,
    run: bool = True,
) -> PriorityRun:
    """Run every unfinished sub-run (none with `run` False: only read the finished ones)."""
    with SharedPool(executor_factory(plan.study, workers)) as pool:
        ctx = Context(plan, Path(out), workers, pool)
        book = run_sub_runs(sub_runs(plan), ctx, DONE_FORMAT, progress, run)
    return PriorityRun(plan, Path(out), book.markers, book.skipped, book.wall_s, book.missing)
