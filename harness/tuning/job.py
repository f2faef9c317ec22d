"""The tune job: the paper's NSGA-II on the drop problem, one checkpointed generation at a time.

Writes into its folder after every generation (atomically): `history.csv` (every individual of
every generation), `runtime.csv` (seconds per step, the paper's Table 5, plus farm counters) and
`checkpoint.json` (the NSGA-II state with its random generator, the evaluation cache and the
counters). At the end: `pareto.csv`, `best_gains.json` and the figures. A run resumed from its
checkpoint writes byte-identical history rows to an uninterrupted one (see docs/tuning.md).

A robust run (`TuneConfig.robust`, `tune --robust`) adds the study's Monte Carlo scenarios to
the cases (harness/tuning/problem.py) and records their seed in a last `scenario_seed` column of
history.csv and pareto.csv, in the checkpoint's config and in best_gains.json's source.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from harness.common.errors import UserError, check_seed
from harness.common.files import csv_lines, finite_or_none, write_text_atomic
from harness.common.paths import default_study_path
from harness.config.gains import DEFAULT_LAW, PitchGains, save_gains
from harness.config.study import (
    OBJECTIVE_NAMES,
    RobustConfig,
    Study,
    check_value,
    record_study,
    study_digest,
)
from harness.flight.laws import LAW_GENES
from harness.nsga2 import (
    NSGA2,
    TIMING_KEYS,
    NSGA2State,
    generation_summary,
    state_from_dict,
    state_to_dict,
)
from harness.runs.farm import Farm
from harness.runs.samples import scenario_setups
from harness.tuning.plots import write_tuning_figures
from harness.tuning.problem import DropProblem

CHECKPOINT_FORMAT = "pullup-jsb tune checkpoint"
CHECKPOINT_VERSION = 2  # 2: the control law in the config and the cache keys
HISTORY, RUNTIME, CHECKPOINT = "history.csv", "runtime.csv", "checkpoint.json"
PARETO, BEST = "pareto.csv", "best_gains.json"


def history_columns(genes: tuple[str, ...]) -> tuple[str, ...]:
    """The columns of history.csv and pareto.csv for a law's genes."""
    return (
        "generation", "individual", "mode", "ps_position", "rank", "crowding", "fc",
        *genes, *OBJECTIVE_NAMES, "bits",
    )  # fmt: skip


COUNTERS = ("simulations", "cache_hits", "retries", "failures")
RUNTIME_COLUMNS = (
    "generation", "mode", "n_evaluated", *COUNTERS, *(f"t_{k}_s" for k in TIMING_KEYS),
    "elapsed_s",
)  # fmt: skip


class TuneError(UserError):
    """A tuning folder or checkpoint that cannot be used as asked."""


@dataclass(frozen=True)
class TuneConfig:
    """What decides a run's result (the worker count and scheduler do not); `robust` the
    scenario settings of a robust run (None: the paper's three cases); `law` the control law
    tuned (harness/flight/laws/)."""

    strategy: str
    priority: str
    pop_size: int
    n_generations: int
    seed: int
    robust: RobustConfig | None = None
    law: str = DEFAULT_LAW

    def __post_init__(self) -> None:
        check_seed(self.seed)


DEFAULT_STRATEGY, DEFAULT_PRIORITY, DEFAULT_SEED = "B", "paper", 1


def tune_config(
    study: Study, given: dict[str, Any], robust: RobustConfig | None = None
) -> TuneConfig:
    """The config of a new run: the options given (None = not given), else the defaults (the
    study's population and generations); `robust` from `robust_config`."""
    defaults = {
        "strategy": DEFAULT_STRATEGY,
        "priority": DEFAULT_PRIORITY,
        "pop_size": study.ga.population,
        "n_generations": study.ga.generations,
        "seed": DEFAULT_SEED,
        "law": DEFAULT_LAW,
    }
    chosen = {k: v if given.get(k) is None else given[k] for k, v in defaults.items()}
    if not LAW_GENES.get(chosen["law"], True):
        raise TuneError(f"law {chosen['law']} has no genes to tune")
    return TuneConfig(**chosen, robust=robust)


