"""The pull-up flight controller: four-stage logic on sensed signals (paper §2.2–2.3, Eqs. 11–12).

Stage 1 release standby, 2 pull-up preparation (angular-rate loops), 3 pull-up control (a
control law's pitch loop tracking the half-cosine command: the paper's variable-parameter PID or
another law of harness/flight/laws/), 4 mission cruise. The same stage machine serves
simulation and flight-log replay: it sees only sensed signals (one `Sensed` record a step).

Signs (JSBSim's): elevator positive = trailing edge down = nose-down; aileron positive = roll right;
θ positive nose-up; the pitch PID's nose-up demand therefore gives a negative elevator.
"""

from __future__ import annotations

import math
from enum import IntEnum
from math import cos, sin
from typing import TYPE_CHECKING, NamedTuple, Protocol, TypeVar

from harness.config.study import Study

if TYPE_CHECKING:
    from harness.flight.simulation import CommandSource

TWO_PI = 2.0 * math.pi

#: Two times (s) this close are the same instant: the round-off of a time summed step by step.
SAME_TIME_S = 1e-9


class Stage(IntEnum):
    """The four stages of §2.2, numbered as in the paper."""

    RELEASE_STANDBY = 1
    PULLUP_PREPARATION = 2
    PULLUP_CONTROL = 3
    MISSION_CRUISE = 4


def pitch_command(theta0_deg: float, t_s: float, period_s: float) -> tuple[float, float]:
    """Eq. 12 as a half-cosine from θ0 to 0 over T/2: (θc deg, dθc/dt deg/s)."""
    if t_s >= 0.5 * period_s:
        return 0.0, 0.0
    w = TWO_PI / period_s
    return 0.5 * theta0_deg * (1.0 + cos(w * t_s)), -0.5 * theta0_deg * w * sin(w * t_s)


class Sensed(NamedTuple):
    """One step's sensed signals, what a command source sees: the frame's (time since release
    (s), step (s), body-x specific force (m/s²), θ and φ (deg), q and p (deg/s), IAS (m/s)),
    then `extra`, the values of the extra signals the source declares, in its order
    (harness/model/signals.py: name, unit and sensor model of each)."""

    t_s: float
    dt_s: float
    ax_mps2: float
    theta_deg: float
    phi_deg: float
    q_dps: float
    p_dps: float
    ias_mps: float
    extra: tuple[float, ...] = ()


class PitchLoop(Protocol):
    """A control law's pitch loop (harness/flight/laws/): pitch error e = θc - θ (deg), its
    rate dθc/dt - q (deg/s) and the step's sensed signals (`Sensed`; its `extra` holds the
    signals the law declares) to the elevator command (deg, clipped to the elevon limit;
    negative = trailing edge up = nose-up)."""

    def update(self, error_deg: float, error_rate_dps: float, s: Sensed) -> float: ...


class StageMachine:
    """The four-stage logic of §2.2 on sensed signals: the controller's, and a flight log's.

    `advance` moves at most one stage per sample and records the entry times; θ0, the pitch at
    stage-3 entry, starts the half-cosine command."""

    def __init__(self, study: Study) -> None:
        s = study.stages
        self._release_ax = s.release_ax_mps2
        self._pullup_theta = s.pullup_theta_deg
        self._pullup_ias = s.pullup_min_ias_mps if s.pullup_min_ias_mps > 0.0 else -math.inf
        any_ias = s.pullup_any_theta_ias_mps
        self._pullup_any_ias = any_ias if any_ias > 0.0 else math.inf
        self._cruise_theta = s.cruise_theta_deg
        self._cruise_ias = s.cruise_ias_mps
        self.stage = Stage.RELEASE_STANDBY
        self.times: dict[int, float] = {}
        self.theta0_deg = math.nan

    def advance(self, t_s: float, ax_mps2: float, theta_deg: float, ias_mps: float) -> Stage:
        """Fold in one sample (t s, body-x specific force m/s², θ deg, IAS m/s): stage 1 ends
        when a_x rises above the release threshold, stage 2 when θ rises above the pull-up
        threshold (and, when the study sets a minimum, the sensed IAS has reached
        `pullup_min_ias_mps`) or, when the study sets it, the sensed IAS reaches
        `pullup_any_theta_ias_mps` whatever θ (both not in the paper; 0 = off), stage 3 when θ
        and IAS both exceed the cruise thresholds."""
        stage = self.stage
        if stage == 1:
            go = ax_mps2 > self._release_ax
        elif stage == 2:
            go = ias_mps >= self._pullup_any_ias or (
                theta_deg > self._pullup_theta and ias_mps >= self._pullup_ias
            )
        elif stage == 3:
            go = theta_deg > self._cruise_theta and ias_mps > self._cruise_ias
        else:
            return stage
        if go:
            self.stage = stage = Stage(stage + 1)
            self.times[int(stage)] = t_s
            if stage == Stage.PULLUP_CONTROL:
                self.theta0_deg = theta_deg
        return stage


