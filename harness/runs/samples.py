"""The Monte Carlo samples of paper §4.2 (docs/monte-carlo.md): what each run draws, and the
sensor noise of each mode. A module of its own, without the farm, the tables and the figures of
`harness.runs.monte_carlo`, so that `run-drop --mc-seed/--mc-index` re-flies one sample without
loading them.

Each sample draws, independently and uniformly within the study's `[monte_carlo]` ranges: one
perturbation factor per quantity of `[perturbation]` (aerodynamics, mass and inertia, thrust,
servo dead zone, release pitch; scale 1 + factor), the steady wind speed and whether it blows
from ahead (probability `headwind_probability`) or behind the release heading, the Dryden
reference wind at 6 m and the time after release at which the turbulence starts, and JSBSim's
random seed (sensor noise and turbulence draws). Sample i is a pure function of (study, seed,
i) — and of the gains in the `snr-measured` noise mode — through
`numpy.random.default_rng([seed, i])`, so it does not depend on the number of samples, the
worker count or the order in which the workers fly them.

Sensor noise (zero-mean Gaussian, white at the 200 Hz controller rate, added by the JSBSim
sensor channels of `Systems/sensors.xml`) acts on the controller's θ, q and V_I inputs:
- `awgn` (default): the paper's SNR read as MATLAB's `awgn(x, snr)` reads it (signal power
  0 dBW): σ = 10^(-SNR/20) in the signal's own unit; at 1 dB σ = 0.891° on θ, 0.891 °/s on q,
  0.891 m/s on V_I.
- `snr-measured`: `awgn(x, snr, 'measured')`: σ of a channel = RMS of that channel's true signal
  over the nominal drop (release to end, same gains) / 10^(SNR/20); at 1 dB σ ≈ 0.89 RMS.
- `mems`: realistic MEMS sensor levels in physical units (`[monte_carlo.mems]`).
- `off`: no noise.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from harness.common.errors import UserError, check_seed
from harness.common.files import parse_json, read_user_file
from harness.common.limits import MAX_MONTE_CARLO_RUNS, limit_text
from harness.config.gains import PitchGains
from harness.config.noise_mode import NoiseMode
from harness.config.study import RobustConfig, Study
from harness.flight.simulation import DropSetup, DropSimulator
from harness.model.jsbsim_adapter import Scales, SensorNoise

NOISE_CHANNELS = ("theta_deg", "q_dps", "ias_mps")
"""The controller inputs that carry noise (θ deg, q deg/s, V_I m/s)."""


class MonteCarloError(UserError):
    """A Monte Carlo request that cannot be carried out (bad seed, index or count)."""


@dataclass(frozen=True)
class SampleRef:
    """Names one sample: the Monte Carlo seed, its index and the noise mode."""

    seed: int
    index: int
    noise: NoiseMode = NoiseMode.awgn


@dataclass(frozen=True)
class Sample:
    """One draw. Scales are dimensionless multipliers (1 = nominal), release pitch in deg,
    wind and turbulence reference wind in m/s, turbulence start in s after release, noise σ in
    deg, deg/s and m/s; `jsbsim_seed` seeds JSBSim's noise and turbulence."""

    index: int
    aero_scale: float
    mass_inertia_scale: float
    thrust_scale: float
    deadzone_scale: float
    release_theta_deg: float
    wind_mps: float
    wind_from: str
    turbulence_mps: float
    turbulence_start_s: float
    noise_theta_deg: float
    noise_q_dps: float
    noise_ias_mps: float
    jsbsim_seed: int
    factors: tuple[tuple[str, float], ...] = ()  # calibration factors drawn (`FactorDraw`)

    def row(self) -> dict[str, object]:
        """The sample's samples.csv columns: every draw, the calibration factors (if any) as
        `factor_<name>` columns."""
        row = asdict(self)
        del row["factors"]
        return row | {f"factor_{name}": value for name, value in self.factors}

    def setup(self, study: Study) -> DropSetup:
        """The drop this sample flies (the study's release otherwise)."""
        scales = Scales(
            aero=self.aero_scale,
            mass_inertia=self.mass_inertia_scale,
            thrust=self.thrust_scale,
            deadzone_deg=study.servo.deadzone_deg * self.deadzone_scale,
            factors=self.factors,
        )
        noise = SensorNoise(
            theta_deg=self.noise_theta_deg, q_dps=self.noise_q_dps, ias_mps=self.noise_ias_mps
        )
        return DropSetup(
            scales=scales,
            release_theta_deg=self.release_theta_deg,
            wind_speed_mps=self.wind_mps,
            wind_from=self.wind_from,
            turbulence_mps=self.turbulence_mps,
            turbulence_start_s=self.turbulence_start_s,
            noise=noise,
            seed=self.jsbsim_seed,
            stop_when_decided=False,  # complete metrics: Table 9 reports every run's extremes
        )


