"""The pull-up flight controller: four-stage logic on sensed signals (paper §2.2–2.3, SPEC §2–3).

Stage 1 release standby, 2 pull-up preparation (angular-rate loops), 3 pull-up control (the
variable-parameter pitch PID tracking the half-cosine command), 4 mission cruise. The same class
serves simulation and flight-log replay: it sees only sensed signals.

Signs (JSBSim's): elevator positive = trailing edge down = nose-down; aileron positive = roll right;
θ positive nose-up; the pitch PID's nose-up demand therefore gives a negative elevator.
"""

from __future__ import annotations

import math
from enum import IntEnum

from harness.gains import PitchGains
from harness.study import Study


class Stage(IntEnum):
    RELEASE_STANDBY = 1
    PULLUP_PREPARATION = 2
    PULLUP_CONTROL = 3
    MISSION_CRUISE = 4


def gain_schedule(
    ias_mps: float, gains: PitchGains, ias_min_mps: float, ias_max_mps: float
) -> float:
    """Eq. 11: K = Ka (V - Kb)^2 + Kc with V = IAS clamped below at the stall speed and, when
    Ka >= 0, above at `ias_max_mps`; with Ka < 0 the parabola's own zero bounds V. K >= 0."""
    v = max(ias_mps, ias_min_mps)
    if gains.ka >= 0.0:
        v = min(v, ias_max_mps)
    return max(0.0, gains.ka * (v - gains.kb) ** 2 + gains.kc)


def pitch_command(theta0_deg: float, t_s: float, period_s: float) -> tuple[float, float]:
    """Eq. 12 as a half-cosine from θ0 to 0 over T/2: (θc deg, dθc/dt deg/s)."""
    if t_s >= 0.5 * period_s:
        return 0.0, 0.0
    w = 2.0 * math.pi / period_s
    return 0.5 * theta0_deg * (1.0 + math.cos(w * t_s)), -0.5 * theta0_deg * w * math.sin(w * t_s)


class VariablePid:
    """δe = -K(V)·(Kp e + Ki ∫e dt + Kd de/dt), e = θc - θ in deg, δe in deg, with conditional
    integration (anti-windup): the integrator holds while the command is saturated and the error
    would drive it further into the limit."""

    def __init__(self, gains: PitchGains, study: Study) -> None:
        self.gains = gains
        self.ias_min = study.pitch_pid.ias_min_mps
        self.ias_max = study.pitch_pid.ias_max_mps
        self.limit = study.servo.elevon_limit_deg
        self.integral = 0.0

    def update(self, error_deg: float, error_rate_dps: float, ias_mps: float, dt_s: float) -> float:
        g = self.gains
        k = gain_schedule(ias_mps, g, self.ias_min, self.ias_max)
        elevator = -k * (g.kp * error_deg + g.ki * self.integral + g.kd * error_rate_dps)
        saturated = abs(elevator) >= self.limit
        # A positive error demands nose-up, i.e. negative elevator: integrate unless that
        # would push an already saturated command further.
        if not saturated or (elevator > 0.0) == (error_deg > 0.0):
            self.integral += error_deg * dt_s
        return min(self.limit, max(-self.limit, elevator))


class PullUpController:
    """The stage machine and its control laws; `update` maps sensed signals to commands."""

    def __init__(self, gains: PitchGains, study: Study, period_s: float | None = None) -> None:
        self.study = study
        self.stages = study.stages
        self.period_s = period_s if period_s is not None else study.pitch_command.period_s
        self.pid = VariablePid(gains, study)
        self.stage = Stage.RELEASE_STANDBY
        self.stage_times: dict[int, float] = {}
        self.theta0_deg = 0.0
        self.theta_cmd_deg = math.nan
        self._roll_integral = 0.0
        self._ias_integral = 0.0

    def update(
        self,
        t_s: float,
        dt_s: float,
        ax_mps2: float,
        theta_deg: float,
        phi_deg: float,
        q_dps: float,
        p_dps: float,
        ias_mps: float,
    ) -> tuple[float, float, float]:
        """Advance the stage machine and return (elevator deg, aileron deg, throttle 0..1)."""
        self._advance_stage(t_s, ax_mps2, theta_deg, ias_mps)
        stage = self.stage
        if stage == Stage.RELEASE_STANDBY:
            return 0.0, 0.0, self.stages.standby_throttle
        if stage == Stage.PULLUP_PREPARATION:
            return self._rate_loops(q_dps, p_dps)
        aileron = self._roll_hold(phi_deg, p_dps, dt_s)
        if stage == Stage.PULLUP_CONTROL:
            cmd, cmd_rate = pitch_command(self.theta0_deg, t_s - self.stage_times[3], self.period_s)
            throttle = self.stages.pullup_throttle
        else:
            cmd, cmd_rate = self.study.cruise.theta_cmd_deg, 0.0
            throttle = self._airspeed_hold(ias_mps, dt_s)
        self.theta_cmd_deg = cmd
        # de/dt = dθc/dt - dθ/dt, with the gyro's q standing for dθ/dt (wings level).
        elevator = self.pid.update(cmd - theta_deg, cmd_rate - q_dps, ias_mps, dt_s)
        return elevator, aileron, throttle

    def _advance_stage(self, t_s: float, ax_mps2: float, theta_deg: float, ias_mps: float) -> None:
        s = self.stages
        if self.stage == Stage.RELEASE_STANDBY and ax_mps2 > s.release_ax_mps2:
            self._enter(Stage.PULLUP_PREPARATION, t_s)
        elif self.stage == Stage.PULLUP_PREPARATION and theta_deg > s.pullup_theta_deg:
            self.theta0_deg = theta_deg
            self._enter(Stage.PULLUP_CONTROL, t_s)
        elif (
            self.stage == Stage.PULLUP_CONTROL
            and theta_deg > s.cruise_theta_deg
            and ias_mps > s.cruise_ias_mps
        ):
            self._enter(Stage.MISSION_CRUISE, t_s)

    def _enter(self, stage: Stage, t_s: float) -> None:
        self.stage = stage
        self.stage_times[int(stage)] = t_s

    def _rate_loops(self, q_dps: float, p_dps: float) -> tuple[float, float, float]:
        s, r = self.stages, self.study.rate_loop
        elevator = -r.q_kp_deg_per_dps * (s.prep_q_cmd_dps - q_dps)
        aileron = r.p_kp_deg_per_dps * (s.prep_p_cmd_dps - p_dps)
        return self._clip(elevator), self._clip(aileron), s.prep_throttle

    def _roll_hold(self, phi_deg: float, p_dps: float, dt_s: float) -> float:
        r = self.study.roll_hold
        error = -phi_deg
        self._roll_integral += error * dt_s
        return self._clip(r.kp * error + r.ki * self._roll_integral - r.kd * p_dps)

    def _airspeed_hold(self, ias_mps: float, dt_s: float) -> float:
        c = self.study.cruise
        error = c.ias_cmd_mps - ias_mps
        throttle = self.stages.pullup_throttle + c.throttle_kp_per_mps * error
        throttle += c.throttle_ki_per_m * self._ias_integral
        if 0.0 < throttle < 1.0:
            self._ias_integral += error * dt_s
        return min(1.0, max(0.0, throttle))

    def _clip(self, deg: float) -> float:
        limit = self.study.servo.elevon_limit_deg
        return min(limit, max(-limit, deg))
