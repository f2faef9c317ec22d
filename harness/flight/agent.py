"""An agent on the elevator: the paper's four-stage frame with a policy in the pitch loop's place.

`AgentSource` is a command source (harness/flight/simulation.py) that flies the paper's stage
logic (§2.2: stage 1 standby, stage 2 the rate loops, the stage transitions on the sensed
signals, roll hold and the stage-3/4 throttle) and hands the elevator (and, with `throttle`, the
throttle) to an agent from stage 3 (the pull-up, where the paper's pitch law acts) or, with
`from_release`, from the release. The agent sees one observation vector a step (OBSERVATION) and
answers an action in [-1, 1]: the elevator command as a fraction of the elevon limit (negative =
trailing edge up = nose-up, the PID's sign) and the throttle as (a + 1) / 2.

The observation (`observation_names`) holds the frame's sensed signals and the extra ones
declared (`signals`, default α, a_z and altitude), all through the sensor models of
harness/model/signals.py. A `policy` (any callable from observation to action) makes it a
control law flown by the drop loop itself (`--law policy`, harness/flight/laws/policy.py);
without one, `update` returns None and the loop yields the step to its driver (the Gymnasium
environment, harness/gym/).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from harness.config.study import Study
from harness.flight.controller import PullUpController, Sensed

FRAME_OBSERVED = tuple(name for name in Sensed._fields if name != "extra")
"""The frame's sensed signals, the first fields of every `Sensed` record."""

OBSERVED_SIGNALS = ("alpha_deg", "az_mps2", "alt_m")
"""The extra sensed signals an agent observes by default (harness/model/signals.py): α from
the vane (deg), the body-z specific force a_z (m/s²), the barometric altitude (m)."""


def observation_names(signals: tuple[str, ...] = OBSERVED_SIGNALS) -> tuple[str, ...]:
    """The observation vector's names, in order: the stage (1-4); the pitch command θc of Eq. 12
    (stage 3) or of cruise (stage 4), deg; the pitch error e = θc − θ (deg) and its rate
    θ̇c − q (deg/s), the two inputs of the paper's PID; the altitude lost since the first
    sample (m, from the sensed altitude: the H_d of Table 2 as the aircraft senses it); then the
    frame's sensed signals (time since release s, the step s, a_x m/s², θ and φ deg, q and p
    deg/s, V_I m/s) and the extra `signals` declared. Before stage 3 there is no command:
    θc = θ, e = ė = 0."""
    lost = ("altitude_lost_m",) if "alt_m" in signals else ()
    head = ("stage", "theta_cmd_deg", "pitch_error_deg", "pitch_error_rate_dps")
    return (*head, *lost, *FRAME_OBSERVED, *signals)


OBSERVATION = observation_names()
"""The default observation vector's names (`observation_names`)."""

Policy = Callable[[np.ndarray], Any]
"""A policy: the observation (float64, `observation_names` order) to an action (a float or a
sequence of one or two floats in [-1, 1])."""


class PitchInputs:
    """The pitch loop's place in the frame: it commands nothing (the agent does) and keeps the
    inputs the frame gives a pitch law (pitch error deg, its rate deg/s)."""

    error_deg = 0.0
    error_rate_dps = 0.0

    def update(self, error_deg: float, error_rate_dps: float, s: Sensed) -> float:
        self.error_deg, self.error_rate_dps = error_deg, error_rate_dps
        return 0.0


class AgentSource(PullUpController):
    """The four-stage frame with an agent on the elevator (and throttle) from stage 3, or from
    the release; `observation` is the last step's vector, `frame_commands` what the frame
    itself commanded then (elevator deg, aileron deg, throttle)."""

    def __init__(
        self,
        study: Study,
        policy: Policy | None = None,
        from_release: bool = False,
        throttle: bool = False,
        period_s: float | None = None,
        signals: tuple[str, ...] = OBSERVED_SIGNALS,
    ) -> None:
        self.inputs = PitchInputs()
        super().__init__(self.inputs, study, period_s, signals, "the agent's observation")
        self.policy = policy
        self.first_stage = 1 if from_release else 3
        self.throttle = throttle
        self.names = observation_names(signals)
        self._alt_at = signals.index("alt_m") if "alt_m" in signals else None
        self._alt0 = math.nan  # the first sensed altitude (m)
        self._size = len(self.names)
        self.observation = np.zeros(self._size)
        self.frame_commands = (0.0, 0.0, 0.0)

    def update(self, s: Sensed) -> tuple[float, float, float] | None:  # type: ignore[override]
        """The frame's commands before the agent's stage; from it on, the policy's (None
        without a policy: the loop's driver sends them)."""
        commands = PullUpController.update(self, s)
        stage = self.machine.stage
        alt = self._alt_at
        if alt is not None and self._alt0 != self._alt0:  # NaN: the first sample
            self._alt0 = s.extra[alt]
        if stage < self.first_stage:
            return commands
        self.frame_commands = commands
        if stage >= 3:
            inputs = self.inputs
            cmd, error, rate = self.theta_cmd_deg, inputs.error_deg, inputs.error_rate_dps
        else:
            cmd, error, rate = s.theta_deg, 0.0, 0.0
        head = (float(stage), cmd, error, rate)
        if alt is not None:
            head += (self._alt0 - s.extra[alt],)
        self.observation = np.fromiter(head + s[:8] + s[8], float, self._size)
        if self.policy is None:
            return None
        return self.commands(self.policy(self.observation))

    def commands(self, action: Any) -> tuple[float, float, float]:
        """The commands of an action (clipped to [-1, 1]; NaN is ValueError): the elevator its
        first component times the elevon limit, the throttle (with `throttle`) (a + 1) / 2 of
        the second, else the frame's; the aileron always the frame's roll loop."""
        try:
            a = float(action[0])
        except (TypeError, IndexError):  # a float, or a 0-d array
            a = float(action)
        if not -1.0 <= a <= 1.0:  # NaN too
            a = _clip(a)
        _, aileron, throttle = self.frame_commands
        if self.throttle:
            throttle = 0.5 * (_clip(float(action[1])) + 1.0)
        return a * self._limit, aileron, throttle


def _clip(value: float) -> float:
    if math.isnan(value):
        raise ValueError("the agent's action is NaN")
    return 1.0 if value > 1.0 else (-1.0 if value < -1.0 else value)


def sensed_of(
    observation: Any, names: tuple[str, ...] = OBSERVATION, signals: tuple[str, ...] = ()
) -> Sensed:
    """The `Sensed` record inside an observation with `names` (the frame's fields, and the
    extra `signals` a law declares, in its order): what a policy hands a law's pitch loop."""
    where = {name: k for k, name in enumerate(names)}
    frame = (float(observation[where[name]]) for name in FRAME_OBSERVED)
    return Sensed(*frame, tuple(float(observation[where[name]]) for name in signals))