class RecordedStages(StageMachine):
    """The stage machine of a recorded flight: it enters each stage at the time the flight did
    (`times`: stage -> entry time, s since the release; a flight log's, harness/runs/replay.py
    `find_stages`) whatever the sensed signals, at the first sample at or after that time;
    θ0 is still the sensed pitch at the stage-3 entry. A closed-loop output-error fit of a log
    flies the controller with these: the signals' machine would move an entry by a whole step
    as a factor moves, and the residual would jump (docs/calibration.md)."""

    def __init__(self, study: Study, times: dict[int, float]) -> None:
        super().__init__(study)
        self._entries = {int(stage): float(t) for stage, t in times.items()}

    def advance(self, t_s: float, ax_mps2: float, theta_deg: float, ias_mps: float) -> Stage:
        """Fold in one sample: enter the next stage once its recorded entry time has come (at
        most one stage per sample, as the signals' machine)."""
        stage = self.stage
        due = self._entries.get(int(stage) + 1)
        if due is not None and t_s >= due - SAME_TIME_S:
            self.stage = stage = Stage(stage + 1)
            self.times[int(stage)] = t_s
            if stage == Stage.PULLUP_CONTROL:
                self.theta0_deg = theta_deg
        return stage


_Source = TypeVar("_Source", bound="StagedSource")


class StagedSource:
    """A command source's view of its stage machine (the controller's, a log playback's)."""

    machine: StageMachine

    def follow(self: _Source, study: Study, times: dict[int, float]) -> _Source:
        """This source with its stages entered at a recorded flight's times (`RecordedStages`)
        instead of on its signals; itself."""
        self.machine = RecordedStages(study, times)
        return self

    @property
    def stage(self) -> Stage:
        return self.machine.stage

    @property
    def stage_times(self) -> dict[int, float]:
        return self.machine.times


class WrappedSource:
    """A command source around another one (`source`): its stages, pitch command and signals
    are the wrapped source's, and so are its commands until a subclass's `update` changes them
    (an excitation on the elevator, harness/flight/excitation.py; a log's throttle,
    harness/calibration/series.py)."""

    def __init__(self, source: CommandSource) -> None:
        self.source = source
        self.signals, self.reader = source.signals, source.reader

    @property
    def machine(self) -> StageMachine:
        return self.source.machine

    @property
    def theta_cmd_deg(self) -> float:
        return self.source.theta_cmd_deg

    @property
    def stage(self) -> Stage:
        return self.source.stage

    @property
    def stage_times(self) -> dict[int, float]:
        return self.source.stage_times

    def update(self, sensed: Sensed) -> tuple[float, float, float]:
        return self.source.update(sensed)


