"""One airdrop simulation: release (optionally after a tethered hang), four stages, metrics.

`DropSimulator` keeps one JSBSim instance per process and reuses it for every run. A run never
raises for flight reasons: a NaN or diverging state, a ground strike or a run that never reaches
cruise is a failed `DropResult` with its reason.
"""

from __future__ import annotations

import math
from collections.abc import Generator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

from harness.common.errors import UserError, check_number, check_seed
from harness.config.gains import PitchGains
from harness.config.study import (
    ExcitationConfig,
    ReleaseConfig,
    Study,
    StudyError,
    field_range,
    monte_carlo_range,
)
from harness.flight.controller import Sensed, Stage, StageMachine
from harness.flight.excitation import Excited
from harness.flight.laws import command_source
from harness.flight.metrics import DropMetrics, violated_criterion
from harness.flight.timeseries import TimeSeries
from harness.model.jsbsim_adapter import (
    TRUTH_NAMES,
    Atmosphere,
    InitialState,
    JSBSimAircraft,
    Scales,
    SensorNoise,
)

if TYPE_CHECKING:
    import pandas as pd


class CaseError(UserError):
    """An unknown perturbation case name."""


@dataclass(frozen=True)
class DropSetup:
    """Everything about one drop besides the study and the gains.

    factor: perturbation factor (paper §3.2; 0 nominal, ±0.2 the ±20 % cases); wind_speed_mps
    steady wind, from ahead (`wind_from='head'`) or behind relative to the release heading;
    turbulence_mps Dryden reference wind at 6 m, switched on `turbulence_start_s` after release;
    noise: sensor noise standard deviations; seed: JSBSim's random seeds.
    hang_time_s 0 releases at once, after idling the motor on the frozen release state for the
    study's hang time (so the propeller turns at release as after a hang).
    initial: the whole release state (altitude, attitude, body velocity and rates), overriding
    the study's release, `release_*` and the case's release pitch (flight-log replay);
    wind_from_deg: the direction (deg true) the steady wind comes from, overriding `wind_from`;
    scales: the perturbation multipliers, each drawn on its own (Monte Carlo), overriding the
    ones the case's `factor` scales together; excitation: a 3-2-1-1 added to the elevator
    command, whatever flies the drop (a system-identification flight, harness/flight/excitation.py).
    """

    factor: float = 0.0
    release_alt_m: float | None = None
    release_theta_deg: float | None = None
    hang_time_s: float | None = None
    wind_speed_mps: float = 0.0
    wind_from: str = "head"
    turbulence_mps: float = 0.0
    turbulence_start_s: float = 0.0
    noise: SensorNoise = field(default_factory=SensorNoise)
    seed: int = 0
    period_s: float | None = None
    stop_when_decided: bool | None = None
    initial: InitialState | None = None
    wind_from_deg: float | None = None
    scales: Scales | None = None
    excitation: ExcitationConfig | None = None


class CommandSource(Protocol):
    """What flies the aircraft in a drop: the pull-up controller, or a log's command playback.

    `update` maps the sensed signals of one step (a `Sensed` record) to (elevator deg, aileron
    deg, throttle 0..1);
    `machine` is the four-stage logic that source advances; `theta_cmd_deg` the pitch command
    (NaN when there is none); `signals` the extra sensed signals (harness/model/signals.py) it
    reads in `Sensed.extra`, in that order, `reader` who reads them (for messages)."""

    signals: tuple[str, ...]
    reader: str

    @property
    def machine(self) -> StageMachine: ...

    @property
    def theta_cmd_deg(self) -> float: ...

    @property
    def stage(self) -> Stage: ...

    @property
    def stage_times(self) -> dict[int, float]: ...

    def update(self, sensed: Sensed) -> tuple[float, float, float]: ...