def resumed_options(out: Path, given: dict[str, Any]) -> tuple[TuneConfig, str | None]:
    """The config and study file of the run checkpointed in `out`, for `--resume` without
    repeating its options; an option given that differs from the run's is TuneError."""
    path = Path(out) / CHECKPOINT
    data = _read_checkpoint(path)
    saved = data.get("config")
    kinds = {
        "strategy": str, "priority": str, "pop_size": int, "n_generations": int, "seed": int,
        "law": str,
    }  # fmt: skip
    if not (
        isinstance(saved, dict)
        and set(saved) - {"robust"} == set(kinds)  # no "robust": a run from before it
        and all(type(saved[k]) is kind for k, kind in kinds.items())
    ):
        raise TuneError(f"checkpoint {path} is corrupt (no valid config)")
    robust = _saved_robust(saved.pop("robust", None), path)
    for key, value in given.items():
        if value is not None and saved[key] != value:
            raise TuneError(
                f"checkpoint {path} was made with {key} = {saved[key]!r}, not {value!r}; "
                "drop the option to resume that run, or choose another --out"
            )
    source = data.get("study_source")
    study_file = source if isinstance(source, str) and source else None
    return TuneConfig(**saved, robust=robust), study_file


def _saved_robust(saved: object, path: Path) -> RobustConfig | None:
    """The robust settings stored in a checkpoint's config (None: a paper run)."""
    if saved is None:
        return None
    names = {f.name for f in fields(RobustConfig)}
    if not (isinstance(saved, dict) and set(saved) == names):
        raise TuneError(f"checkpoint {path} is corrupt (no valid robust config)")
    return RobustConfig(**saved)


def check_resumed_robust(
    config: TuneConfig, robust: bool, scenarios: int | None, scenario_seed: int | None
) -> None:
    """`--resume` reads the robust settings back: options given must be the run's own."""
    saved = config.robust
    if saved is None:
        if robust or scenarios is not None or scenario_seed is not None:
            raise TuneError("the checkpointed run is not a robust one; drop --robust to resume it")
        return
    for flag, value, theirs in (
        ("--scenarios", scenarios, saved.scenarios),
        ("--scenario-seed", scenario_seed, saved.scenario_seed),
    ):
        if value is not None and value != theirs:
            raise TuneError(
                f"the checkpointed run has {flag} {theirs}, not {value}; drop the option to resume"
            )


@dataclass(frozen=True)
class GenerationReport:
    """Progress after one generation: counters are totals since the run started."""

    generation: int
    n_generations: int
    mode: str
    simulations: int
    cache_hits: int
    n_rp1: int
    best_fc: float
    elapsed_s: float


@dataclass
class TuneResult:
    out: Path
    state: NSGA2State
    best: PitchGains | None
    best_objectives: tuple[float, ...] | None
    elapsed_s: float
    counters: dict[str, int]
    resumed_from: int | None


def robust_config(
    study: Study, robust: bool, scenarios: int | None = None, scenario_seed: int | None = None
) -> RobustConfig | None:
    """The robust settings of a run: None unless `robust`, else the study's [robust] table
    with the command line's overrides (checked)."""
    if not robust:
        if scenarios is not None or scenario_seed is not None:
            raise TuneError("--scenarios and --scenario-seed need --robust")
        return None
    if scenarios is not None:
        check_value(RobustConfig, "scenarios", scenarios, "--scenarios", TuneError)
    if scenario_seed is not None:
        check_seed(scenario_seed, "--scenario-seed")
    r = study.robust
    return replace(
        r,
        scenarios=r.scenarios if scenarios is None else scenarios,
        scenario_seed=r.scenario_seed if scenario_seed is None else scenario_seed,
    )


