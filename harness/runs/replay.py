"""Flight-log replay (the paper's §4.2, Fig. 16 and Table 10; docs/replay.md).

A canonical flight log (`harness.logs`) is compared with a simulation started from the log's
own release state. The release and the stages are found in the log by the controller's own
`StageMachine` (release at the a_x > −5 m/s² crossing, from the first sample where the UAV hangs
nose-down). Two modes:

- `closed`: our pull-up controller, with the given gains, flies the simulation;
- `open`: the log's surface and throttle commands drive the model (zero-order hold), a check of
  the aircraft model independent of the controller.

Times are seconds since the release (the log's release sample, the simulation's start). Both
sides are compared over the log's drop: from the release to the simulator's end rule applied to
the log (stage 4 held for `cruise_hold_s`, then no longer descending), else to the end of the
log, at most the study's time limit; the simulation flies exactly that long.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.lines import Line2D

from harness.common.errors import UserError, check_number
from harness.common.figures import save_figure
from harness.common.files import (
    output_dir,
    parse_json,
    read_user_file,
    write_csv_atomic,
    write_json_atomic,
)
from harness.config.gains import PitchGains
from harness.config.study import (
    ReleaseConfig,
    Study,
    field_range,
    monte_carlo_range,
    record_study,
    study_digest,
)
from harness.flight.controller import SAME_TIME_S, Sensed, Stage, StagedSource, StageMachine
from harness.flight.export_fcs import read_drop_log
from harness.flight.plots import DROP_PANELS, Trace, drop_figure
from harness.flight.simulation import DropResult, DropSetup, DropSimulator
from harness.logs import (
    COLUMNS,
    COMMANDS,
    FlightLog,
    LogMetadata,
    SurfaceMapping,
    detect_format,
    read_log,
)
from harness.model.jsbsim_adapter import InitialState
from harness.model.signals import SIGNALS

#: The sensed signals the stage machine advances on (StageMachine.advance), read from the log
#: columns the signal table maps them to.
STAGE_SIGNALS = ("ax_mps2", "theta_deg", "ias_mps")

MODES = ("closed", "open")

#: Channels every replay needs: the release state, the stage logic and the Table 10 metrics.
NEEDED = (
    "alt_m", "ias_mps", "phi_deg", "theta_deg", "psi_deg", "p_dps", "q_dps", "r_dps",
    "ax_mps2", "az_mps2", "vn_mps", "ve_mps", "vd_mps",
)  # fmt: skip

#: Channels compared sample by sample on the common time grid (the Fig. 16 panels plus roll).
FIT_CHANNELS = (*(column for column, _ in DROP_PANELS), "phi_deg")

COMPARISON_COLUMNS = ("metric", "sim", "log", "bias_pct", "t_max_sim_s", "t_max_log_s")


class ReplayError(UserError):
    """A log that cannot be replayed as asked; the message names what is missing."""


# -- reading ------------------------------------------------------------------------------------
def read_replay_log(path: Path, format: str = "auto", mapping: Path | None = None) -> FlightLog:
    """Read a log for replay; `mapping` is a JSON file: for ULog and DataFlash a surface
    mapping ({"elevator": {"source": "RCOU.C2", "kind": "pwm", "sign": -1, ...}, ...}, see
    `harness.logs.SurfaceMapping`), for a CSV a {canonical column: CSV column} object. A CSV
    that JSBSim wrote through the aircraft's output directive (the drop `export-fcs` flies:
    columns named by property, English units) is read in SI from its release on."""
    if mapping is None and format in ("auto", "csv") and is_jsbsim_csv(Path(path)):
        return read_jsbsim_csv(Path(path))
    if mapping is None:
        return read_log(path, format=format)
    fmt = detect_format(path) if format == "auto" else format
    try:
        text = read_user_file(Path(mapping), "the mapping file", ReplayError)
        raw = parse_json(text, f"the mapping file {mapping}", ReplayError)
    except ReplayError as exc:
        raise ReplayError(f"{exc}.") from None  # this module's messages are sentences
    if not isinstance(raw, dict):
        raise ReplayError(f"the mapping file {mapping} must hold one JSON object.")
    if fmt == "csv":
        return read_log(path, format=fmt, mapping=raw)
    try:
        surfaces = SurfaceMapping.from_dict(raw)
    except TypeError as exc:
        raise ReplayError(f"the mapping file {mapping} is not a surface mapping ({exc}).") from None
    return read_log(path, format=fmt, mapping=surfaces)


JSBSIM_TIME = "Time"
"""The first column of every CSV JSBSim writes."""


def is_jsbsim_csv(path: Path) -> bool:
    """True when `path` is a CSV whose header is JSBSim's (`Time`, then property names)."""
    if path.suffix.lower() != ".csv" or not path.is_file():
        return False
    with path.open(encoding="utf-8", errors="replace") as f:
        header = f.readline()
    return header.split(",", 1)[0].strip() == JSBSIM_TIME and "position/h-sl-ft" in header