@dataclass
class DropResult:
    """Outcome of one drop: metrics, success and the reason of a failure (empty on success).

    Times are seconds since the release (the tether letting go); the hang runs before 0. A
    stage entry time is that of the step whose sensed sample triggered it (the sensors lag the
    state by one step); the time of a maximum is that of the state it was read from."""

    success: bool
    reason: str
    metrics: DropMetrics
    end_s: float
    steps: int
    series: TimeSeries | None = None  # the per-step record of `DropSimulator.run(record=True)`
    # when recorded: each stage's entry row (RECORD_COLUMNS, the step that entered it)
    entry_rows: dict[int, list[float]] = field(default_factory=dict)

    @property
    def timeseries(self) -> pd.DataFrame | None:
        """The recorded time series as a DataFrame (pandas is imported on first use), or None
        when the run was not recorded."""
        return None if self.series is None else self.series.frame

    def summary(self) -> dict[str, object]:
        """Plain-data summary (the `run-drop --json` object)."""
        m = self.metrics
        stage_keys = {2: "t_prep_s", 3: "t_pullup_s", 4: "t_cruise_s"}
        out: dict[str, object] = {
            "success": self.success,
            "reason": self.reason,
            "az_max_mps2": m.az_max_mps2,
            "vi_max_mps": m.vi_max_mps,
            "hd_max_m": m.hd_max_m,
            "alpha_max_deg": m.alpha_max_deg,
            "theta_track_rms_deg": m.theta_track_rms_deg,
        }
        for stage, key in stage_keys.items():
            out[key] = m.stage_times_s.get(stage)
        out.update(
            t_az_max_s=m.t_az_max_s,
            t_vi_max_s=m.t_vi_max_s,
            t_hd_max_s=m.t_hd_max_s,
            t_alpha_max_s=m.t_alpha_max_s,
            t_end_s=self.end_s,
        )
        return {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in out.items()}


def check_setup(study: Study, setup: DropSetup) -> None:
    """Raise a UserError naming the first value of a user's setup that cannot be flown; each
    limit is the study's own for the same quantity (harness/config/study.py)."""
    hang = setup.hang_time_s
    if hang is not None and hang != 0.0:
        check_number(hang, "hang time", field_range(ReleaseConfig, "hang_time_s"), " s", "0 or ")
    check_number(setup.wind_speed_mps, "wind speed", monte_carlo_range("wind_mps"), " m/s")
    check_number(setup.turbulence_mps, "turbulence", monte_carlo_range("turbulence_mps"), " m/s")
    alt = setup.release_alt_m
    if alt is not None and not (math.isfinite(alt) and alt > study.simulation.ground_alt_m):
        raise CaseError(f"release altitude {alt:g} m must be above the ground")
    if alt is not None:
        check_number(alt, "release altitude", field_range(ReleaseConfig, "altitude_m"), " m")
    check_seed(setup.seed)


def case_factor(study: Study, case: str) -> float:
    """The perturbation factor of a named case of the study (nominal, plus, minus, ...)."""
    try:
        return study.perturbation.cases[case]
    except KeyError:
        names = ", ".join(study.perturbation.cases)
        raise CaseError(f"unknown case {case!r}; the study defines {names}") from None


def case_scales(study: Study, factor: float) -> Scales:
    """The perturbation multipliers of a case: each enabled quantity scaled by (1 + factor)."""
    p, k = study.perturbation, 1.0 + factor
    return Scales(
        aero=k if p.aero else 1.0,
        mass_inertia=k if p.mass_inertia else 1.0,
        thrust=k if p.thrust else 1.0,
        deadzone_deg=study.servo.deadzone_deg * (k if p.deadzone else 1.0),
    )


RECORD_COLUMNS = (
    "stage",
    *TRUTH_NAMES,
    "theta_cmd_deg",
    "elevator_cmd_deg",
    "aileron_cmd_deg",
    "throttle_cmd",
)


