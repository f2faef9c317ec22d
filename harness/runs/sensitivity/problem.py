"""The sensitivity problem: the Monte Carlo's parameters (paper §4.2; harness/runs/samples.py
draws them) with the ranges of the study's `[monte_carlo]` table, a calibration's factors with
their 95 % intervals in place of the study's ±20 %, and the drop each row of a sample flies.

A parameter is a quantity of the Monte Carlo's `Sample` in its own unit:

| parameter | range (study key) | unit |
|---|---|---|
| `aero_scale`, `mass_inertia_scale`, `thrust_scale`, `deadzone_scale` | 1 + `factor` | – |
| `release_theta_deg` | `release.theta_deg` · (1 + `factor`) | deg |
| `wind_mps` | `wind_mps` | m/s |
| `wind_from` | [0, 1]: from ahead below `headwind_probability` | quantile |
| `turbulence_mps` | `turbulence_mps` (Dryden reference wind at 6 m) | m/s |
| `turbulence_start_s` | `turbulence_start_s` (after release) | s |
| `jsbsim_seed` | [0, 1): JSBSim's seed = ⌊u · 2^30⌋ (sensor noise, turbulence) | quantile |
| `factor_<name>` | a calibration factor's 95 % interval (`--calibration`) | – |

A quantity switched off in `[perturbation]`, or with an empty range, is not a parameter; it
keeps its value. The two quantiles make the Monte Carlo's discrete draws (the wind's direction,
the random seed) continuous inputs whose uniform distribution gives exactly its draws, so the
indices share out the whole variance of the Monte Carlo: the seed's share is that of the noise
and turbulence realisation.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

from harness.common.errors import UserError
from harness.config.study import Study
from harness.model.factors import FACTORS
from harness.model.jsbsim_adapter import SensorNoise
from harness.runs.samples import FactorDraw, Sample

SEED_RANGE = 2**30  # JSBSim seeds drawn by the Monte Carlo: 0 .. 2^30 - 1
FACTOR_PREFIX = "factor_"  # a calibration factor's parameter, as in monte-carlo's samples.csv
Z95 = 1.959963984540054  # two-sided 95 % normal quantile
SCALES = ("aero", "mass_inertia", "thrust", "deadzone")
"""The `[perturbation]` quantities scaled by 1 + factor (parameter `<name>_scale`)."""


class SensitivityError(UserError):
    """A sensitivity request that cannot be carried out; the message names the problem."""


@dataclass(frozen=True)
class Parameter:
    """One input: its name (a `Sample` field), its range [lo, hi] in `unit`, and where the
    range comes from."""

    name: str
    lo: float
    hi: float
    unit: str
    source: str

    def __post_init__(self) -> None:
        if not (math.isfinite(self.lo) and math.isfinite(self.hi)) or self.lo >= self.hi:
            raise SensitivityError(
                f"the range of {self.name} must be [low, high] with low < high, not "
                f"[{self.lo:g}, {self.hi:g}] ({self.source})"
            )


@dataclass(frozen=True)
class Problem:
    """The parameters of an analysis, in order (the columns of a sample)."""

    parameters: tuple[Parameter, ...]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.parameters)

    def salib(self) -> dict[str, object]:
        """The problem as SALib describes one."""
        return {
            "num_vars": len(self.parameters),
            "names": list(self.names),
            "bounds": [[p.lo, p.hi] for p in self.parameters],
        }

    def chosen(self, picks: Sequence[str]) -> Problem:
        """The parameters `picks` (`NAME` or `NAME=LOW:HIGH`, a range of the user's own) in the
        order given; all of them when `picks` is empty."""
        if not picks:
            return self
        known = {p.name: p for p in self.parameters}
        chosen: list[Parameter] = []
        for pick in picks:
            name, _, given = pick.partition("=")
            name = name.strip()
            if name not in known:
                raise SensitivityError(
                    f"unknown parameter {name!r}; the parameters are {', '.join(known)}"
                )
            if name in (p.name for p in chosen):
                raise SensitivityError(f"parameter {name} is named twice")
            chosen.append(_with_range(known[name], given) if given else known[name])
        return Problem(tuple(chosen))


def _with_range(parameter: Parameter, text: str) -> Parameter:
    """`parameter` with the range `LOW:HIGH` given on the command line."""
    low, sep, high = text.partition(":")
    try:
        lo, hi = float(low), float(high)
    except ValueError:
        lo = hi = math.nan
    if not sep or math.isnan(lo) or math.isnan(hi):
        raise SensitivityError(
            f"--param {parameter.name}={text}: a range is written LOW:HIGH, e.g. "
            f"{parameter.name}={parameter.lo:g}:{parameter.hi:g}"
        )
    return replace(parameter, lo=lo, hi=hi, source="--param")


# -- the drop problem -------------------------------------------------------------------------


def drop_problem(study: Study, factors: FactorDraw | None = None) -> Problem:
    """The Monte Carlo's parameters with the study's ranges and, with a calibration's
    `factors` (`pullup-jsb calibrate`), each identifiable factor `factor_<name>` over its 95 %
    interval (value ± 1.96 sd, within its bounds) instead of the ±20 % aerodynamic scale (and
    the thrust scale when the thrust is calibrated), as `monte-carlo --calibration` replaces
    them. The factors are taken as independent (Sobol's indices need independent inputs; the
    Monte Carlo draws them with the calibration's correlations)."""
    mc, on = study.monte_carlo, study.perturbation
    params: list[Parameter] = []
    lo, hi = mc.factor
    for name in SCALES:
        if lo < hi and getattr(on, name) and name not in _calibrated(factors):
            params.append(Parameter(f"{name}_scale", 1 + lo, 1 + hi, "", "monte_carlo.factor"))
    theta = study.release.theta_deg
    if on.release_theta and lo < hi:
        ends = sorted((theta * (1 + lo), theta * (1 + hi)))
        if ends[0] < ends[1]:
            params.append(Parameter("release_theta_deg", *ends, "deg", "monte_carlo.factor"))
    ranged = (
        ("wind_mps", mc.wind_mps, "m/s", "monte_carlo.wind_mps"),
        ("wind_from", (0.0, 1.0), "quantile", "monte_carlo.headwind_probability"),
        ("turbulence_mps", mc.turbulence_mps, "m/s", "monte_carlo.turbulence_mps"),
        ("turbulence_start_s", mc.turbulence_start_s, "s", "monte_carlo.turbulence_start_s"),
        ("jsbsim_seed", (0.0, 1.0), "quantile", "JSBSim's random seed"),
    )
    direction_drawn = 0.0 < mc.headwind_probability < 1.0 and mc.wind_mps[1] > 0.0
    for name, (a, b), unit, source in ranged:
        if a < b and (name != "wind_from" or direction_drawn):
            params.append(Parameter(name, float(a), float(b), unit, source))
    return Problem((*params, *factor_parameters(factors)))


def factor_parameters(factors: FactorDraw | None) -> tuple[Parameter, ...]:
    """The calibration's factors over their 95 % intervals; SensitivityError for a name that
    is not a factor of the aircraft interface (harness/model/factors.py)."""
    if factors is None:
        return ()
    known = [f.name for f in FACTORS]
    params = []
    for k, name in enumerate(factors.names):
        if name not in known:
            raise SensitivityError(
                f"the calibration's factor {name!r} is not a calibration factor of the aircraft "
                f"interface ({', '.join(known)})"
            )
        half = Z95 * math.sqrt(factors.cov[k][k])
        mean = factors.mean[k]
        lo, hi = max(factors.lo[k], mean - half), min(factors.hi[k], mean + half)
        params.append(Parameter(f"{FACTOR_PREFIX}{name}", lo, hi, "", "calibration 95 % interval"))
    return tuple(params)


def _calibrated(factors: FactorDraw | None) -> set[str]:
    """The scales a calibration replaces: the aerodynamic one, and the thrust's when fitted."""
    if factors is None:
        return set()
    return {"aero", "thrust"} if factors.replaces_thrust else {"aero"}


def held_values(study: Study, factors: FactorDraw | None = None) -> dict[str, float]:
    """The value of every quantity when it is not a parameter: a calibrated factor's value;
    the one value of an empty range; else the nominal drop's (scale 1, the study's release
    pitch, calm air, seed 0)."""
    mc, on = study.monte_carlo, study.perturbation
    lo, hi = mc.factor
    fixed = 1.0 + lo if lo == hi else 1.0  # an empty ±factor range perturbs by its one value
    replaced = _calibrated(factors)
    held = {
        f"{name}_scale": fixed if getattr(on, name) and name not in replaced else 1.0
        for name in SCALES
    }
    if factors is not None:
        held |= {f"{FACTOR_PREFIX}{n}": v for n, v in zip(factors.names, factors.mean)}
    held["release_theta_deg"] = study.release.theta_deg * (fixed if on.release_theta else 1.0)
    for name in ("wind_mps", "turbulence_mps"):
        a, b = getattr(mc, name)
        held[name] = a if a == b else 0.0
    held["turbulence_start_s"] = mc.turbulence_start_s[0]
    held["wind_from"] = 0.0 if mc.headwind_probability > 0.0 else 1.0
    held["jsbsim_seed"] = 0.0
    return held


def row_sample(study: Study, noise: SensorNoise, values: dict[str, float], index: int) -> Sample:
    """The Monte Carlo sample of one row: `values` holds every quantity (parameters and held
    values, see the module docstring); the noise σ is the run's."""
    seed = min(int(values["jsbsim_seed"] * SEED_RANGE), SEED_RANGE - 1)
    head = values["wind_from"] < study.monte_carlo.headwind_probability
    return Sample(
        index=index,
        aero_scale=values["aero_scale"],
        mass_inertia_scale=values["mass_inertia_scale"],
        thrust_scale=values["thrust_scale"],
        deadzone_scale=values["deadzone_scale"],
        release_theta_deg=values["release_theta_deg"],
        wind_mps=values["wind_mps"],
        wind_from="head" if head else "tail",
        turbulence_mps=values["turbulence_mps"],
        turbulence_start_s=values["turbulence_start_s"],
        noise_theta_deg=noise.theta_deg,
        noise_q_dps=noise.q_dps,
        noise_ias_mps=noise.ias_mps,
        jsbsim_seed=seed,
        factors=tuple(
            (name.removeprefix(FACTOR_PREFIX), value)
            for name, value in values.items()
            if name.startswith(FACTOR_PREFIX)
        ),
    )