def read_jsbsim_csv(path: Path) -> FlightLog:
    """A CSV JSBSim wrote through the aircraft's output directive (`export-fcs`'s standalone
    drop) as a canonical flight log: SI channels, `t_s` from the release, the commands of the
    exported controller."""
    frame = read_drop_log(path)
    meta = LogMetadata(
        source_file=path.name,
        source_format="csv",
        notes=(f"a JSBSim CSV log ({path.name}), read in SI from its release",),
    )
    return FlightLog(frame[[c for c in COLUMNS if c in frame]], meta)


# -- the log's release and stages ---------------------------------------------------------------
def check_channels(data: pd.DataFrame, mode: str) -> None:
    """Raise ReplayError naming the first channel the mode needs that the log lacks."""
    if mode not in MODES:
        raise ReplayError(f"the replay mode '{mode}' is unknown: use 'closed' or 'open'.")
    needed = NEEDED + (COMMANDS if mode == "open" else ())
    for name in needed:
        if name not in data or not np.isfinite(data[name].to_numpy(float)).any():
            why = ("to drive the model in open mode" if name in COMMANDS
                   else "for the release state, the stages and Table 10")  # fmt: skip
            raise ReplayError(f"the log has no '{name}' channel, which replay needs {why}.")


def find_stages(data: pd.DataFrame, study: Study) -> dict[int, float]:
    """Stage entry times (s, log time) found by the controller's stage machine.

    The machine is fed from the first sample at which a_x is at or below the release threshold
    (the UAV hanging nose-down reads ≈ −9.81 m/s²), so the release is a real crossing."""
    threshold = study.stages.release_ax_mps2
    ax = data["ax_mps2"].to_numpy(float)
    hanging = np.flatnonzero(ax <= threshold)
    if len(hanging) == 0:
        raise ReplayError(
            f"the log has no release: a_x never reads at or below {threshold:g} m/s², so the "
            "UAV never hangs nose-down before a drop."
        )
    machine = StageMachine(study)
    columns = ("t_s", *(SIGNALS[n].log_column for n in STAGE_SIGNALS))
    rows = data[list(columns)].to_numpy(float)[hanging[0] :]
    for t, a, theta, ias in rows:
        machine.advance(t, a, theta, ias)
    if int(Stage.PULLUP_PREPARATION) not in machine.times:
        raise ReplayError(
            f"the log has no release: a_x hangs at or below {threshold:g} m/s² but never "
            "rises above it afterwards."
        )
    return dict(machine.times)


def stage_column(t_s: np.ndarray, stage_times: dict[int, float]) -> np.ndarray:
    """The stage (1..4) at each time, from the stage entry times."""
    stage = np.ones(len(t_s))
    for entry in stage_times.values():
        stage += t_s >= entry
    return stage


def ned_to_body(
    phi_deg: float, theta_deg: float, psi_deg: float, vn: float, ve: float, vd: float
) -> tuple[float, float, float]:
    """A NED vector (any unit) in body axes (x forward, y right, z down), ZYX Euler angles."""
    ph, th, ps = (math.radians(a) for a in (phi_deg, theta_deg, psi_deg))
    cph, sph, cth, sth, cps, sps = (math.cos(ph), math.sin(ph), math.cos(th), math.sin(th),
                                    math.cos(ps), math.sin(ps))  # fmt: skip
    u = cth * cps * vn + cth * sps * ve - sth * vd
    v = (sph * sth * cps - cph * sps) * vn + (sph * sth * sps + cph * cps) * ve + sph * cth * vd
    w = (cph * sth * cps + sph * sps) * vn + (cph * sth * sps - sph * cps) * ve + cph * cth * vd
    return u, v, w


