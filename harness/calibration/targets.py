"""Published metrics as a calibration's residuals (`pullup-jsb calibrate --targets FILE`).

A targets file (TOML) names one drop case and the metrics it should show:

    [case]                  # the drop: every key optional (the study's release otherwise)
    release_alt_m = 620.0
    release_theta_deg = -90.0
    wind_speed_mps = 0.0
    wind_from = "head"      # or "tail"
    [case.gains]            # the gains flown, {law?, genes} as in a gains file
    kp = 0.254 ...
    [targets]               # metric = [value, tolerance], in the metric's unit
    vi_max_mps = [42.2, 0.5]
    [bounds]                # optional: a factor's [min, max]
    lift = [0.8, 1.3]
    factors = [...]         # optional (top level): the factors fitted

Each residual is (model − value) / tolerance. The metrics are Table 10's of the drop
(harness/runs/replay.py `flight_metrics`: the time series from the release to the drop's
end), the stage-3 elevator range (`de_min_pullup_deg`, `de_max_pullup_deg`: the paper's
"continuous positive control surface deflection" of the pull-up, §4.2 item 7) and the drop's
α_max over stages 3-4 (paper Table 2, `alpha_max_deg`). Every flight goes through the farm.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from harness.calibration.spec import CalibrationError
from harness.common.figures import pyplot
from harness.common.files import read_user_toml
from harness.config.gains import PitchGains
from harness.config.study import CalibrationConfig, Study, field_range
from harness.flight.controller import Stage
from harness.flight.laws import check_gains, gains_from_mapping
from harness.flight.simulation import DropResult, DropSetup, case_scales
from harness.runs.farm import Farm, executor_factory, local_workers, worker_simulator
from harness.runs.replay import TABLE10, Flight, flight_metrics

EXTRA_METRICS = ("alpha_max_deg", "de_min_pullup_deg", "de_max_pullup_deg")
METRICS = (*(key for key, _, _ in TABLE10), *EXTRA_METRICS)
CASE_KEYS = {"release_alt_m": float, "release_theta_deg": float, "wind_speed_mps": float,
             "wind_from": str, "gains": dict}  # fmt: skip
FAILED = 1e3  # the residual (in tolerances) of a metric a flight could not give


@dataclass(frozen=True)
class TargetsFile:
    """A read targets file: the drop setup and gains, the targets {metric: (value, tol)}, the
    bounds and factors it asks for (empty: the command's or the study's), and its Jacobian
    step (a fraction of a factor's bounds; None: the study's `calibration.fd_step`)."""

    path: Path
    setup: DropSetup
    gains: PitchGains
    targets: dict[str, tuple[float, float]]
    bounds: dict[str, tuple[float, float]]
    factors: tuple[str, ...]
    fd_step: float | None = None


KIND_NAMES = {float: "number", str: "string", dict: "table"}


def _is(value: object, kind: type) -> bool:
    """A TOML value of the kind (an integer is a number; a boolean is not; a number finite)."""
    if kind is float:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        return ok and math.isfinite(value)
    return isinstance(value, kind)


def _pair(value: object, key: str) -> tuple[float, float]:
    ok = isinstance(value, list) and len(value) == 2 and all(_is(v, float) for v in value)
    if not ok:
        raise CalibrationError(f"{key} must be [value, tolerance], two finite numbers")
    return float(value[0]), float(value[1])


def read_targets(path: Path, study: Study) -> TargetsFile:
    """Read and check a targets file: unknown sections, case keys or metrics, a tolerance not
    above 0 are one CalibrationError sentence naming the file and the key."""
    raw = read_user_toml(Path(path), "targets file", CalibrationError)
    where = f"targets file {path}"
    unknown = sorted(set(raw) - {"case", "targets", "bounds", "factors", "fd_step"})
    if unknown:
        raise CalibrationError(
            f"{where}: unknown key {unknown[0]!r} (case, targets, bounds, factors, fd_step)"
        )
    fd_step = raw.get("fd_step")
    if fd_step is not None:
        lo, hi = field_range(CalibrationConfig, "fd_step")
        if not (_is(fd_step, float) and isinstance(fd_step, (int, float)) and lo < fd_step <= hi):
            raise CalibrationError(f"{where}: fd_step must be a number in ({lo:g}, {hi:g}]")
    case = raw.get("case", {})
    bad = sorted(set(case) - set(CASE_KEYS))
    if bad:
        raise CalibrationError(
            f"{where}: unknown case key {bad[0]!r}; the case keys are {', '.join(CASE_KEYS)}"
        )
    for key, kind in CASE_KEYS.items():
        if key in case and not _is(case[key], kind):
            raise CalibrationError(f"{where}: case.{key} must be a {KIND_NAMES[kind]}")
    targets = raw.get("targets")
    if not isinstance(targets, dict) or not targets:
        raise CalibrationError(f"{where}: [targets] must list at least one metric")
    for name in targets:
        if name not in METRICS:
            raise CalibrationError(
                f"{where}: unknown metric {name!r}; the metrics are {', '.join(METRICS)}"
            )
    pairs = {n: _pair(v, f"{where}: targets.{n}") for n, v in targets.items()}
    for name, (_, tol) in pairs.items():
        if tol <= 0.0:
            raise CalibrationError(f"{where}: targets.{name}'s tolerance must be above 0")
    bounds = {n: _pair(v, f"{where}: bounds.{n}") for n, v in raw.get("bounds", {}).items()}
    factors = raw.get("factors", [])
    if not isinstance(factors, list) or not all(isinstance(f, str) for f in factors):
        raise CalibrationError(f"{where}: factors must be an array of factor names")
    gains = gains_from_mapping(case.get("gains", {}), f"{where} [case.gains]")
    check_gains(study, gains)
    setup = DropSetup(
        release_alt_m=_float_or_none(case.get("release_alt_m")),
        release_theta_deg=_float_or_none(case.get("release_theta_deg")),
        wind_speed_mps=float(case.get("wind_speed_mps", 0.0)),
        wind_from=case.get("wind_from", "head"),
    )
    return TargetsFile(Path(path), setup, gains, pairs, bounds, tuple(factors),
                       None if fd_step is None else float(fd_step))  # fmt: skip


def _float_or_none(value: object) -> float | None:
    return None if value is None else float(value)


@dataclass(frozen=True)
class MetricsTask:
    """One flight of the targets' case with a factor point (the cache key)."""

    setup: DropSetup
    gains: PitchGains
    factors: tuple[tuple[str, float], ...]


