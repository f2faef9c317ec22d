"""The library API: the `pullup-jsb` commands as Python functions (docs/api.md).

`fly` (run-drop), `monte_carlo` (monte-carlo), `tune` (tune), `replay` (replay), `calibrate`
(calibrate) and `sensitivity` (sensitivity) run the jobs the commands run (harness/runs/,
harness/tuning/, harness/calibration/) and return typed results: the metrics under the names of
`run-drop --json`, success and the failure's reason, the stage entry times, and pandas frames of
the time series, the samples or the history. Each takes a study as a path or a loaded `Study`
(None: the paper's) and gains as a mapping {gene: value}, a gains file or `PitchGains` (None:
the law's shipped gains). Nothing is written unless `out=` names a folder, which is then written
whole or not at all, as the command writes it. A bad input raises the command's `UserError` with
the same sentence.

>>> import harness
>>> drop = harness.fly()
>>> drop.success, round(drop.metrics["vi_max_mps"], 1)
(True, 39.6)
>>> sorted(drop.stage_times_s)
[2, 3, 4]

May import (the map: `LAYERS` in harness/__init__.py): `common`, `config`, `model`, `flight`,
`logs`, `runs`, `nsga2`, `tuning`, `calibration`.
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from harness.common.files import Staged
from harness.config.gains import PitchGains
from harness.config.noise_mode import NoiseMode
from harness.config.study import Study, load_study, with_aircraft
from harness.flight.laws import check_gains, gains_from_mapping, load_gains
from harness.flight.simulation import DropResult, DropSetup

if TYPE_CHECKING:
    import pandas as pd

    from harness.calibration.job import CalibrationRun
    from harness.logs import FlightLog
    from harness.runs.monte_carlo import MonteCarloResult, Summary
    from harness.runs.replay import Replay
    from harness.runs.sensitivity.job import SensitivityResult

StudyLike = str | Path | Study | None
"""A study: a TOML path, a loaded `Study`, or None for the paper's (data/studies/paper.toml)."""
GainsLike = str | Path | Mapping[str, object] | PitchGains | None
"""Gains: a gains JSON path, a mapping {"law"?: NAME, gene: value}, `PitchGains`, or None for
the law's shipped gains."""


def as_study(study: StudyLike, aircraft: str | Path | None = None) -> Study:
    """A loaded study (`load_study` for a path or None; StudyError naming a bad key), flying
    `aircraft` (a folder anywhere, or a shipped aircraft's name) when given."""
    if isinstance(study, Study):
        return study if aircraft is None else with_aircraft(study, aircraft)
    return load_study(study, aircraft)


def as_gains(gains: GainsLike, law: str | None = None) -> PitchGains:
    """Loaded gains of `law` (None: the gains' own law, else the paper's); a mapping is checked
    as a gains file is (GainsError naming the gene)."""
    if isinstance(gains, PitchGains):
        return gains if law is None else load_gains_of(gains, law)
    if isinstance(gains, Mapping):
        data = dict(gains)
        if law is not None:
            data.setdefault("law", law)
        return load_gains_of(gains_from_mapping(data, "the gains mapping"), law)
    return load_gains(gains, law)


def _with_policy(study: Study, policy, law: str | None) -> tuple[Study, str | None]:
    """The study carrying `policy` as its `[laws.policy]` callable, and the law (policy)."""
    if policy is None:
        return study, law
    from harness.flight.laws.policy import NAME, with_policy

    return with_policy(study, policy), law or NAME


def load_gains_of(gains: PitchGains, law: str | None) -> PitchGains:
    """`gains` when they are `law`'s (or `law` is None), else the GainsError a file would get."""
    from harness.config.gains import GainsError

    if law is not None and gains.law != law:
        raise GainsError(f"the gains hold law {gains.law}, not {law}")
    return gains