def release_state(row: pd.Series, ground_alt_m: float) -> InitialState:
    """The simulation's initial state from one log sample (SI, degrees)."""
    bad = [c for c in NEEDED if not math.isfinite(row[c])]
    if bad:
        raise ReplayError(f"the log's '{bad[0]}' has no value at the release sample.")
    if row["alt_m"] <= ground_alt_m:
        raise ReplayError(
            f"the log releases at {row['alt_m']:.1f} m, at or below the study's ground "
            f"altitude {ground_alt_m:g} m."
        )
    u, v, w = ned_to_body(row["phi_deg"], row["theta_deg"], row["psi_deg"],
                          row["vn_mps"], row["ve_mps"], row["vd_mps"])  # fmt: skip
    return InitialState(
        altitude_m=row["alt_m"],
        phi_deg=row["phi_deg"],
        theta_deg=row["theta_deg"],
        psi_deg=row["psi_deg"],
        u_mps=u,
        v_mps=v,
        w_mps=w,
        p_dps=row["p_dps"],
        q_dps=row["q_dps"],
        r_dps=row["r_dps"],
        ground_alt_m=ground_alt_m,
    )


# -- one side of the comparison -----------------------------------------------------------------
def bias_pct(sim: float, log: float) -> float:
    """The paper's bias (log − sim) / |sim| in percent, its sign that of log − sim (for the
    paper's positive metrics (log − sim) / sim; an interval's negative end, R_q min at −4.70
    against −14.46 °/s, reads −208 %, the log below the simulation, not +208 %); NaN when sim
    is 0 or missing."""
    if not sim or not math.isfinite(sim):
        return math.nan
    return 100.0 * (log - sim) / abs(sim)


@dataclass(frozen=True)
class Flight:
    """One side of a comparison: canonical columns plus `stage`, `t_s` since the release;
    `stage_times` entry times (s since release); `end_s` the end of the compared drop."""

    frame: pd.DataFrame
    stage_times: dict[int, float]
    end_s: float


def drop_end(frame: pd.DataFrame, stage_times: dict[int, float], hold_s: float) -> float:
    """The simulator's end rule on a time series: the first time `hold_s` into stage 4 at which
    the aircraft no longer descends (v_d <= 0), else the last sample (s)."""
    t = frame["t_s"].to_numpy(float)
    cruise = stage_times.get(int(Stage.MISSION_CRUISE))
    if cruise is None:
        return float(t[-1])
    done = np.flatnonzero((t >= cruise + hold_s) & (frame["vd_mps"].to_numpy(float) <= 0.0))
    return float(t[done[0]]) if len(done) else float(t[-1])


def log_flight(log: FlightLog, study: Study) -> Flight:
    """The log as a Flight: times rebased to its release, from its first hanging sample to the
    end of its drop (at most the study's time limit after the release)."""
    times = find_stages(log.data, study)
    release = times[int(Stage.PULLUP_PREPARATION)]
    frame = log.data.copy()
    frame["t_s"] = frame["t_s"] - release
    times = {k: v - release for k, v in times.items()}
    first_hang = np.flatnonzero(frame["ax_mps2"].to_numpy(float) <= study.stages.release_ax_mps2)
    frame = frame.iloc[first_hang[0] :].reset_index(drop=True)
    frame["stage"] = stage_column(frame["t_s"].to_numpy(float), times)
    end = drop_end(frame[frame["t_s"] >= 0.0], times, study.simulation.cruise_hold_s)
    end = min(end, study.simulation.time_limit_s)
    return Flight(frame[frame["t_s"] <= end].reset_index(drop=True), times, end)


def sim_flight(result: DropResult, end_s: float) -> Flight:
    """A recorded simulation as a Flight compared up to `end_s` (s since release)."""
    if result.timeseries is None:
        raise ReplayError(f"the simulation from the log's release state failed: {result.reason}.")
    frame = result.timeseries
    frame = frame[frame["t_s"] <= end_s + SAME_TIME_S].reset_index(drop=True)
    return Flight(frame, dict(result.metrics.stage_times_s), end_s)


# -- the two modes ------------------------------------------------------------------------------
class CommandPlayback(StagedSource):
    """A log's commands as a command source (zero-order hold: the latest sample at or before
    each time), with the stage machine still advanced on the sensed signals for the metrics.

    t_s: command times (s since release); commands: rows of (elevator deg, aileron deg,
    throttle 0..1)."""

    def __init__(
        self, study: Study, t_s: Sequence[float], commands: Sequence[Sequence[float]]
    ) -> None:
        self.machine = StageMachine(study)
        self.theta_cmd_deg = math.nan
        self.signals, self.reader = (), "the log's command playback"  # the frame's only
        self._t = [float(t) for t in t_s]
        self._commands = [tuple(float(x) for x in row) for row in commands]
        self._due = 1  # the first command whose time has not come yet

    def update(self, sensed: Sensed) -> tuple[float, float, float]:
        """Advance the stage machine; return the held log command at the sensed time."""
        s = sensed
        self.machine.advance(s.t_s, s.ax_mps2, s.theta_deg, s.ias_mps)
        return self.held(s.t_s)

    def held(self, t_s: float) -> tuple[float, ...]:
        """The log's command row held at `t_s` (s since release; a drop's times only grow, so
        the held command only moves forward)."""
        t, now = self._t, t_s + SAME_TIME_S
        while self._due < len(t) and t[self._due] <= now:
            self._due += 1
        return self._commands[self._due - 1]