class TuneJob:
    """One tuning run in folder `out`: start or resume, then step to the last generation."""

    def __init__(
        self, study: Study, config: TuneConfig, farm: Farm, out: Path, figures: bool = True
    ) -> None:
        """`figures` False skips the run's figures (a study of many runs draws its own)."""
        self.study, self.config, self.farm, self.out = study, config, farm, Path(out)
        self.figures = figures
        robust = config.robust
        self.problem = DropProblem(
            study,
            config.priority,
            scenario_setups(study, robust) if robust else (),
            worst_metrics=robust is not None and robust.metrics == "worst",
            law=config.law,
        )
        columns = history_columns(self.problem.law.genes)
        self.columns = (*columns, "scenario_seed") if robust else columns
        # the keys of `NSGA2.records` in the order of the columns (genes x0…, objectives f0…)
        names = {n: f"x{j}" for j, n in enumerate(self.problem.law.genes)}
        names |= {n: f"f{j}" for j, n in enumerate(OBJECTIVE_NAMES)}
        self._record_keys = [names.get(column, column) for column in columns]
        settings = self.problem.settings(config.strategy, config.pop_size, config.n_generations)
        self.schedule = self.problem.schedule(config.n_generations)
        self.algorithm = NSGA2(
            settings,
            self.problem.lower,
            self.problem.upper,
            self._evaluate,
            epoch=self.schedule.epoch,
        )
        self._history: list[str] = []
        self._runtime: list[str] = []
        self._cache_json: list[str] = []
        self._elapsed_before = 0.0

    def _evaluate(self, X: np.ndarray, generation: int) -> np.ndarray:
        return self.problem.evaluate(X, self.schedule.cases_of(generation), self.farm.run_staged)

    # -- the run ------------------------------------------------------------------------------
    def run(
        self, resume: bool = False, progress: Callable[[GenerationReport], None] | None = None
    ) -> TuneResult:
        """Run (or resume) to the last generation with the algorithm's own loop, every
        generation committed (history, runtime, checkpoint) as it is seen; return the result."""
        started = time.perf_counter()

        def commit(state: NSGA2State) -> None:
            self._commit(state, started, progress)

        if resume:
            state = self._load(self.out / CHECKPOINT)
            if progress:
                progress(self._report(state, started))
            resumed_from: int | None = state.generation
            state = self.algorithm.resume(state, commit)
        else:
            self._check_fresh()
            resumed_from = None
            record_study(self.out, self.study)
            state = self.algorithm.run(self.config.seed, commit)
        return self._finish(state, self._elapsed(started), resumed_from)

    def _check_fresh(self) -> None:
        if (self.out / CHECKPOINT).exists():
            raise TuneError(
                f"{self.out} already holds a tuning run ({CHECKPOINT}); pass --resume to "
                "continue it or choose another --out"
            )

    def _elapsed(self, started: float) -> float:
        return self._elapsed_before + time.perf_counter() - started

    def _commit(self, state: NSGA2State, started: float, progress) -> None:
        """Record one generation: history, runtime, then the checkpoint (in that order, so a
        checkpoint never refers to rows that are not written)."""
        self._history.extend(csv_lines(self.history_rows(state)))
        self._runtime.extend(csv_lines([self._runtime_row(state, self._elapsed(started))]))
        write_text_atomic(self.out / HISTORY, _csv_text(self.columns, self._history))
        write_text_atomic(self.out / RUNTIME, _csv_text(RUNTIME_COLUMNS, self._runtime))
        self._write_checkpoint(state, self._elapsed(started))
        if progress:
            progress(self._report(state, started))

    def _report(self, state: NSGA2State, started: float) -> GenerationReport:
        fc = state.fc[np.isfinite(state.fc)]
        return GenerationReport(
            state.generation,
            self.config.n_generations,
            state.mode,
            self.farm.stats.simulations,
            self.farm.stats.cache_hits,
            int(np.sum(state.F[:, 0] == 1.0)),
            float(fc.max()) if len(fc) else float("nan"),
            self._elapsed(started),
        )

    # -- rows ---------------------------------------------------------------------------------
    def history_rows(self, state: NSGA2State) -> list[list[Any]]:
        """One row per individual of a generation, in the order of `self.columns`."""
        tail = [self.config.robust.scenario_seed] if self.config.robust else []
        keys = self._record_keys
        return [[record[k] for k in keys] + tail for record in self.algorithm.records(state)]

    def _runtime_row(self, state: NSGA2State, elapsed_s: float) -> list[Any]:
        row = generation_summary(state) | self.farm.stats.as_dict() | {"elapsed_s": elapsed_s}
        row |= {f"t_{k}_s": row.pop(f"t_{k}") for k in TIMING_KEYS}
        return [row[column] for column in RUNTIME_COLUMNS]

    # -- checkpoint ---------------------------------------------------------------------------
    def _identity(self) -> dict[str, Any]:
        return {"config": asdict(self.config), "study_sha256": study_digest(self.study)}

    def _write_checkpoint(self, state: NSGA2State, elapsed_s: float) -> None:
        """Strict JSON; the cache's entries are serialised once each and then reused."""
        new = self.farm.cache_entries(len(self._cache_json))
        self._cache_json.extend(json.dumps(finite_or_none(e), allow_nan=False) for e in new)
        payload = {
            "format": CHECKPOINT_FORMAT,
            "version": CHECKPOINT_VERSION,
            **self._identity(),
            "study_source": self.study.source,
            "state": state_to_dict(state),
            "counters": self.farm.stats.as_dict(),
            "elapsed_s": elapsed_s,
        }
        head = json.dumps(payload, allow_nan=False)
        cache = ", ".join(self._cache_json)
        write_text_atomic(self.out / CHECKPOINT, f'{head[:-1]}, "cache": [{cache}]}}')

    def _load(self, path: Path) -> NSGA2State:
        """Restore state, cache, counters and the rows written up to the checkpoint."""
        data = _read_checkpoint(path)
        self._check_identity(data, path)
        try:
            state = state_from_dict(data["state"])
            self.farm.load_cache(data["cache"])
            counters = {k: int(data["counters"][k]) for k in COUNTERS}
            self._elapsed_before = float(data["elapsed_s"])
        except (KeyError, TypeError, ValueError) as exc:
            raise TuneError(f"checkpoint {path} is corrupt ({_what(exc)})") from None
        self._check_shape(state, path)
        for key, value in counters.items():
            setattr(self.farm.stats, key, value)
        self._history = _rows_until(self.out / HISTORY, self.columns, state.generation)
        self._runtime = _rows_until(self.out / RUNTIME, RUNTIME_COLUMNS, state.generation)
        expected = (state.generation + 1) * self.config.pop_size
        if len(self._history) != expected or len(self._runtime) != state.generation + 1:
            raise TuneError(f"{self.out / HISTORY} or {RUNTIME} does not match the checkpoint")
        return state

    def _check_identity(self, data: dict[str, Any], path: Path) -> None:
        if data.get("format") != CHECKPOINT_FORMAT or data.get("version") != CHECKPOINT_VERSION:
            raise TuneError(f"{path} is not a version-{CHECKPOINT_VERSION} tune checkpoint")
        mine = self._identity()
        theirs = data.get("config")
        if not isinstance(theirs, dict):
            raise TuneError(f"checkpoint {path} is corrupt (no config)")
        for key, value in mine["config"].items():
            if theirs.get(key) != value:
                raise TuneError(
                    f"checkpoint {path} was made with {key} = {theirs.get(key)!r}, not "
                    f"{value!r}; resume with the options of that run"
                )
        if data.get("study_sha256") != mine["study_sha256"]:
            raise TuneError(f"checkpoint {path} was made with another study than {_src(self)}")

    def _check_shape(self, state: NSGA2State, path: Path) -> None:
        n_bits = self.algorithm.encoding.n_bits
        ok = (
            state.bits.shape == (self.config.pop_size, n_bits)
            and state.F.shape == (self.config.pop_size, len(OBJECTIVE_NAMES))
            and 0 <= state.generation < self.config.n_generations
        )
        if not ok:
            raise TuneError(f"checkpoint {path} is corrupt (population of the wrong shape)")

    # -- the end ------------------------------------------------------------------------------
    def _finish(self, state: NSGA2State, elapsed_s: float, resumed_from: int | None):
        self._write_checkpoint(state, elapsed_s)
        pareto = _csv_text(("law", *self.columns), self.pareto_lines(state))
        write_text_atomic(self.out / PARETO, pareto)
        best = choose_best(
            state.F,
            state.rank,
            self.problem.importance,
            self._limits(),
            self.study.objectives.failed_value,
        )
        gains = objectives = None
        if best is not None:
            gains = self.problem.law.gains(self.algorithm.encoding.decode(state.bits)[best])
            objectives = tuple(float(v) for v in state.F[best])
            save_gains(
                gains,
                self.out / BEST,
                source=self._source(state, best),
                comment=_objective_text(objectives) + self._robust_text(),
            )
        if self.figures:
            history = read_history(self.out / HISTORY)
            failed = self.study.objectives.failed_value
            write_tuning_figures(history, self.out, failed, self.conditions())
        return TuneResult(
            self.out, state, gains, objectives, elapsed_s, self.farm.stats.as_dict(), resumed_from
        )

    def pareto_lines(self, state: NSGA2State) -> list[str]:
        """The final first front as CSV lines, one per distinct chromosome (its first member),
        each led by the control law its genes belong to."""
        rank, bits = self.columns.index("rank"), self.columns.index("bits")
        front: dict[str, list[Any]] = {}
        for row in self.history_rows(state):
            if row[rank] == 0:
                front.setdefault(row[bits], [self.config.law, *row])
        return csv_lines(front.values())

    def _limits(self) -> tuple[float, ...]:
        s = self.study.success
        return (s.az_max_mps2, s.vi_max_mps, s.hd_max_m, s.alpha_max_deg)

    def _source(self, state: NSGA2State, best: int) -> str:
        c = self.config
        source = Path(self.study.source) if self.study.source else default_study_path()
        study = "" if source == default_study_path() else f" --study {source}"
        robust = (
            f" --robust --scenarios {c.robust.scenarios} --scenario-seed {c.robust.scenario_seed}"
            if c.robust
            else ""
        )
        law = "" if c.law == DEFAULT_LAW else f" --law {c.law}"
        return (
            f"pullup-jsb tune{study}{law} --strategy {c.strategy} --priority {c.priority} --pop "
            f"{c.pop_size} --gens {c.n_generations} --seed {c.seed}{robust} (generation "
            f"{state.generation}, individual {best})"
        )

    def conditions(self) -> str:
        """The run's conditions in a few words, for its figures' titles."""
        c = self.config
        robust = (
            f", robust: {c.robust.scenarios} scenarios of seed {c.robust.scenario_seed}"
            if c.robust
            else ""
        )
        study = Path(self.study.source).name if self.study.source else "paper.toml"
        return (
            f"tune: Strategy {c.strategy}, priority {c.priority}, population {c.pop_size}, "
            f"{c.n_generations} generations, seed {c.seed}, law {c.law}, study {study}{robust}"
        )

    def _robust_text(self) -> str:
        r = self.config.robust
        if r is None:
            return ""
        return (
            f"; rp over the {len(self.problem.cases) - r.scenarios} cases and {r.scenarios} "
            f"scenarios of seed {r.scenario_seed} ({r.noise} noise), metrics {r.metrics}"
        )