class DropSimulator:
    """Runs drops of one study's aircraft on a reused JSBSim instance."""

    def __init__(self, study: Study) -> None:
        self.study = study
        self.aircraft = JSBSimAircraft(study.aircraft.folder, study.simulation.dt_s)
        travel = self.aircraft.surface_limit_deg
        if study.servo.elevon_limit_deg > travel:
            raise StudyError(
                f"servo.elevon_limit_deg = {study.servo.elevon_limit_deg:g} exceeds the elevon "
                f"travel ±{travel:g}° of aircraft {study.aircraft.folder} (its Systems/elevons.xml)"
            )

    def run(
        self,
        gains: PitchGains,
        setup: DropSetup = DropSetup(),
        record: bool = False,
        source: CommandSource | None = None,
        record_every: int = 1,
    ) -> DropResult:
        """Fly one drop; with `record`, the result carries the time series (every
        `record_every`-th step from the first) and each stage's entry row. What commands the
        aircraft is `source`, or else the pull-up controller of the gains' control law
        (harness/flight/laws/)."""
        if record_every < 1:
            raise ValueError(f"record_every must be at least 1, not {record_every}")
        try:
            return self._run(gains, setup, record_every if record else 0, source)
        except UserError:
            raise  # a request that cannot be flown (a signal the aircraft lacks), not a flight
        except (ArithmeticError, ValueError) as exc:  # numerical trouble inside our loop
            return self.diverged(setup, exc)

    def diverged(self, setup: DropSetup, exc: Exception) -> DropResult:
        """The failed result of a drop whose loop raised on numerical trouble."""
        metrics = DropMetrics(release_alt_m=self._release_alt(setup))
        return DropResult(False, f"diverged: {exc}", metrics, math.nan, 0)

    def _release_alt(self, setup: DropSetup) -> float:
        if setup.initial is not None:
            return setup.initial.altitude_m
        return (
            setup.release_alt_m
            if setup.release_alt_m is not None
            else self.study.release.altitude_m
        )

    def initial_state(self, setup: DropSetup) -> InitialState:
        """The release state of a setup: the study's, with the setup's overrides and case."""
        if setup.initial is not None:
            return setup.initial
        r = self.study.release
        theta = setup.release_theta_deg if setup.release_theta_deg is not None else r.theta_deg
        if self.study.perturbation.release_theta:
            theta *= 1.0 + setup.factor
        return InitialState(
            altitude_m=self._release_alt(setup),
            phi_deg=r.phi_deg,
            theta_deg=theta,
            psi_deg=r.psi_deg,
            ground_alt_m=self.study.simulation.ground_alt_m,
        )

    def _atmosphere(self, setup: DropSetup) -> Atmosphere:
        if setup.wind_from not in ("head", "tail"):
            raise CaseError(f"wind_from must be 'head' or 'tail', not {setup.wind_from!r}")
        heading = self.study.release.psi_deg
        wind_from = heading if setup.wind_from == "head" else heading + 180.0
        if setup.wind_from_deg is not None:
            wind_from = setup.wind_from_deg
        return Atmosphere(setup.wind_speed_mps, wind_from % 360.0, setup.turbulence_mps)

    def _run(
        self, gains: PitchGains, setup: DropSetup, record: int, source: CommandSource | None
    ) -> DropResult:
        """`run`'s drop; `record`: keep every how many steps (0: none)."""
        loop = self.start(gains, setup, source, record)
        return self.finish(loop, loop.fly())

    def start(
        self,
        gains: PitchGains,
        setup: DropSetup = DropSetup(),
        source: CommandSource | None = None,
        record: int = 0,
    ) -> DropLoop:
        """Reset the aircraft to the setup's release and make the drop's loop, not yet flown
        (`DropLoop.fly`, or `DropLoop.steps` for an agent's source); `record`: keep every how
        many steps (0: none)."""
        study, sim = self.study, self.study.simulation
        ac = self.aircraft
        hang = setup.hang_time_s if setup.hang_time_s is not None else study.release.hang_time_s
        initial = self.initial_state(setup)
        ctrl: CommandSource = (
            source if source is not None else command_source(gains, study, setup.period_s)
        )
        if setup.excitation is not None:
            ctrl = Excited(ctrl, setup.excitation, study.servo.elevon_limit_deg)
        ac.read_signals(ctrl.signals, ctrl.reader)
        ac.reset(
            initial,
            setup.scales if setup.scales is not None else case_scales(study, setup.factor),
            self._atmosphere(setup),
            setup.noise,
            setup.seed,
            tethered=hang > 0.0,  # a release without a hang flies free from the start
        )
        if hang <= 0.0:  # no hang: idle the motor on the frozen release state instead
            ac.idle_frozen(study.stages.standby_throttle, study.release.hang_time_s)
        metrics = DropMetrics(release_alt_m=initial.altitude_m)
        stop_early = (
            sim.stop_when_decided if setup.stop_when_decided is None else setup.stop_when_decided
        )
        turb_at_s = setup.turbulence_start_s
        return DropLoop(ac, ctrl, metrics, study, hang, turb_at_s, stop_early, record)

    def finish(self, loop: DropLoop, reason: str) -> DropResult:
        """The result of a flown loop that ended with `reason` ('' on success)."""
        study, ctrl, metrics = self.study, loop.ctrl, loop.metrics
        steps = round((loop.t + loop.hang_s) / study.simulation.dt_s)
        result = DropResult(not reason, reason, metrics, loop.t, steps)
        metrics.stage_times_s = dict(ctrl.stage_times)
        if loop.record:
            result.series = TimeSeries(RECORD_COLUMNS, loop.rows)
            result.entry_rows = loop.entry_rows
        return result


