"""A sensitivity run: the method's sample drawn, its rows flown on the farm
(harness/runs/farm.py: parallel, retried, one outcome per row in row order), checkpointed, and
analysed (harness/runs/sensitivity/methods.py).

The rows are flown in batches of `BATCH_ROWS`. After each batch `samples.csv` (every row flown
so far: index, parameters, outputs) and then `checkpoint.json` (the request, the identity of
what is flown, the rows done) are rewritten atomically, so a killed run loses at most one
batch and `--resume` goes on from the last one. Each row's outcome is a pure function of its
parameters (a drop: of (study, gains, noise σ, row)), and the analysis reads the rows back from
samples.csv's text: a resumed run's outputs are identical to an uninterrupted one's, whatever
the worker count or the executor (local processes or Dask).

`--from-mc DIR` analyses the rows of a `monte-carlo` run instead of flying any.
"""

from __future__ import annotations

import io
import json
import math
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from harness.common.errors import check_seed
from harness.common.extras import require_extra
from harness.common.files import (
    check_writable,
    claim_output,
    csv_lines,
    marked_command,
    parse_json,
    read_user_file,
    staged_output,
    write_text_atomic,
)
from harness.config.gains import PitchGains
from harness.config.noise_mode import NoiseMode
from harness.config.study import Study, load_study, study_digest
from harness.flight.simulation import DropSimulator
from harness.runs.farm import Farm, executor_factory, local_workers, worker_simulator
from harness.runs.monte_carlo import METRICS, load_inputs
from harness.runs.samples import Sample, load_factor_draw, noise_levels
from harness.runs.sensitivity.methods import (
    MIN_SIZE,
    Analysis,
    analyse,
    check_size,
    convergence,
    draw,
)
from harness.runs.sensitivity.problem import (
    SEED_RANGE,
    Problem,
    SensitivityError,
    drop_problem,
    held_values,
    row_sample,
)

BATCH_ROWS = 256  # rows flown between two checkpoints
CHECKPOINT_FORMAT, CHECKPOINT_VERSION = "pullup-jsb sensitivity checkpoint", 1
SAMPLES, CHECKPOINT = "samples.csv", "checkpoint.json"
DEFAULT_SIZE = {"morris": 20, "sobol": 1024, "rsa": 1000}
"""-n when not given: Morris trajectories, Sobol base samples, rsa rows."""
DROP_OUTPUTS = ("success", *METRICS)
"""The outputs of a drop: success (1 pulled up, 0 failed) and the four Table 2 metrics."""


# -- the model --------------------------------------------------------------------------------


@dataclass(frozen=True)
class Model:
    """What a run evaluates: the problem, the outputs analysed (the pass/fail ones among them
    in `binary`), the other columns a row holds, the values of the quantities that are not
    parameters, the task of a row (parent side) and `fly(study, task)` (worker side, a
    module-level function returning the row's outputs and columns)."""

    problem: Problem
    outputs: tuple[str, ...]
    task: Callable[[int, dict[str, float]], Any]
    fly: Callable[[Study, Any], dict[str, object]]
    binary: tuple[str, ...] = ()
    extra: tuple[str, ...] = ()
    held: dict[str, float] = field(default_factory=dict)

    def failed(self, task: Any, reason: str) -> dict[str, object]:
        """The row of a task whose evaluation failed twice: failed, no values."""
        row: dict[str, object] = {name: math.nan for name in self.outputs}
        row |= dict.fromkeys(self.binary, False)
        return row | {"reason": reason} if "reason" in self.extra else row

    def tasks(self, X: np.ndarray, start: int, stop: int) -> list[Any]:
        names = self.problem.names
        return [self.task(i, self.held | dict(zip(names, map(float, X[i])))) for i in
                range(start, stop)]  # fmt: skip


@dataclass(frozen=True)
class DropTask:
    """One row as a drop: the gains and the Monte Carlo sample it flies."""

    gains: PitchGains
    sample: Sample

    @property
    def index(self) -> int:
        return self.sample.index