def choose_best(
    F: np.ndarray,
    rank: np.ndarray,
    importance: tuple[float, ...],
    limits: tuple[float, ...],
    failed_value: float,
) -> int | None:
    """The shipped individual: among first-front rows with the lowest rp (1: passes every
    case), the lowest importance-weighted sum of a_z, V_I, H_d, α, each divided by its success
    limit; ties go to the lower index. None when no individual passed its nominal case."""
    rp = F[:, 0]
    if rp.min() >= failed_value:
        return None
    candidates = np.flatnonzero((rank == 0) & (rp == rp.min()))
    score = (F[candidates, 1:] / np.asarray(limits)) @ np.asarray(importance[1:])
    return int(candidates[np.argmin(score)])


def read_history(path: Path) -> pd.DataFrame:
    """history.csv as a frame (bits kept as text)."""
    return pd.read_csv(path, dtype={"bits": str, "mode": str})


def _objective_text(objectives: tuple[float, ...]) -> str:
    return ", ".join(f"{n} = {v:.4g}" for n, v in zip(OBJECTIVE_NAMES, objectives))


def _src(job: TuneJob) -> str:
    return job.study.source or "the given study"


def _csv_text(columns: tuple[str, ...], lines: list[str]) -> str:
    return "\n".join([",".join(columns), *lines]) + "\n"


def _rows_until(path: Path, columns: tuple[str, ...], generation: int) -> list[str]:
    """Lines of a CSV written by this job, for generations ≤ `generation` (later rows belong to
    the generation in flight when the run stopped)."""
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except OSError:
        raise TuneError(f"{path} is missing; it must sit beside the checkpoint") from None
    if not lines or lines[0] != ",".join(columns):
        raise TuneError(f"{path} is not a file of this tuning run (unexpected header)")
    try:
        return [line for line in lines[1:] if int(line.split(",", 1)[0]) <= generation]
    except ValueError:
        raise TuneError(f"{path} is corrupt (a row without a generation number)") from None


def _read_checkpoint(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise TuneError(f"nothing to resume: {path} does not exist") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise TuneError(f"checkpoint {path} is corrupt ({_what(exc)})") from None
    if not isinstance(data, dict):
        raise TuneError(f"checkpoint {path} is corrupt (not a JSON object)")
    return data


def _what(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"
