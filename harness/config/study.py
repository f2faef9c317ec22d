"""The study file: every default of a study (the paper's numbers as docs/design.md §3 reads
them), loaded into frozen dataclasses.

A study is a TOML file (`data/studies/paper.toml` holds the paper's defaults). Loading validates
it completely: an unknown key, a missing key, a wrong type or an out-of-range value raises
`StudyError` with one sentence naming the key.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

from harness.common.errors import SEED_MAX, UserError
from harness.common.files import read_user_toml
from harness.common.paths import aircraft_dir, default_study_path
from harness.config.noise_mode import NoiseMode

MIN_HANG_S = 0.25  # s: the idling motor needs this long to spin the propeller up on the tether
OBJECTIVE_NAMES = ("rp", "az_max_mps2", "vi_max_mps", "hd_max_m", "alpha_max_deg")
T = TypeVar("T")


class StudyError(UserError):
    """A study file that cannot be used; the message names the file and the key."""


def table_field(
    lo: float | None = None,
    hi: float | None = None,
    *,
    open_lo: bool = False,
    choices: tuple[str, ...] = (),
    even: bool = False,
    length: int | None = None,
    distinct: bool = False,
    convert: Callable[[object, str], object] | None = None,
    internal: bool = False,
) -> Any:
    """A dataclass field read from a TOML table by `table_of`: a number in [lo, hi] (left-open
    with `open_lo`; an `even` integer), a word of `choices`; an array of exactly `length` items
    or of `distinct` ones, each item checked so; `convert(value, key)` reads the value instead;
    an `internal` field is not read from the file (it defaults to "")."""
    meta = {"range": (lo, hi, open_lo), "choices": choices, "even": even, "length": length,
            "distinct": distinct, "convert": convert}  # fmt: skip
    if internal:
        return field(default="", metadata={"internal": True})
    return field(metadata=meta)


def _choice(*values: str) -> Any:
    """Field metadata: the words a text value may take."""
    return table_field(choices=values)


def gene_bounds(unit: str):
    """Field metadata of a control law's gene: its [min, max] in the study (min < max), and
    the gene's unit (harness/flight/laws/)."""
    return field(metadata={"gene": unit})


@dataclass(frozen=True)
class AircraftConfig:
    """[aircraft]: the JSBSim aircraft folder under aircraft/."""

    name: str


@dataclass(frozen=True)
class SimulationConfig:
    """[simulation]: step, time limit, end of run, ground, divergence, early stop."""

    dt_s: float = table_field(0.0, 0.05, open_lo=True)
    time_limit_s: float = table_field(1.0, 600.0)
    cruise_hold_s: float = table_field(0.0, 60.0)
    ground_alt_m: float = table_field(-500.0, 10000.0)
    max_rate_dps: float = table_field(0.0, 1e5, open_lo=True)
    stop_when_decided: bool


@dataclass(frozen=True)
class ReleaseConfig:
    """[release]: the nominal release state (paper §2.2) and the tethered hang."""

    altitude_m: float = table_field(1.0, 20000.0)
    phi_deg: float = table_field(-180.0, 180.0)
    theta_deg: float = table_field(-180.0, 180.0)
    psi_deg: float = table_field(-360.0, 360.0)
    hang_time_s: float = table_field(MIN_HANG_S, 600.0)


@dataclass(frozen=True)
class StagesConfig:
    """[stages]: thresholds, commands and throttles of the four stages (paper §2.2, Fig. 3)."""

    standby_throttle: float = table_field(0.0, 1.0)
    release_ax_mps2: float = table_field(-9.8, 9.8)
    prep_q_cmd_dps: float = table_field(-200.0, 200.0)
    prep_p_cmd_dps: float = table_field(-200.0, 200.0)
    prep_throttle: float = table_field(0.0, 1.0)
    pullup_theta_deg: float = table_field(-90.0, 0.0)
    pullup_min_ias_mps: float = table_field(0.0, 100.0)
    pullup_any_theta_ias_mps: float = table_field(0.0, 100.0)
    pullup_throttle: float = table_field(0.0, 1.0)
    cruise_theta_deg: float = table_field(-90.0, 45.0)
    cruise_ias_mps: float = table_field(0.0, 100.0)


@dataclass(frozen=True)
class RateLoopConfig:
    """[rate_loop]: stage-2 pitch- and roll-rate P gains."""

    q_kp_deg_per_dps: float = table_field(0.0, 10.0)
    p_kp_deg_per_dps: float = table_field(0.0, 10.0)


@dataclass(frozen=True)
class PitchCommandConfig:
    """[pitch_command]: the period T of the half-cosine command (Eq. 12)."""

    period_s: float = table_field(0.1, 120.0)