# -- one drop -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Drop:
    """A flown drop (`run-drop`): `metrics` {name: value} under the `run-drop --json` names
    (m/s², m/s, m, deg, s; None where a stage or maximum was never reached), `success` and
    `reason` (empty on success), `stage_times_s` {stage: entry time s since release}, the
    recorded `timeseries` (every step: the record's columns, a superset of timeseries.csv's,
    SI and degrees), the loaded study and gains, and the files written (none without `out=`)."""

    success: bool
    reason: str
    metrics: dict[str, object]
    stage_times_s: dict[int, float]
    study: Study
    gains: PitchGains
    result: DropResult
    paths: tuple[Path, ...] = ()
    inputs: dict[str, object] = field(default_factory=dict)
    conditions: str = ""

    @property
    def summary(self) -> dict[str, object]:
        """summary.json's object, the `run-drop --json` one: metrics, law, gains and every
        input the drop was flown with (`inputs`)."""
        return self.result.summary() | {
            "law": self.gains.law,
            "gains": self.gains.as_dict(),
            "inputs": self.inputs,
        }

    @property
    def timeseries(self) -> pd.DataFrame:
        """The recorded time series (pandas is imported on first use)."""
        return self.result.timeseries  # type: ignore[return-value]


def fly(
    study: StudyLike = None,
    gains: GainsLike = None,
    *,
    law: str | None = None,
    case: str = "nominal",
    setup: DropSetup | None = None,
    mc_seed: int | None = None,
    mc_index: int | None = None,
    mc_noise: str = "awgn",
    aircraft: str | Path | None = None,
    out: str | Path | None = None,
    force: bool = False,
    plot: bool = True,
    acmi: str | Path | None = None,
    policy: str | Callable | None = None,
    excitation: bool = False,
) -> Drop:
    """Fly one drop, as `pullup-jsb run-drop`: the study's release in perturbation `case`
    (nominal, plus, minus), with `setup` (a `DropSetup`: release altitude, wind, turbulence,
    seed, ...), or Monte Carlo sample `mc_index` of seed `mc_seed` drawn with noise mode
    `mc_noise`; `aircraft` (a folder anywhere) replaces the study's. With `out`, write
    timeseries.csv, summary.json and (with `plot`) drop.png there (`force` replaces an earlier
    run-drop); `acmi` writes a Tacview ACMI file of the flight. `policy` (a callable from
    observation to action, or its "module:function" reference) flies as the control law
    `policy` (harness/flight/laws/policy.py). `excitation` adds the study's 3-2-1-1 elevator
    input (`calibration.excitation`, harness/flight/excitation.py): a system-identification
    flight (docs/calibration.md).

    >>> drop = fly(gains={"kp": 0.254, "ki": 0.00058, "kd": 0.0137,
    ...                   "ka": 0.01932, "kb": 36.22, "kc": 0.9214})
    >>> drop.success, round(drop.metrics["hd_max_m"], 1), round(drop.metrics["alpha_max_deg"], 2)
    (True, 99.4, 8.69)
    >>> float(drop.timeseries["t_s"].iloc[0])  # the tethered hang runs before the release
    -0.5
    """
    from harness.runs.drop import fly_drop, write_drop_outputs
    from harness.runs.samples import MonteCarloError, SampleRef

    the_study, law = _with_policy(as_study(study, aircraft), policy, law)
    the_gains = as_gains(gains, law)
    ref = None
    if mc_seed is not None or mc_index is not None:
        if mc_seed is None or mc_index is None:
            raise MonteCarloError("mc_seed and mc_index go together: give both or neither")
        ref = SampleRef(mc_seed, mc_index, NoiseMode(mc_noise))
    _check_acmi(acmi, force)
    with _output(out, "run-drop", force) as stage:
        outcome = fly_drop(the_study, the_gains, case, setup, ref, excitation)
        title = f"pull-up drop: {outcome.conditions()}"
        paths = _final(stage, lambda d: write_drop_outputs(outcome, d, title=title, plot=plot))
    result = outcome.result
    if acmi is not None:
        paths += _write_acmi(acmi, [("simulation", result.timeseries)], the_study, title)
    summary = result.summary()
    metrics = {k: v for k, v in summary.items() if k not in ("success", "reason")}
    stage_times = dict(result.metrics.stage_times_s)
    return Drop(
        result.success, result.reason, metrics, stage_times, the_study, the_gains, result, paths,
        outcome.inputs(), outcome.conditions(),
    )  # fmt: skip


