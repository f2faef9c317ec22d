"""Control laws compared at the same tuning budget, in one resumable run (`pullup-jsb study
laws`): does the airspeed schedule K(V) of the paper's pitch PID (§2.3, Eq. 11) pay off?

A plan (`data/studies/laws.toml`, validated on load) names the laws (harness/flight/laws/), one
strategy and importance vector, the seeds and sizes, and the Monte Carlo (paper §4.2) that
each tuned gain set flies. Sub-runs, each in `OUT/runs/NAME` (git-ignored): a `pullup-jsb tune
--law LAW --seed S` per law and seed, then a `pullup-jsb monte-carlo` of that run's
best_gains.json. A finished sub-run leaves `done.json` and is skipped when the study runs
again; an unfinished tuning run resumes from its checkpoint. `harness.studies.laws_report`
reads the folders back.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from harness.common.errors import SEED_MAX
from harness.config.noise_mode import NoiseMode
from harness.config.study import Study, load_study, table_field
from harness.flight.laws import LAWS, law_for
from harness.runs.farm import Farm, executor_factory
from harness.runs.monte_carlo import MonteCarloJob, run_monte_carlo, write_outputs
from harness.studies.framework import (
    RUNS_DIR,
    Context,
    PlanError,
    Progress,
    SharedPool,
    SubRun,
    Tick,
    aircraft_identity,
    plan_sizes,
    planned_file,
    read_plan,
    run_sub_runs,
    seed_list,
    share,
    shown,
)
from harness.studies.reproduction import NOISE_MODES
from harness.tuning.job import BEST, CHECKPOINT, TuneConfig, TuneJob

DONE_FORMAT = "pullup-jsb study laws sub-run"


def default_laws_plan_path() -> Path:
    from harness.common.paths import data_dir

    return data_dir() / "studies" / "laws.toml"


@dataclass(frozen=True)
class LawSizes:
    """Tuning seeds (the same for every law), GA sizes, Monte Carlo drops per tuned gain set."""

    seeds: tuple[int, ...] = seed_list()
    population: int = table_field(4, 100000, even=True)  # as the study's [ga] population
    generations: int = table_field(1, 100000)
    mc_runs: int = table_field(1, 1_000_000)


@dataclass(frozen=True)
class LawsMonteCarlo:
    """[monte_carlo]: the seed (no tuning seed) and the noise of every tuned set's Monte Carlo."""

    seed: int = table_field(0, SEED_MAX)
    noise: str = table_field(choices=NOISE_MODES)


@dataclass(frozen=True)
class LawsShipped:
    """[shipped]: `study laws --shipped` (harness/studies/laws_shipped.py): Monte Carlo drops
    per shipped gain set, and the study the `-robust` sets were tuned on and fly."""

    runs: int = table_field(1, 1_000_000)
    robust_study: Path


@dataclass(frozen=True)
class LawsFindings:
    """[findings]: Welch's t level."""

    alpha: float = share()


@dataclass(frozen=True)
class LawsPlanFile:
    """A laws plan file as written (data/studies/laws.toml)."""

    study: Path
    laws: tuple[str, ...] = table_field(choices=tuple(LAWS), distinct=True)
    strategy: str = table_field(choices=("A", "B"))
    priority: str
    full: LawSizes
    quick: LawSizes
    monte_carlo: LawsMonteCarlo
    findings: LawsFindings
    shipped: LawsShipped


@dataclass(frozen=True)
class LawsPlan:
    """A loaded plan: the study, the laws (the paper's first), strategy and priority, sizes
    (full or quick), the Monte Carlo seed and noise, Welch's t level."""

    source: Path
    study_path: Path
    study: Study
    quick: bool
    laws: tuple[str, ...]
    strategy: str
    priority: str
    sizes: LawSizes
    mc_seed: int
    mc_noise: NoiseMode
    alpha: float
    shipped_runs: int
    shipped_robust_study: Path
    aircraft: Path | None = None  # --aircraft: flown instead of the study's


def load_laws_plan(
    path: Path | None = None,
    quick: bool = False,
    seeds: int | None = None,
    aircraft: Path | None = None,
) -> LawsPlan:
    """Read and validate a plan; `quick` takes its [quick] sizes, `seeds` N the seeds 1..N,
    `aircraft` flies that folder instead of the study's."""
    path = Path(path) if path is not None else default_laws_plan_path()
    return read_plan(path, LawsPlanFile, lambda raw: _build(path, raw, quick, seeds, aircraft))


def _build(
    path: Path, raw: LawsPlanFile, quick: bool, seeds: int | None, aircraft: Path | None
) -> LawsPlan:
    study_path = (path.parent / raw.study).resolve()
    study = load_study(study_path, aircraft)
    for law in raw.laws:
        law_for(study, law)  # the study must define every law's table
    if len(raw.laws) < 2:
        raise PlanError("laws needs at least two laws to compare")
    if raw.priority not in study.objectives.priorities:
        raise PlanError(f"priority {raw.priority!r} is not in the study's priorities")
    sizes = plan_sizes(raw.full, raw.quick, quick, seeds)
    mc = raw.monte_carlo
    if mc.seed in sizes.seeds:
        raise PlanError(f"monte_carlo.seed {mc.seed} is a tuning seed; pick an unused one")
    robust_path = (path.parent / raw.shipped.robust_study).resolve()
    robust = load_study(robust_path)
    for law in raw.laws:
        law_for(robust, law)
    if mc.seed in (study.robust.scenario_seed, robust.robust.scenario_seed):
        raise PlanError(f"monte_carlo.seed {mc.seed} is robust tuning's scenario seed")
    return LawsPlan(
        path, study_path, study, quick, raw.laws, raw.strategy, raw.priority, sizes,
        mc.seed, NoiseMode(mc.noise), raw.findings.alpha, raw.shipped.runs, robust_path,
        aircraft,
    )  # fmt: skip


