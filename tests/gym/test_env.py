"""The Gymnasium environment (harness/gym/): gymnasium's own checker, the PID flown through it
as a scripted policy against the drop loop's own run, the Monte Carlo draw of a reset, and the
drop's termination rules."""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from harness import api  # noqa: E402
from harness.flight.agent import OBSERVATION, sensed_of  # noqa: E402
from harness.flight.laws import law_named, load_gains  # noqa: E402
from harness.flight.simulation import DropSetup, DropSimulator  # noqa: E402
from harness.gym import ENV_ID  # noqa: E402
from harness.gym.env import PullUpEnv  # noqa: E402

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[2]
E, R = (OBSERVATION.index(k) for k in ("pitch_error_deg", "pitch_error_rate_dps"))


def pid_policy(env: PullUpEnv):
    """The paper's pitch PID with the shipped gains, as a policy of the observation."""
    gains = load_gains(None)
    pid = law_named(gains.law).pitch_loop(gains, env.study)
    limit = env.study.servo.elevon_limit_deg
    signals = law_named(gains.law).signals

    def policy(obs):
        sensed = sensed_of(obs, OBSERVATION, signals)
        return np.array([pid.update(float(obs[E]), float(obs[R]), sensed) / limit])

    return policy


def episode(env: PullUpEnv, policy, **reset):
    obs, info = env.reset(**reset)
    total, steps = 0.0, 0
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        total, steps = total + reward, steps + 1
        if terminated or truncated:
            return total, steps, info


def test_gymnasium_checks_the_environment() -> None:
    env = gymnasium.make(f"harness.gym:{ENV_ID}")
    check_env(env.unwrapped)  # raises on any breach of the API
    check_env(PullUpEnv(from_release=True, throttle=True))


def test_the_scripted_pid_reproduces_the_drop_loops_nominal_drop() -> None:
    env = PullUpEnv(nominal=True, record=True)
    _, steps, info = episode(env, pid_policy(env), seed=0)
    gains = load_gains(None)
    ref = DropSimulator(env.study).run(gains, DropSetup(stop_when_decided=True), record=True)
    assert info["success"] and ref.success
    for key, value in ref.summary().items():
        if isinstance(value, float):
            assert info["metrics"][key] == pytest.approx(value, abs=1e-9), key
    a, b = env.result.timeseries, ref.timeseries
    assert a.shape == b.shape
    np.testing.assert_allclose(a.to_numpy(), b.to_numpy(), rtol=0.0, atol=1e-9)  # NaN = NaN
    stage3 = round((ref.metrics.stage_times_s[3] + 0.5) / env.dt)  # hang 0.5 s before release
    assert steps == pytest.approx(ref.steps - stage3, abs=1)  # the agent's steps: from stage 3


def test_a_reset_draws_the_monte_carlo_sample_the_command_flies() -> None:
    env = PullUpEnv(stop_when_decided=False)
    _, _, info = episode(env, pid_policy(env), options={"mc_seed": 7, "mc_index": 3})
    drop = api.fly(mc_seed=7, mc_index=3)
    for key in ("az_max_mps2", "vi_max_mps", "hd_max_m", "alpha_max_deg"):
        assert info["metrics"][key] == pytest.approx(drop.metrics[key], abs=1e-9)
    env.reset(seed=11)
    first = env.sample
    env.reset(seed=11)
    assert env.sample == first
    env.reset(seed=12)
    assert env.sample != first


def test_a_dive_fails_by_the_drops_rules_and_scores_below_the_pid() -> None:
    env = PullUpEnv(nominal=True)
    pid_return, _, pid_info = episode(env, pid_policy(env), seed=0)
    dive_return, _, info = episode(env, lambda obs: np.array([1.0]), seed=0)  # full nose-down
    assert pid_info["success"] and not info["success"]
    assert info["reason"] and dive_return < 0.0 < pid_return
    _, _, info = episode(env, lambda obs: np.array([np.nan]), seed=0)
    assert info["reason"].startswith("diverged")


def test_the_agent_from_release_sees_stage_1_and_commands_the_throttle() -> None:
    env = PullUpEnv(nominal=True, from_release=True, throttle=True)
    obs, info = env.reset(seed=0)
    assert info["stage"] == 1 and obs[OBSERVATION.index("stage")] == 1.0
    assert env.action_space.shape == (2,)
    assert env.source.commands(np.array([0.5, 0.0]))[::2] == (
        0.5 * env.study.servo.elevon_limit_deg, 0.5,
    )  # fmt: skip


def test_the_entry_point_registers_the_environment() -> None:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    target = project["project"]["entry-points"]["gymnasium.envs"]["pullup_jsb"]
    module, function = target.split(":")
    register = getattr(importlib.import_module(module), function)
    gymnasium.registry.pop(ENV_ID, None)
    register()
    assert gymnasium.spec(ENV_ID).entry_point == "harness.gym.env:PullUpEnv"