@contextmanager
def _output(out: str | Path | None, command: str, force: bool) -> Iterator[Staged | None]:
    """A command's output folder written whole or not at all (`staged_output`: checked before
    the work), or None when `out` is None."""
    if out is None:
        yield None
        return
    from harness.common.files import staged_output

    with staged_output(Path(out), command, force) as stage:
        yield stage


def _final(stage: Staged | None, write: Callable[[Path], list[Path]]) -> tuple[Path, ...]:
    """The files `write` puts into the staged folder, by their final paths (none without one)."""
    return () if stage is None else tuple(stage.final(write(stage.path)))


def _check_acmi(acmi: str | Path | None, force: bool) -> None:
    if acmi is not None:
        from harness.runs.acmi import check_acmi_path

        check_acmi_path(Path(acmi), force)


def _write_acmi(acmi: str | Path | None, sides, study: Study, title: str) -> tuple[Path, ...]:
    """A Tacview ACMI file of the flown sides [(name, frame)] (nothing when `acmi` is None)."""
    if acmi is None:
        return ()
    from harness.runs.acmi import write_acmi

    return (write_acmi(Path(acmi), sides, study, title),)


# -- Monte Carlo ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class MonteCarlo:
    """A flown Monte Carlo (`monte-carlo`): `samples` (samples.csv as a frame: the draws, the
    `run-drop --json` metrics, success and reason of every run), `summary` (Table 9: success
    rate with its 95 % Wilson interval, extremes, failures), `trajectories` (the decimated time
    series of every run, trajectories.csv as a frame) and the files written."""

    samples: pd.DataFrame
    summary: Summary
    study: Study
    gains: PitchGains
    result: MonteCarloResult
    paths: tuple[Path, ...] = ()

    @property
    def success_rate(self) -> float:
        return self.summary.rate

    @property
    def trajectories(self) -> pd.DataFrame:
        import pandas as pd

        from harness.runs.monte_carlo import TRAJECTORY_COLUMNS, trajectory_rows

        rows = list(trajectory_rows(self.result.outcomes))
        return pd.DataFrame(rows, columns=["index", *TRAJECTORY_COLUMNS])


def monte_carlo(
    study: StudyLike = None,
    gains: GainsLike = None,
    *,
    law: str | None = None,
    runs: int | None = None,
    seed: int = 0,
    noise: str = "awgn",
    workers: int | None = None,
    scheduler: str | None = None,
    aircraft: str | Path | None = None,
    out: str | Path | None = None,
    force: bool = False,
    policy: str | Callable | None = None,
    acmi: str | Path | None = None,
    mc_index: int | None = None,
    calibration: str | Path | None = None,
    on_start: Callable[[int], None] = lambda total: None,
    on_done: Callable[[int], None] = lambda n: None,
) -> MonteCarlo:
    """Fly `runs` Monte Carlo drops (paper §4.2; default the study's 100) as `pullup-jsb
    monte-carlo`: sample i is drawn from (`seed`, i) whatever the `workers`; `noise` is awgn,
    snr-measured, mems or off; `aircraft` (a folder anywhere) replaces the study's. With `out`,
    write its files there; with `acmi` and `mc_index`, write sample `mc_index`'s recorded trace
    as a Tacview file; `calibration` (a calibrate run's calibration.json) draws its factors.
    `policy` flies a policy as the law (see `fly`; a callable must be importable by name where
    workers run); `on_start(total)` and `on_done(k)` follow the progress.

    >>> mc = monte_carlo(runs=4, seed=0, workers=1)
    >>> mc.summary.runs, list(mc.samples["index"])
    (4, [0, 1, 2, 3])
    >>> bool(mc.samples["success"].mean() == mc.success_rate)
    True
    """
    from harness.runs.monte_carlo import MonteCarloJob, fly_monte_carlo, write_outputs

    the_study, law = _with_policy(as_study(study, aircraft), policy, law)
    the_gains = as_gains(gains, law)
    job = MonteCarloJob(
        None, None, runs, seed, NoiseMode(noise), workers, scheduler, law,
        calibration=Path(calibration) if calibration is not None else None,
    )  # fmt: skip
    if (acmi is None) != (mc_index is None):
        from harness.runs.samples import MonteCarloError

        raise MonteCarloError("--acmi and --mc-index go together: give both or neither")
    _check_acmi(acmi, force)
    _check_index(mc_index, runs if runs is not None else the_study.monte_carlo.runs)
    with _output(out, "monte-carlo", force) as stage:
        result = fly_monte_carlo(the_study, the_gains, job, on_start, on_done)
        paths = _final(stage, lambda folder: write_outputs(result, folder))
    if acmi is not None:  # the sample's recorded trace (every 4th step: 50 Hz at 5 ms)
        frame = result.outcomes[mc_index].frame
        if frame is None:
            from harness.runs.samples import MonteCarloError

            raise MonteCarloError(f"sample {mc_index} could not fly: it has no trajectory")
        title = f"Monte Carlo seed {seed} sample {mc_index}"
        paths += _write_acmi(acmi, [(f"sample {mc_index}", frame)], the_study, title)
    return MonteCarlo(result.table, result.summary, the_study, the_gains, result, paths)


