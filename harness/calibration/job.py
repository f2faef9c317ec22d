"""The `pullup-jsb calibrate` job (docs/calibration.md): the problem (a log's time series, or
published metrics of a targets file), the fit with its uncertainty and identifiability rounds,
the held-out check, and everything the outputs report."""

from __future__ import annotations

import dataclasses
import hashlib
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from harness.calibration.fit import Calibration, calibrate, fit, uncertainty
from harness.calibration.series import SeriesProblem
from harness.calibration.spec import factor_spec, parse_bounds, parse_names
from harness.calibration.targets import TargetsProblem, read_targets
from harness.config.gains import PitchGains
from harness.config.study import Study, load_study
from harness.flight.laws import check_gains, load_gains
from harness.flight.simulation import DropSimulator
from harness.runs.replay import Wind, read_replay_log


@dataclass(frozen=True)
class CalibrateJob:
    """What the command was asked: the log (or a targets file, harness/calibration/targets.py),
    the mode and gains of a log's flights, the study, the factors and bound overrides
    (NAME=LO,HI), the wind of the log, the workers or Dask scheduler."""

    log: Path | None = None
    targets: Path | None = None
    mode: str = "open"
    gains_path: Path | None = None
    study_path: Path | None = None
    factors: str | None = None
    bounds: tuple[str, ...] = ()
    wind: Wind = field(default_factory=Wind)
    log_format: str = "auto"
    mapping: Path | None = None
    workers: int | None = None
    scheduler: str | None = None


@dataclass
class CalibrationRun:
    """A finished calibration: the study, gains, problem, fit rounds, the held-out check (a
    log's), wall time, and where the log and the model came from."""

    job: CalibrateJob
    study: Study
    gains: PitchGains
    problem: SeriesProblem | TargetsProblem
    calibration: Calibration
    holdout: dict[str, object] = field(default_factory=dict)
    wall_s: float = 0.0
    provenance: dict[str, object] = field(default_factory=dict)

    @property
    def source_name(self) -> str:
        """The log's or the targets file's name."""
        return Path(str(self.job.log if self.job.log is not None else self.job.targets)).name

    @property
    def converged(self) -> bool:
        return all(f.converged for f, _ in self.calibration.rounds)

    @property
    def final_point(self) -> tuple[tuple[str, float], ...]:
        """The factors the calibrated aircraft flies: the identifiable ones of the last round
        and those on a bound (at the bound)."""
        fitted, unc = self.calibration.final
        keep = zip(fitted.spec.names, fitted.x, unc.identifiable, unc.bound, strict=True)
        return tuple((n, float(v)) for n, v, ok, b in keep if ok or b)


def offered_factors(study: Study) -> dict[str, float]:
    """The factors the study's aircraft offers, with its own values."""
    return dict(DropSimulator(study).aircraft.factors)


def sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def run_calibration(job: CalibrateJob, on_start=lambda study: None) -> CalibrationRun:
    """Fit the factors to the log or the targets of `job` (CalibrationError / UserError on bad
    input); `on_start(study)` once the study is loaded."""
    start = time.perf_counter()
    study = load_study(job.study_path)
    on_start(study)
    run = _targets_run(job, study) if job.targets is not None else _log_run(job, study)
    run.wall_s = time.perf_counter() - start
    return run


def _fit(problem, spec, study: Study, holdout: bool) -> tuple[Calibration, dict[str, object]]:
    try:
        cal = calibrate(problem, spec, study.calibration)
        if isinstance(problem, SeriesProblem):  # the after flights start from the fitted state
            problem.release_fit = tuple(cal.final[0].nuisance.items())
        checked = held_out_check(problem, cal, study) if holdout else {}
        problem.flights = problem.farm.stats.simulations
        return cal, checked
    finally:
        problem.close()