def fly_drop(study: Study, task: DropTask) -> dict[str, object]:
    """Worker side: fly a row's sample as the Monte Carlo flies it (complete metrics), not
    recorded; an exception fails the row with its reason."""
    try:
        result = worker_simulator(study).run(task.gains, task.sample.setup(study))
    except Exception as exc:  # a broken evaluation is a failed row, not a crashed run
        reason = f"evaluation error: {type(exc).__name__}: {exc}"
        return {"success": False, **dict.fromkeys(METRICS, math.nan), "reason": reason}
    summary = result.summary()
    values = {m: math.nan if summary[m] is None else float(summary[m]) for m in METRICS}
    return {"success": result.success, **values, "reason": result.reason}


# -- the request ------------------------------------------------------------------------------


@dataclass(frozen=True)
class SensitivityJob:
    """A `sensitivity` request as the user gave it (None, False or (): not given)."""

    method: str | None = None
    n: int | None = None
    seed: int | None = None
    second_order: bool = False
    params: tuple[str, ...] = ()
    noise: str | None = None
    law: str | None = None
    gains_path: str | None = None
    study_path: str | None = None
    calibration_path: str | None = None
    from_mc: str | None = None
    aircraft_path: str | None = None  # fly this aircraft folder instead of the study's

    def settled(self) -> SensitivityJob:
        """The request with its defaults: Morris (rsa on --from-mc), the method's -n, seed 0,
        awgn noise; SensitivityError for a combination that cannot run."""
        method = self.method or ("rsa" if self.from_mc else "morris")
        if self.from_mc and method != "rsa":
            raise SensitivityError("--from-mc analyses given samples: use --method rsa")
        if self.from_mc and (self.n is not None or self.calibration_path):
            raise SensitivityError("--from-mc analyses the run's own rows: drop -n/--calibration")
        if self.second_order and method != "sobol":
            raise SensitivityError("--second-order is a sobol option")
        n = self.n if self.n is not None else DEFAULT_SIZE[method]
        if not self.from_mc:
            check_size(method, n)
        seed = check_seed(self.seed if self.seed is not None else 0)
        noise = NoiseMode(self.noise or NoiseMode.awgn.value).value
        return replace(self, method=method, n=n, seed=seed, noise=noise)


def resumed_job(out: Path, given: SensitivityJob) -> SensitivityJob:
    """The request checkpointed in `out`, for `--resume` without repeating its options; an
    option given that differs from the run's is SensitivityError."""
    data = read_checkpoint(out / CHECKPOINT)
    saved = data.get("request")
    names = {f for f in asdict(given)}
    if not isinstance(saved, dict) or set(saved) != names:
        raise SensitivityError(f"checkpoint {out / CHECKPOINT} is corrupt (no valid request)")
    saved["params"] = tuple(saved["params"])
    for key, value in asdict(given).items():
        if value not in (None, False, ()) and value != saved[key]:
            raise SensitivityError(
                f"the run in {out} was made with {key} = {saved[key]!r}, not {value!r}; drop "
                "the option to resume it, or choose another --out"
            )
    return SensitivityJob(**saved)


def read_checkpoint(path: Path) -> dict[str, Any]:
    data = parse_json(read_user_file(path, "checkpoint", SensitivityError), str(path),
                      SensitivityError)  # fmt: skip
    if not isinstance(data, dict) or data.get("format") != CHECKPOINT_FORMAT:
        raise SensitivityError(f"{path} is not a sensitivity checkpoint")
    if data.get("version") != CHECKPOINT_VERSION:
        raise SensitivityError(f"{path} is not a version-{CHECKPOINT_VERSION} checkpoint")
    return data


@dataclass(frozen=True)
class DropInputs:
    """What a drop run flies with: the study, the gains, the model of the rows and the
    sensor-noise σ (deg, deg/s, m/s)."""

    study: Study
    gains: PitchGains
    model: Model
    noise_sd: dict[str, float]