class PullUpController(StagedSource):
    """The stage machine, its fixed loops and a control law's pitch loop `pitch` (stages 3-4);
    `update` maps the sensed signals to commands. `signals`: the extra signals the pitch loop
    reads (its law's declaration), `reader` the law's name for messages."""

    def __init__(
        self,
        pitch: PitchLoop,
        study: Study,
        period_s: float | None = None,
        signals: tuple[str, ...] = (),
        reader: str = "the controller",
    ) -> None:
        s, r, h, c = study.stages, study.rate_loop, study.roll_hold, study.cruise
        self.signals, self.reader = signals, reader  # the pitch loop's extra signals
        self.period_s = period_s if period_s is not None else study.pitch_command.period_s
        self.pid = pitch
        self.machine = StageMachine(study)
        self.theta_cmd_deg = math.nan
        self._limit = study.servo.elevon_limit_deg
        self._standby = (0.0, 0.0, s.standby_throttle)
        self._prep = (s.prep_q_cmd_dps, s.prep_p_cmd_dps, s.prep_throttle)
        self._rate_kp = (r.q_kp_deg_per_dps, r.p_kp_deg_per_dps)
        self._pullup_throttle = s.pullup_throttle
        self._roll_gains = (h.kp, h.ki, h.kd)
        self._cruise = (c.theta_cmd_deg, c.ias_cmd_mps, c.throttle_kp_per_mps, c.throttle_ki_per_m)
        self._roll_integral = 0.0
        self._ias_integral = 0.0

    def update(self, s: Sensed) -> tuple[float, float, float]:
        """Advance the stage machine and return (elevator deg, aileron deg, throttle 0..1).

        Stages 3-4: the law's pitch loop tracks θc (stage 3 the half-cosine of Eq. 12 at
        constant throttle, stage 4 the climb-to-recover command with airspeed held by throttle),
        roll held level. de/dt = dθc/dt - dθ/dt, the gyro's q standing for dθ/dt (wings level).
        """
        t_s, dt_s, ax_mps2, theta_deg, phi_deg, q_dps, p_dps, ias_mps, _ = s
        machine = self.machine
        stage = machine.advance(t_s, ax_mps2, theta_deg, ias_mps)
        if stage >= 3:
            if stage == 3:
                t_cmd = t_s - machine.times[3]
                cmd, cmd_rate = pitch_command(machine.theta0_deg, t_cmd, self.period_s)
                throttle = self._pullup_throttle
            else:
                cmd, cmd_rate = self._cruise[0], 0.0
                throttle = self._airspeed_hold(ias_mps, dt_s)
            self.theta_cmd_deg = cmd
            elevator = self.pid.update(cmd - theta_deg, cmd_rate - q_dps, s)
            return elevator, self._roll_hold(phi_deg, p_dps, dt_s), throttle
        if stage == 2:
            return self._rate_loops(q_dps, p_dps)
        return self._standby

    def _rate_loops(self, q_dps: float, p_dps: float) -> tuple[float, float, float]:
        """Stage 2: P loops on the pitch and roll rates, fixed throttle."""
        q_cmd, p_cmd, throttle = self._prep
        kq, kp = self._rate_kp
        lim = self._limit
        elevator = -kq * (q_cmd - q_dps)
        aileron = kp * (p_cmd - p_dps)
        elevator = lim if elevator > lim else (-lim if elevator < -lim else elevator)
        aileron = lim if aileron > lim else (-lim if aileron < -lim else aileron)
        return elevator, aileron, throttle

    def _roll_hold(self, phi_deg: float, p_dps: float, dt_s: float) -> float:
        kp, ki, kd = self._roll_gains
        error = -phi_deg
        self._roll_integral += error * dt_s
        aileron = kp * error + ki * self._roll_integral - kd * p_dps
        lim = self._limit
        return lim if aileron > lim else (-lim if aileron < -lim else aileron)

    def _airspeed_hold(self, ias_mps: float, dt_s: float) -> float:
        _, ias_cmd, kp, ki = self._cruise
        error = ias_cmd - ias_mps
        throttle = self._pullup_throttle + kp * error + ki * self._ias_integral
        if 0.0 < throttle < 1.0:
            self._ias_integral += error * dt_s
        return 1.0 if throttle > 1.0 else (0.0 if throttle < 0.0 else throttle)