def drop_metrics(result: DropResult) -> dict[str, float]:
    """Every metric of METRICS of a recorded drop (NaN where the flight gives none)."""
    frame = result.timeseries
    if frame is None:
        return dict.fromkeys(METRICS, math.nan)
    flight = Flight(frame, dict(result.metrics.stage_times_s), result.end_s)
    out = {k: v[0] for k, v in flight_metrics(flight).items()}
    pullup = frame[frame["stage"] == int(Stage.PULLUP_CONTROL)]["elevator_cmd_deg"]
    out["de_min_pullup_deg"] = float(pullup.min()) if len(pullup) else math.nan
    out["de_max_pullup_deg"] = float(pullup.max()) if len(pullup) else math.nan
    out["alpha_max_deg"] = result.metrics.alpha_max_deg
    return out


def fly_metrics(study: Study, task: MetricsTask) -> dict[str, float]:
    """Worker side (the farm's `fly`): the drop with the task's factors, its metrics."""
    scales = dataclasses.replace(case_scales(study, task.setup.factor), factors=task.factors)
    setup = dataclasses.replace(task.setup, scales=scales)
    result = worker_simulator(study).run(task.gains, setup, record=True)
    return {**drop_metrics(result), "success": float(result.success)}


class TargetsProblem:
    """The targets' residuals (the `Evaluator` of harness/calibration/fit.py); independent
    residuals, one per metric."""

    lags = 0
    known_sd = True  # the tolerances are the targets' stated uncertainties
    nuisance_names: tuple[str, ...] = ()  # the case is the targets' own: nothing to estimate
    nuisance_sd: tuple[float, ...] = ()
    centre = np.zeros(0)
    # each round from the factors' start: the shipped paper-sim calibration's rounds (from the
    # last optimum, its third round reaches windmill_drag's bound: docs/calibration.md, Limits)
    warm_rounds = False

    def __init__(
        self,
        targets: TargetsFile,
        study: Study,
        workers: int | None = None,
        scheduler: str | None = None,
    ) -> None:
        self.targets, self.study = targets, study
        self.names = tuple(targets.targets)
        self.value = np.array([targets.targets[n][0] for n in self.names])
        self.tol = np.array([targets.targets[n][1] for n in self.names])
        self.farm = Farm(
            study,
            executor_factory(study, workers, scheduler),
            fly_metrics,
            local_workers(workers, scheduler),
            key=lambda task: task.factors,
            failed=lambda task, reason: dict.fromkeys(METRICS, math.nan),
        )
        self.flights = 0

    def close(self) -> None:
        self.farm.close()

    def metrics(self, points: Sequence[tuple[tuple[str, float], ...]]) -> list[dict[str, float]]:
        tasks = [MetricsTask(self.targets.setup, self.targets.gains, p) for p in points]
        return self.farm.run(tasks)  # type: ignore[arg-type, return-value]

    def residuals(self, points: Sequence[tuple[tuple[str, float], ...]]) -> list[np.ndarray]:
        out = []
        for m in self.metrics(points):
            got = np.array([m[n] for n in self.names])
            r = (got - self.value) / self.tol
            out.append(np.where(np.isfinite(r), r, FAILED))
        return out

    def series(self, mask: np.ndarray) -> list[np.ndarray]:
        return []

    def nuisance(self, point: tuple[tuple[str, float], ...]) -> np.ndarray:
        return np.zeros((len(self.names), 0))

    def recentre(self, values: np.ndarray) -> None:
        """No nuisance parameters: nothing to move."""

    def fit_frame(self, before: tuple, after: tuple) -> pd.DataFrame:
        """fit.csv: per metric, the target and tolerance, the model before and after, and each
        residual in tolerances."""
        b, a = self.metrics([before, after])
        rows = [
            (n, v, t, b[n], a[n], (b[n] - v) / t, (a[n] - v) / t)
            for n, v, t in zip(self.names, self.value, self.tol, strict=True)
        ]
        return pd.DataFrame(
            rows,
            columns=[
                "metric",
                "target",
                "tolerance",
                "before",
                "after",
                "residual_before",
                "residual_after",
            ],
        )

    def weights_info(self) -> dict[str, dict[str, float]]:
        tol = dict(zip(self.names, map(float, self.tol), strict=True))
        return {"tolerances": tol, "weights": {n: 1.0 / t for n, t in tol.items()}}

    def summary(self, before: tuple, after: tuple) -> dict[str, object]:
        b, a = self.metrics([before, after])
        return {
            "metrics": {"before": b, "after": a},
            "targets": {n: list(v) for n, v in self.targets.targets.items()},
        }

    def figure(self, before: tuple, after: tuple, title: str):
        """Each metric before and after against its target band (value ± tolerance), in
        tolerances from the target."""
        frame = self.fit_frame(before, after)
        fig, ax = pyplot().subplots(figsize=(9, 0.5 * len(frame) + 2))
        y = np.arange(len(frame))
        ax.axvspan(-1, 1, color="C2", alpha=0.15, label="target ± tolerance")
        ax.barh(y + 0.2, frame["residual_before"], height=0.4, color="0.6", label="before")
        ax.barh(y - 0.2, frame["residual_after"], height=0.4, color="C0", label="calibrated")
        ax.set_yticks(y, [f"{m} ({v:g})" for m, v in zip(frame["metric"], frame["target"],
                                                        strict=True)])  # fmt: skip
        ax.axvline(0, color="k", lw=0.8)
        ax.set_xlabel("(model − target) / tolerance")
        ax.set_title(title)
        ax.legend(loc="best", fontsize=8)
        fig.tight_layout()
        return fig

    def series_frame(self, before: tuple, after: tuple) -> None:
        """No time series: the targets are metrics."""
        return None