@dataclass(frozen=True)
class FactorDraw:
    """The calibration factors a Monte Carlo draws instead of the paper's ±20 % on the
    aerodynamics (`monte-carlo --calibration`, docs/calibration.md): a normal distribution of
    the identifiable factors with the calibration's values as mean and its covariance (95 %
    intervals and correlations), each draw clipped to the factor's bounds. `replaces_thrust`:
    the thrust is among them, so the ±20 % thrust scale is off too."""

    names: tuple[str, ...]
    mean: tuple[float, ...]
    cov: tuple[tuple[float, ...], ...]
    lo: tuple[float, ...]
    hi: tuple[float, ...]

    @property
    def replaces_thrust(self) -> bool:
        return bool({"thrust", "windmill_drag"} & set(self.names))

    def draw(self, rng: np.random.Generator) -> tuple[tuple[str, float], ...]:
        x = rng.multivariate_normal(self.mean, self.cov, method="cholesky")
        x = np.clip(x, self.lo, self.hi)
        return tuple((n, float(v)) for n, v in zip(self.names, x, strict=True))


def load_factor_draw(path: Path) -> FactorDraw:
    """The `FactorDraw` of a calibration.json (`pullup-jsb calibrate`): its identifiable
    factors, sd from `sd`, correlations from `correlation`; MonteCarloError naming the file
    when it is not one."""
    text = read_user_file(Path(path), "calibration file", MonteCarloError)
    data = parse_json(text, f"calibration file {path}", MonteCarloError)
    try:
        factors = {n: f for n, f in data["factors"].items() if f["identifiable"]}  # with an sd
        order = list(data["correlation"]["factors"])
        matrix = data["correlation"]["matrix"]
        names = tuple(n for n in order if n in factors)
        sd = np.array([float(factors[n]["sd"]) for n in names])
        idx = [order.index(n) for n in names]
        corr = np.array([[float(matrix[i][j]) for j in idx] for i in idx])
        bounds = [factors[n]["bounds"] for n in names]
    except (AttributeError, KeyError, TypeError, ValueError, IndexError):
        raise MonteCarloError(
            f"calibration file {path} is not a calibration.json of "
            "pullup-jsb calibrate (factors, sd, correlation)"
        ) from None
    if not names:
        raise MonteCarloError(f"calibration file {path} has no identifiable factor to draw")
    cov = corr * np.outer(sd, sd)
    return FactorDraw(names, tuple(float(factors[n]["value"]) for n in names),
                      tuple(map(tuple, cov.tolist())), tuple(float(b[0]) for b in bounds),
                      tuple(float(b[1]) for b in bounds))  # fmt: skip