def playback(log: Flight, study: Study) -> CommandPlayback:
    """The log's commands from its release on, gaps held from the previous sample."""
    after = log.frame[log.frame["t_s"] >= 0.0]
    commands = after[list(COMMANDS)].ffill()
    gap = commands.columns[commands.iloc[0].isna()]
    if len(gap):
        raise ReplayError(
            f"the log's '{gap[0]}' has no value at the release, which open mode needs."
        )
    return CommandPlayback(study, after["t_s"].to_numpy(float), commands.to_numpy(float))


@dataclass(frozen=True)
class Wind:
    """A steady wind given with the log: speed (m/s) coming from `from_deg` (deg true)."""

    speed_mps: float = 0.0
    from_deg: float = 0.0

    def __post_init__(self) -> None:
        """Speed and direction within the study's ranges of wind and heading (study.py)."""
        check_number(self.speed_mps, "wind speed", monte_carlo_range("wind_mps"), " m/s")
        check_number(self.from_deg, "wind direction", field_range(ReleaseConfig, "psi_deg"), "°")


def flown_for(study: Study, duration_s: float) -> Study:
    """The study with a simulation that flies exactly `duration_s` after the release: the time
    limit just past it, and the cruise end rule held off until then."""
    limit = duration_s + 1.5 * study.simulation.dt_s
    sim = dataclasses.replace(study.simulation, time_limit_s=limit, cruise_hold_s=limit)
    return dataclasses.replace(study, simulation=sim)


def simulate(log: Flight, study: Study, gains: PitchGains, mode: str, wind: Wind) -> DropResult:
    """Fly the model from the log's release state for the log's drop, by the controller
    (`closed`) or by the log's commands (`open`)."""
    setup = DropSetup(
        initial=release_state(log.frame[log.frame["t_s"] >= 0.0].iloc[0],
                              study.simulation.ground_alt_m),
        hang_time_s=0.0,
        wind_speed_mps=wind.speed_mps,
        wind_from_deg=wind.from_deg,
    )  # fmt: skip
    study = flown_for(study, log.end_s)
    source = playback(log, study) if mode == "open" else None
    return DropSimulator(study).run(gains, setup, record=True, source=source)


# -- Table 10 and the fit statistics ------------------------------------------------------------
@dataclass(frozen=True)
class MetricRow:
    """One Table 10 row: the metric of the simulation and the log, and when each occurred (s
    since release; NaN for metrics that are not an extreme)."""

    metric: str
    label: str
    sim: float
    log: float
    t_max_sim_s: float = math.nan
    t_max_log_s: float = math.nan

    @property
    def bias_pct(self) -> float:
        """(log − sim) / |sim| in percent (see `bias_pct`)."""
        return bias_pct(self.sim, self.log)


#: (metric, label, unit) of the Table 10 rows, in order.
TABLE10 = (
    ("hd_max_m", "H_d,max", "m"),
    ("vi_max_mps", "V_I,max", "m/s"),
    ("rq_dps", "R_q span", "°/s"),
    ("q_min_dps", "R_q min", "°/s"),
    ("q_max_dps", "R_q max", "°/s"),
    ("az_max_mps2", "|a_z|max", "m/s²"),
    ("rde_deg", "R_δe span", "°"),
    ("de_min_deg", "R_δe min", "°"),
    ("de_max_deg", "R_δe max", "°"),
    ("t_pullup_s", "t_pullup", "s"),
    ("d_pullup_s", "d_pullup", "s"),
)

Measure = tuple[float, float]  # (value, time s since release; NaN when not an extreme)


def _extreme(t: np.ndarray, y: np.ndarray, pick) -> Measure:
    ok = np.isfinite(y)
    if not ok.any():
        return math.nan, math.nan
    i = int(pick(np.where(ok, y, np.nan)))
    return float(y[i]), float(t[i])


