"""The paper's studies in one resumable run (`pullup-jsb study paper`).

A plan (`data/studies/reproduction.toml`, validated on load) sizes the sub-runs: tuning runs of
Strategies A and B over several seeds (Table 6, Figs. 7, 8, 10), of the priority variants C–F
(Table 8, Fig. 11), the Monte Carlo of the tuned gains (Table 9, Fig. 15) and the replay of the
sample log in both modes (Table 10, Fig. 16); Table 5 comes from the tuning runs' step timings.

Each sub-run runs through the library API of its command (`TuneJob`, `run_monte_carlo`,
`replay`) into its own folder `OUT/runs/NAME` (git-ignored: histories and checkpoints are
bulky). A finished sub-run leaves `done.json` and is skipped when the study is run again; an
unfinished tuning run resumes from its checkpoint. `collect_tables` reads the folders back into
the tables the report (`harness.studies.report`) writes beside the paper's values.
"""

from __future__ import annotations

import json
import math
import re
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field, fields, make_dataclass, replace
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from harness.common.errors import SEED_MAX
from harness.common.files import write_json_atomic
from harness.common.paths import data_dir, default_gains_path
from harness.common.stats import mean_sd
from harness.config.gains import PitchGains, gains_text, save_gains
from harness.config.study import Study, load_study, repeated, table_field, table_of
from harness.flight.laws import gains_from_mapping, load_gains
from harness.nsga2 import TIMING_KEYS
from harness.runs.farm import make_farm
from harness.runs.monte_carlo import ENTRY_STATE, MonteCarloJob, NoiseMode, run_monte_carlo
from harness.runs.monte_carlo import write_outputs as write_mc_outputs
from harness.runs.replay import MODES, bias_pct, read_replay_log, replay
from harness.runs.replay import write_outputs as write_replay_outputs
from harness.runs.tasks import METRIC_NAMES
from harness.studies.framework import (
    RUNS_DIR,
    Book,
    Context,
    PlanError,
    Progress,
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
from harness.tuning.job import (
    CHECKPOINT,
    HISTORY,
    RUNTIME,
    TuneConfig,
    TuneJob,
    TuneResult,
    read_history,
)

INVOCATIONS = "invocations.json"
DONE_FORMAT = "pullup-jsb study sub-run"
PAPER_VARIANTS = ("C", "D", "E", "F")
GAINS = ("tuned", "shipped")  # or a table of the six genes


def default_plan_path() -> Path:
    return data_dir() / "studies" / "reproduction.toml"


# -- the plan -----------------------------------------------------------------------------------
NOISE_MODES = tuple(m.value for m in NoiseMode)


@dataclass(frozen=True)
class Sizes:
    """How large the study is: tuning seeds (A/B and variants), GA sizes, Monte Carlo runs."""

    seeds: tuple[int, ...] = seed_list()
    variant_seeds: tuple[int, ...] = seed_list()
    population: int = table_field(4, 100000, even=True)  # as the study's [ga] population
    generations: int = table_field(1, 100000)
    mc_runs: int = table_field(1, 1_000_000)


def _replay_gains(value: object, key: str) -> str | PitchGains:
    """`runs.replay_gains`: "tuned", "shipped" or a table of the six genes."""
    if isinstance(value, str) and value in GAINS:
        return value
    if isinstance(value, dict):
        return gains_from_mapping(value, key)
    raise PlanError(f"{key} must be one of {', '.join(GAINS)} or a table of the genes")


REPLAY_GAINS: Any = table_field(convert=_replay_gains)


@dataclass(frozen=True)
class Runs:
    """Which sub-runs: strategies, variants, Monte Carlo and replay settings (paths relative to
    the plan file)."""

    strategies: tuple[str, ...] = table_field(choices=("A", "B"), distinct=True)
    variants: tuple[str, ...] = table_field(distinct=True)
    variant_strategy: str = table_field(choices=("A", "B"))
    mc_seed: int = table_field(0, SEED_MAX)
    mc_noise: tuple[str, ...] = table_field(choices=NOISE_MODES, distinct=True)
    mc_gains: str = table_field(choices=GAINS)
    mc_robust_gains: Path
    mc_robust_study: Path
    mc_robust_noise: tuple[str, ...] = table_field(choices=NOISE_MODES, distinct=True)
    replay_log: Path
    replay_modes: tuple[str, ...] = table_field(choices=MODES, distinct=True)
    replay_gains: str | PitchGains = REPLAY_GAINS


@dataclass(frozen=True)
class Criteria:
    """How a finding's verdict is decided (see `harness.studies.findings`)."""

    stable_band: float = share()
    final_window: float = share()
    close_yes: float = share()
    close_partly: float = share()
    mc_partly_rate: float = share()
    evaluation_share: float = share()
    evaluation_rise: float = table_field(0.0, 100.0)
    early_entry_s: float = table_field(0.0, 100.0)
    alpha: float = share()
    close_sd: float = table_field(0.0, 100.0)


def _values(n: int) -> Any:
    """The paper's n numbers of one row (a table's metrics, or [simulation, test])."""
    return table_field(-1e9, 1e9, length=n)


PaperTable5 = make_dataclass(
    "PaperTable5",
    [(k, float, table_field(0.0, 1e6))
     for k in (*TIMING_KEYS, "evaluation_nominal_only", "evaluation_all_cases")],
    frozen=True,
)  # fmt: skip
PaperTable6 = make_dataclass(
    "PaperTable6",
    [(f"{s}_{stat}", tuple[float, ...], _values(4)) for s in "AB" for stat in ("mean", "min")]
    + [(f"{s}_stable_generation", int, table_field(0, 10**9)) for s in "AB"],
    frozen=True,
)
PaperTable8 = make_dataclass(
    "PaperTable8",
    [(f"{v}_{stat}", tuple[float, ...], _values(4)) for v in PAPER_VARIANTS
     for stat in ("mean", "range")],
    frozen=True,
)  # fmt: skip


@dataclass(frozen=True)
class PaperTable10:
    """Table 10 (§4.2): [simulation, test] pairs, the test's H_d bias (%) and pull-up lead (s)."""

    vi_max_mps: tuple[float, ...] = _values(2)
    hd_bias_pct: float = table_field(-1e9, 1e9)
    az_max_mps2: tuple[float, ...] = _values(2)
    q_sim_dps: tuple[float, ...] = _values(2)
    q_log_dps: tuple[float, ...] = _values(2)
    de_sim_deg: tuple[float, ...] = _values(2)
    de_log_deg: tuple[float, ...] = _values(2)
    pullup_earlier_s: float = table_field(-1e9, 1e9)
    d_pullup_s: tuple[float, ...] = _values(2)


@dataclass(frozen=True)
class PaperTables:
    """[paper.*]: the paper's numbers the report compares with (Tables 5, 6, 8, 10)."""

    table5: PaperTable5
    table6: PaperTable6
    table8: PaperTable8
    table10: PaperTable10


def _model_name(value: object, key: str) -> str:
    """A model's name in the report's model column: letters, digits, '-', '_', '.'."""
    if not isinstance(value, str) or not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]*", value):
        raise PlanError(f"{key} must be a name of letters, digits, '-', '_' and '.', not {value!r}")
    return value


