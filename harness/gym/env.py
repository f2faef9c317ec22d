"""`PullUpEnv`: one drop an episode, one simulation step (the study's dt, 5 ms) an env step.

The episode is the drop loop itself (`DropLoop.steps`, harness/flight/simulation.py) driven by
an `AgentSource` without a policy (harness/flight/agent.py): every step from the agent's stage
on, the loop yields and `step(action)` sends the commands back, so an episode flies exactly
the drop `DropSimulator.run` would fly with the same commands.

Reward (docs/gym.md): with the running maxima m = (a_z,max, V_I,max, H_d,max, α_max) and the
success limits L of Table 2 (40 m/s², 60 m/s, 200 m, 10°: the study's `[success]`), the margin
used is u = mean(m / L); each step pays −Δu (the growth of the worst-so-far of each criterion,
relative to its limit), and the last step adds +1 on success and −1 on failure. An episode's
return is therefore ±1 − u_end + u_start: a pull-up that passes with the most margin scores
highest, a failure always scores below any success.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any, ClassVar

import gymnasium
import numpy as np
from gymnasium import spaces

from harness.config.gains import PitchGains
from harness.config.noise_mode import NoiseMode
from harness.config.study import Study, load_study
from harness.flight.agent import OBSERVED_SIGNALS, AgentSource, observation_names
from harness.flight.laws import load_gains
from harness.flight.simulation import DropResult, DropSetup, DropSimulator, case_factor
from harness.runs.samples import draw_sample, noise_levels

SEED_RANGE = 2**30  # a reset's Monte Carlo seed is drawn in [0, 2^30)


class PullUpEnv(gymnasium.Env):
    """The air-drop pull-up (paper §2.2) as a Gymnasium environment.

    study: a study path or `Study` (None: the paper's); gains: only for the snr-measured noise
    mode (it measures the nominal drop flown with them; None: the shipped gains); noise: the
    Monte Carlo's sensor-noise mode (awgn, snr-measured, mems, off); nominal: every reset flies
    the calm nominal case instead of drawing a sample; from_release: the agent commands from
    the release instead of stage 3; throttle: the action's second component commands the
    throttle; stop_when_decided: the episode ends as soon as a Table 2 limit is reached (the
    drop's verdict is then known) instead of flying on to cruise; record: keep the time series
    (`result.timeseries` after the episode); signals: the extra sensed signals observed
    (harness/model/signals.py; default α, a_z, altitude), the names in `observation_names`.

    `reset(seed=..., options=...)` options: {"nominal": True}, {"case": "plus"} or
    {"mc_seed": S, "mc_index": I} (sample I of `monte-carlo --seed S`) override the draw.
    The stage is the observation's first component; the last step's `info` holds the drop's
    `reason`, `success`, `metrics` (the `run-drop --json` object) and stage; `result` is the
    last episode's `DropResult`.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": []}

    def __init__(
        self,
        study: str | Study | None = None,
        gains: str | PitchGains | None = None,
        noise: str = "awgn",
        nominal: bool = False,
        from_release: bool = False,
        throttle: bool = False,
        stop_when_decided: bool = True,
        record: bool = False,
        signals: tuple[str, ...] = OBSERVED_SIGNALS,
    ) -> None:
        self.study = study if isinstance(study, Study) else load_study(study)
        self.noise_mode = NoiseMode(noise)
        self._gains = gains if isinstance(gains, PitchGains) else load_gains(gains)
        self.nominal, self.from_release, self.throttle = nominal, from_release, throttle
        self.stop_when_decided, self.record = stop_when_decided, record
        self.simulator = DropSimulator(self.study)
        self.dt = self.study.simulation.dt_s
        s = self.study.success
        self._limits = (s.az_max_mps2, s.vi_max_mps, s.hd_max_m, s.alpha_max_deg)
        self.signals = tuple(signals)
        self.observation_names = observation_names(self.signals)
        n_obs = len(self.observation_names)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(n_obs,), dtype=np.float64)
        n_act = 2 if throttle else 1
        self.action_space = spaces.Box(-1.0, 1.0, shape=(n_act,), dtype=np.float64)
        self.result: DropResult | None = None
        self.sample = None  # the Monte Carlo sample of the last drawn reset
        self._noise = None
        self._steps = None

    # -- the episode --------------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self._close_episode()
        setup = self._setup(options or {})
        self.source = AgentSource(
            self.study, None, self.from_release, self.throttle, signals=self.signals
        )
        self.loop = self.simulator.start(self._gains, setup, self.source, 1 if self.record else 0)
        self.setup = setup
        self._steps = self.loop.steps()
        self.result = None
        maxima = self._advance(None)
        if maxima is None:  # the drop ended before the agent's stage (it fell or diverged)
            raise RuntimeError(f"the drop ended before the agent's first step: {self.result}")
        self._used = self._margin_used(maxima)
        return self.source.observation, {"stage": int(self.source.stage)}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._steps is None:
            raise RuntimeError("call reset() before step()")
        try:
            commands = self.source.commands(action)
        except ValueError:  # a NaN action: the drop diverges, as in the drop loop
            self._steps.close()
            self._end_diverged(ValueError("the agent's action is NaN"))
            return self._final_step()
        try:  # `_advance`, inline: the step's own cost is the benchmark's (scripts/bench_env.py)
            az, vi, hd, alpha = self._steps.send(commands)  # finite: the loop checked them
        except (StopIteration, ArithmeticError, ValueError) as exc:
            self._ended(exc)
            return self._final_step()
        laz, lvi, lhd, lalpha = self._limits
        used = 0.25 * (az / laz + vi / lvi + hd / lhd + alpha / lalpha)
        reward, self._used = self._used - used, used
        return self.source.observation, reward, False, False, {}

    def _advance(self, commands: tuple[float, float, float] | None):
        """Fly to the agent's next step; None when the drop ended (`result` set)."""
        try:
            return self._steps.send(commands)
        except (StopIteration, ArithmeticError, ValueError) as exc:
            self._ended(exc)
        return None

    def _ended(self, exc: Exception) -> None:
        """The drop's end: its result (StopIteration carries the loop's reason), or the failed
        result of numerical trouble in the loop, as `DropSimulator.run` makes it."""
        if isinstance(exc, StopIteration):
            self.result = self.simulator.finish(self.loop, exc.value)
        else:
            self.result = self.simulator.diverged(self.setup, exc)
        self._steps = None

    def _end_diverged(self, exc: Exception) -> None:
        self.result = self.simulator.diverged(self.setup, exc)
        self._steps = None

    def _final_step(self) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        result = self.result
        assert result is not None
        m = result.metrics
        used = self._margin_used((m.az_max_mps2, m.vi_max_mps, m.hd_max_m, m.alpha_max_deg))
        reward = self._used - used + (1.0 if result.success else -1.0)
        self._used = used
        info = {"stage": int(self.source.stage), "success": result.success,
                "reason": result.reason, "metrics": result.summary()}  # fmt: skip
        return self.source.observation, float(reward), True, False, info

    def _margin_used(self, maxima) -> float:
        """u = mean(m / L) over the four criteria (0 at the release)."""
        total = 0.0
        for value, limit in zip(maxima, self._limits):
            total += (value if math.isfinite(value) else limit) / limit
        return 0.25 * total

    def close(self) -> None:
        self._close_episode()

    def _close_episode(self) -> None:
        if self._steps is not None:
            self._steps.close()
            self._steps = None

    # -- the drop of a reset ------------------------------------------------------------------

    def _setup(self, options: dict[str, Any]) -> DropSetup:
        """The drop of a reset: the options' case or sample, else nominal or a drawn sample."""
        unknown = set(options) - {"nominal", "case", "mc_seed", "mc_index"}
        if unknown:
            raise ValueError(f"unknown reset option {sorted(unknown)[0]!r}")
        stop = self.stop_when_decided
        if options.get("nominal", self.nominal and not {"mc_seed", "case"} & set(options)):
            return DropSetup(stop_when_decided=stop)
        if "case" in options:
            factor = case_factor(self.study, options["case"])
            return DropSetup(factor=factor, stop_when_decided=stop)
        if "mc_seed" in options:
            seed, index = int(options["mc_seed"]), int(options.get("mc_index", 0))
        else:
            seed, index = int(self.np_random.integers(SEED_RANGE)), 0
        if self._noise is None:
            self._noise = noise_levels(self.study, self._gains, self.noise_mode)
        sample = draw_sample(self.study, self._noise, seed, index)
        self.sample = sample
        return replace(sample.setup(self.study), stop_when_decided=stop)