@dataclass(frozen=True)
class RollHoldConfig:
    """[roll_hold]: the fixed-gain roll-angle PID (aileron deg per deg)."""

    kp: float = table_field(0.0, 100.0)
    ki: float = table_field(0.0, 100.0)
    kd: float = table_field(0.0, 100.0)


@dataclass(frozen=True)
class CruiseConfig:
    """[cruise]: stage 4's pitch command and airspeed-hold throttle gains."""

    theta_cmd_deg: float = table_field(-30.0, 45.0)
    ias_cmd_mps: float = table_field(0.0, 100.0)
    throttle_kp_per_mps: float = table_field(0.0, 10.0)
    throttle_ki_per_m: float = table_field(0.0, 10.0)


@dataclass(frozen=True)
class ServoConfig:
    """[servo]: nominal dead-zone width and elevon travel."""

    deadzone_deg: float = table_field(0.0, 30.0)
    elevon_limit_deg: float = table_field(0.0, 90.0, open_lo=True)


@dataclass(frozen=True)
class SuccessConfig:
    """[success]: the success limits of Table 2."""

    az_max_mps2: float = table_field(0.0, None, open_lo=True)
    vi_max_mps: float = table_field(0.0, None, open_lo=True)
    hd_max_m: float = table_field(0.0, None, open_lo=True)
    alpha_max_deg: float = table_field(0.0, 180.0, open_lo=True)


@dataclass(frozen=True)
class PerturbationConfig:
    """[perturbation]: what a case scales, and the cases' factors (paper §3.2)."""

    aero: bool
    mass_inertia: bool
    thrust: bool
    deadzone: bool
    release_theta: bool
    cases: dict[str, float]


@dataclass(frozen=True)
class ObjectivesConfig:
    """[objectives]: the failed value and the importance vectors (Tables 3, 7)."""

    failed_value: float = table_field(0.0, None, open_lo=True)
    priorities: dict[str, tuple[float, ...]]


@dataclass(frozen=True)
class GaConfig:
    """[ga]: the NSGA-II settings (§3, Table 4) and the readings of §3.5 (docs/nsga2.md):
    fc_role "parents" | "survival", segments "range" | "rank", failed_dominance "paper" |
    "constrained"."""

    population: int = table_field(4, 100000, even=True)  # Ps is half, children come in pairs
    generations: int = table_field(1, 100000)
    bits_per_gene: int = table_field(2, 30)
    nominal_only_fraction: float = table_field(0.0, 1.0)
    normal_crossover: float = table_field(0.0, 1.0)
    normal_mutation: float = table_field(0.0, 1.0)
    priority_crossover: float = table_field(0.0, 1.0)
    priority_mutation: float = table_field(0.0, 1.0)
    tournament_fraction: float = table_field(0.0, 1.0, open_lo=True)
    segment_scores: tuple[float, ...]
    fc_role: str = _choice("parents", "survival")
    segments: str = _choice("range", "rank")
    failed_dominance: str = _choice("paper", "constrained")


@dataclass(frozen=True)
class MemsNoiseConfig:
    """Realistic MEMS sensor noise, standard deviations in physical units."""

    theta_deg: float = table_field(0.0, 90.0)
    q_dps: float = table_field(0.0, 1000.0)
    ias_mps: float = table_field(0.0, 100.0)


@dataclass(frozen=True)
class Table9Config:
    """The paper's Monte Carlo result (Table 9): runs, extremes over them, success rate."""

    runs: int = table_field(1, 1_000_000)
    az_max_mps2: float = table_field(0.0, None)
    vi_max_mps: float = table_field(0.0, None)
    hd_max_m: float = table_field(0.0, None)
    alpha_max_deg: float = table_field(0.0, None)
    success_rate: float = table_field(0.0, 1.0)


@dataclass(frozen=True)
class MonteCarloConfig:
    """Paper §4.2: each factor's [min, max], drawn uniformly and independently per sample.

    factor: perturbation factor of each quantity of [perturbation] (scale 1 + factor); wind_mps
    steady wind (from ahead with `headwind_probability`, else from behind); turbulence_mps
    Dryden reference wind at 6 m; turbulence_start_s its start after release; snr_db the
    paper's noise level."""

    runs: int = table_field(1, 1_000_000)
    factor: tuple[float, ...]
    wind_mps: tuple[float, ...]
    headwind_probability: float = table_field(0.0, 1.0)
    turbulence_mps: tuple[float, ...]
    turbulence_start_s: tuple[float, ...]
    snr_db: float = table_field(-100.0, 200.0)
    mems: MemsNoiseConfig
    paper: Table9Config


ROBUST_NOISE = (NoiseMode.awgn.value, NoiseMode.mems.value, NoiseMode.off.value)
"""Noise modes a robust scenario may use (`snr-measured` depends on the gains being tuned)."""