@dataclass(frozen=True)
class Comparison:
    """A `compare` entry: the same plan flown on another model (another study file): its plan
    file (relative to this plan file), its study folder (relative to this study's --out) and
    its name in the report's model column."""

    plan: Path
    out: Path
    model: str = table_field(convert=_model_name)


def _comparisons(value: object, key: str) -> tuple[Comparison, ...]:
    """`compare`: an array (empty: none) of tables, each a `Comparison`."""
    if not isinstance(value, list):
        raise PlanError(f"{key} must be an array of tables (plan, out, model); [] for none")
    return tuple(table_of(Comparison, item, f"{key}[{i}]", PlanError)
                 for i, item in enumerate(value))  # fmt: skip


@dataclass(frozen=True)
class PlanFile:
    """A reproduction plan file as written (data/studies/reproduction.toml)."""

    study: Path
    full: Sizes
    quick: Sizes
    runs: Runs
    findings: Criteria
    paper: PaperTables
    model: str = table_field(convert=_model_name)
    compare: tuple[Comparison, ...] = table_field(convert=_comparisons)


@dataclass(frozen=True)
class Plan:
    """A loaded plan: its file, the study it runs, sizes (full or quick), runs, criteria, the
    paper's values (`paper[table][key]`: a number or a tuple of numbers), the name of its
    model and the comparisons (their plan paths resolved against this plan's folder)."""

    source: Path
    study_path: Path
    study: Study
    quick: bool
    sizes: Sizes
    runs: Runs
    criteria: Criteria
    paper: dict[str, dict[str, Any]]
    model: str
    compare: tuple[Comparison, ...]
    aircraft: Path | None = None  # --aircraft: flown instead of the study's
    seeds_option: int | None = None  # --seeds N (a compared plan takes the same)


def load_plan(
    path: Path | None = None,
    quick: bool = False,
    seeds: int | None = None,
    aircraft: Path | None = None,
) -> Plan:
    """Read and validate a plan; `quick` takes its [quick] sizes, `seeds` N the A/B seeds 1..N,
    `aircraft` flies that folder instead of the study's."""
    path = Path(path) if path is not None else default_plan_path()
    return read_plan(path, PlanFile, lambda raw: _build_plan(path, raw, quick, seeds, aircraft))


def _build_plan(
    path: Path, raw: PlanFile, quick: bool, seeds: int | None, aircraft: Path | None
) -> Plan:
    sizes = plan_sizes(raw.full, raw.quick, quick, seeds)
    files = {k: path.parent / getattr(raw.runs, k)
             for k in ("replay_log", "mc_robust_gains", "mc_robust_study")}  # fmt: skip
    for key, file in files.items():
        if not file.is_file():
            raise PlanError(f"runs.{key}: {file} is not a file")
    runs = replace(raw.runs, **files)
    study_path = path.parent / raw.study
    study = load_study(study_path, aircraft)
    unknown = [v for v in runs.variants if v not in study.objectives.priorities]
    if unknown:
        raise PlanError(
            f"runs.variants: {unknown[0]} is not in the study's [objectives.priorities]"
        )
    paper = {f.name: asdict(getattr(raw.paper, f.name)) for f in fields(PaperTables)}
    compare = _checked_comparisons(path, raw)
    return Plan(path, study_path, study, quick, sizes, runs, raw.findings, paper, raw.model,
                compare, aircraft, seeds)  # fmt: skip


