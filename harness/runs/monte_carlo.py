"""Monte Carlo robustness (paper §4.2, Fig. 15, Table 9; docs/monte-carlo.md): the samples of
harness/runs/samples.py flown on the farm, their table, Table 9's extremes and the figures."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor
from dataclasses import asdict, dataclass, field
from itertools import repeat
from pathlib import Path

import numpy as np
import pandas as pd

from harness.common.figures import save_figure
from harness.common.files import write_csv_atomic, write_json_atomic, write_rows_csv_atomic
from harness.common.stats import wilson_interval
from harness.config.gains import PitchGains
from harness.config.noise_mode import NoiseMode
from harness.config.study import Study, load_study, record_study, study_digest
from harness.flight.controller import Stage
from harness.flight.laws import check_gains, load_gains
from harness.flight.laws.policy import with_policy
from harness.flight.plots import DROP_PANELS, Trace, drop_figure
from harness.flight.simulation import RECORD_COLUMNS, DropResult
from harness.flight.timeseries import TimeSeries
from harness.runs.farm import Farm, executor_factory, local_workers, worker_simulator
from harness.runs.samples import NOISE_CHANNELS, Sample, draw_samples, load_factor_draw

METRICS = ("az_max_mps2", "vi_max_mps", "hd_max_m", "alpha_max_deg")
"""The four Table 9 metrics (m/s², m/s, m, deg), named as in `run-drop --json`."""

ENTRY_STATE = ("ias_mps", "alpha_deg", "theta_deg", "q_dps")
ENTRY_COLUMNS = tuple(f"pullup_{c}" for c in ENTRY_STATE)
"""samples.csv columns of the true state at stage-3 entry (m/s, deg, deg, deg/s)."""

FIGURE_EVERY = 4  # envelope traces keep every 4th step (50 Hz at dt = 5 ms)
FIGURE_COLUMNS = ("t_s", "stage", *(column for column, _ in DROP_PANELS))
TRAJECTORY_COLUMNS = (*FIGURE_COLUMNS, "phi_deg", "psi_deg", "vn_mps", "ve_mps")
"""trajectories.csv's columns after `index`: the envelope's, and roll, heading and ground
velocity for the 3-D path (deg, m/s; harness/flight/track.py)."""


# -- flying ---------------------------------------------------------------------------------


@dataclass
class SampleOutcome:
    """A flown sample: its samples.csv row (draws, `run-drop --json` metrics, success, reason)
    and its decimated time series for the envelope figure (None when it could not fly)."""

    row: dict[str, object]
    frame: pd.DataFrame | None = None

    @property
    def success(self) -> bool:
        return bool(self.row["success"])


def outcome_of(sample: Sample, result: DropResult) -> SampleOutcome:
    """The row and the figure trace of a sample flown with `record_every=FIGURE_EVERY`; the row
    also holds the true state at stage-3 entry (`pullup_*`, see `pullup_entry`)."""
    summary = result.summary()
    frame = None
    if result.series is not None:
        frame = TimeSeries(TRAJECTORY_COLUMNS, result.series.select(TRAJECTORY_COLUMNS)).frame
    return SampleOutcome(sample.row() | summary | pullup_entry(result), frame)


def pullup_entry(result: DropResult) -> dict[str, float]:
    """The true state at stage-3 entry (the recorded row of the step that entered it): IAS
    m/s, α deg, θ deg, q deg/s; NaN when the drop was not recorded or never entered stage 3."""
    row = result.entry_rows.get(int(Stage.PULLUP_CONTROL))
    if row is None:
        return dict.fromkeys(ENTRY_COLUMNS, math.nan)
    return {f"pullup_{c}": float(row[RECORD_COLUMNS.index(c)]) for c in ENTRY_STATE}


def failed_outcome(sample: Sample, reason: str) -> SampleOutcome:
    """A sample whose evaluation itself broke (worker error): failed, metrics empty."""
    row: dict[str, object] = sample.row() | {"success": False, "reason": reason}
    row.update({metric: None for metric in (*METRICS, *ENTRY_COLUMNS)})
    return SampleOutcome(row)


def fly_sample(study: Study, gains: PitchGains, sample: Sample) -> SampleOutcome:
    """Fly one sample as `run-drop` flies it: recorded, on the worker's simulator (a reset
    instance flies bit-identically to a fresh one, so a sample re-flown alone gives exactly its
    metrics). An exception fails the sample."""
    try:
        simulator = worker_simulator(study)
        result = simulator.run(gains, sample.setup(study), record=True, record_every=FIGURE_EVERY)
    except Exception as exc:  # a broken evaluation is a failed sample, not a crashed run
        return failed_outcome(sample, f"evaluation error: {type(exc).__name__}: {exc}")
    return outcome_of(sample, result)


@dataclass(frozen=True)
class SampleTask:
    """One sample to fly with one gain set: what the farm sends a worker (and its cache key)."""

    gains: PitchGains
    sample: Sample


def fly_task(study: Study, task: SampleTask) -> SampleOutcome:
    """Worker side (the farm's `fly`): one sample."""
    return fly_sample(study, task.gains, task.sample)


def run_samples(
    study: Study,
    gains: PitchGains,
    samples: Sequence[Sample],
    make_executor: Callable[[], Executor],
    workers: int | None = None,
    on_done: Callable[[int], None] = lambda n: None,
) -> list[SampleOutcome]:
    """Fly `samples` through the farm's retry engine (harness/runs/farm.py), chunked for
    `workers` workers (None: one sample a chunk); outcomes in sample order. `on_done(k)`
    reports k more samples finished. A chunk whose worker raises or dies is flown again,
    sample by sample, on a healthy executor; a sample that fails there too is a failed sample
    with the reason, and the others go on."""
    tasks = [SampleTask(gains, sample) for sample in samples]
    farm = Farm(
        study, make_executor, fly_task, workers,
        key=lambda task: task.sample.index,
        failed=lambda task, reason: failed_outcome(task.sample, reason),
    )  # fmt: skip
    with farm:
        return farm.run(tasks, on_done)  # type: ignore[arg-type, return-value]


# -- Table 9 ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Extreme:
    """The largest value of one metric over the runs and the index of the run it came from."""

    metric: str
    value: float
    index: int


@dataclass(frozen=True)
class Summary:
    """The Table 9 summary: runs, successes, success rate with its 95 % Wilson interval, the
    extreme of each metric over all runs that flew and over the successful ones, and the failed
    runs (index, reason)."""

    runs: int
    successes: int
    rate: float
    rate_low: float
    rate_high: float
    extremes: tuple[Extreme, ...]
    extremes_successful: tuple[Extreme, ...] = field(default=())
    failures: tuple[tuple[int, str], ...] = field(default=())

    def as_dict(self) -> dict[str, object]:
        return asdict(self)


def summarise(table: pd.DataFrame) -> Summary:
    """Table 9 of a samples table (one row per run, the samples.csv columns)."""
    ok = table["success"].astype(bool)
    runs, successes = len(table), int(ok.sum())
    failed = table[~ok]
    failures = tuple((int(i), str(r)) for i, r in zip(failed["index"], failed["reason"]))
    low, high = wilson_interval(successes, runs)
    return Summary(
        runs, successes, successes / runs, low, high,
        _extremes(table), _extremes(table[ok]), failures,
    )  # fmt: skip


def _extremes(table: pd.DataFrame) -> tuple[Extreme, ...]:
    """The largest value of each metric and its run (metrics no run has are left out)."""
    extremes = []
    for metric in METRICS:
        values = pd.to_numeric(table[metric], errors="coerce")
        if values.notna().any():
            at = values.idxmax()
            extremes.append(Extreme(metric, float(values[at]), int(table["index"][at])))
    return tuple(extremes)


def samples_table(outcomes: Sequence[SampleOutcome]) -> pd.DataFrame:
    """samples.csv: one row per sample, in index order."""
    return pd.DataFrame([o.row for o in outcomes])


def trajectory_rows(outcomes: Sequence[SampleOutcome]) -> Iterator[tuple[float, ...]]:
    """trajectories.csv's rows: the decimated time series of every flown sample (the Fig. 15
    traces, every FIGURE_EVERY-th step), one row per sample and time, the sample's `index`
    first (it prints as an int in %.6g below a million, the study's limit on runs)."""
    for o in outcomes:
        if o.frame is not None:  # column by column: pandas' itertuples costs twice the printing
            columns = (o.frame[c].tolist() for c in TRAJECTORY_COLUMNS)
            yield from zip(repeat(o.row["index"]), *columns)


def envelope_figure(outcomes: Sequence[SampleOutcome], title: str):
    """The paper's Fig. 15: every run overlaid on the drop panels a–g, successful ones in blue,
    failures in red; the smaller group is drawn last and each group's opacity falls with its
    size, so that neither hides the other."""
    flown = [o for o in outcomes if o.frame is not None]
    ok = _group([o.frame for o in flown if o.success], "successful", "C0")
    bad = _group([o.frame for o in flown if not o.success], "failed", "C3")
    groups = sorted((ok, bad), key=len, reverse=True)
    return drop_figure(groups[0] + groups[1], title=title)


MAP_WIND_BINS = 5  # success-map cells per wind direction (head, tail) ...
MAP_TURBULENCE_BINS = 4  # ... and over the turbulence reference wind


def signed_wind(table: pd.DataFrame) -> np.ndarray:
    """Steady wind, m/s: positive from ahead (headwind), negative from behind (tailwind)."""
    speed = table["wind_mps"].to_numpy(dtype=float)
    return np.where(table["wind_from"].to_numpy() == "head", speed, -speed)


def success_map_figure(table: pd.DataFrame, study: Study, title: str):
    """Success and α_max over the steady wind (speed and direction) × the turbulence reference
    wind: left, the success rate per cell with its runs; right, every run's α_max (the
    Table 2 limit marked; failures as crosses)."""
    import matplotlib.pyplot as plt

    wind, turbulence = signed_wind(table), table["turbulence_mps"].to_numpy(dtype=float)
    ok = table["success"].astype(bool).to_numpy()
    w_hi, t_lo, t_hi = study.monte_carlo.wind_mps[1], *study.monte_carlo.turbulence_mps
    w_edges = np.linspace(-w_hi, w_hi, 2 * MAP_WIND_BINS + 1)
    t_edges = np.linspace(t_lo, t_hi, MAP_TURBULENCE_BINS + 1)
    runs, _, _ = np.histogram2d(wind, turbulence, (w_edges, t_edges))
    passed, _, _ = np.histogram2d(wind[ok], turbulence[ok], (w_edges, t_edges))
    rate = np.divide(passed, runs, out=np.full_like(runs, np.nan), where=runs > 0)
    fig, (left, right) = plt.subplots(1, 2, figsize=(13, 5), constrained_layout=True)
    mesh = left.pcolormesh(w_edges, t_edges, rate.T, cmap="RdYlGn", vmin=0.0, vmax=1.0)
    for i, j in np.ndindex(runs.shape):
        if runs[i, j]:
            x, y = (w_edges[i] + w_edges[i + 1]) / 2, (t_edges[j] + t_edges[j + 1]) / 2
            text = f"{rate[i, j]:.0%}\n{int(runs[i, j])}"
            left.text(x, y, text, ha="center", va="center", fontsize=7)
    fig.colorbar(mesh, ax=left, label="success rate (runs in the cell below it)")
    left.set_title("success rate")
    alpha = pd.to_numeric(table["alpha_max_deg"], errors="coerce").to_numpy(dtype=float)
    limit = study.success.alpha_max_deg
    norm = plt.Normalize(0.0, 2.0 * limit)
    for mask, marker, label in ((ok, "o", "successful"), (~ok, "x", "failed")):
        shown = np.minimum(alpha[mask], 2 * limit)
        points = right.scatter(
            wind[mask], turbulence[mask], c=shown, cmap="coolwarm", norm=norm, marker=marker,
            s=14, label=label,
        )  # fmt: skip
    fig.colorbar(points, ax=right, label=f"α_max (°), limit {limit:g}°, clipped at {2 * limit:g}°")
    right.set_title("α_max of every run")
    right.legend(loc="upper right", fontsize=8)
    for ax in (left, right):
        ax.set_xlabel("steady wind (m/s): < 0 from behind (tail), > 0 from ahead (head)")
        ax.set_ylabel("turbulence reference wind at 6 m (m/s)")
    fig.suptitle(title)
    return fig


def _group(frames: list[pd.DataFrame], label: str, color: str) -> list[Trace]:
    """Traces of one colour, opacity 8/N within [0.25, 0.9]; only the first is labelled (one
    legend entry per group)."""
    alpha = min(0.9, max(0.25, 8.0 / max(1, len(frames))))
    return [
        Trace(frame, f"{label} ({len(frames)})" if i == 0 else "", color, alpha, 1.0, False)
        for i, frame in enumerate(frames)
    ]


# -- the job ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class MonteCarloJob:
    """A `monte-carlo` request as the user gave it; `runs` None = the study's default."""

    study_path: Path | None = None
    gains_path: Path | None = None
    runs: int | None = None
    seed: int = 0
    noise: NoiseMode = NoiseMode.awgn
    workers: int | None = None
    scheduler: str | None = None
    law: str | None = None  # the control law (None: the gains file's, else the paper's)
    aircraft: Path | None = None  # fly this aircraft folder instead of the study's
    calibration: Path | None = None  # draw its factors instead of the paper's +-20 % aero
    policy: str | None = None  # law policy's callable, module:function (flight/laws/policy.py)


@dataclass
class MonteCarloResult:
    """The flown samples, their table and Table 9 summary, and the wall time (s)."""

    study: Study
    gains: PitchGains
    job: MonteCarloJob
    outcomes: list[SampleOutcome]
    table: pd.DataFrame
    summary: Summary
    wall_s: float


def load_inputs(
    study_path: Path | None,
    gains_path: Path | None,
    law: str | None = None,
    aircraft: Path | None = None,
    policy: str | None = None,
) -> tuple[Study, PitchGains]:
    """The study (flying `aircraft` when given, carrying `policy` as law policy's callable)
    and the gains of `law` (checked against the law's bounds in the study)."""
    study = with_policy(load_study(study_path, aircraft), policy)
    gains = load_gains(gains_path, law)
    check_gains(study, gains)
    return study, gains


def run_monte_carlo(
    job: MonteCarloJob,
    on_start: Callable[[int], None] = lambda total: None,
    on_done: Callable[[int], None] = lambda n: None,
) -> MonteCarloResult:
    """Load the job's study and gains, draw and fly its samples; `on_start(total)` once, then
    `on_done(k)` per chunk."""
    started = time.perf_counter()
    study, gains = load_inputs(job.study_path, job.gains_path, job.law, job.aircraft, job.policy)
    return fly_monte_carlo(study, gains, job, on_start, on_done, started)


def fly_monte_carlo(
    study: Study,
    gains: PitchGains,
    job: MonteCarloJob,
    on_start: Callable[[int], None] = lambda total: None,
    on_done: Callable[[int], None] = lambda n: None,
    started: float | None = None,
) -> MonteCarloResult:
    """Draw and fly the job's samples with a loaded study and gains (the job's own paths and
    law unused); the wall time counts from `started` (a `time.perf_counter()`, default now)."""
    started = time.perf_counter() if started is None else started
    check_gains(study, gains)
    runs = job.runs if job.runs is not None else study.monte_carlo.runs
    make_executor = executor_factory(study, job.workers, job.scheduler)
    draw = load_factor_draw(job.calibration) if job.calibration is not None else None
    samples = draw_samples(study, gains, job.seed, runs, job.noise, draw)
    on_start(len(samples))
    workers = local_workers(job.workers, job.scheduler)
    outcomes = run_samples(study, gains, samples, make_executor, workers, on_done)
    table = samples_table(outcomes)
    wall = time.perf_counter() - started
    return MonteCarloResult(study, gains, job, outcomes, table, summarise(table), wall)


def noise_sd(outcomes: Sequence[SampleOutcome]) -> dict[str, float]:
    """The sensor-noise σ of each noisy channel (θ deg, q deg/s, V_I m/s; the same for every
    sample of a run)."""
    row = outcomes[0].row
    return {c: float(row[f"noise_{c}"]) for c in NOISE_CHANNELS}  # type: ignore[arg-type]


def write_outputs(result: MonteCarloResult, out: Path) -> list[Path]:
    """Write samples.csv (floats round-trip exactly), summary.json, envelope.png,
    success_map.png, trajectories.csv and study.resolved.toml into `out`; return their paths."""
    names = ("samples.csv", "summary.json", "envelope.png", "success_map.png", "trajectories.csv")
    paths = [out / name for name in names]
    write_csv_atomic(paths[0], result.table, float_format=None)
    rows = trajectory_rows(result.outcomes)
    write_rows_csv_atomic(paths[4], ("index", *TRAJECTORY_COLUMNS), rows)
    job = result.job
    write_json_atomic(
        paths[1],
        result.summary.as_dict()
        | {"seed": job.seed, "noise": job.noise.value, "noise_sd": noise_sd(result.outcomes),
           "wall_s": result.wall_s, "study": result.study.source,
           "study_sha256": study_digest(result.study), "aircraft": result.study.aircraft.name,
           "law": result.gains.law, "gains": result.gains.as_dict(),
           "gains_file": None if job.gains_path is None else str(job.gains_path)},
    )  # fmt: skip
    s = result.summary
    gains = "shipped gains" if job.gains_path is None else f"gains {Path(job.gains_path).name}"
    title = (
        f"Monte Carlo envelope: {s.runs} runs, seed {job.seed}, noise {job.noise.value}, "
        f"{gains}, study {Path(result.study.source).name}, {s.successes} successful"
    )
    save_figure(envelope_figure(result.outcomes, title), paths[2])
    map_title = title.replace("envelope", "success map")
    save_figure(success_map_figure(result.table, result.study, map_title), paths[3])
    return [*paths, record_study(out, result.study)]