def draw_sample(
    study: Study, noise: SensorNoise, seed: int, index: int, factors: FactorDraw | None = None
) -> Sample:
    """Sample `index` of Monte Carlo `seed`: a pure function of (study, noise, seed, index,
    factors).

    The five factors are always drawn, in a fixed order, so that switching a quantity off in
    `[perturbation]` (scale 1) leaves every other draw unchanged; calibration `factors` are
    drawn from a stream of their own ([seed, index, 1]) and replace the aerodynamic scale (and
    the thrust scale when they include the thrust): every other draw is the same."""
    check_seed(seed, "the Monte Carlo seed")
    if index < 0:
        raise MonteCarloError(f"the sample index must be >= 0, not {index}")
    mc, on = study.monte_carlo, study.perturbation
    rng = np.random.default_rng([seed, index])
    aero, mass, thrust, deadzone, theta = (float(f) for f in rng.uniform(*mc.factor, size=5))
    wind = rng.uniform(*mc.wind_mps)
    from_ahead = rng.random() < mc.headwind_probability
    turbulence = rng.uniform(*mc.turbulence_mps)
    turbulence_start = rng.uniform(*mc.turbulence_start_s)
    jsbsim_seed = int(rng.integers(0, 2**30))
    drawn = factors.draw(np.random.default_rng([seed, index, 1])) if factors else ()
    return Sample(
        index=index,
        aero_scale=1.0 + aero if on.aero and not factors else 1.0,
        mass_inertia_scale=1.0 + mass if on.mass_inertia else 1.0,
        thrust_scale=1.0 + thrust
        if on.thrust and not (factors and factors.replaces_thrust)
        else 1.0,
        deadzone_scale=1.0 + deadzone if on.deadzone else 1.0,
        release_theta_deg=study.release.theta_deg * (1.0 + theta if on.release_theta else 1.0),
        wind_mps=float(wind),
        wind_from="head" if from_ahead else "tail",
        turbulence_mps=float(turbulence),
        turbulence_start_s=float(turbulence_start),
        noise_theta_deg=noise.theta_deg,
        noise_q_dps=noise.q_dps,
        noise_ias_mps=noise.ias_mps,
        jsbsim_seed=jsbsim_seed,
        factors=drawn,
    )


def nominal_rms(study: Study, gains: PitchGains) -> dict[str, float]:
    """RMS of each noisy channel's true signal over the calm, noiseless nominal drop, from
    release to its end (θ deg, q deg/s, V_I m/s)."""
    frame = DropSimulator(study).run(gains, DropSetup(), record=True).timeseries
    assert frame is not None
    after = frame[frame["t_s"] >= 0.0]
    return {c: float(np.sqrt(np.mean(after[c].to_numpy() ** 2))) for c in NOISE_CHANNELS}


def noise_levels(study: Study, gains: PitchGains | None, mode: NoiseMode) -> SensorNoise:
    """The sensor noise σ of a noise mode (see the module docstring); only `snr-measured`
    needs the gains."""
    if mode == NoiseMode.off:
        return SensorNoise()
    if mode == NoiseMode.mems:
        mems = study.monte_carlo.mems
        return SensorNoise(theta_deg=mems.theta_deg, q_dps=mems.q_dps, ias_mps=mems.ias_mps)
    ratio = 10.0 ** (study.monte_carlo.snr_db / 20.0)  # amplitude ratio of the SNR in dB
    if mode == NoiseMode.awgn:  # signal power 0 dBW: unit RMS in the signal's own unit
        return SensorNoise(**{c: 1.0 / ratio for c in NOISE_CHANNELS})
    if gains is None:
        raise MonteCarloError("snr-measured noise depends on the gains; give them")
    return SensorNoise(**{c: rms / ratio for c, rms in nominal_rms(study, gains).items()})


def draw_samples(
    study: Study,
    gains: PitchGains | None,
    seed: int,
    count: int,
    mode: NoiseMode,
    factors: FactorDraw | None = None,
) -> list[Sample]:
    """Samples 0 .. count-1 of Monte Carlo `seed` (gains: see `noise_levels`; `factors`: see
    `draw_sample`)."""
    problem = limit_text("the number of runs", count, 1, MAX_MONTE_CARLO_RUNS)
    if problem:
        raise MonteCarloError(problem)
    check_seed(seed, "the Monte Carlo seed")
    noise = noise_levels(study, gains, mode)
    return [draw_sample(study, noise, seed, i, factors) for i in range(count)]


def scenario_setups(study: Study, robust: RobustConfig) -> list[DropSetup]:
    """The drops of robust tuning's scenarios: samples 0 .. scenarios-1 of Monte Carlo seed
    `scenario_seed` with the noise mode of `robust` (the same for every individual)."""
    samples = draw_samples(
        study, None, robust.scenario_seed, robust.scenarios, NoiseMode(robust.noise)
    )
    return [sample.setup(study) for sample in samples]


def sample_setup(study: Study, gains: PitchGains, ref: SampleRef) -> DropSetup:
    """The drop of one named sample, for re-flying it alone (`run-drop --mc-seed/--mc-index`)."""
    return draw_sample(study, noise_levels(study, gains, ref.noise), ref.seed, ref.index).setup(
        study
    )