def _checked_comparisons(path: Path, raw: PlanFile) -> tuple[Comparison, ...]:
    """The plan's `compare` entries, each plan an existing other file, each model named once."""
    compare = tuple(replace(c, plan=path.parent / c.plan) for c in raw.compare)
    for i, c in enumerate(compare):
        if not c.plan.is_file():
            raise PlanError(f"compare[{i}].plan: {c.plan} is not a file")
        if c.plan.resolve() == path.resolve():
            raise PlanError(f"compare[{i}].plan names this plan itself")
    twice = repeated([raw.model, *(c.model for c in compare)])
    if twice is not None:
        raise PlanError(f"compare: model {twice!r} is named twice (the model column needs "
                        "distinct names)")  # fmt: skip
    return compare


# -- the sub-runs -------------------------------------------------------------------------------
@dataclass(frozen=True)
class TuneRun:
    """One tuning run: strategy, priority vector of the study, seed."""

    strategy: str
    priority: str
    seed: int

    @property
    def name(self) -> str:
        return f"tune-{self.strategy}-{self.priority}-seed{self.seed}"

    def config(self, plan: Plan) -> TuneConfig:
        s = plan.sizes
        return TuneConfig(self.strategy, self.priority, s.population, s.generations, self.seed)

    def identity(self, ctx: Context) -> dict[str, Any]:
        return _identity(self.name, ctx, asdict(self.config(ctx.plan)))

    def total(self, ctx: Context) -> int:
        return ctx.plan.sizes.generations

    def blocked(self, ctx: Context, markers: Mapping[str, dict[str, Any]]) -> str:
        return ""

    def command(self, ctx: Context) -> str:
        return tune_command(ctx.plan.study_path, self.config(ctx.plan), ctx.folder(self.name))

    def execute(self, ctx: Context, tick: Tick) -> dict[str, Any]:
        study = ctx.plan.study
        with make_farm(study, ctx.workers) as farm:
            job = TuneJob(study, self.config(ctx.plan), farm, ctx.folder(self.name))
            result = run_tune_job(job, tick)
        return {"summary": {
            "counters": result.counters,
            "tune_elapsed_s": result.elapsed_s,
            "best": result.best.as_dict() if result.best else None,
        }}  # fmt: skip


def tune_command(study_path: Path, c: TuneConfig, folder: Path) -> str:
    """The `pullup-jsb tune` command equivalent to a tuning sub-run."""
    return (
        f"pullup-jsb tune --study {shown(study_path)} --strategy {c.strategy} "
        f"--priority {c.priority} --pop {c.pop_size} --gens {c.n_generations} "
        f"--seed {c.seed} --out {shown(folder)}"
    )


def run_tune_job(job: TuneJob, tick: Tick) -> TuneResult:
    """Run a tuning sub-run, resuming it from its checkpoint when an earlier invocation was
    stopped; `tick` sees the generations done."""
    return job.run((job.out / CHECKPOINT).exists(), lambda r: tick(r.generation + 1))


def tuned_gains(ctx: Context) -> Path | None:
    """best_gains.json of the first-seed Strategy B run with the paper's priorities, if any."""
    seed = ctx.plan.sizes.seeds[0]
    path = ctx.folder(TuneRun("B", "paper", seed).name) / "best_gains.json"
    return path if path.exists() else None


def gains_path(ctx: Context, which: str | PitchGains, folder: Path) -> tuple[Path, str]:
    """The gains file a sub-run flies (gains given in the plan are written into its folder)
    and a note on where they came from."""
    if isinstance(which, PitchGains):
        path = folder / "gains.json"
        if not path.exists():
            save_gains(which, path, source=f"{ctx.plan.source.name}: runs.replay_gains")
        return path, f"given in the plan ({gains_text(which)})"
    tuned = tuned_gains(ctx) if which == "tuned" else None
    if tuned is not None:
        return tuned, f"tuned: best gains of Strategy B, seed {ctx.plan.sizes.seeds[0]}"
    note = "shipped: data/gains/default.json"
    if which == "tuned":
        note += " (no tuned gains: the Strategy B run has no individual that passed)"
    return default_gains_path(), note