def drop_inputs(job: SensitivityJob) -> DropInputs:
    """The study, gains, noise σ and problem of a settled request (all checked)."""
    study, gains = load_inputs(
        _path(job.study_path), _path(job.gains_path), job.law, _path(job.aircraft_path)
    )
    factors = load_factor_draw(Path(job.calibration_path)) if job.calibration_path else None
    problem = drop_problem(study, factors).chosen(job.params)
    noise = noise_levels(study, gains, NoiseMode(job.noise))

    def task(index: int, values: dict[str, float]) -> DropTask:
        return DropTask(gains, row_sample(study, noise, values, index))

    model = Model(problem, DROP_OUTPUTS, task, fly_drop, binary=("success",),
                  extra=("reason",), held=held_values(study, factors))  # fmt: skip
    if factors is not None:  # an aircraft without one of them is said now, not in every row
        DropSimulator(study).run(gains, task(0, model.held).sample.setup(study))
    sd = {"theta_deg": noise.theta_deg, "q_dps": noise.q_dps, "ias_mps": noise.ias_mps}
    return DropInputs(study, gains, model, sd)


def _path(text: str | None) -> Path | None:
    return Path(text) if text else None


# -- the run ----------------------------------------------------------------------------------


@dataclass
class Findings:
    """A finished run: the problem, the sample and its rows (samples.csv), the indices, their
    convergence, and what it cost (drops flown in this session, wall time over all sessions)."""

    method: str
    problem: Problem
    X: np.ndarray
    table: pd.DataFrame
    analysis: Analysis
    convergence: list[dict[str, object]]
    flown: int
    wall_s: float
    resumed_at: int | None = None


@dataclass
class SensitivityRun:
    """One analysis of `model` by `method` with `n` (and `seed`, `second_order`) in folder
    `out`; `identity` is what a resumed checkpoint must match, `request` what it saves."""

    model: Model
    method: str
    n: int
    seed: int
    study: Study
    out: Path
    second_order: bool = False
    identity: dict[str, Any] = field(default_factory=dict)
    request: dict[str, Any] = field(default_factory=dict)

    def run(
        self,
        make_executor: Callable[[], Executor],
        workers: int | None,
        resume: bool = False,
        on_start: Callable[[int, int], None] = lambda total, done: None,
        on_done: Callable[[int], None] = lambda n: None,
    ) -> Findings:
        """Draw, fly (resuming from the checkpoint with `resume`), analyse."""
        started = time.perf_counter()
        X = draw(self.method, self.model.problem, self.n, self.seed, self.second_order)
        lines, elapsed = self._resumed(X) if resume else ([], 0.0)
        resumed_at = len(lines) if resume else None
        on_start(len(X), len(lines))
        farm = Farm(self.study, make_executor, self.model.fly, workers,
                    key=lambda task: task.index, failed=self.model.failed)  # fmt: skip
        flown = 0
        with farm:
            for start in range(len(lines), len(X), BATCH_ROWS):
                stop = min(start + BATCH_ROWS, len(X))
                rows = farm.run(self.model.tasks(X, start, stop), on_done)
                lines += self._lines(X, start, rows)
                flown += stop - start
                self._commit(lines, len(X), elapsed + time.perf_counter() - started)
        if not lines:  # nothing to fly: the folder holds every row already
            self._commit(lines, len(X), elapsed)
        table = read_rows(self._text(lines))
        analysis, steps = self.analyse(X, table)
        wall = elapsed + time.perf_counter() - started
        return Findings(self.method, self.model.problem, X, table, analysis, steps, flown, wall,
                        resumed_at)  # fmt: skip

    def analyse(self, X: np.ndarray, table: pd.DataFrame) -> tuple[Analysis, list[dict]]:
        """The indices of every output and their convergence over the sample size."""
        Y = outputs_of(table, self.model.outputs, self.model.binary)
        args = (self.method, self.model.problem, X, Y)
        found = analyse(*args, self.model.binary, self.seed, self.second_order)
        steps = convergence(*args, self.n, self.model.binary, self.seed, self.second_order)
        return found, steps

    # -- the rows and the checkpoint ---------------------------------------------------------
    @property
    def columns(self) -> tuple[str, ...]:
        return ("index", *self.model.problem.names, *self.model.outputs, *self.model.extra)

    def _lines(self, X: np.ndarray, start: int, rows: Sequence[dict[str, object]]) -> list[str]:
        tail = (*self.model.outputs, *self.model.extra)
        return csv_lines(
            [start + k, *map(float, X[start + k]), *(row[c] for c in tail)]
            for k, row in enumerate(rows)
        )

    def _text(self, lines: list[str]) -> str:
        return "\n".join([",".join(self.columns), *lines]) + "\n"

    def _commit(self, lines: list[str], total: int, elapsed_s: float) -> None:
        """samples.csv, then the checkpoint that counts its rows."""
        write_text_atomic(self.out / SAMPLES, self._text(lines))
        payload = {
            "format": CHECKPOINT_FORMAT, "version": CHECKPOINT_VERSION,
            "request": self.request, "identity": self.identity, "rows_done": len(lines),
            "rows": total, "elapsed_s": elapsed_s,
        }  # fmt: skip
        write_text_atomic(self.out / CHECKPOINT, json.dumps(payload, indent=1) + "\n")

    def _resumed(self, X: np.ndarray) -> tuple[list[str], float]:
        """The rows samples.csv holds up to the checkpoint, checked against the sample."""
        path = self.out / CHECKPOINT
        data = read_checkpoint(path)
        theirs = data.get("identity")
        if not isinstance(theirs, dict):
            raise SensitivityError(f"checkpoint {path} is corrupt (no identity)")
        for key, value in self.identity.items():
            if theirs.get(key) != value:
                raise SensitivityError(
                    f"checkpoint {path} was made with another {key}; resume with that run's "
                    "inputs or choose another --out"
                )
        done = data.get("rows_done")
        if not isinstance(done, int) or not 0 <= done <= len(X) or data.get("rows") != len(X):
            raise SensitivityError(f"checkpoint {path} is corrupt (rows done)")
        text = read_user_file(self.out / SAMPLES, "samples", SensitivityError)
        lines = text.splitlines()[1 : 1 + done]
        expected = csv_lines([i, *map(float, X[i])] for i in range(done))
        if len(lines) != done or any(
            not line.startswith(head + ",") for line, head in zip(lines, expected)
        ):
            raise SensitivityError(f"{self.out / SAMPLES} does not match the checkpoint")
        return lines, float(data.get("elapsed_s", 0.0))