def _check_index(index: int | None, runs: int) -> None:
    if index is not None and not 0 <= index < runs:
        from harness.runs.samples import MonteCarloError

        raise MonteCarloError(f"--mc-index {index} is not a sample of the {runs} runs")


# -- tuning ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Tuning:
    """A tuning run (`tune`): `history` (history.csv as a frame: one row per individual and
    generation, its genes and five objectives), `best` gains (None when no individual pulled
    up) and their objectives (rp, a_z m/s², V_I m/s, H_d m, α deg), the wall time (s), the
    farm's counters and the files written (none without `out=`)."""

    history: pd.DataFrame
    best: PitchGains | None
    best_objectives: tuple[float, ...] | None
    elapsed_s: float
    counters: dict[str, int]
    paths: tuple[Path, ...] = ()


def tune(
    study: StudyLike = None,
    *,
    strategy: str | None = None,
    priority: str | None = None,
    pop: int | None = None,
    gens: int | None = None,
    seed: int | None = None,
    law: str | None = None,
    robust: bool = False,
    scenarios: int | None = None,
    scenario_seed: int | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    out: str | Path | None = None,
    force: bool = False,
    progress: Callable[[object], None] | None = None,
) -> Tuning:
    """Tune a law's genes with the paper's improved NSGA-II, as `pullup-jsb tune` with the same
    defaults (strategy B, the study's population and generations, seed 1); `progress(report)`
    sees each generation. Without `out` the run works in a temporary folder that is removed.

    >>> run = tune(pop=4, gens=2, seed=3, workers=1)
    >>> len(run.history), run.history["generation"].unique().tolist()
    (8, [0, 1])
    >>> run.best.names, run.paths  # nothing was written
    (('kp', 'ki', 'kd', 'ka', 'kb', 'kc'), ())
    """
    from harness.common.files import claim_output
    from harness.runs.farm import make_farm
    from harness.tuning.job import HISTORY, TuneJob, read_history, robust_config, tune_config

    the_study = as_study(study)
    given = {"strategy": strategy, "priority": priority, "pop_size": pop,
             "n_generations": gens, "seed": seed, "law": law}  # fmt: skip
    config = tune_config(
        the_study, given, robust_config(the_study, robust, scenarios, scenario_seed)
    )
    with tempfile.TemporaryDirectory(prefix="pullup-tune.") as scratch:
        folder = Path(out) if out is not None else Path(scratch)
        with make_farm(the_study, workers, scheduler) as farm:
            job = TuneJob(the_study, config, farm, folder)  # checks the options first
            claim_output(folder, "tune", force, also=", --resume to continue it")
            result = job.run(False, progress)
        history = read_history(folder / HISTORY)
        paths = tuple(sorted(folder.iterdir())) if out is not None else ()
    return Tuning(
        history, result.best, result.best_objectives, result.elapsed_s, result.counters, paths
    )


