"""The paper's pitch PID written as a policy: a template for `--law policy` (docs/gym.md).

    pullup-jsb run-drop --law policy --policy examples/pid_policy.py:policy
    pullup-jsb monte-carlo --law policy --policy examples/pid_policy.py:policy -n 20

It maps the observation (harness/flight/agent.py `observation_names`) to the action in [-1, 1]
with the variable-parameter PID of the shipped gains (paper §2.3, Eq. 11), the same floats as
the law itself: flown as a policy it reproduces the PID's drops. The PID keeps an integrator and
a derivative filter, so the policy starts a fresh one whenever the time goes back (a new drop).
"""

import numpy as np

from harness.config.study import load_study
from harness.flight.agent import OBSERVATION, sensed_of
from harness.flight.laws import law_named, load_gains

STUDY = load_study()
GAINS = load_gains(None)
LAW = law_named(GAINS.law)
LIMIT_DEG = STUDY.servo.elevon_limit_deg
E, R, T = (OBSERVATION.index(name) for name in ("pitch_error_deg", "pitch_error_rate_dps", "t_s"))
_state = {"t_s": float("inf"), "pid": None}


def policy(obs: np.ndarray) -> np.ndarray:
    """The elevator command as a fraction of the elevon limit."""
    if obs[T] <= _state["t_s"]:  # a new drop
        _state["pid"] = LAW.pitch_loop(GAINS, STUDY)
    _state["t_s"] = obs[T]
    sensed = sensed_of(obs, OBSERVATION, LAW.signals)
    elevator_deg = _state["pid"].update(float(obs[E]), float(obs[R]), sensed)
    return np.array([elevator_deg / LIMIT_DEG])