@dataclass(frozen=True)
class MonteCarloRun:
    """The Monte Carlo of the plan's gains with one sensor-noise mode; `robust`: of the robust
    gains (`runs.mc_robust_gains`, tuned by `tune --robust`) with their study instead."""

    noise: str
    robust: bool = False

    @property
    def key(self) -> str:
        """The run's key in the Table 9 tables: the noise mode, prefixed `robust-`."""
        return f"robust-{self.noise}" if self.robust else self.noise

    @property
    def name(self) -> str:
        return f"monte-carlo-{self.key}"

    def identity(self, ctx: Context) -> dict[str, Any]:
        plan = ctx.plan
        r = plan.runs
        gains = planned_file(r.mc_robust_gains, plan.source) if self.robust else r.mc_gains
        config = {"runs": plan.sizes.mc_runs, "seed": r.mc_seed, "noise": self.noise,
                  "gains": gains}  # fmt: skip
        return _identity(self.name, ctx, config, r.mc_robust_study if self.robust else None)

    def total(self, ctx: Context) -> int:
        return ctx.plan.sizes.mc_runs

    def blocked(self, ctx: Context, markers: Mapping[str, dict[str, Any]]) -> str:
        return ""

    def inputs(self, ctx: Context) -> tuple[Path, Path, str]:
        """The study and gains files it flies, and a note on the gains."""
        r = ctx.plan.runs
        if self.robust:
            return r.mc_robust_study, r.mc_robust_gains, f"robust: {shown(r.mc_robust_gains)}"
        gains, note = gains_path(ctx, r.mc_gains, ctx.folder(self.name))
        return ctx.plan.study_path, gains, note

    def command(self, ctx: Context) -> str:
        r = ctx.plan.runs
        study, gains, _ = self.inputs(ctx)
        return (
            f"pullup-jsb monte-carlo --study {shown(study)} --gains {shown(gains)} "
            f"--runs {ctx.plan.sizes.mc_runs} --seed {r.mc_seed} --noise {self.noise} "
            f"--out {ctx.folder(self.name)}"
        )

    def execute(self, ctx: Context, tick: Tick) -> dict[str, Any]:
        r = ctx.plan.runs
        study, gains, note = self.inputs(ctx)
        job = MonteCarloJob(
            study, gains, ctx.plan.sizes.mc_runs, r.mc_seed, NoiseMode(self.noise), ctx.workers,
            aircraft=ctx.plan.aircraft,
        )  # fmt: skip
        done = [0]

        def advance(n: int) -> None:
            done[0] += n
            tick(done[0])

        result = run_monte_carlo(job, on_done=advance)
        write_mc_outputs(result, ctx.folder(self.name))
        values = result.gains.as_dict()
        return {"summary": {"gains": note, "gains_values": values, "mc_wall_s": result.wall_s}}


@dataclass(frozen=True)
class ReplayRun:
    """The replay of the plan's log in one mode."""

    mode: str

    @property
    def name(self) -> str:
        return f"replay-{self.mode}"

    def identity(self, ctx: Context) -> dict[str, Any]:
        plan = ctx.plan
        return _identity(self.name, ctx, {
            "mode": self.mode,
            "log": planned_file(plan.runs.replay_log, plan.source),
            "gains": _plain(plan.runs.replay_gains),
        })  # fmt: skip

    def total(self, ctx: Context) -> int:
        return 1

    def blocked(self, ctx: Context, markers: Mapping[str, dict[str, Any]]) -> str:
        return ""

    def command(self, ctx: Context) -> str:
        gains, _ = gains_path(ctx, ctx.plan.runs.replay_gains, ctx.folder(self.name))
        return (
            f"pullup-jsb replay {shown(ctx.plan.runs.replay_log)} --mode {self.mode} --study "
            f"{shown(ctx.plan.study_path)} --gains {shown(gains)} --out {ctx.folder(self.name)}"
        )

    def execute(self, ctx: Context, tick: Tick) -> dict[str, Any]:
        gains, note = gains_path(ctx, ctx.plan.runs.replay_gains, ctx.folder(self.name))
        log = read_replay_log(ctx.plan.runs.replay_log)
        rp = replay(
            log, ctx.plan.study, load_gains(gains), self.mode, name=ctx.plan.runs.replay_log.name
        )
        write_replay_outputs(rp, ctx.folder(self.name))
        tick(1)
        return {"summary": {
            "gains": note,
            "success": rp.result.success,
            "reason": rp.result.reason,
            "log_notes": list(log.metadata.notes),
        }}  # fmt: skip


SubRun = TuneRun | MonteCarloRun | ReplayRun


def strategy_runs(plan: Plan) -> list[TuneRun]:
    return [TuneRun(s, "paper", seed) for s in plan.runs.strategies for seed in plan.sizes.seeds]


def variant_runs(plan: Plan) -> list[TuneRun]:
    r = plan.runs
    return [
        TuneRun(r.variant_strategy, v, seed)
        for v in r.variants
        for seed in plan.sizes.variant_seeds
    ]


def sub_runs(plan: Plan) -> list[SubRun]:
    """Every sub-run in the order they run (the Monte Carlo needs the tuned gains)."""
    replays: list[SubRun] = [ReplayRun(m) for m in plan.runs.replay_modes]
    return [*strategy_runs(plan), *variant_runs(plan), *mc_runs(plan), *replays]


def mc_runs(plan: Plan) -> list[MonteCarloRun]:
    """The Monte Carlo runs: the plan's gains with each noise mode, then the robust gains."""
    return [MonteCarloRun(noise) for noise in plan.runs.mc_noise] + [
        MonteCarloRun(noise, robust=True) for noise in plan.runs.mc_robust_noise
    ]


# -- running the study --------------------------------------------------------------------------
@dataclass
class StudyRun:
    """A study run: its context, the done markers of every sub-run (in order), the names this
    invocation skipped as finished, and this invocation's wall time (s)."""

    ctx: Context
    markers: list[dict[str, Any]]
    skipped: list[str] = field(default_factory=list)
    wall_s: float = 0.0
    started: float = field(default_factory=time.perf_counter)
    log: InvocationLog | None = None
    missing: dict[str, str] = field(default_factory=dict)  # none once run: the report needs all
    compared: list[Compared] = field(default_factory=list)  # the plan's `compare` entries

    @property
    def notes(self) -> list[str]:
        """What the command says besides its report: the comparisons it could not make."""
        return [c.note for c in self.compared if c.note]