@dataclass(frozen=True)
class RobustConfig:
    """[robust]: `tune --robust` (docs/tuning.md). rp counts the [perturbation] cases plus
    `scenarios` drops drawn from the [monte_carlo] distribution as Monte Carlo seed
    `scenario_seed` draws them (samples 0 .. scenarios-1, sensor noise `noise`): the same
    scenarios for every individual. `metrics`: the four objectives after rp are the nominal
    case's ("nominal", the paper's) or the worst over every passed case ("worst")."""

    scenarios: int = table_field(1, 10_000)
    scenario_seed: int = table_field(0, SEED_MAX)
    noise: str = _choice(*ROBUST_NOISE)
    metrics: str = _choice("nominal", "worst")


@dataclass(frozen=True)
class Study:
    """A whole study; `source` is the file it came from. `laws` holds each control law's
    `[laws.NAME]` table as read: the law validates its own (harness/flight/laws/)."""

    aircraft: AircraftConfig
    simulation: SimulationConfig
    release: ReleaseConfig
    stages: StagesConfig
    rate_loop: RateLoopConfig
    pitch_command: PitchCommandConfig
    roll_hold: RollHoldConfig
    cruise: CruiseConfig
    servo: ServoConfig
    success: SuccessConfig
    perturbation: PerturbationConfig
    laws: dict[str, dict]
    objectives: ObjectivesConfig
    ga: GaConfig
    monte_carlo: MonteCarloConfig
    robust: RobustConfig
    source: str = table_field(internal=True)


def load_study(path: str | Path | None = None) -> Study:
    """Read and validate a study file (the paper's defaults when `path` is None)."""
    path = Path(path) if path is not None else default_study_path()
    study = read_toml_file(path, Study, "study file", StudyError)
    try:
        _check_consistency(study)
    except StudyError as exc:
        raise StudyError(f"study file {path}: {exc}") from None
    return dataclasses.replace(study, source=str(path))


def read_toml_file(path: Path, cls: type[T], what: str, error: type[UserError]) -> T:
    """A TOML file read into dataclass `cls` by `table_of`; unreadable, not TOML or not valid is
    one `error` sentence naming `what` (e.g. "study file"), the file and the key."""
    raw = read_user_toml(path, what, error)
    try:
        return table_of(cls, raw, error=error)
    except error as exc:
        raise error(f"{what} {path}: {exc}") from None


def table_of(cls: type[T], raw: object, where: str = "", error: type[UserError] = StudyError) -> T:
    """Build dataclass `cls` from a TOML table, checking keys, types and ranges (`table_field`):
    an unknown key, a missing key, a wrong type or a value out of range raises `error` with one
    sentence naming the key. The one validator of the study file and the study plans."""
    if not isinstance(raw, dict):
        raise error(f"[{where or 'top level'}] must be a table")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if not f.metadata.get("internal")}
    unknown = sorted(set(raw) - set(fields))
    if unknown:
        raise error(f"unknown key {_key(where, unknown[0])}")
    values = {}
    for name, fld in fields.items():
        key = _key(where, name)
        if name not in raw:
            raise error(f"missing key {key}")
        convert = fld.metadata.get("convert")
        if convert is not None:
            values[name] = convert(raw[name], key)
            continue
        values[name] = _convert(hints[name], raw[name], key, error)
        _check_field(fld, values[name], key, error)
    return cls(**values)


def _convert(hint: object, value: object, key: str, error: type[UserError]):
    """Convert one TOML value to the annotated type, or raise naming the key."""
    origin = typing.get_origin(hint)
    if hint is dict:  # a table its owner validates (a control law's section)
        if not isinstance(value, dict):
            raise error(f"[{key}] must be a table")
        return value
    if dataclasses.is_dataclass(hint):
        return table_of(hint, value, key, error)
    if origin is dict:
        _, item_hint = typing.get_args(hint)
        if not isinstance(value, dict) or not value:
            raise error(f"{key} must be a non-empty table")
        return {k: _convert(item_hint, v, f"{key}.{k}", error) for k, v in value.items()}
    if origin is tuple:
        item_hint = typing.get_args(hint)[0]
        if not isinstance(value, list) or not value:
            raise error(f"{key} must be a non-empty array of {_KINDS[item_hint]}s")
        return tuple(_convert(item_hint, v, f"{key}[{i}]", error) for i, v in enumerate(value))
    return _scalar(hint, value, key, error)


_KINDS = {bool: "boolean", int: "integer", float: "number", str: "string", Path: "path"}