def read_rows(text: str) -> pd.DataFrame:
    return pd.read_csv(io.StringIO(text), keep_default_na=False, na_values=[""])


def outputs_of(
    table: pd.DataFrame, outputs: Sequence[str], binary: Sequence[str]
) -> dict[str, np.ndarray]:
    """Each output's values (a pass/fail one as 1.0 / 0.0; NaN where a row has none)."""
    Y = {}
    for name in outputs:
        column = table[name]
        if name in binary:
            column = column.astype(str).str.lower().map({"true": 1.0, "false": 0.0})
        Y[name] = pd.to_numeric(column, errors="coerce").to_numpy(float)
    return Y


# -- the command's job ------------------------------------------------------------------------


@dataclass
class SensitivityResult:
    """A finished `sensitivity` command: its settled request, study, gains ({law, genes}),
    noise σ (deg, deg/s, m/s), the held values and the findings."""

    job: SensitivityJob
    findings: Findings
    study: Study
    gains: dict[str, object]
    noise_sd: dict[str, float]
    held: dict[str, float]
    outputs: tuple[str, ...] = DROP_OUTPUTS
    binary: tuple[str, ...] = ("success",)


COMMAND = "sensitivity"


def run_sensitivity(
    job: SensitivityJob,
    out: Path,
    force: bool = False,
    resume: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    on_start: Callable[[int, int], None] = lambda total, done: None,
    on_done: Callable[[int], None] = lambda n: None,
) -> SensitivityResult:
    """The whole command: the extra's presence (SALib), the request (read back from `out`'s
    checkpoint with `resume`) and its inputs are checked before `out` is claimed; then fly,
    analyse and write the outputs."""
    from harness.runs.sensitivity.outputs import write_outputs

    require_extra("sensitivity", "sensitivity")
    job = (resumed_job(out, job) if resume else job).settled()
    if job.from_mc:
        with staged_output(out, COMMAND, force) as stage:
            result = from_monte_carlo(job)
            write_outputs(result, stage.path)
        return result
    inputs = drop_inputs(job)
    make_executor = executor_factory(inputs.study, workers, scheduler)
    if resume:
        if marked_command(out) != COMMAND:
            raise SensitivityError(f"{out} holds no sensitivity run to resume")
        check_writable(out)
    else:
        claim_output(out, COMMAND, force, also=", --resume to continue it")
    result = run_drops(job, inputs, out, make_executor, local_workers(workers, scheduler),
                       resume, on_start, on_done)  # fmt: skip
    write_outputs(result, out)
    return result


