"""A flight log's time series as a calibration's residuals (output error).

The model is flown from the log's release state (harness/runs/replay.py) for the log's drop,
by the log's own surface and throttle commands (`open`) or by the controller with given gains
(`closed`), each flight with one point of calibration factors; its channels (the study's
`calibration.channels`: θ, q, V_I, a_z, altitude) are sampled on the log's time grid and each
residual is (model − log) / sd, the sd of the channel's noise estimated from the log itself
(`noise_sd`). The flights go through the farm (harness/runs/farm.py): parallel, cached by the
factor point, the same answer with any worker count or on Dask.

The release state is estimated from the log (`release_row`) and corrected by the fit: the
study's `calibration.release_state` names the corrections (`corrected`), nuisance parameters
of the fit (harness/calibration/fit.py) whose sensitivities `SeriesProblem.nuisance` flies.
In closed mode the controller enters its stages at the log's stage times (RecordedStages,
harness/flight/controller.py) and, where the log has its throttle command, the motor gets that
(`LoggedThrottle`), so that the residual is continuous in the factors; the entries
are timed from the noisy log to a few ms, about a simulation step, and a step moves the
closed-loop flight by more than the noise, so the study's `calibration.stage_entry` corrects
them too (`shifted`), nuisance parameters as the release state's.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.spatial.transform import Rotation

from harness.calibration.spec import CalibrationError
from harness.config.gains import PitchGains
from harness.config.study import RELEASE_STATE_OFFSETS, Study
from harness.flight.controller import SAME_TIME_S, PullUpController, Sensed, Stage, WrappedSource
from harness.flight.laws import command_source
from harness.flight.plots import Trace, drop_figure
from harness.flight.simulation import DropSetup, case_scales
from harness.logs import COMMANDS, FlightLog
from harness.model.jsbsim_adapter import InitialState
from harness.runs.farm import Farm, executor_factory, local_workers, worker_simulator
from harness.runs.replay import (
    NEEDED,
    CommandPlayback,
    Flight,
    Wind,
    check_channels,
    flown_for,
    log_flight,
    release_state,
)

#: Second differences of white noise of sd σ have variance 6σ² (a smooth signal's own second
#: difference adds to it: at a low log rate the estimate is high, never low).
SECOND_DIFFERENCE_VARIANCE = 6.0


@dataclass(frozen=True)
class ReplayCase:
    """What a worker needs to fly one flight of a log's calibration: the release state as the
    log gives it, the mode, the log's commands (times s since release and rows of elevator
    deg, aileron deg, throttle: open, and closed with `logged_throttle`), the gains and the
    log's stage entry times (closed; (stage, s since release) pairs, on the simulation's
    steps), the wind, the grid (s since release) and the channels."""

    initial: InitialState
    mode: str
    t_cmd: tuple[float, ...]
    commands: tuple[tuple[float, ...], ...]
    logged_throttle: bool
    gains: PitchGains
    stage_times: tuple[tuple[int, float], ...]
    wind: Wind
    grid_s: tuple[float, ...]
    channels: tuple[str, ...]


@dataclass(frozen=True)
class SeriesTask:
    """One flight: the case, the factor point and the release-state corrections, each as
    (name, value) pairs (together the cache key)."""

    case: ReplayCase
    factors: tuple[tuple[str, float], ...]
    release: tuple[tuple[str, float], ...] = ()


@dataclass(frozen=True)
class SeriesOutcome:
    """The model's channels on the grid (rows: channels), or None with the reason when the
    flight produced no time series."""

    values: np.ndarray | None
    reason: str = ""


#: The stage each stage-entry correction moves (harness/config/study.py STAGE_ENTRY_OFFSETS).
ENTRY_STAGES = {"pullup_s": Stage.PULLUP_CONTROL, "cruise_s": Stage.MISSION_CRUISE}


def on_steps(t_s: float, dt_s: float) -> float:
    """The first simulation step at or after `t_s` (s): where the controller enters a stage
    due at `t_s` (RecordedStages)."""
    return math.ceil(t_s / dt_s - SAME_TIME_S) * dt_s


def shifted(
    times: Sequence[tuple[int, float]], shifts: Sequence[tuple[str, float]], dt_s: float
) -> dict[int, float]:
    """Stage entry times (stage -> s since release, on the simulation's steps) moved by the
    stage-entry corrections (name -> s, each rounded to whole steps), each entry kept at least
    a step after the one before."""
    out, moves = dict(times), {int(ENTRY_STAGES[n]): v for n, v in shifts}
    for stage in sorted(out):
        t = out[stage] + round(moves.get(stage, 0.0) / dt_s) * dt_s
        before = out.get(stage - 1)
        out[stage] = t if before is None else max(t, before + dt_s)
    return out


def corrected(initial: InitialState, release: Sequence[tuple[str, float]]) -> InitialState:
    """The release state with corrections (harness/config/study.py RELEASE_STATE_OFFSETS):
    added to altitude, body velocity and rates; roll_deg, pitch_deg, yaw_deg a rotation about
    the body axes after the state's attitude (Euler angles are degenerate at θ = −90°, where a
    drop starts: a θ increment there is a yaw, not a pitch)."""
    offsets = dict(release)
    turn = [offsets.pop(k, 0.0) for k in ("yaw_deg", "pitch_deg", "roll_deg")]
    state = dataclasses.replace(initial, **{k: getattr(initial, k) + v for k, v in offsets.items()})
    if not any(turn):
        return state
    s = state
    attitude = Rotation.from_euler("ZYX", [s.psi_deg, s.theta_deg, s.phi_deg], degrees=True)
    with warnings.catch_warnings():  # at a gimbal lock the rotation is still exact
        warnings.simplefilter("ignore", UserWarning)
        psi, theta, phi = (attitude * Rotation.from_euler("ZYX", turn, degrees=True)).as_euler(
            "ZYX", degrees=True
        )
    return dataclasses.replace(s, psi_deg=float(psi) % 360.0, theta_deg=float(theta),
                               phi_deg=float(phi))  # fmt: skip


class LoggedThrottle(WrappedSource):
    """Closed mode's command source for a log with its throttle command: the controller's
    elevator and aileron, the log's throttle. The airspeed hold of the cruise (stage 4) holds a
    descending UAV near zero throttle, where the aircraft's ESC switches between freewheeling
    (exactly 0) and braking (above 0; aircraft/tandem_uav/Systems/esc.xml): the model's own
    hold would switch at other steps than the log's as a factor moves, and the residual jump
    (the fit then stops short of the optimum). Like the stage entries, the throttle the motor
    got is data of the log."""

    def __init__(self, controller: PullUpController, playback: CommandPlayback) -> None:
        super().__init__(controller)
        self.playback = playback

    def update(self, sensed: Sensed) -> tuple[float, float, float]:
        elevator, aileron, _ = self.source.update(sensed)
        return elevator, aileron, self.playback.held(sensed.t_s)[2]


def fly_series(study: Study, task: SeriesTask) -> SeriesOutcome:
    """Worker side (the farm's `fly`): one flight of the case with the task's factors, from
    its release state corrected by the task's corrections."""
    case = task.case
    release = [(n, v) for n, v in task.release if n in RELEASE_STATE_OFFSETS]
    entries = [(n, v) for n, v in task.release if n in ENTRY_STAGES]
    source: CommandPlayback | PullUpController | LoggedThrottle
    if case.mode == "open":
        source = CommandPlayback(study, case.t_cmd, case.commands)
    else:
        times = shifted(case.stage_times, entries, study.simulation.dt_s)
        source = command_source(case.gains, study, None).follow(study, times)
        if case.logged_throttle:
            source = LoggedThrottle(source, CommandPlayback(study, case.t_cmd, case.commands))
    setup = DropSetup(
        initial=corrected(case.initial, release),
        hang_time_s=0.0,
        wind_speed_mps=case.wind.speed_mps,
        wind_from_deg=case.wind.from_deg,
        scales=dataclasses.replace(case_scales(study, 0.0), factors=task.factors),
    )
    result = worker_simulator(study).run(case.gains, setup, record=True, source=source)
    frame = result.timeseries
    if frame is None:
        return SeriesOutcome(None, result.reason)
    t = frame["t_s"].to_numpy(float)
    grid = np.asarray(case.grid_s)
    # past a flight's end (a ground strike) the last state is held: a large, finite residual
    values = np.vstack([np.interp(grid, t, frame[c].to_numpy(float)) for c in case.channels])
    return SeriesOutcome(values, result.reason)


def noise_sd(log: Flight, channels: Sequence[str], floor: dict[str, float]) -> dict[str, float]:
    """Each channel's noise sd from the log's drop, std(second difference) / √6, at least the
    study's floor (channel units)."""
    f = log.frame[(log.frame["t_s"] >= 0.0) & (log.frame["t_s"] <= log.end_s)]
    out = {}
    for c in channels:
        y = f[c].to_numpy(float)
        y = y[np.isfinite(y)]
        spread = float(np.std(np.diff(y, 2))) if len(y) > 3 else 0.0
        est = spread / np.sqrt(SECOND_DIFFERENCE_VARIANCE)
        out[c] = max(est, floor[c])
    return out


def release_row(frame: pd.DataFrame, window_s: float) -> pd.Series:
    """The log's state at the release (t = 0) from a straight line fitted to each channel over
    the `window_s` before it, the release sample included (heading unwrapped first): one noisy
    sample would start every flight of the fit off by its noise, a bias the factors would
    absorb; before the release the UAV hangs on its tether, after it the state moves at once."""
    near = frame[(frame["t_s"] >= -window_s) & (frame["t_s"] <= SAME_TIME_S)]
    row = frame[frame["t_s"] >= 0.0].iloc[0].copy()
    t = near["t_s"].to_numpy(float)
    for c in NEEDED:
        y = near[c].to_numpy(float)
        if c == "psi_deg":
            y = np.degrees(np.unwrap(np.radians(y)))
        ok = np.isfinite(y)
        if ok.sum() >= 3:
            row[c] = float(np.polyval(np.polyfit(t[ok], y[ok], 1), 0.0))
    row["psi_deg"] = row["psi_deg"] % 360.0
    return row


def interpolated_commands(
    after: pd.DataFrame, dt_s: float
) -> tuple[tuple[float, ...], tuple[tuple[float, ...], ...]]:
    """The log's commands from the release on, linearly interpolated onto the simulation's
    steps (gaps filled from the previous sample): a log samples the autopilot's commands, and
    holding each sample (replay's playback) delays them by half a sample on average, which an
    output-error fit would mistake for the aircraft's dynamics. A step within SAME_TIME_S of a
    sample takes the sample's value exactly: the times' round-off would otherwise put a
    throttle cut to 0 at 1e-17, and the aircraft's ESC treats any throttle above 0 as driven
    (aircraft/tandem_uav/Systems/esc.xml: JSBSim's regenerative brake instead of freewheeling)."""
    t = after["t_s"].to_numpy(float)
    values = after[list(COMMANDS)].ffill().to_numpy(float)
    steps = np.arange(0.0, t[-1] + dt_s / 2, dt_s)
    at = np.interp(steps, t, np.arange(len(t), dtype=float))  # the fractional sample index
    nearest = np.round(at)
    on_sample = np.abs(steps - t[nearest.astype(int)]) <= SAME_TIME_S
    at = np.where(on_sample, nearest, at)
    lo = np.floor(at).astype(int)
    hi, frac = np.minimum(lo + 1, len(t) - 1), (at - lo)[:, None]
    rows = np.where(frac > 0.0, values[lo] * (1.0 - frac) + values[hi] * frac, values[lo])
    return tuple(steps), tuple(map(tuple, rows))


#: Half-width (s) of the line fitted around a stage entry to time its threshold crossing.
CROSSING_WINDOW_S = 0.1


def crossing_s(frame: pd.DataFrame, column: str, threshold: float, near_s: float) -> float:
    """When a straight line fitted to the log's `column` within CROSSING_WINDOW_S of `near_s`
    rises through `threshold` (s since release); NaN when it does not rise there."""
    t = frame["t_s"].to_numpy(float)
    near = (np.abs(t - near_s) <= CROSSING_WINDOW_S) & np.isfinite(frame[column].to_numpy(float))
    if near.sum() < 3:
        return np.nan
    slope, icept = np.polyfit(t[near], frame[column].to_numpy(float)[near], 1)
    cross = (threshold - icept) / slope if slope > 0.0 else np.nan
    return float(cross) if abs(cross - near_s) <= CROSSING_WINDOW_S else np.nan


def entry_times(log: Flight, study: Study) -> dict[int, float]:
    """The log's stage entries with the pull-up's and the cruise's timed by their threshold
    crossings (`crossing_s`: θ, and IAS for the cruise, the later of the two), not by the
    first noisy sample past them: the first sample over a threshold comes early by the noise
    (0.2° on θ rising at 15 °/s: a few samples), and closed mode flies the controller with
    these entries. A crossing no line times keeps the stage machine's entry."""
    s, times = study.stages, dict(log.stage_times)
    rules = {int(Stage.PULLUP_CONTROL): (("theta_deg", s.pullup_theta_deg),),
             int(Stage.MISSION_CRUISE): (("theta_deg", s.cruise_theta_deg),
                                         ("ias_mps", s.cruise_ias_mps))}  # fmt: skip
    for stage, conditions in rules.items():
        if stage not in times:
            continue
        found = [crossing_s(log.frame, c, v, times[stage]) for c, v in conditions]
        found = [f for f in found if np.isfinite(f)]
        if found:
            times[stage] = max(max(found), times[stage - 1])
    return times


def _has_throttle(log: Flight) -> bool:
    """Whether the log has its throttle command from the release on (gaps held)."""
    if "throttle_cmd" not in log.frame:
        return False
    after = log.frame.loc[log.frame["t_s"] >= 0.0, "throttle_cmd"].ffill()
    return bool(after.notna().all())


class SeriesProblem:
    """A log's calibration residuals (the `Evaluator` of harness/calibration/fit.py): the
    log's drop, the grid, the weights, and the farm that flies the model."""

    known_sd = False  # the noise sd is estimated: the intervals take the residual variance
    warm_rounds = True  # a round after the first starts from the last one's optimum

    def __init__(
        self,
        log: FlightLog,
        study: Study,
        mode: str,
        gains: PitchGains,
        wind: Wind | None = None,
        workers: int | None = None,
        scheduler: str | None = None,
    ) -> None:
        settings, wind = study.calibration, wind or Wind()
        check_channels(log.data, mode)
        for c in settings.channels:
            if c not in log.data or not np.isfinite(log.data[c].to_numpy(float)).any():
                raise CalibrationError(
                    f"the log has no {c!r} channel, which calibrate compares "
                    "(study calibration.channels)"
                )
        self.log = log_flight(log, study)
        self.logged_throttle = mode == "closed" and _has_throttle(self.log)
        self.mode, self.channels = mode, tuple(settings.channels)
        dt = study.simulation.dt_s
        prior = dict(settings.release_state)
        if mode == "closed":
            prior.update(settings.stage_entry)
        # each correction's finite-difference step: its prior sd, whole steps for an entry
        self.correction_steps = {
            n: max(1, round(sd / dt)) * dt if n in ENTRY_STAGES else sd for n, sd in prior.items()
        }
        self.nuisance_names = tuple(prior)
        self.nuisance_sd = tuple(prior.values())
        self.centre = np.zeros(len(prior))  # the corrections every flight starts from
        self.release_fit: tuple[tuple[str, float], ...] = ()  # the fit's corrections (after)
        drop = self.log.frame[
            (self.log.frame["t_s"] >= 0.0) & (self.log.frame["t_s"] <= self.log.end_s)
        ]
        self.grid_s = drop["t_s"].to_numpy(float)
        self.observed = np.vstack([drop[c].to_numpy(float) for c in self.channels])
        self.valid = np.isfinite(self.observed)
        self.sd = noise_sd(self.log, self.channels, dict(settings.noise_floor))
        self.case = self._case(study, gains, wind)
        self.study = flown_for(study, self.log.end_s)
        self.farm = Farm(self.study, executor_factory(self.study, workers, scheduler),
                         fly_series, local_workers(workers, scheduler),
                         key=lambda task: (task.factors, task.release),
                         failed=lambda task, reason: SeriesOutcome(None, reason))  # fmt: skip
        self.flights = 0
        rate = (len(self.grid_s) - 1) / max(self.grid_s[-1] - self.grid_s[0], 1e-9)
        self.lags = max(1, round(settings.correlation_time_s * rate))

    def _case(self, study: Study, gains: PitchGains, wind: Wind) -> ReplayCase:
        after = self.log.frame[self.log.frame["t_s"] >= 0.0]
        row = release_row(self.log.frame, study.calibration.release_window_s)
        initial = release_state(row, study.simulation.ground_alt_m)
        t_cmd, commands = (), ()
        if self.mode == "open" or self.logged_throttle:
            t_cmd, commands = interpolated_commands(after, study.simulation.dt_s)
        entries = sorted(entry_times(self.log, study).items())
        stages = tuple((k, on_steps(t, study.simulation.dt_s)) for k, t in entries)
        return ReplayCase(initial, self.mode, t_cmd, commands, self.logged_throttle, gains,
                          stages, wind, tuple(self.grid_s), self.channels)  # fmt: skip

    def close(self) -> None:
        self.farm.close()

    @property
    def throttle(self) -> str:
        """What flies the motor: the log's commands, its throttle, or the airspeed hold."""
        if self.mode == "open":
            return "the log's commands"
        return "the log's throttle_cmd" if self.logged_throttle else "the airspeed hold"

    @property
    def n_residuals(self) -> int:
        return int(self.valid.sum())

    def weights(self) -> np.ndarray:
        """1 / sd per residual (the valid samples, channel by channel)."""
        w = np.array([1.0 / self.sd[c] for c in self.channels])[:, None]
        return np.broadcast_to(w, self.observed.shape)[self.valid]

    def flights_for(
        self,
        points: Sequence[tuple[tuple[str, float], ...]],
        release: Sequence[tuple[tuple[str, float], ...]] | None = None,
    ) -> list[SeriesOutcome]:
        """The flights of the factor points, each from the log's release state with its
        corrections (`release`, one per point; none: the `centre`'s)."""
        fixes = release if release is not None else [self._centred()] * len(points)
        tasks = [SeriesTask(self.case, p, f) for p, f in zip(points, fixes, strict=True)]
        return self.farm.run(tasks)  # type: ignore[arg-type, return-value]

    def _weighted(self, outcome: SeriesOutcome) -> np.ndarray:
        if outcome.values is None:  # no flight at all: a residual of 1000 sd everywhere
            return np.full(self.n_residuals, 1e3)
        return ((outcome.values - self.observed)[self.valid]) * self.weights()

    def residuals(
        self,
        points: Sequence[tuple[tuple[str, float], ...]],
        release: Sequence[tuple[tuple[str, float], ...]] | None = None,
    ) -> list[np.ndarray]:
        """Weighted residuals (model − log) / sd of each point, the log's valid samples
        (`release` as `flights_for`)."""
        return [self._weighted(o) for o in self.flights_for(points, release)]

    def recentre(self, values: np.ndarray) -> None:
        """Fly every later flight from these corrections (`nuisance_names` order)."""
        self.centre = np.asarray(values, float)

    def _centred(self, step: tuple[str, float] | None = None) -> tuple[tuple[str, float], ...]:
        """The centre's corrections as (name, value) pairs, one of them moved by `step`."""
        moved = dict(zip(self.nuisance_names, map(float, self.centre), strict=True))
        if step is not None:
            moved[step[0]] += step[1]
        return tuple((n, v) for n, v in moved.items() if v != 0.0)

    def nuisance(self, point: tuple[tuple[str, float], ...]) -> np.ndarray:
        """The weighted residuals' sensitivities to the corrections at a factor point and the
        centre (rows: residuals; columns: `nuisance_names`), by forward differences of the
        study's steps, flown as one batch."""
        names = self.nuisance_names
        fixes = [self._centred()] + [self._centred((n, self.correction_steps[n])) for n in names]
        base, *moved = map(self._weighted, self.flights_for([point] * len(fixes), fixes))
        columns = [(r - base) / self.correction_steps[n] for n, r in zip(names, moved, strict=True)]
        return np.column_stack(columns) if columns else np.zeros((len(base), 0))

    def series(self, mask: np.ndarray) -> list[np.ndarray]:
        """Per channel, the indices into the `mask`ed residuals of its samples (time order)."""
        channel = np.broadcast_to(np.arange(len(self.channels))[:, None],
                                  self.observed.shape)[self.valid][mask]  # fmt: skip
        return [np.flatnonzero(channel == k) for k in range(len(self.channels))]

    def held_out(self, fraction: float) -> np.ndarray:
        """Mask of the residuals in the log's last `fraction` of its drop (time)."""
        cut = self.grid_s[-1] * (1.0 - fraction)
        t = np.broadcast_to(self.grid_s, self.observed.shape)[self.valid]
        return t > cut

    def model_frame(
        self, point: tuple[tuple[str, float], ...], fixed: bool = False
    ) -> pd.DataFrame:
        """The model's channels on the grid at one point (`fixed`: from the release state the
        fit corrected), t_s first."""
        values = self.flights_for([point], [self.release_fit if fixed else ()])[0].values
        data = {"t_s": self.grid_s}
        for k, c in enumerate(self.channels):
            data[c] = values[k] if values is not None else np.full(len(self.grid_s), np.nan)
        return pd.DataFrame(data)

    def channel_fit(
        self, point: tuple[tuple[str, float], ...], fixed: bool = False
    ) -> dict[str, dict[str, float]]:
        """Per channel at one point (`fixed` as `model_frame`): rmse (channel unit), weighted
        rms, samples."""
        values = self.flights_for([point], [self.release_fit if fixed else ()])[0].values
        out = {}
        for k, c in enumerate(self.channels):
            ok = self.valid[k]
            err = (values[k] - self.observed[k])[ok] if values is not None else np.array([np.nan])
            rmse = float(np.sqrt(np.mean(err**2)))
            out[c] = {"rmse": rmse, "weighted_rms": rmse / self.sd[c], "samples": int(ok.sum())}
        return out

    def fit_frame(self, before: tuple, after: tuple) -> pd.DataFrame:
        """fit.csv: per channel, samples, noise sd, RMS error and weighted RMS before and after."""
        b, a = self.channel_fit(before), self.channel_fit(after, fixed=True)
        rows = [
            (
                c,
                a[c]["samples"],
                self.sd[c],
                b[c]["rmse"],
                a[c]["rmse"],
                b[c]["weighted_rms"],
                a[c]["weighted_rms"],
            )
            for c in self.channels
        ]
        return pd.DataFrame(rows, columns=["channel", "samples", "noise_sd", "rmse_before",
                                           "rmse_after", "weighted_rms_before",
                                           "weighted_rms_after"])  # fmt: skip

    def weights_info(self) -> dict[str, dict[str, float]]:
        return {"noise_sd": self.sd, "weights": {c: 1.0 / s for c, s in self.sd.items()}}

    def summary(self, before: tuple, after: tuple) -> dict[str, object]:
        """The channels' fit before and after; the release state from the log and the fit's
        corrections to it (the after flights start from the corrected state)."""
        s, fit = self.case.initial, dict(self.release_fit)
        entries = {int(stage): name for name, stage in ENTRY_STAGES.items()}
        return {
            "channels": {"before": self.channel_fit(before),
                         "after": self.channel_fit(after, fixed=True)},
            "release_state": {
                "from_log": {k: float(getattr(s, k)) for k in
                             ("altitude_m", "phi_deg", "theta_deg", "psi_deg", "u_mps", "v_mps",
                              "w_mps", "p_dps", "q_dps", "r_dps")},
                "correction": {n: v for n, v in fit.items() if n in RELEASE_STATE_OFFSETS},
            },
            "stage_entry_s": {
                "from_log": {entries[k]: t for k, t in self.case.stage_times if k in entries},
                "correction": {n: v for n, v in fit.items() if n in ENTRY_STAGES},
            },
        }  # fmt: skip

    def figure(self, before: tuple, after: tuple, title: str):
        """The log against the model before and after, the Fig. 16 panels."""
        log = self.log.frame[self.log.frame["t_s"] >= 0.0]
        traces = [
            Trace(log, "flight log", "C3", alpha=0.55, linewidth=2.8, show_command=False),
            Trace(self.model_frame(before), "model before", "0.5"),
            Trace(self.model_frame(after, fixed=True), "model calibrated", "C0"),
        ]
        return drop_figure(traces, title=title)

    def series_frame(self, before: tuple, after: tuple) -> pd.DataFrame:
        """series.csv: t_s, then per channel the log and the model before and after on the
        log's grid (the page's residuals)."""
        b, a = self.model_frame(before), self.model_frame(after, fixed=True)
        data = {"t_s": self.grid_s}
        for k, c in enumerate(self.channels):
            data.update({f"log_{c}": self.observed[k], f"before_{c}": b[c], f"after_{c}": a[c]})
        return pd.DataFrame(data)