def _scalar(hint: object, value: object, key: str, error: type[UserError]):
    if hint is bool:
        if not isinstance(value, bool):
            raise error(f"{key} must be true or false, not {value!r}")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise error(f"{key} must be an integer, not {value!r}")
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise error(f"{key} must be a number, not {value!r}")
        if not math.isfinite(value):
            raise error(f"{key} must be finite, not {value!r}")
        return float(value)
    if hint in (str, Path):
        if not isinstance(value, str) or not value:
            raise error(f"{key} must be a non-empty string, not {value!r}")
        return Path(value) if hint is Path else value
    raise TypeError(f"unsupported study field type {hint!r} at {key}")  # a bug, not user input


def _check_field(fld: dataclasses.Field, value: object, key: str, error: type[UserError]) -> None:
    """The field's rules (`table_field`): on the value, or on each item of an array."""
    if "gene" in fld.metadata and not (len(value) == 2 and value[0] < value[1]):
        raise error(f"{key} must be [min, max] with min < max")
    if not isinstance(value, tuple):
        _check_range(fld, value, key, error)
        return
    length = fld.metadata.get("length")
    if length is not None and len(value) != length:
        raise error(f"{key} needs {length} values, not {len(value)}")
    if fld.metadata.get("distinct") and len(set(value)) != len(value):
        raise error(f"{key} lists a value twice")
    for i, item in enumerate(value):
        _check_range(fld, item, f"{key}[{i}]", error)


def _check_range(fld: dataclasses.Field, value: object, key: str, error: type[UserError]) -> None:
    choices = fld.metadata.get("choices")
    if choices and value not in choices:
        raise error(f"{key} = {value!r} must be one of {', '.join(choices)}")
    lo, hi, open_lo = fld.metadata.get("range", (None, None, False))
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        return
    if lo is not None and (value < lo or (open_lo and value == lo)):
        raise error(f"{key} = {value} must be {'>' if open_lo else '>='} {lo}")
    if hi is not None and value > hi:
        raise error(f"{key} = {value} must be <= {hi}")
    if fld.metadata.get("even") and value % 2:
        raise error(f"{key} = {value} must be even")


def check_value(cls: type, name: str, value: object, key: str, error: type[UserError]) -> None:
    """Check a value given for study key `name` of dataclass `cls` elsewhere (a command-line
    override) by the key's own rules: one limit, one place."""
    fld = next(f for f in dataclasses.fields(cls) if f.name == name)
    _check_field(fld, value, key, error)


def field_range(cls: type, name: str) -> tuple[float, float]:
    """The [min, max] a study key must lie in (from its dataclass field), for options that
    override it on the command line: one limit, one place."""
    lo, hi, _ = next(f for f in dataclasses.fields(cls) if f.name == name).metadata["range"]
    return (-math.inf if lo is None else lo, math.inf if hi is None else hi)


def monte_carlo_range(name: str) -> tuple[float, float]:
    """The interval a Monte Carlo draw's [min, max] must lie in (wind_mps, turbulence_mps,
    ...): also the limits of the same quantity given as an option."""
    return _MC_RANGES[name]


def _check_consistency(study: Study) -> None:
    """Rules that span several keys."""
    name = study.aircraft.name
    if Path(name).name != name or not (aircraft_dir(name) / f"{name}.xml").is_file():
        raise StudyError(f"aircraft.name = {name!r} is not an aircraft folder under aircraft/")
    for name, importance in study.objectives.priorities.items():
        if len(importance) != len(OBJECTIVE_NAMES):
            raise StudyError(
                f"objectives.priorities.{name} needs {len(OBJECTIVE_NAMES)} values "
                f"({', '.join(OBJECTIVE_NAMES)})"
            )
    if "paper" not in study.objectives.priorities:
        raise StudyError("objectives.priorities needs a 'paper' entry")
    if "nominal" not in study.perturbation.cases:
        raise StudyError("perturbation.cases needs a 'nominal' entry")
    for name, factor in study.perturbation.cases.items():
        if not -1.0 < factor < 1.0:
            raise StudyError(f"perturbation.cases.{name} = {factor} must lie in (-1, 1)")
    if len(study.ga.segment_scores) != 3:
        raise StudyError("ga.segment_scores needs 3 values (best, middle, worst third)")
    _check_monte_carlo(study.monte_carlo)


# [min, max] ranges of the Monte Carlo factors and the interval each must lie in.
_MC_RANGES = {
    "factor": (-0.999, 0.999),
    "wind_mps": (0.0, 100.0),
    "turbulence_mps": (0.0, 100.0),
    "turbulence_start_s": (0.0, 600.0),
}


def _check_monte_carlo(mc: MonteCarloConfig) -> None:
    for name, (lo, hi) in _MC_RANGES.items():
        bounds = getattr(mc, name)
        if len(bounds) != 2 or not lo <= bounds[0] <= bounds[1] <= hi:
            raise StudyError(
                f"monte_carlo.{name} must be [min, max] with {lo:g} <= min <= max <= {hi:g}"
            )


def _key(where: str, name: str) -> str:
    return f"{where}.{name}" if where else name
