"""Benchmark of the Gymnasium environment's step against the drop loop's own step, side by side.

The flight is the nominal drop with the shipped gains. The drop loop (`DropSimulator.run`, the
paper's PID as its command source) is timed per JSBSim step over the whole drop. The
environment flies the same drop: the PID's elevator commands are recorded once through the
environment (a scripted policy), then replayed as precomputed actions, so that the timed
episode holds the environment's own work (the generator hand-off, the observation vector, the
reward, the info) and not the policy's; it ends in the same final state (checked). Its cost is
given per env step (`step` calls only) and per JSBSim step of the whole episode (reset and the
stages 1-2 flown inside it included), for the bare environment and through `gymnasium.make`
(with its order-enforcing and passive-checker wrappers). Each repeat times all of them back to
back in alternating order: this machine is shared, so the ratios are taken within each repeat
and the median is printed with the range.

    python scripts/bench_env.py [--repeats 7]
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium
import numpy as np

from harness.flight.agent import sensed_of
from harness.flight.laws import law_named, load_gains
from harness.flight.simulation import DropSetup, DropSimulator
from harness.gym import ENV_ID
from harness.gym.env import PullUpEnv


def recorded_actions(env: PullUpEnv) -> list[np.ndarray]:
    """The PID's actions on the nominal drop, flown once through the environment."""
    gains = load_gains(None)
    pid = law_named(gains.law).pitch_loop(gains, env.study)
    limit = env.study.servo.elevon_limit_deg
    names = env.observation_names
    e, r = (names.index(k) for k in ("pitch_error_deg", "pitch_error_rate_dps"))
    signals = law_named(gains.law).signals
    obs, _ = env.reset(seed=0)
    actions = []
    while True:
        sensed = sensed_of(obs, env.observation_names, signals)
        actions.append(np.array([pid.update(float(obs[e]), float(obs[r]), sensed) / limit]))
        obs, _, terminated, truncated, _ = env.step(actions[-1])
        if terminated or truncated:
            return actions


def time_loop(sim: DropSimulator, setup: DropSetup) -> tuple[float, int, float]:
    gains = load_gains(None)
    started = time.process_time()
    result = sim.run(gains, setup)
    return time.process_time() - started, result.steps, result.metrics.hd_max_m


def time_env(env, actions: list[np.ndarray]) -> tuple[float, float, float]:
    """(whole episode s, step calls s, H_d m) of the replayed actions."""
    started = time.process_time()
    env.reset(seed=0)
    stepping = time.process_time()
    info: dict = {}
    for action in actions:
        _, _, terminated, _, info = env.step(action)
    ended = time.process_time()
    assert terminated, "the replayed actions did not end the drop"
    return ended - started, ended - stepping, info["metrics"]["hd_max_m"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    bare = PullUpEnv(nominal=True)
    made = gymnasium.make(f"harness.gym:{ENV_ID}", nominal=True)
    sim = DropSimulator(bare.study)
    setup = DropSetup(stop_when_decided=True)
    actions = recorded_actions(bare)
    n_env = len(actions)
    rows = {"loop": [], "env step": [], "env episode": [], "make step": [], "make episode": []}
    ratios = {k: [] for k in rows if k != "loop"}
    for k in range(args.repeats):
        order = ("loop", "env", "make") if k % 2 == 0 else ("make", "env", "loop")
        got = {}
        for what in order:
            if what == "loop":
                wall, steps, _ = time_loop(sim, setup)
                got["loop"] = wall / steps
            else:
                wall, stepping, _ = time_env(bare if what == "env" else made, actions)
                got[f"{what} step"] = stepping / n_env
                got[f"{what} episode"] = wall / steps
        for key, value in got.items():
            rows[key].append(value)
            if key != "loop":
                ratios[key].append(value / got["loop"])
    _, steps, hd_loop = time_loop(sim, setup)
    _, _, hd_env = time_env(bare, actions)
    assert hd_env == hd_loop, "the environment's drop is not the loop's"
    print(f"nominal drop: {steps} JSBSim steps, {n_env} of them env steps (from stage 3); "
          f"{args.repeats} repeats, best time, ratio median [min, max]")  # fmt: skip
    print(f"{'':<22}{'µs/step':>9}{'× loop':>10}   range")
    print(f"{'drop loop (PID)':<22}{min(rows['loop']) * 1e6:>9.2f}{1.0:>10.2f}")
    labels = {"env step": "env.step", "env episode": "env episode / step",
              "make step": "make() env.step", "make episode": "make() episode / step"}  # fmt: skip
    for key, label in labels.items():
        r = ratios[key]
        print(f"{label:<22}{min(rows[key]) * 1e6:>9.2f}{statistics.median(r):>10.2f}   "
              f"[{min(r):.2f}, {max(r):.2f}]")  # fmt: skip


if __name__ == "__main__":
    main()