def tune_history(out: str | Path) -> pd.DataFrame:
    """The history.csv of a `tune` run's folder as a frame (TuneError when it has none)."""
    from harness.tuning.job import HISTORY, TuneError, read_history

    path = Path(out) / HISTORY
    if not path.is_file():
        raise TuneError(f"{out} holds no tune history ({HISTORY})")
    return read_history(path)


# -- replay ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ReplayRun:
    """A replayed flight log (`replay`): `table10` (the paper's Table 10: each metric of the
    simulation and the log, the bias and the times of the maxima), `fit` (per-channel RMSE,
    NRMSE, Theil's U), the two sides' time series `sim` and `log`, each side's stage entry
    times, the simulation's success and reason, and the files written."""

    table10: pd.DataFrame
    fit: pd.DataFrame
    sim: pd.DataFrame
    log: pd.DataFrame
    stage_times_sim_s: dict[int, float]
    stage_times_log_s: dict[int, float]
    success: bool
    reason: str
    replay: Replay
    paths: tuple[Path, ...] = field(default=())


def replay(
    log: str | Path | FlightLog,
    study: StudyLike = None,
    gains: GainsLike = None,
    *,
    format: str = "auto",
    mapping: str | Path | None = None,
    mode: str = "closed",
    wind_speed_mps: float = 0.0,
    wind_from_deg: float = 0.0,
    out: str | Path | None = None,
    force: bool = False,
    acmi: str | Path | None = None,
) -> ReplayRun:
    """Replay a flight log (a PX4 .ulg, ArduPilot .bin or CSV path, or a loaded `FlightLog`)
    against the simulation started from its own release state, as `pullup-jsb replay`: `mode`
    closed (our controller flies) or open (the log's commands do). With `out`, write its files;
    `acmi` writes both sides into one Tacview ACMI file."""
    from harness.logs import FlightLog
    from harness.runs.replay import Wind, comparison_frame, read_replay_log, side_frame
    from harness.runs.replay import replay as replay_log
    from harness.runs.replay import write_outputs as write_replay

    the_study, the_gains = as_study(study), as_gains(gains)
    check_gains(the_study, the_gains)
    wind = Wind(wind_speed_mps, wind_from_deg)
    _check_acmi(acmi, force)
    name = ""
    if not isinstance(log, FlightLog):
        name = Path(log).name
        log = read_replay_log(Path(log), format, Path(mapping) if mapping else None)
    with _output(out, "replay", force) as stage:
        rp = replay_log(log, the_study, the_gains, mode, wind, name)
        paths = _final(stage, lambda folder: write_replay(rp, folder))
    sides = [("simulation", rp.sim.frame), ("flight log", rp.log.frame)]
    paths += _write_acmi(acmi, sides, the_study, f"replay of {rp.name}")
    return ReplayRun(
        comparison_frame(rp.rows), rp.fit, side_frame(rp.sim), side_frame(rp.log),
        dict(rp.sim.stage_times), dict(rp.log.stage_times), rp.result.success, rp.result.reason,
        rp, paths,
    )  # fmt: skip


# -- calibration ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Calibration:
    """A calibration (`calibrate`): `factors` {name: value} the calibrated aircraft flies (the
    identifiable ones of the last round), `converged`, `fit` (fit.csv: each channel or metric
    before and after), the held-out check of a log (`holdout`), the wall time (s), the run
    (`harness.calibration.job.CalibrationRun`) and the files written."""

    factors: dict[str, float]
    converged: bool
    fit: pd.DataFrame
    holdout: dict[str, object]
    wall_s: float
    run: CalibrationRun
    paths: tuple[Path, ...] = ()