@dataclass
class Compared:
    """A `compare` entry, read: its plan (loaded like this one: quick, --seeds), its study
    folder, and its run when every sub-run there has finished (else None, and `note` says
    how many have not and how to fly them)."""

    entry: Comparison
    plan: Plan
    out: Path
    run: StudyRun | None
    note: str = ""


def compared_runs(plan: Plan, out: Path) -> list[Compared]:
    """Each `compare` entry of `plan`: its plan, which must be `plan` but for its study
    (PlanError naming the first key that differs), and its folder OUT/out read by the runner
    without running anything (a folder of another plan, or flown with another study than the
    entry's plan names, is PlanError; an unfinished one is kept with its note)."""
    return [_compared(plan, entry, Path(out) / entry.out) for entry in plan.compare]


def _compared(plan: Plan, entry: Comparison, folder: Path) -> Compared:
    other = load_plan(entry.plan, plan.quick, plan.seeds_option)
    differs = plan_difference(plan, other)
    if differs:
        raise PlanError(f"compare: plan {shown(entry.plan)} differs from {shown(plan.source)} in "
                        f"{differs}, not only in its study (the model column compares one plan "
                        "on two models)")  # fmt: skip
    ctx = Context(other, folder)
    runs = sub_runs(other)
    try:  # a sub-run flown with another study than the entry's plan names is another plan's
        book = run_sub_runs(runs, ctx, DONE_FORMAT, run=False)
    except PlanError as exc:
        raise PlanError(f"compare (plan {shown(entry.plan)}): {exc}") from None
    if book.missing or book.blocked:
        note = (
            f"model {entry.model} not compared: {shown(folder)} holds {len(book.markers)} of "
            f"{len(runs)} finished sub-runs of plan {shown(entry.plan)}; fly them with "
            f"`pullup-jsb study paper --plan {shown(entry.plan)} --out {shown(folder)}"
            f"{' --quick' if plan.quick else ''}`, then write this report again (--report-only)"
        )
        return Compared(entry, other, folder, None, note)
    return Compared(entry, other, folder, StudyRun(ctx, list(book.markers.values())))


def plan_difference(plan: Plan, other: Plan) -> str:
    """The first key (as the plan file names it) in which two loaded plans differ but for
    their study, model and comparisons; "" when none."""
    sizes = "quick" if plan.quick else "full"
    pairs = [(f"{sizes}.{k}", v, asdict(other.sizes)[k]) for k, v in asdict(plan.sizes).items()]
    pairs += [(f"runs.{k}", v, asdict(other.runs)[k]) for k, v in asdict(plan.runs).items()]
    pairs += [
        (f"findings.{k}", v, asdict(other.criteria)[k]) for k, v in asdict(plan.criteria).items()
    ]
    pairs += [
        (f"paper.{t}.{k}", v, other.paper[t][k]) for t, row in plan.paper.items()
        for k, v in row.items()
    ]  # fmt: skip
    return next((key for key, a, b in pairs if _same_file(a) != _same_file(b)), "")


def _same_file(value: object) -> object:
    """A plan value compared across plan files: a path as the file it names."""
    return Path(value).resolve() if isinstance(value, Path) else value


def _identity(
    name: str, ctx: Context, config: dict[str, Any], study: Path | None = None
) -> dict[str, Any]:
    """What decides a sub-run's result (a marker with another identity is not this run): the
    study file it flies (`study`, else the plan's) and the other files by their paths relative
    to the plan (`planned_file`)."""
    plan = ctx.plan
    flown = planned_file(study or plan.study_path, plan.source)
    return {"name": name, "study": flown, "config": config, **aircraft_identity(plan.aircraft)}


def _plain(gains: str | PitchGains) -> str | dict[str, float]:
    return gains.as_dict() if isinstance(gains, PitchGains) else gains


def run_study(
    plan: Plan,
    out: Path,
    workers: int | None = None,
    progress: Progress | None = None,
    run: bool = True,
) -> StudyRun:
    """Run every sub-run of the plan that has not finished yet; finished ones are skipped
    (`run` False: run none, an unfinished one is PlanError: the report needs them all). The
    plan's comparisons are read first (`compared_runs`: a wrong one is PlanError before any
    work). The invocation is logged in OUT/runs/invocations.json from its start on (updated
    after every sub-run), so a killed one still counts in the study's wall time."""
    ctx = Context(plan, Path(out), workers)
    result = StudyRun(ctx, [], compared=compared_runs(plan, ctx.out))
    log = InvocationLog(ctx.out / RUNS_DIR / INVOCATIONS)

    def after(book: Book) -> None:
        result.markers, result.skipped = list(book.markers.values()), book.skipped
        if run:  # --report-only is no invocation of the study: its report stays the same
            log.update(result, finished=False)

    book = run_sub_runs(sub_runs(plan), ctx, DONE_FORMAT, progress, run, after)
    if book.missing:
        name = next(iter(book.missing))
        raise PlanError(
            f"sub-run {name} in {ctx.folder(name)} has not finished; run the study "
            "without --report-only first"
        )
    result.wall_s = time.perf_counter() - result.started
    result.log = log if run else None
    return result