def flight_metrics(flight: Flight) -> dict[str, Measure]:
    """The Table 10 metrics of one side over its drop (release to `end_s`)."""
    f = flight.frame[(flight.frame["t_s"] >= 0.0) & (flight.frame["t_s"] <= flight.end_s)]
    t = f["t_s"].to_numpy(float)
    col = {c: f[c].to_numpy(float) for c in ("alt_m", "ias_mps", "q_dps", "az_mps2")}
    de = f["elevator_cmd_deg"].to_numpy(float)
    low, t_low = _extreme(t, col["alt_m"], np.nanargmin)
    q_lo, q_hi = _extreme(t, col["q_dps"], np.nanargmin), _extreme(t, col["q_dps"], np.nanargmax)
    de_lo, de_hi = _extreme(t, de, np.nanargmin), _extreme(t, de, np.nanargmax)
    az = _extreme(t, np.abs(col["az_mps2"]), np.nanargmax)
    times = flight.stage_times
    nan = math.nan
    return {
        "hd_max_m": (float(col["alt_m"][0]) - low, t_low),
        "vi_max_mps": _extreme(t, col["ias_mps"], np.nanargmax),
        "rq_dps": (q_hi[0] - q_lo[0], nan),
        "q_min_dps": q_lo,
        "q_max_dps": q_hi,
        "az_max_mps2": az,
        "rde_deg": (de_hi[0] - de_lo[0], nan),
        "de_min_deg": de_lo,
        "de_max_deg": de_hi,
        "t_pullup_s": (times.get(3, nan) - times.get(2, nan), nan),
        "d_pullup_s": (times.get(4, nan) - times.get(3, nan), nan),
    }


def table10(sim: Flight, log: Flight) -> list[MetricRow]:
    """The paper's Table 10: every metric of the simulation beside the log's."""
    s, g = flight_metrics(sim), flight_metrics(log)
    return [
        MetricRow(key, f"{label} ({unit})", s[key][0], g[key][0], s[key][1], g[key][1])
        for key, label, unit in TABLE10
    ]


def comparison_frame(rows: list[MetricRow]) -> pd.DataFrame:
    """Table 10 as the rows of comparison.csv."""
    return pd.DataFrame(
        [(r.metric, r.sim, r.log, r.bias_pct, r.t_max_sim_s, r.t_max_log_s) for r in rows],
        columns=list(COMPARISON_COLUMNS),
    )


def fit_statistics(sim: Flight, log: Flight) -> pd.DataFrame:
    """Per-channel agreement on the log's time grid over the drop both cover.

    rmse: root-mean-square of sim − log (channel unit); nrmse: rmse over the log's range
    (max − min); theil_u: Theil's inequality coefficient U = rmse / (rms(sim) + rms(log)),
    0 for a perfect fit, 1 for the worst."""
    end = min(sim.end_s, log.end_s, float(sim.frame["t_s"].iloc[-1]))
    grid = log.frame[(log.frame["t_s"] >= 0.0) & (log.frame["t_s"] <= end)]
    t = grid["t_s"].to_numpy(float)
    rows = []
    for name in FIT_CHANNELS:
        y_sim = np.interp(t, sim.frame["t_s"], sim.frame[name], left=np.nan, right=np.nan)
        y_log = grid[name].to_numpy(float)
        ok = np.isfinite(y_sim) & np.isfinite(y_log)
        rows.append((name, int(ok.sum()), *_fit(y_sim[ok], y_log[ok])))
    return pd.DataFrame(rows, columns=["channel", "samples", "rmse", "nrmse", "theil_u"])


def _fit(y_sim: np.ndarray, y_log: np.ndarray) -> tuple[float, float, float]:
    if len(y_sim) == 0:
        return math.nan, math.nan, math.nan
    rmse = float(np.sqrt(np.mean((y_sim - y_log) ** 2)))
    span = float(np.ptp(y_log))
    scale = float(np.sqrt(np.mean(y_sim**2)) + np.sqrt(np.mean(y_log**2)))
    return rmse, rmse / span if span > 0 else math.nan, rmse / scale if scale > 0 else 0.0


# -- the whole replay ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Replay:
    """A log replayed: both sides, the simulation's result, Table 10, the fit statistics and
    the study flown."""

    mode: str
    name: str
    sim: Flight
    log: Flight
    result: DropResult
    rows: list[MetricRow]
    fit: pd.DataFrame
    study: Study
    inputs: dict[str, object] = field(default_factory=dict)

    def conditions(self) -> str:
        """The replay's conditions in a few words, for figure titles."""
        i = self.inputs
        loop = "closed loop, law " + str(i.get("law")) if self.mode == "closed" else "open loop"
        wind = f"wind {i.get('wind_speed_mps', 0):g} m/s from {i.get('wind_from_deg', 0):g}°"
        return f"{loop}, {wind}"