PULLUP, CRUISE = Stage.PULLUP_CONTROL, Stage.MISSION_CRUISE


class DropLoop:
    """The closed loop of one drop (a class so that `fly` stays short and the state visible).

    The per-step work runs on plain floats and the adapter's bound closures: the running
    extremes of `DropMetrics.update` and the stage-3 tracking sums are kept in locals and
    written back to the metrics when the loop ends, with the same operations in the same
    order, so the result is that of folding every sample through `DropMetrics`."""

    def __init__(self, ac, ctrl, metrics, study: Study, hang_s, turb_start_s, stop_early, record):
        self.ac, self.ctrl, self.metrics, self.study = ac, ctrl, metrics, study
        self.hang_s, self.turb_at_s = hang_s, turb_start_s
        self.stop_early, self.record = stop_early, record  # record: every how many steps (0 off)
        self.entry_rows: dict[int, list[float]] = {}
        self.t, self.rows = 0.0, []
        self.commands = (0.0, 0.0, 0.0)  # until the first sensed sample

    def fly(self) -> str:
        """Run to the end; return the failure reason, or '' on success. Time is counted from
        the release (the tether letting go): the hang runs at negative times."""
        steps = self.steps()
        try:
            steps.send(None)
        except StopIteration as end:
            return end.value
        steps.close()
        raise RuntimeError("an agent's command source flies only under harness.gym's environment")

    def steps(self) -> Generator[tuple[float, float, float, float], tuple[float, ...], str]:
        """The drop as a generator (the loop of `fly`): a command source whose `update` returns
        None hands that step to an agent: the generator yields the running maxima (a_z m/s²,
        V_I m/s, H_d m, α deg, as `DropMetrics`) and takes the commands (elevator deg, aileron
        deg, throttle) sent back. It returns the failure reason, or '' on success."""
        sim, ac, ctrl, m = self.study.simulation, self.ac, self.ctrl, self.metrics
        dt = sim.dt_s
        first_step = -round(self.hang_s / dt)
        last_step = round(sim.time_limit_s / dt)
        tethered, turbulence_on, turb_at_s = True, False, self.turb_at_s
        ground, max_rate, release = sim.ground_alt_m, sim.max_rate_dps, m.release_alt_m
        lim, inf = self.study.success, math.inf
        # a run that stops once decided stops at these (a limit reached); else it never stops
        stop_az, stop_vi, stop_hd, stop_alpha = (
            (lim.az_max_mps2, lim.vi_max_mps, lim.hd_max_m, lim.alpha_max_deg)
            if self.stop_early
            else (inf, inf, inf, inf)
        )
        machine, isfinite, new_sensed = ctrl.machine, math.isfinite, tuple.__new__
        record, commands = self.record, self.commands
        pullup, cruise = PULLUP, CRUISE
        observe, set_commands, advance = ac.observe, ac.set_commands, ac.step
        climb_rate = ac.climb_rate
        update, cruise_hold_s, cruise_from_s = ctrl.update, sim.cruise_hold_s, inf
        az_max, t_az, vi_max, t_vi, hd_max, t_hd, alpha_max, t_alpha = (
            m.az_max_mps2, m.t_az_max_s, m.vi_max_mps, m.t_vi_max_s,
            m.hd_max_m, m.t_hd_max_s, m.alpha_max_deg, m.t_alpha_max_s,
        )  # fmt: skip
        sq_sum, samples = m.track_sq_sum_deg2, m.track_samples
        t_now, decided = 0.0, False
        ax = theta = phi = q = p = ias = math.nan  # sensed after each step, used in the next
        extra: tuple[float, ...] = ()  # the extra signals the command source declares
        try:
            for step in range(first_step, last_step):
                t = step * dt
                if tethered and t >= 0.0:
                    ac.set_tether(False)
                    tethered = False
                if not turbulence_on and t >= turb_at_s:
                    ac.start_turbulence()
                    turbulence_on = True
                if step > first_step:  # the sensors are valid from the second step on
                    if not (-max_rate < q < max_rate and -max_rate < p < max_rate):  # NaN too
                        return f"diverged: body rate {q:.4g}, {p:.4g} deg/s at t = {t:.2f} s"
                    # tuple.__new__ makes the same Sensed record as Sensed(...), a call cheaper
                    commands = update(new_sensed(Sensed, (t, dt, ax, theta, phi, q, p, ias, extra)))
                    if commands is None:  # the agent's turn (harness/gym/)
                        commands = yield az_max, vi_max, hd_max, alpha_max
                    set_commands(*commands)
                    if machine.stage == pullup:
                        error = ctrl.theta_cmd_deg - theta
                        sq_sum += error * error
                        samples += 1
                if record:
                    self._record(step - first_step, t, commands)
                advance()
                t_now = t + dt
                alt, ias_true, alpha, az, ax, theta, phi, q, p, ias, extra = observe()
                if not isfinite(alt + ias_true + alpha + az):
                    return f"diverged: non-finite state at t = {t_now:.2f} s"
                if tethered:
                    continue
                stage = machine.stage
                # The running extremes of DropMetrics.update, each checked against its stop
                # limit when it grows (the values are finite here).
                if az > az_max or -az > az_max:
                    az_max, t_az = abs(az), t_now
                    decided = decided or az_max >= stop_az
                if ias_true > vi_max:
                    vi_max, t_vi = ias_true, t_now
                    decided = decided or vi_max >= stop_vi
                if release - alt > hd_max:
                    hd_max, t_hd = release - alt, t_now
                    decided = decided or hd_max >= stop_hd
                if stage >= pullup and (alpha > alpha_max or -alpha > alpha_max):
                    alpha_max, t_alpha = abs(alpha), t_now
                    decided = decided or alpha_max >= stop_alpha
                if alt <= ground:
                    return f"hit the ground at t = {t_now:.2f} s in stage {int(stage)}"
                if decided:
                    break  # a criterion is broken: the verdict names it
                if stage == cruise:  # the run ends cruise_hold_s into cruise, once it climbs
                    if cruise_from_s == inf:
                        cruise_from_s = ctrl.stage_times[int(cruise)]
                    if t_now - cruise_from_s >= cruise_hold_s and climb_rate() >= 0.0:
                        break
        finally:  # the extremes and the tracking sums back into the metrics
            self.t = t_now
            (m.az_max_mps2, m.t_az_max_s, m.vi_max_mps, m.t_vi_max_s,
             m.hd_max_m, m.t_hd_max_s, m.alpha_max_deg, m.t_alpha_max_s) = (
                az_max, t_az, vi_max, t_vi, hd_max, t_hd, alpha_max, t_alpha
            )  # fmt: skip
            m.track_sq_sum_deg2, m.track_samples = sq_sum, samples
        return (violated_criterion(m, lim) or "") if decided else self._verdict()

    def _verdict(self) -> str:
        if self.ctrl.stage != Stage.MISSION_CRUISE:
            limit = self.study.simulation.time_limit_s
            return f"never reached cruise: stage {int(self.ctrl.stage)} at the {limit:g} s limit"
        return violated_criterion(self.metrics, self.study.success) or ""

    def _record(self, index: int, t: float, commands: tuple[float, float, float]) -> None:
        """The row of step `index` (from 0): the state at time t and the commands that follow
        it, kept in the series every `record`-th step and as its stage's entry row when the
        step entered a stage."""
        stage = int(self.ctrl.stage)
        entered, kept = stage not in self.entry_rows, index % self.record == 0
        if not (entered or kept):
            return
        truth = self.ac.truth()
        truth[0] = t
        row = [stage, *truth, self.ctrl.theta_cmd_deg, *commands]
        if entered:
            self.entry_rows[stage] = row
        if kept:
            self.rows.append(row)
