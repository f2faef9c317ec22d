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

import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from harness.common.errors import SEED_MAX
from harness.common.files import write_json_atomic
from harness.config.noise_mode import NoiseMode
from harness.config.study import Study, load_study, table_field
from harness.flight.laws import LAWS, law_for
from harness.runs.farm import Farm, executor_factory
from harness.runs.monte_carlo import MonteCarloJob, run_monte_carlo, write_outputs
from harness.studies.reproduction import (
    DONE,
    NOISE_MODES,
    RUNS_DIR,
    NoProgress,
    PlanError,
    Progress,
    read_done,
    read_plan,
    seed_list,
    share,
    shown,
)
from harness.studies.subruns import SharedPool, SubRunBook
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


def load_laws_plan(path: Path | None = None, quick: bool = False) -> LawsPlan:
    """Read and validate a plan; `quick` takes its [quick] sizes."""
    path = Path(path) if path is not None else default_laws_plan_path()
    return read_plan(path, LawsPlanFile, lambda raw: _build(path, raw, quick))


def _build(path: Path, raw: LawsPlanFile, quick: bool) -> LawsPlan:
    study_path = (path.parent / raw.study).resolve()
    study = load_study(study_path)
    for law in raw.laws:
        law_for(study, law)  # the study must define every law's table
    if len(raw.laws) < 2:
        raise PlanError("laws needs at least two laws to compare")
    if raw.priority not in study.objectives.priorities:
        raise PlanError(f"priority {raw.priority!r} is not in the study's priorities")
    sizes = raw.quick if quick else raw.full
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

    def identity(self, plan: LawsPlan) -> dict[str, Any]:
        config = asdict(self.config(plan))
        return {"name": self.name, "study": str(plan.study_path), "config": config}

    def command(self, plan: LawsPlan, folder: Path) -> str:
        c = self.config(plan)
        return (
            f"pullup-jsb tune --study {shown(plan.study_path)} --law {c.law} --strategy "
            f"{c.strategy} --priority {c.priority} --pop {c.pop_size} --gens {c.n_generations} "
            f"--seed {c.seed} --out {shown(folder)}"
        )


@dataclass(frozen=True)
class LawMonteCarlo:
    """The Monte Carlo of one tuning run's chosen gains."""

    tune: LawTune

    @property
    def name(self) -> str:
        return f"mc-{self.tune.law}-seed{self.tune.seed}"

    def identity(self, plan: LawsPlan) -> dict[str, Any]:
        return {
            "name": self.name,
            "study": str(plan.study_path),
            "tune": self.tune.identity(plan),
            "runs": plan.sizes.mc_runs,
            "seed": plan.mc_seed,
            "noise": plan.mc_noise.value,
        }

    def command(self, plan: LawsPlan, gains: Path, folder: Path) -> str:
        return (
            f"pullup-jsb monte-carlo --study {shown(plan.study_path)} --gains {shown(gains)} "
            f"--runs {plan.sizes.mc_runs} --seed {plan.mc_seed} --noise {plan.mc_noise.value} "
            f"--out {shown(folder)}"
        )


def tune_runs(plan: LawsPlan) -> list[LawTune]:
    """Seed by seed, every law: a study stopped early has whole seeds to compare."""
    return [LawTune(law, seed) for seed in plan.sizes.seeds for law in plan.laws]


@dataclass
class LawsRun:
    """A study run: the plan, its folder, the finished sub-runs' markers (by name), the names
    this invocation skipped as finished, and its wall time (s)."""

    plan: LawsPlan
    out: Path
    markers: dict[str, dict[str, Any]]
    skipped: list[str]
    wall_s: float

    def folder(self, name: str) -> Path:
        return self.out / RUNS_DIR / name


def read_marker(identity: dict[str, Any], folder: Path) -> dict[str, Any] | None:
    return read_done(folder, DONE_FORMAT, identity)


def _marker(identity: dict[str, Any], command: str, started: float, **extra: Any) -> dict:
    wall = time.perf_counter() - started
    return {"format": DONE_FORMAT, **identity, "command": command, "wall_s": wall, **extra}


def run_tune(run: LawTune, plan: LawsPlan, folder: Path, pool: SharedPool, progress) -> dict:
    """Run (or resume) one tuning run and write its done marker."""
    started = time.perf_counter()
    job = TuneJob(plan.study, run.config(plan), Farm(plan.study, lambda: pool), folder)
    result = job.run((folder / CHECKPOINT).exists(), lambda r: progress.step(r.generation + 1))
    command = run.command(plan, folder)
    marker = _marker(
        run.identity(plan), command, started,
        passed=result.best is not None, tune_elapsed_s=result.elapsed_s,
    )  # fmt: skip
    write_json_atomic(folder / DONE, marker)
    return marker


def run_monte_carlo_of(run: LawMonteCarlo, plan: LawsPlan, tuned: Path, folder: Path, workers):
    """Fly the Monte Carlo of a tuning run's best_gains.json and write its done marker."""
    started = time.perf_counter()
    gains = tuned / BEST
    job = MonteCarloJob(
        plan.study_path, gains, plan.sizes.mc_runs, plan.mc_seed, plan.mc_noise, workers,
        law=run.tune.law,
    )  # fmt: skip
    result = run_monte_carlo(job)
    folder.mkdir(parents=True, exist_ok=True)
    write_outputs(result, folder)
    marker = _marker(run.identity(plan), run.command(plan, gains, folder), started)
    write_json_atomic(folder / DONE, marker)
    return marker


def run_laws_study(
    plan: LawsPlan,
    out: Path,
    workers: int | None = None,
    progress: Progress | None = None,
    run: bool = True,
) -> LawsRun:
    """Run every unfinished sub-run (none with `run` False: only read the finished ones): the
    tuning runs, then the Monte Carlo of each one whose best individual passed."""
    progress = progress or NoProgress()
    started = time.perf_counter()
    result = LawsRun(plan, Path(out), {}, [], 0.0)
    tunes = tune_runs(plan)
    book = SubRunBook(result.markers, result.skipped, progress, 2 * len(tunes))
    with SharedPool(executor_factory(plan.study, workers)) as pool:
        for index, sub in enumerate(tunes):
            folder = result.folder(sub.name)

            def tune(sub=sub, folder=folder) -> dict[str, Any]:
                return run_tune(sub, plan, folder, pool, progress)

            marker = read_marker(sub.identity(plan), folder)
            book.visit(sub.name, marker, index, plan.sizes.generations, tune if run else None)
    for index, sub in enumerate(tunes, start=len(tunes)):
        mc, tuned = LawMonteCarlo(sub), result.folder(sub.name)
        folder = result.folder(mc.name)

        def fly(mc=mc, tuned=tuned, folder=folder) -> dict[str, Any]:
            return run_monte_carlo_of(mc, plan, tuned, folder, workers)

        passed = result.markers.get(sub.name, {}).get("passed", False)
        marker = read_marker(mc.identity(plan), folder)
        book.visit(mc.name, marker, index, 1, fly if run and passed else None)
    result.wall_s = time.perf_counter() - started
    return result