def _log_run(job: CalibrateJob, study: Study) -> CalibrationRun:
    gains = load_gains(job.gains_path)
    check_gains(study, gains)
    names = parse_names(job.factors, study)
    spec = factor_spec(study, names, offered_factors(study), parse_bounds(job.bounds))
    log = read_replay_log(job.log, job.log_format, job.mapping)
    problem = SeriesProblem(log, study, job.mode, gains, job.wind, job.workers, job.scheduler)
    cal, holdout = _fit(problem, spec, study, holdout=True)
    run = CalibrationRun(job, study, gains, problem, cal, holdout)
    run.provenance = {
        "log": {"file": str(job.log), "sha256": sha256(job.log), "format": job.log_format,
                "notes": list(log.metadata.notes), "aircraft": log.metadata.aircraft},
        "model": {"aircraft": study.aircraft.name, "study": study.source, "mode": job.mode,
                  "throttle": problem.throttle,
                  "gains": gains.as_dict(), "law": gains.law,
                  "wind": {"speed_mps": job.wind.speed_mps, "from_deg": job.wind.from_deg}},
    }  # fmt: skip
    return run


def _targets_run(job: CalibrateJob, study: Study) -> CalibrationRun:
    targets = read_targets(job.targets, study)
    if targets.fd_step is not None:  # the file's own Jacobian step (docs/calibration.md)
        study = dataclasses.replace(
            study, calibration=dataclasses.replace(study.calibration, fd_step=targets.fd_step)
        )
    text = job.factors if job.factors is not None else (",".join(targets.factors) or None)
    names = parse_names(text, study)
    # the file's bounds are plausible ranges of any factor; only the fitted ones apply
    own = {n: b for n, b in targets.bounds.items() if n in names}
    bounds = {**own, **parse_bounds(job.bounds)}
    spec = factor_spec(study, names, offered_factors(study), bounds)
    problem = TargetsProblem(targets, study, job.workers, job.scheduler)
    cal, _ = _fit(problem, spec, study, holdout=False)
    run = CalibrationRun(job, study, targets.gains, problem, cal)
    s = targets.setup
    run.provenance = {
        "targets": {"file": str(job.targets), "sha256": sha256(job.targets)},
        "model": {"aircraft": study.aircraft.name, "study": study.source,
                  "gains": targets.gains.as_dict(), "law": targets.gains.law,
                  "fd_step": study.calibration.fd_step,
                  "case": {"release_alt_m": s.release_alt_m,
                           "release_theta_deg": s.release_theta_deg,
                           "wind_speed_mps": s.wind_speed_mps, "wind_from": s.wind_from}},
    }  # fmt: skip
    return run


def held_out_check(problem: SeriesProblem, cal: Calibration, study: Study) -> dict[str, object]:
    """Refit the final factors on the log without its last `holdout_fraction` (from the full
    fit's optimum), then predict that part: its weighted RMS residual with the refit's factors
    and release-state corrections beside the full fit's and the uncalibrated model's, and
    whether each refit factor lies in the full fit's 95 % interval."""
    fraction = study.calibration.holdout_fraction
    fitted, unc = cal.final
    if fraction <= 0.0:
        return {}
    held = problem.held_out(fraction)
    refit = fit(problem, fitted.spec, study.calibration, mask=~held, start=fitted.x)
    refit_unc = uncertainty(refit, study.calibration, problem.series(~held), problem.lags)

    def rms(point, release=()) -> float:
        r = problem.residuals([point], [tuple(release)])[0][held]
        return float(np.sqrt(np.mean(r**2)))

    spec = fitted.spec
    # a refit factor the held-in part does not identify gets no number (on a bound: flown there)
    shown = [ok or b for ok, b in zip(refit_unc.identifiable, refit_unc.bound, strict=True)]
    return {
        "fraction": fraction,
        "held_out_from_s": float(problem.grid_s[-1] * (1.0 - fraction)),
        "refit": {
            n: float(v) if ok else None for n, v, ok in zip(spec.names, refit.x, shown, strict=True)
        },
        "refit_within_ci95": {
            n: bool(lo <= v <= hi) if ok else None
            for n, v, (lo, hi), ok in zip(spec.names, refit.x, unc.ci95, shown, strict=True)
        },
        "refit_identifiable": dict(zip(spec.names, refit_unc.identifiable, strict=True)),
        "prediction_weighted_rms": {
            "refit": rms(spec.pairs(refit.x), refit.nuisance.items()),
            "full_fit": rms(spec.pairs(fitted.x), fitted.nuisance.items()),
            "uncalibrated": rms(spec.pairs(spec.start)),
        },
    }