def calibrate(
    log: str | Path | None = None,
    *,
    targets: str | Path | None = None,
    study: str | Path | None = None,
    gains: str | Path | None = None,
    mode: str = "open",
    factors: str | None = None,
    bounds: tuple[str, ...] = (),
    format: str = "auto",
    mapping: str | Path | None = None,
    wind_speed_mps: float = 0.0,
    wind_from_deg: float = 0.0,
    workers: int | None = None,
    scheduler: str | None = None,
    out: str | Path | None = None,
    force: bool = False,
) -> Calibration:
    """Fit the aircraft's calibration factors to a flight log or to a targets file's metrics,
    as `pullup-jsb calibrate` (`factors` "lift,drag,...", `bounds` ("NAME=LO,HI", ...)). The
    study and gains are paths here (the calibration job reads them itself); with `out`, write
    calibration.json, fit.csv, the overlay and the calibrated aircraft there."""
    from harness.calibration.job import CalibrateJob, run_calibration
    from harness.calibration.outputs import fit_frame
    from harness.calibration.outputs import write_outputs as write_calibration
    from harness.calibration.spec import CalibrationError
    from harness.runs.replay import Wind

    if (log is None) == (targets is None):
        raise CalibrationError("give either a flight LOG or --targets FILE (not both)")
    path = lambda p: None if p is None else Path(p)  # noqa: E731
    job = CalibrateJob(path(log), path(targets), mode, path(gains), path(study), factors,
                       tuple(bounds), Wind(wind_speed_mps, wind_from_deg), format,
                       path(mapping), workers, scheduler)  # fmt: skip
    with _output(out, "calibrate", force) as stage:
        run = run_calibration(job)
        paths = _final(stage, lambda folder: write_calibration(run, folder))
    holdout = dict(run.holdout)
    return Calibration(
        dict(run.final_point), run.converged, fit_frame(run), holdout, run.wall_s, run, paths
    )


# -- sensitivity ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Sensitivity:
    """A sensitivity analysis (`sensitivity`): `indices` (indices.csv: each parameter's index
    of each Table 2 metric and of success, with its interval), the analysed rows `samples`
    (samples.csv), the run (`harness.runs.sensitivity.job.SensitivityResult`: findings, study,
    gains, noise) and the files written (none without `out=`)."""

    indices: pd.DataFrame
    samples: pd.DataFrame
    result: SensitivityResult
    paths: tuple[Path, ...] = ()


def sensitivity(
    *,
    method: str | None = None,
    n: int | None = None,
    params: tuple[str, ...] = (),
    second_order: bool = False,
    seed: int | None = None,
    noise: str | None = None,
    law: str | None = None,
    gains: str | Path | None = None,
    study: str | Path | None = None,
    calibration: str | Path | None = None,
    from_mc: str | Path | None = None,
    aircraft: str | Path | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    out: str | Path | None = None,
    force: bool = False,
) -> Sensitivity:
    """Share out the variance of each Table 2 metric and of success among the Monte Carlo's
    parameters, as `pullup-jsb sensitivity` (docs/sensitivity.md): `method` morris, sobol or
    rsa, `params` ("NAME" or "NAME=LOW:HIGH", ...); the study, gains, calibration and
    `from_mc` folder are paths (the job reads them itself). It checkpoints as the command
    does: into `out`, or a temporary folder removed at the end.

    >>> run = sensitivity(n=2, params=("aero_scale", "wind_mps"), workers=1)
    >>> sorted(set(run.indices["parameter"])), len(run.samples)
    (['aero_scale', 'wind_mps'], 6)
    """
    import pandas as pd

    from harness.runs.sensitivity.job import SensitivityJob, run_sensitivity

    text = lambda p: None if p is None else str(p)  # noqa: E731
    job = SensitivityJob(method, n, seed, second_order, tuple(params), noise, law, text(gains),
                         text(study), text(calibration), text(from_mc), text(aircraft))  # fmt: skip
    with tempfile.TemporaryDirectory(prefix="pullup-sensitivity.") as scratch:
        folder = Path(out) if out is not None else Path(scratch) / "sensitivity"
        result = run_sensitivity(job, folder, force, False, workers, scheduler)
        indices = pd.read_csv(folder / "indices.csv")
        samples = pd.read_csv(folder / "samples.csv")
        paths = tuple(sorted(folder.iterdir())) if out is not None else ()
    return Sensitivity(indices, samples, result, paths)


__all__ = [
    "Calibration",
    "Drop",
    "GainsLike",
    "MonteCarlo",
    "ReplayRun",
    "Sensitivity",
    "StudyLike",
    "Tuning",
    "as_gains",
    "as_study",
    "calibrate",
    "fly",
    "monte_carlo",
    "replay",
    "sensitivity",
    "tune",
    "tune_history",
]  # fmt: skip