def run_drops(
    job: SensitivityJob,
    inputs: DropInputs,
    out: Path,
    make_executor: Callable[[], Executor],
    workers: int | None,
    resume: bool = False,
    on_start: Callable[[int, int], None] = lambda total, done: None,
    on_done: Callable[[int], None] = lambda n: None,
) -> SensitivityResult:
    """Fly and analyse a settled request in the claimed folder `out`."""
    study, model = inputs.study, inputs.model
    identity = {
        "study_sha256": study_digest(study),
        "law": inputs.gains.law, "gains": inputs.gains.as_dict(), "noise_sd": inputs.noise_sd,
        "problem": model.problem.salib(), "held": model.held,
        "method": job.method, "n": job.n, "seed": job.seed, "second_order": job.second_order,
    }  # fmt: skip
    run = SensitivityRun(model, job.method, job.n, job.seed, study, out, job.second_order,
                         identity, asdict(job))  # fmt: skip
    findings = run.run(make_executor, workers, resume, on_start, on_done)
    gains = {"law": inputs.gains.law} | inputs.gains.as_dict()
    return SensitivityResult(job, findings, study, gains, inputs.noise_sd, model.held)


# -- given samples: a Monte Carlo run ---------------------------------------------------------


def from_monte_carlo(job: SensitivityJob) -> SensitivityResult:
    """The rsa analysis of a `monte-carlo` run's samples.csv (its drops are not flown again),
    with the run's study unless --study names another: the parameters with a spread over its
    rows, the wind's direction as 0 (from ahead) or 1 (from behind), the seed as seed / 2^30."""
    started = time.perf_counter()
    folder = Path(job.from_mc or "")
    table, mc = _mc_run(folder)
    study = load_study(_path(job.study_path) or _path(mc.get("study")), _path(job.aircraft_path))
    problem = drop_problem(study).chosen(job.params)
    kept = tuple(p for p in problem.parameters if table[p.name].nunique() > 1)
    if not kept:
        raise SensitivityError(f"{folder / SAMPLES}: no parameter varies over its rows")
    problem = Problem(kept)
    X = table[list(problem.names)].to_numpy(float)
    model = Model(problem, DROP_OUTPUTS, lambda i, v: None, fly_drop, binary=("success",))
    run = SensitivityRun(model, "rsa", len(table), job.seed or 0, study, folder)
    analysis, steps = run.analyse(X, table)
    rows = table[["index", *problem.names, *DROP_OUTPUTS, "reason"]]
    wall = time.perf_counter() - started
    findings = Findings("rsa", problem, X, rows, analysis, steps, 0, wall)
    gains = {"law": mc.get("law")} | dict(mc.get("gains") or {})
    return SensitivityResult(job, findings, study, gains, dict(mc.get("noise_sd") or {}), {})


def _mc_run(folder: Path) -> tuple[pd.DataFrame, dict[str, Any]]:
    """A monte-carlo run's samples.csv (the two discrete draws as quantiles, see
    `from_monte_carlo`) and summary.json."""
    path, summary_path = folder / SAMPLES, folder / "summary.json"
    if not path.is_file() or not summary_path.is_file():
        raise SensitivityError(f"--from-mc {folder} is not a monte-carlo run folder")
    summary = parse_json(read_user_file(summary_path, "summary", SensitivityError),
                         str(summary_path), SensitivityError)  # fmt: skip
    table = read_rows(read_user_file(path, "samples", SensitivityError))
    needed = {"index", "wind_from", "jsbsim_seed", "success", "reason", *METRICS}
    if not isinstance(summary, dict) or not needed <= set(table.columns):
        raise SensitivityError(f"--from-mc {folder} is not a monte-carlo run folder")
    if len(table) < MIN_SIZE["rsa"]:
        raise SensitivityError(
            f"--from-mc {folder} has {len(table)} rows; rsa needs at least {MIN_SIZE['rsa']}"
        )
    table["wind_from"] = (table["wind_from"].astype(str) == "tail").astype(float)
    table["jsbsim_seed"] = table["jsbsim_seed"].astype(float) / SEED_RANGE
    return table, summary