@dataclass(frozen=True)
class LawTune:
    """One tuning run: a law and a seed."""

    law: str
    seed: int

    @property
    def name(self) -> str:
        return f"tune-{self.law}-seed{self.seed}"

    def config(self, plan: LawsPlan) -> TuneConfig:
        s = plan.sizes
        return TuneConfig(
            plan.strategy, plan.priority, s.population, s.generations, self.seed, law=self.law
        )

    def identity(self, ctx: Context) -> dict[str, Any]:
        plan = ctx.plan
        return {
            "name": self.name,
            "study": planned_file(plan.study_path, plan.source),
            "config": asdict(self.config(plan)),
            **aircraft_identity(plan.aircraft),
        }

    def command(self, ctx: Context) -> str:
        c = self.config(ctx.plan)
        return (
            f"pullup-jsb tune --study {shown(ctx.plan.study_path)} --law {c.law} --strategy "
            f"{c.strategy} --priority {c.priority} --pop {c.pop_size} --gens {c.n_generations} "
            f"--seed {c.seed} --out {shown(ctx.folder(self.name))}"
        )

    def total(self, ctx: Context) -> int:
        return ctx.plan.sizes.generations

    def blocked(self, ctx: Context, markers: Mapping[str, dict[str, Any]]) -> str:
        return ""

    def execute(self, ctx: Context, tick: Tick) -> dict[str, Any]:
        """Run (or resume) the tuning run on the shared pool."""
        plan, folder = ctx.plan, ctx.folder(self.name)
        job = TuneJob(plan.study, self.config(plan), Farm(plan.study, lambda: ctx.pool), folder)
        result = job.run((folder / CHECKPOINT).exists(), lambda r: tick(r.generation + 1))
        return {"passed": result.best is not None, "tune_elapsed_s": result.elapsed_s}


@dataclass(frozen=True)
class LawMonteCarlo:
    """The Monte Carlo of one tuning run's chosen gains."""

    tune: LawTune

    @property
    def name(self) -> str:
        return f"mc-{self.tune.law}-seed{self.tune.seed}"

    def identity(self, ctx: Context) -> dict[str, Any]:
        plan = ctx.plan
        return {
            "name": self.name,
            "study": planned_file(plan.study_path, plan.source),
            "tune": self.tune.identity(ctx),
            "runs": plan.sizes.mc_runs,
            "seed": plan.mc_seed,
            "noise": plan.mc_noise.value,
        }

    def gains(self, ctx: Context) -> Path:
        return ctx.folder(self.tune.name) / BEST

    def command(self, ctx: Context) -> str:
        plan = ctx.plan
        return (
            f"pullup-jsb monte-carlo --study {shown(plan.study_path)} --gains "
            f"{shown(self.gains(ctx))} --runs {plan.sizes.mc_runs} --seed {plan.mc_seed} "
            f"--noise {plan.mc_noise.value} --out {shown(ctx.folder(self.name))}"
        )

    def total(self, ctx: Context) -> int:
        return 1

    def blocked(self, ctx: Context, markers: Mapping[str, dict[str, Any]]) -> str:
        """Why the Monte Carlo can never fly: no individual of its finished tuning run passed
        (no gains to fly)."""
        tune = markers.get(self.tune.name)
        if tune is None or tune.get("passed"):
            return ""
        return f"its tuning run {self.tune.name} found no individual that pulled up (no gains)"

    def execute(self, ctx: Context, tick: Tick) -> dict[str, Any]:
        """Fly the Monte Carlo of the tuning run's best_gains.json."""
        plan, folder = ctx.plan, ctx.folder(self.name)
        job = MonteCarloJob(
            plan.study_path, self.gains(ctx), plan.sizes.mc_runs, plan.mc_seed, plan.mc_noise,
            ctx.workers, law=self.tune.law, aircraft=plan.aircraft,
        )  # fmt: skip
        result = run_monte_carlo(job)
        folder.mkdir(parents=True, exist_ok=True)
        write_outputs(result, folder)
        tick(1)
        return {}


def tune_runs(plan: LawsPlan) -> list[LawTune]:
    """Seed by seed, every law: a study stopped early has whole seeds to compare."""
    return [LawTune(law, seed) for seed in plan.sizes.seeds for law in plan.laws]


@dataclass
class LawsRun:
    """A study run: the plan, its folder, the finished sub-runs' markers (by name), the names
    this invocation skipped as finished, the unfinished ones, and its wall time (s)."""

    plan: LawsPlan
    out: Path
    markers: dict[str, dict[str, Any]]
    skipped: list[str]
    wall_s: float
    missing: dict[str, str] = field(default_factory=dict)
    notes: tuple[str, ...] = ()  # nothing besides the report (`StudyResult`)

    def folder(self, name: str) -> Path:
        return self.out / RUNS_DIR / name


def run_laws_study(
    plan: LawsPlan,
    out: Path,
    workers: int | None = None,
    progress: Progress | None = None,
    run: bool = True,
) -> LawsRun:
    """Run every unfinished sub-run (none with `run` False: only read the finished ones): the
    tuning runs, then the Monte Carlo of each one whose best individual passed."""
    tunes = tune_runs(plan)
    runs: list[SubRun] = [*tunes, *(LawMonteCarlo(t) for t in tunes)]
    with SharedPool(executor_factory(plan.study, workers)) as pool:
        ctx = Context(plan, Path(out), workers, pool)
        book = run_sub_runs(runs, ctx, DONE_FORMAT, progress, run)
    return LawsRun(plan, Path(out), book.markers, book.skipped, book.wall_s, book.missing)