class InvocationLog:
    """The invocations of the study command in one folder: start (UTC), wall time so far,
    sub-runs run and skipped, and whether the invocation got to its report."""

    def __init__(self, path: Path) -> None:
        self.path = path
        try:
            past = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            past = []
        self.past: list[dict[str, Any]] = past if isinstance(past, list) else []
        self.started_utc = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M:%S")
        self.entries = self.past

    def update(self, result: StudyRun, finished: bool) -> list[dict[str, Any]]:
        """Write this invocation's entry (after the earlier ones); return every entry."""
        entry = {
            "started_utc": self.started_utc,
            "wall_s": time.perf_counter() - result.started,
            "ran": len(result.markers) - len(result.skipped),
            "skipped": len(result.skipped),
            "finished": finished,
        }
        self.entries = [*self.past, entry]
        write_json_atomic(self.path, self.entries)
        return self.entries


# -- tables -------------------------------------------------------------------------------------
def final_ps(history: pd.DataFrame, failed_value: float) -> pd.DataFrame:
    """Ps of the last generation, the members that passed their nominal drop."""
    last = history[history["generation"] == history["generation"].max()]
    return last[(last["ps_position"] >= 0) & (last["rp"] < failed_value)]


def rp1_share(history: pd.DataFrame) -> pd.Series:
    """Share of the population with rp = 1, per generation."""
    return history.groupby("generation")["rp"].apply(lambda rp: float((rp == 1.0).mean()))


def stable_generation(share: pd.Series, start: int, band: float, window: float) -> int | None:
    """First generation ≥ `start` from which the rp = 1 share stays within `band` of its final
    level (mean share over the last `window` fraction of the generations); None if never."""
    n_last = max(1, round(window * len(share)))
    level = float(share.iloc[-n_last:].mean())
    inside = (share - level).abs() <= band
    candidates = [g for g in share.index if g >= start and bool(inside.loc[g:].all())]
    return int(candidates[0]) if candidates else None


def seed_row(run: TuneRun, ctx: Context) -> dict[str, Any]:
    """Per tuning run: final-Ps statistics (mean, min, range) and the convergence generation."""
    plan = ctx.plan
    history = read_history(ctx.folder(run.name) / HISTORY)
    ps = final_ps(history, plan.study.objectives.failed_value)
    last = history[history["generation"] == history["generation"].max()]
    start = round(plan.study.ga.nominal_only_fraction * plan.sizes.generations)
    crit = plan.criteria
    row: dict[str, Any] = {
        "strategy": run.strategy,
        "priority": run.priority,
        "seed": run.seed,
        "n_ps": int((last["ps_position"] >= 0).sum()),
        "n_ps_passed": len(ps),
        "n_ps_rp1": int((ps["rp"] == 1.0).sum()),
        "n_ps_distinct": int(last.loc[last["ps_position"] >= 0, "bits"].nunique()),
        "final_rp1_share": float((last["rp"] == 1.0).mean()),
        "stable_generation": stable_generation(
            rp1_share(history), start, crit.stable_band, crit.final_window
        ),
    }
    for metric in METRIC_NAMES:
        values = ps[metric]
        row[f"{metric}_mean"] = float(values.mean()) if len(values) else math.nan
        row[f"{metric}_min"] = float(values.min()) if len(values) else math.nan
        row[f"{metric}_range"] = float(values.max() - values.min()) if len(values) else math.nan
    return row


def _mean_sd(values: pd.Series) -> tuple[float, float]:
    return mean_sd(pd.to_numeric(values, errors="coerce").to_numpy(dtype=float))


def aggregate(seeds: pd.DataFrame, group: str, stats: Sequence[str], paper: dict[str, Any]):
    """One row per (group value, statistic, metric): mean and sd over seeds beside the paper's
    value (`paper[f"{group value}_{statistic}"][metric index]`, NaN when it has none)."""
    rows = []
    for key, frame in seeds.groupby(group, sort=False):
        for stat in stats:
            for i, metric in enumerate(METRIC_NAMES):
                mean, sd = _mean_sd(frame[f"{metric}_{stat}"])
                ref = paper.get(f"{key}_{stat}")
                rows.append(
                    {
                        group: key,
                        "statistic": stat,
                        "metric": metric,
                        "ours_mean": mean,
                        "ours_sd": sd,
                        "n_seeds": len(frame),
                        "paper": ref[i] if ref else math.nan,
                    }
                )
    return pd.DataFrame(rows)


def convergence_table(seeds: pd.DataFrame, paper: dict[str, Any]) -> pd.DataFrame:
    """Per strategy: the rp = 1 stable generation, mean ± sd over seeds, beside the paper's."""
    rows = []
    for strategy, frame in seeds.groupby("strategy", sort=False):
        mean, sd = _mean_sd(frame["stable_generation"])
        rows.append(
            {
                "strategy": strategy,
                "ours_mean": mean,
                "ours_sd": sd,
                "never": int(frame["stable_generation"].isna().sum()),
                "n_seeds": len(frame),
                "per_seed": " ".join(
                    "—" if pd.isna(g) else str(int(g)) for g in frame["stable_generation"]
                ),
                "paper": paper.get(f"{strategy}_stable_generation", math.nan),
            }
        )
    return pd.DataFrame(rows)