def replay(
    log: FlightLog,
    study: Study,
    gains: PitchGains,
    mode: str = "closed",
    wind: Wind = Wind(),
    name: str = "",
) -> Replay:
    """Replay a canonical flight log against the simulation in `mode` ('closed' or 'open')."""
    check_channels(log.data, mode)
    logged = log_flight(log, study)
    result = simulate(logged, study, gains, mode, wind)
    sim = sim_flight(result, logged.end_s)
    name = name or log.metadata.source_file or "flight log"
    rows, fit = table10(sim, logged), fit_statistics(sim, logged)
    inputs = {
        "log": name,
        "log_format": log.metadata.source_format,
        "mode": mode,
        "law": gains.law,
        "gains": gains.as_dict() if mode == "closed" else None,  # open mode flies the log's
        "wind_speed_mps": wind.speed_mps,
        "wind_from_deg": wind.from_deg,
        "study": study.source,
        "study_sha256": study_digest(study),
        "aircraft": study.aircraft.name,
    }
    return Replay(mode, name, sim, logged, result, rows, fit, study, inputs)


def overlay_figure(rp: Replay):
    """Fig. 16 panels a–g, the simulation against the log, each side's stage entries marked."""
    what = "our controller (closed loop)" if rp.mode == "closed" else "the log's commands (open)"
    traces = [  # the log wide and light underneath, so that a close fit stays visible
        Trace(rp.log.frame, "flight log", "C3", alpha=0.55, linewidth=2.8, show_command=False),
        Trace(rp.sim.frame, f"simulation, {what}", "C0"),
    ]
    title = f"replay of {rp.name}: simulation from the log's release ({rp.conditions()})"
    fig = drop_figure(traces, title=title)
    for ax in fig.axes[: len(DROP_PANELS)]:
        for stage, t in rp.log.stage_times.items():
            if stage > int(Stage.PULLUP_PREPARATION):
                ax.axvline(t, color="C3", ls=":", lw=0.9, alpha=0.8)
    top = fig.axes[0]
    handles, labels = top.get_legend_handles_labels()
    handles += [Line2D([], [], color="0.5", ls=":", lw=0.9), Line2D([], [], color="C3", ls=":")]
    labels += ["simulation: stage changes", "flight log: stage changes"]
    top.legend(handles, labels, fontsize=8, loc="lower left")
    return fig


#: Columns of sim.csv and log.csv: time since release, stage, θc, the compared channels, and
#: heading and ground velocity for the 3-D path (harness/flight/track.py).
SIDE_COLUMNS = ("t_s", "stage", "theta_cmd_deg", *FIT_CHANNELS, "psi_deg", "vn_mps", "ve_mps")


def side_frame(flight: Flight) -> pd.DataFrame:
    """One side's compared time series, SIDE_COLUMNS (θc is NaN where a side has none)."""
    return flight.frame.reindex(columns=list(SIDE_COLUMNS))


def write_outputs(rp: Replay, out: Path) -> list[Path]:
    """Write comparison.csv, fit.csv, overlay.png, the two sides' time series sim.csv and
    log.csv, replay.json (name, mode, stage entry times, end of the compared drop, the
    simulation's verdict) and study.resolved.toml into `out`; return their paths."""
    output_dir(out)
    paths = [out / "comparison.csv", out / "fit.csv", out / "overlay.png"]
    write_csv_atomic(paths[0], comparison_frame(rp.rows))
    write_csv_atomic(paths[1], rp.fit)
    save_figure(overlay_figure(rp), paths[2])
    paths += [out / "sim.csv", out / "log.csv", out / "replay.json"]
    write_csv_atomic(paths[3], side_frame(rp.sim))
    write_csv_atomic(paths[4], side_frame(rp.log))
    write_json_atomic(paths[5], {
        "name": rp.name, "mode": rp.mode, "end_s": rp.log.end_s,
        "stage_times_sim_s": rp.sim.stage_times, "stage_times_log_s": rp.log.stage_times,
        "success": rp.result.success, "reason": rp.result.reason, "inputs": rp.inputs,
    })  # fmt: skip
    return [*paths, record_study(out, rp.study)]
