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
from pathlib import Path

from harness.common.errors import UserError
from harness.common.files import parse_json, read_user_file
from harness.config.study import Study
from harness.model.jsbsim_adapter import SensorNoise
from harness.runs.samples import Sample

SEED_RANGE = 2**30  # JSBSim seeds drawn by the Monte Carlo: 0 .. 2^30 - 1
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


# -- the calibration's factors ----------------------------------------------------------------


@dataclass(frozen=True)
class CalibratedFactor:
    """A factor of `pullup-jsb calibrate`'s calibration.json: its value and 95 % interval
    (multipliers, 1 = the aircraft as generated) and whether the fit identified it."""

    name: str
    value: float
    ci95: tuple[float, float]
    identifiable: bool


def read_calibration(path: Path) -> tuple[CalibratedFactor, ...]:
    """The factors of a calibration.json (`{"factors": {name: {"value", "ci95": [lo, hi],
    "identifiable"}}, ...}`), checked; SensitivityError naming the first problem."""
    what = f"calibration {path}"
    data = parse_json(read_user_file(path, "calibration", SensitivityError), what, SensitivityError)
    factors = data.get("factors") if isinstance(data, dict) else None
    if not isinstance(factors, dict) or not factors:
        raise SensitivityError(f'{what} has no "factors" table')
    return tuple(_factor(name, entry, what) for name, entry in factors.items())


def _factor(name: str, entry: object, what: str) -> CalibratedFactor:
    where = f"{what}: factor {name}"
    if not isinstance(entry, dict) or not {"value", "ci95", "identifiable"} <= set(entry):
        raise SensitivityError(f"{where} needs value, ci95 and identifiable")
    ci, value, identifiable = entry["ci95"], entry["value"], entry["identifiable"]
    if not isinstance(identifiable, bool):
        raise SensitivityError(f"{where}: identifiable must be true or false")
    if not identifiable:  # no trusted interval: the study's range stays
        return CalibratedFactor(name, math.nan, (math.nan, math.nan), False)
    numbers = [ci[0], ci[1], value] if isinstance(ci, list) and len(ci) == 2 else []
    if not numbers or not all(_is_number(v) for v in numbers):
        raise SensitivityError(f"{where}: value and ci95 = [low, high] must be numbers")
    lo, hi = float(ci[0]), float(ci[1])
    if not 0.0 < lo < hi:
        raise SensitivityError(f"{where}: ci95 = [{lo:g}, {hi:g}] must have 0 < low < high")
    return CalibratedFactor(name, float(value), (lo, hi), True)


def _is_number(value: object) -> bool:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    return ok and math.isfinite(value)


# -- the drop problem -------------------------------------------------------------------------


def drop_problem(study: Study, calibration: Sequence[CalibratedFactor] = ()) -> Problem:
    """The Monte Carlo's parameters with the study's ranges; an identifiable calibration
    factor replaces the ±`factor` range of its quantity by its 95 % interval. A factor the
    model does not offer is SensitivityError."""
    mc, on = study.monte_carlo, study.perturbation
    calibrated = {f.name: f for f in calibration}
    unknown = sorted(set(calibrated) - set(SCALES))
    if unknown:
        raise SensitivityError(
            f"the calibration's factor {unknown[0]!r} is not one the model offers "
            f"({', '.join(SCALES)})"
        )
    params: list[Parameter] = []
    lo, hi = mc.factor
    for name in SCALES:
        factor = calibrated.get(name)
        if factor is not None and factor.identifiable:
            params.append(Parameter(f"{name}_scale", *factor.ci95, "", "calibration ci95"))
        elif getattr(on, name) and lo < hi:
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
    return Problem(tuple(params))


def held_values(study: Study, calibration: Sequence[CalibratedFactor] = ()) -> dict[str, float]:
    """The value of every quantity when it is not a parameter: a calibrated factor's value;
    the one value of an empty range; else the nominal drop's (scale 1, the study's release
    pitch, calm air, seed 0)."""
    mc, on = study.monte_carlo, study.perturbation
    lo, hi = mc.factor
    fixed = 1.0 + lo if lo == hi else 1.0  # an empty ±factor range perturbs by its one value
    held = {f"{name}_scale": fixed if getattr(on, name) else 1.0 for name in SCALES}
    held |= {f"{f.name}_scale": f.value for f in calibration if f.identifiable}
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
    )