def table5(runs: Sequence[TuneRun], ctx: Context) -> pd.DataFrame:
    """Seconds per generation of each step, mean ± sd over the runs, beside the paper's; plus
    the evaluation in the nominal-only generations and after (the ±20 % cases)."""
    per_run = [pd.read_csv(ctx.folder(r.name) / RUNTIME) for r in runs]
    start = round(ctx.plan.study.ga.nominal_only_fraction * ctx.plan.sizes.generations)
    paper = ctx.plan.paper["table5"]
    columns = {k: (lambda f, k=k: f[f"t_{k}_s"].mean()) for k in TIMING_KEYS}
    columns["evaluation_nominal_only"] = lambda f: f.loc[  # generation 0 starts the workers
        (f["generation"] >= 1) & (f["generation"] < start), "t_evaluation_s"
    ].mean()
    columns["evaluation_all_cases"] = lambda f: f.loc[
        f["generation"] >= start, "t_evaluation_s"
    ].mean()
    rows = []
    for step, stat in columns.items():
        mean, sd = _mean_sd(pd.Series([stat(f) for f in per_run]))
        rows.append(
            {
                "step": step,
                "ours_mean_s": mean,
                "ours_sd_s": sd,
                "n_runs": len(per_run),
                "paper_s": paper[step],
            }
        )
    return pd.DataFrame(rows)


def mc_summary(ctx: Context, run: MonteCarloRun) -> dict[str, Any]:
    return json.loads((ctx.folder(run.name) / "summary.json").read_text())


def table9(ctx: Context, run: MonteCarloRun) -> pd.DataFrame:
    """Monte Carlo extremes (all runs, successful runs) and the success rate, beside Table 9."""
    summary = mc_summary(ctx, run)
    paper = asdict(ctx.plan.study.monte_carlo.paper)
    every = {e["metric"]: e for e in summary["extremes"]}
    ok = {e["metric"]: e for e in summary["extremes_successful"]}
    nan = {"value": math.nan, "index": -1}
    rows = [
        {
            "metric": m,
            "max_all": every.get(m, nan)["value"],
            "run_all": every.get(m, nan)["index"],
            "max_successful": ok.get(m, nan)["value"],
            "paper": paper[m],
        }
        for m in METRIC_NAMES
    ]
    rows.append(
        {
            "metric": "success_rate",
            "max_all": summary["rate"],
            "run_all": summary["successes"],
            "max_successful": math.nan,
            "paper": paper["success_rate"],
            "runs": summary["runs"],
            "rate_low": summary["rate_low"],
            "rate_high": summary["rate_high"],
        }
    )
    return pd.DataFrame(rows)


def failure_kind(reason: str) -> str:
    """The criterion or event that failed a drop, from its reason."""
    if "reached the limit" in reason:
        return reason.split(" ", 1)[0]
    for kind in ("diverged", "hit the ground", "never reached cruise"):
        if reason.startswith(kind):
            return kind
    return "evaluation error"


def mc_failures(ctx: Context, run: MonteCarloRun) -> dict[str, Any]:
    """What failed the Monte Carlo runs: counts by criterion, the noise σ (θ deg, V_I m/s),
    the median release-to-pull-up time of the failed and successful runs, the runs that entered
    the pull-up within `early_entry_s` of release (and how many of them succeeded), and the
    success rate below and above the middle of the wind range."""
    summary = mc_summary(ctx, run)
    kinds = [failure_kind(str(reason)) for _, reason in summary["failures"]]
    samples = pd.read_csv(ctx.folder(run.name) / "samples.csv")
    ok = samples["success"].astype(bool)
    entry = pd.to_numeric(samples["t_pullup_s"], errors="coerce") - pd.to_numeric(
        samples["t_prep_s"], errors="coerce"
    )
    early = entry <= ctx.plan.criteria.early_entry_s
    wind_mid = float(np.mean(ctx.plan.study.monte_carlo.wind_mps))
    calm = samples["wind_mps"] <= wind_mid
    return entry_states(samples, ok) | {
        "kinds": {k: kinds.count(k) for k in sorted(set(kinds), key=kinds.count, reverse=True)},
        "theta_sd_deg": float(samples["noise_theta_deg"].iloc[0]),
        "ias_sd_mps": float(samples["noise_ias_mps"].iloc[0]),
        "t_pullup_failed_s": _median(entry[~ok]),
        "t_pullup_ok_s": _median(entry[ok]),
        "early_entry_s": ctx.plan.criteria.early_entry_s,
        "early_runs": int(early.sum()),
        "early_ok": int((early & ok).sum()),
        "wind_mid_mps": wind_mid,
        "ok_calm": float(ok[calm].mean()) if calm.any() else math.nan,
        "ok_windy": float(ok[~calm].mean()) if (~calm).any() else math.nan,
    }


def entry_states(samples: pd.DataFrame, ok: pd.Series) -> dict[str, Any]:
    """The true state at stage-3 entry from samples.csv: the median V_I (m/s) and α (deg) of
    the successful and the failed runs, and for each Table 9 metric the successful run with
    the largest value (its sample index, value, entry V_I and α)."""
    ias, alpha = (pd.to_numeric(samples[f"pullup_{c}"], errors="coerce") for c in ENTRY_STATE[:2])
    worst = {}
    for metric in METRIC_NAMES:
        values = pd.to_numeric(samples[metric], errors="coerce")[ok].dropna()
        if len(values):
            i = values.idxmax()
            worst[metric] = {
                "sample": int(samples.loc[i, "index"]),
                "value": float(values[i]),
                "ias_mps": float(ias[i]),
                "alpha_deg": float(alpha[i]),
            }
    return {
        "entry_ias_ok_mps": _median(ias[ok]),
        "entry_alpha_ok_deg": _median(alpha[ok]),
        "entry_ias_failed_mps": _median(ias[~ok]),
        "entry_alpha_failed_deg": _median(alpha[~ok]),
        "worst": worst,
    }


def _median(values: pd.Series) -> float:
    return float(values.median()) if len(values.dropna()) else math.nan


def paper_table10(paper: dict[str, Any]) -> dict[str, tuple[float, float, float]]:
    """The paper's Table 10 as (simulation, test, bias %) per replay metric (NaN: not given)."""
    nan = math.nan
    q_s, q_l, d_s, d_l = (paper[k] for k in ("q_sim_dps", "q_log_dps", "de_sim_deg", "de_log_deg"))
    span = {
        "rq_dps": (q_s[1] - q_s[0], q_l[1] - q_l[0]),
        "rde_deg": (d_s[1] - d_s[0], d_l[1] - d_l[0]),
        "q_min_dps": (q_s[0], q_l[0]),
        "q_max_dps": (q_s[1], q_l[1]),
        "de_min_deg": (d_s[0], d_l[0]),
        "de_max_deg": (d_s[1], d_l[1]),
        "vi_max_mps": tuple(paper["vi_max_mps"]),
        "az_max_mps2": tuple(paper["az_max_mps2"]),
        "d_pullup_s": tuple(paper["d_pullup_s"]),
    }
    table = {k: (s, g, bias_pct(s, g)) for k, (s, g) in span.items()}
    table["hd_max_m"] = (nan, nan, paper["hd_bias_pct"])
    table["t_pullup_s"] = (nan, nan, nan)
    return table


def table10(ctx: Context, mode: str) -> pd.DataFrame:
    """The replay's comparison.csv beside the paper's simulation, test and bias."""
    frame = pd.read_csv(ctx.folder(ReplayRun(mode).name) / "comparison.csv")
    paper = paper_table10(ctx.plan.paper["table10"])
    nan3 = (math.nan, math.nan, math.nan)
    for i, column in enumerate(("paper_sim", "paper_log", "paper_bias_pct")):
        frame[column] = [paper.get(m, nan3)[i] for m in frame["metric"]]
    return frame


@dataclass
class Tables:
    """Everything the report shows: per-seed rows, the aggregated tables, Table 5, 9, 10."""

    strategy_seeds: pd.DataFrame
    table6: pd.DataFrame
    convergence: pd.DataFrame
    variant_seeds: pd.DataFrame
    table8: pd.DataFrame
    table5: pd.DataFrame
    table9: dict[str, pd.DataFrame]
    table10: dict[str, pd.DataFrame]
    mc_failures: dict[str, dict[str, Any]] = field(default_factory=dict)


def collect_tables(study_run: StudyRun) -> Tables:
    """Read every sub-run folder back into the report's tables."""
    ctx, paper = study_run.ctx, study_run.ctx.plan.paper
    a_b = pd.DataFrame([seed_row(r, ctx) for r in strategy_runs(ctx.plan)])
    variants = pd.DataFrame([seed_row(r, ctx) for r in variant_runs(ctx.plan)])
    return Tables(
        strategy_seeds=a_b,
        table6=aggregate(a_b, "strategy", ("mean", "min"), paper["table6"]),
        convergence=convergence_table(a_b, paper["table6"]),
        variant_seeds=variants,
        table8=aggregate(variants, "priority", ("mean", "range", "min"), paper["table8"]),
        table5=table5(strategy_runs(ctx.plan), ctx),
        table9={run.key: table9(ctx, run) for run in mc_runs(ctx.plan)},
        table10={mode: table10(ctx, mode) for mode in ctx.plan.runs.replay_modes},
        mc_failures={run.key: mc_failures(ctx, run) for run in mc_runs(ctx.plan)},
    )


def history_of(run: TuneRun, ctx: Context) -> pd.DataFrame:
    return read_history(ctx.folder(run.name) / HISTORY)


def shares(runs: Sequence[TuneRun], ctx: Context) -> dict[TuneRun, pd.Series]:
    """The rp = 1 share per generation of each run (Fig. 7 across seeds)."""
    return {r: rp1_share(history_of(r, ctx)) for r in runs}


def marker_wall(marker: dict[str, Any]) -> float:
    """A sub-run's wall time (s); a tuning run resumed after a kill counts its checkpointed
    elapsed time when that is larger (it includes the generations before the kill)."""
    return max(float(marker.get("wall_s", 0.0)), float(marker["summary"].get("tune_elapsed_s", 0)))


def wall_total(study_run: StudyRun) -> float:
    """The study's wall time (s): every sub-run's, as it ran (over every invocation), plus this
    invocation's time outside its sub-runs (reading, figures, report)."""
    ran_now = [m for m in study_run.markers if m["name"] not in study_run.skipped]
    overhead = time.perf_counter() - study_run.started - sum(m["wall_s"] for m in ran_now)
    return float(np.sum([marker_wall(m) for m in study_run.markers])) + max(0.0, overhead)
