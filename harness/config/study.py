"""The study file: every default of a study (the paper's numbers as docs/design.md §3 reads
them), loaded into frozen dataclasses.

A study is a TOML file (`data/studies/paper.toml` holds the paper's defaults). A file may be an
overlay: `extends = "paper.toml"` (a path relative to the file) reads that study first and the
file holds only what differs (tables merge key by key, any other value replaces the base's;
docs/studies.md). Loading validates the resolved study completely: an unknown key, a missing
key, a wrong type or a value out of its range raises `StudyError` with one sentence naming the
key. `resolved_toml` writes the resolved study back as one plain TOML file, `study_digest` is
the SHA-256 of that text, and `record_study` puts both into a run folder.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import re
import typing
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

from harness.common.errors import SEED_MAX, UserError
from harness.common.files import read_user_toml, write_text_atomic
from harness.common.paths import aircraft_dir, default_study_path, shipped_aircraft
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


def repeated(values: Sequence[object]) -> object | None:
    """The first value `values` holds twice, None when each is there once: the rule of a
    `distinct` field, and of a plan's names that must differ across its tables."""
    return next((v for i, v in enumerate(values) if v in values[:i]), None)


def _choice(*values: str) -> Any:
    """Field metadata: the words a text value may take."""
    return table_field(choices=values)


def gene_bounds(unit: str, lo: float, hi: float):
    """Field metadata of a control law's gene: its [min, max] in the study (min < max, both in
    the physical range [lo, hi]), and the gene's unit (harness/flight/laws/)."""
    return field(metadata={"gene": unit, "range": (lo, hi, False)})


@dataclass(frozen=True)
class AircraftConfig:
    """[aircraft]: the JSBSim aircraft flown. `name` is a shipped aircraft's name (a folder of
    the package's aircraft/) or a folder path (any value with a "/" or starting with "."),
    relative to the study file that says it; once loaded, a path is absolute."""

    name: str

    @property
    def folder(self) -> Path:
        """The aircraft's folder (it holds `<folder name>.xml`)."""
        return Path(self.name) if is_aircraft_path(self.name) else aircraft_dir(self.name)


def is_aircraft_path(name: str) -> bool:
    """Whether an `aircraft.name` value is a folder path rather than a shipped aircraft's name."""
    return "/" in name or os.sep in name or name.startswith(".")


@dataclass(frozen=True)
class SimulationConfig:
    """[simulation]: step, time limit, end of run, ground, divergence, early stop."""

    dt_s: float = table_field(0.0005, 0.05)  # 2 kHz .. 20 Hz: a drop stays under 10^6 steps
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

    az_max_mps2: float = table_field(0.0, 1000.0, open_lo=True)
    vi_max_mps: float = table_field(0.0, 1000.0, open_lo=True)
    hd_max_m: float = table_field(0.0, 20000.0, open_lo=True)
    alpha_max_deg: float = table_field(0.0, 180.0, open_lo=True)


@dataclass(frozen=True)
class PerturbationConfig:
    """[perturbation]: what a case scales, and the cases' factors (paper §3.2)."""

    aero: bool
    mass_inertia: bool
    thrust: bool
    deadzone: bool
    release_theta: bool
    cases: dict[str, float] = table_field(-0.999, 0.999)  # noqa: RUF009 (a field(), no default)


@dataclass(frozen=True)
class ObjectivesConfig:
    """[objectives]: the failed value and the importance vectors (Tables 3, 7)."""

    failed_value: float = table_field(0.0, 1e6, open_lo=True)
    priorities: dict[str, tuple[float, ...]] = table_field(  # noqa: RUF009 (a field(), no default)
        0.0, 1e9, length=len(OBJECTIVE_NAMES)
    )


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
    segment_scores: tuple[float, ...] = table_field(0.0, 1e6, length=3)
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
    az_max_mps2: float = table_field(0.0, 1000.0)
    vi_max_mps: float = table_field(0.0, 1000.0)
    hd_max_m: float = table_field(0.0, 20000.0)
    alpha_max_deg: float = table_field(0.0, 180.0)
    success_rate: float = table_field(0.0, 1.0)


@dataclass(frozen=True)
class MonteCarloConfig:
    """Paper §4.2: each factor's [min, max], drawn uniformly and independently per sample.

    factor: perturbation factor of each quantity of [perturbation] (scale 1 + factor); wind_mps
    steady wind (from ahead with `headwind_probability`, else from behind); turbulence_mps
    Dryden reference wind at 6 m; turbulence_start_s its start after release; snr_db the
    paper's noise level."""

    runs: int = table_field(1, 1_000_000)
    factor: tuple[float, ...] = table_field(-0.999, 0.999, length=2)
    wind_mps: tuple[float, ...] = table_field(0.0, 100.0, length=2)
    headwind_probability: float = table_field(0.0, 1.0)
    turbulence_mps: tuple[float, ...] = table_field(0.0, 100.0, length=2)
    turbulence_start_s: tuple[float, ...] = table_field(0.0, 600.0, length=2)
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
class ExcitationConfig:
    """[calibration.excitation]: the 3-2-1-1 elevator input of a system-identification flight,
    added to the controller's elevator command (harness/flight/excitation.py; `run-drop
    --excitation`, the known-answer logs of harness/calibration/synthetic.py): amplitude_deg the
    first pulse's deflection (deg, JSBSim's sign: + trailing edge down, nose-down), pulse_s the
    base pulse width Δt (s; the pulses last 3Δt, 2Δt, Δt, Δt with alternating signs), start_s
    when it starts (s since the release)."""

    amplitude_deg: float = table_field(-30.0, 30.0)
    pulse_s: float = table_field(0.0, 5.0, open_lo=True)
    start_s: float = table_field(0.0, 600.0)


@dataclass(frozen=True)
class CalibrationConfig:
    """[calibration]: `pullup-jsb calibrate` (docs/calibration.md). factors: the factors fitted
    when the command names none (harness/model/factors.py); scale_bounds the [min, max] of a
    multiplying factor, offset_bounds of the additive pitch_offset (a Cm increment); channels
    the log's time series compared; noise_floor the least noise sd of each channel (its unit;
    the weight is 1 / sd, the sd estimated from the log and floored here); fd_step the
    Jacobian's finite-difference step as a fraction of a factor's bounds; max_evaluations the
    least-squares iterations at most; release_window_s the time before the release over which
    a line fitted to the log gives the flights' initial state; correlation_time_s the
    residuals' autocorrelation the intervals count (Newey-West; 0: independent residuals);
    holdout_fraction the log's end held out of a refit that checks the intervals (0: none); a
    factor is not identifiable when its 95 % interval's half-width exceeds max_ci_fraction of
    its bounds or its correlation with another factor exceeds max_correlation in magnitude;
    release_state the corrections to the log's release state fitted with the factors (nuisance
    parameters, each of RELEASE_STATE_OFFSETS: how far the log's state may be off, in its
    unit, the correction's prior sd and finite-difference step; none: the state as the log
    gives it); stage_entry, in closed mode, the corrections to the log's stage entries (each of
    STAGE_ENTRY_OFFSETS, s: the prior sd, its finite-difference step that many whole
    simulation steps, at least one; none: the entries as the log gives them); excitation the
    elevator input a log needs to separate the pitching moment's factors (`ExcitationConfig`)."""

    factors: tuple[str, ...] = table_field(distinct=True)
    scale_bounds: tuple[float, ...] = table_field(0.0, 100.0, length=2, open_lo=True)
    offset_bounds: tuple[float, ...] = table_field(-1.0, 1.0, length=2)
    channels: tuple[str, ...] = table_field(distinct=True)
    noise_floor: dict[str, float] = table_field(0.0, 1000.0, open_lo=True)  # noqa: RUF009
    fd_step: float = table_field(0.0, 0.5, open_lo=True)
    max_evaluations: int = table_field(1, 100_000)
    release_window_s: float = table_field(0.0, 5.0)
    correlation_time_s: float = table_field(0.0, 60.0)
    holdout_fraction: float = table_field(0.0, 0.9)
    max_ci_fraction: float = table_field(0.0, 1.0, open_lo=True)
    max_correlation: float = table_field(0.0, 1.0, open_lo=True)
    release_state: dict[str, float] = table_field(0.0, 100.0, open_lo=True)  # noqa: RUF009
    stage_entry: dict[str, float] = table_field(0.0, 1.0, open_lo=True)  # noqa: RUF009
    excitation: ExcitationConfig = table_field()  # noqa: RUF009


#: The release-state corrections a calibration may fit (`CalibrationConfig.release_state`):
#: altitude (m), body velocity (m/s), body rates (deg/s), and small rotations about the body
#: axes (deg; a rotation, not an Euler angle increment: at θ = −90° those are degenerate).
RELEASE_STATE_OFFSETS = ("altitude_m", "u_mps", "v_mps", "w_mps", "p_dps", "q_dps", "r_dps",
                         "roll_deg", "pitch_deg", "yaw_deg")  # fmt: skip

#: The stage-entry corrections a closed-mode calibration may fit (`CalibrationConfig.
#: stage_entry`, s): the pull-up control's (stage 3) and the mission cruise's (stage 4).
STAGE_ENTRY_OFFSETS = ("pullup_s", "cruise_s")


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
    calibration: CalibrationConfig
    source: str = table_field(internal=True)


def load_study(path: str | Path | None = None, aircraft: str | Path | None = None) -> Study:
    """Read, resolve (`extends`) and validate a study file (the paper's defaults when `path`
    is None); `aircraft` (a folder, or a shipped aircraft's name) replaces its [aircraft]."""
    path = Path(path) if path is not None else default_study_path()
    raw = resolved_table(path)
    if aircraft is not None:
        raw["aircraft"] = {"name": _aircraft_option(aircraft)}
    try:
        study = table_of(Study, raw, error=StudyError)
        _check_consistency(study)
    except StudyError as exc:
        raise StudyError(f"study file {path}: {exc}") from None
    return dataclasses.replace(study, source=str(path))


def with_aircraft(study: Study, aircraft: str | Path) -> Study:
    """`study` flying `aircraft` (a folder anywhere, or a shipped aircraft's name) instead."""
    return dataclasses.replace(study, aircraft=AircraftConfig(_aircraft_option(aircraft)))


def aircraft_folder(aircraft: str | Path) -> Path:
    """The folder an `--aircraft` value names (a folder anywhere, or a shipped aircraft's
    name; checked as `with_aircraft` checks it)."""
    return AircraftConfig(_aircraft_option(aircraft)).folder


def _aircraft_option(aircraft: str | Path) -> str:
    """The `aircraft.name` of an `--aircraft` value: an existing folder (made absolute), else a
    shipped aircraft's name; neither is StudyError naming the option."""
    given = Path(aircraft)
    if given.is_dir() or given.parent != Path():
        spec = _absolute(given)
    elif str(given) in shipped_aircraft():
        return str(given)
    else:
        raise StudyError(f"--aircraft {str(given)!r} is neither an aircraft folder nor a shipped "
                         f"aircraft ({', '.join(shipped_aircraft())})")  # fmt: skip
    try:
        _check_aircraft(AircraftConfig(spec))
    except StudyError as exc:
        raise StudyError(str(exc).replace("aircraft.name =", "--aircraft", 1)) from None
    return spec


MAX_EXTENDS = 16  # overlays of overlays: deeper is a mistake (or a loop)


def resolved_table(path: Path) -> dict:
    """A study file's TOML with its `extends` chain applied (`extended_table`; a base named by
    its bare file name may be a shipped study, `_base_path`). Each file's aircraft path is
    made absolute against its own folder."""
    return extended_table(path, "study file", StudyError, _base_path, _absolute_aircraft)


def extended_table(
    path: Path,
    what: str,
    error: type[UserError],
    base_of: Callable[[Path, str], Path],
    layer: Callable[[dict, Path], dict] = lambda raw, path: raw,
    depth: int = 0,
) -> dict:
    """A TOML file's table with its `extends = "BASE"` chain applied: the base (the file
    `base_of(path, BASE)`, itself resolved so, up to MAX_EXTENDS deep) first, then this file's
    tables merged into it key by key (any other value, an array too, replaces the base's).
    `layer(table, file)` prepares each file's own table; every mistake one `error` sentence
    naming `what` (e.g. "study file") and the file. The one overlay mechanism of study and
    plan files."""
    raw = layer(read_user_toml(path, what, error), Path(path))
    base = raw.pop("extends", None)
    if base is None:
        return raw
    if not isinstance(base, str) or not base:
        raise error(f"{what} {path}: extends must be the path of a {what}")
    if depth >= MAX_EXTENDS:
        raise error(f"{what} {path}: extends goes more than {MAX_EXTENDS} files deep "
                    "(a file that extends itself?)")  # fmt: skip
    below = extended_table(base_of(Path(path), base), what, error, base_of, layer, depth + 1)
    return _merged(below, raw)


def _absolute_aircraft(raw: dict, path: Path) -> dict:
    """A study file's own table with its [aircraft] name, when a path, made absolute against
    the file's folder."""
    aircraft = raw.get("aircraft")
    if isinstance(aircraft, dict) and isinstance(aircraft.get("name"), str):
        name = aircraft["name"]
        if is_aircraft_path(name):
            aircraft["name"] = _absolute(path.parent / name)
    return raw


def _base_path(path: Path, base: str) -> Path:
    """The file `extends = base` names in study file `path`: a path relative to the file, or
    else the file name of a shipped study (data/studies/), so that a study anywhere can extend
    the paper's."""
    beside = path.parent / base
    shipped = default_study_path().parent / base
    if not beside.is_file() and Path(base).name == base and shipped.is_file():
        return shipped
    return beside


def _merged(base: dict, over: dict) -> dict:
    merged = dict(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            merged[key] = _merged(base[key], value)
        else:
            merged[key] = value
    return merged


def _absolute(path: Path) -> str:
    return os.path.normpath(Path(path).absolute())


def resolved_toml(study: Study) -> str:
    """The resolved study as one plain TOML file (no `extends`, every key, tables in the
    study's order, each number in its shortest round-trip text): loading it gives the same
    study, and the same study always gives the same text."""
    data = dataclasses.asdict(dataclasses.replace(study, source=""))
    del data["source"]
    return "\n".join(_toml_table(data, "")).lstrip("\n") + "\n"


def study_digest(study: Study) -> str:
    """SHA-256 (hex) of the resolved study's text (`resolved_toml`): the same resolved content,
    whatever file or overlay it came from, gives the same digest."""
    return hashlib.sha256(resolved_toml(study).encode("utf-8")).hexdigest()


RESOLVED_STUDY = "study.resolved.toml"  # the resolved study every run folder keeps


def record_study(folder: Path, study: Study) -> Path:
    """Write the resolved study into a run folder as `study.resolved.toml`, its digest and
    source in a header comment (`--study` that file flies the same study again)."""
    path = Path(folder) / RESOLVED_STUDY
    header = (f"# The resolved study of this run (from {study.source or 'the built-in study'}).\n"
              f"# sha256 of the text below this header: {study_digest(study)}\n\n")  # fmt: skip
    write_text_atomic(path, header + resolved_toml(study))
    return path


_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def _toml_table(table: dict, name: str) -> list[str]:
    """A table's lines: its header (not for the top level, nor for a table holding only
    tables), its values, then each of its tables."""
    subtables = [(k, v) for k, v in table.items() if isinstance(v, dict)]
    values = [
        f"{_toml_key(k)} = {_toml_value(v)}" for k, v in table.items() if not isinstance(v, dict)
    ]
    lines = [f"[{name}]"] if name and (values or not subtables) else []
    lines += values
    for key, value in subtables:
        lines += ["", *_toml_table(value, f"{name}.{_toml_key(key)}" if name else _toml_key(key))]
    return lines


def _toml_key(key: str) -> str:
    return key if _BARE_KEY.match(key) else json.dumps(key)


def _toml_value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, (str, Path)):
        return json.dumps(str(value), ensure_ascii=False)  # JSON's escapes are TOML's
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"no TOML text for {value!r}")  # a bug: a study holds only these


def read_toml_file(path: Path, cls: type[T], what: str, error: type[UserError]) -> T:
    """A TOML file read into dataclass `cls` by `table_of`, its `extends` chain applied
    (`extended_table`: a base beside it, `_base_beside`); unreadable, not TOML or not valid is
    one `error` sentence naming `what` (e.g. "plan file"), the file and the key."""

    def beside(file: Path, base: str) -> Path:
        return _base_beside(file, base, what, error)

    raw = extended_table(path, what, error, beside)
    try:
        return table_of(cls, raw, error=error)
    except error as exc:
        raise error(f"{what} {path}: {exc}") from None


def _base_beside(path: Path, base: str, what: str, error: type[UserError]) -> Path:
    """The file `extends = base` names in `path`: a file in the same folder (its relative paths
    then mean the same files in both)."""
    file = path.parent / base
    if _absolute(file.parent) != _absolute(path.parent):
        raise error(f"{what} {path}: extends = {base!r} must name a {what} in the same folder "
                    "(the paths in both are relative to it)")  # fmt: skip
    return file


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
    """The field's rules (`table_field`): on the value, on each item of an array, or on each
    entry of a table (each an array or a number)."""
    if isinstance(value, dict):
        for name, item in value.items():
            _check_field(fld, item, f"{key}.{name}", error)
        return
    if "gene" in fld.metadata and not (len(value) == 2 and value[0] < value[1]):
        raise error(f"{key} must be [min, max] with min < max")
    if not isinstance(value, tuple):
        _check_range(fld, value, key, error)
        return
    length = fld.metadata.get("length")
    if length is not None and len(value) != length:
        raise error(f"{key} needs {length} values, not {len(value)}")
    if fld.metadata.get("distinct") and repeated(value) is not None:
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
    span = f" (its range: {'(' if open_lo else '['}{lo:g}, {hi:g}])" if None not in (lo, hi) else ""
    if lo is not None and (value < lo or (open_lo and value == lo)):
        raise error(f"{key} = {value} must be {'>' if open_lo else '>='} {lo}{span}")
    if hi is not None and value > hi:
        raise error(f"{key} = {value} must be <= {hi}{span}")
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
    return field_range(MonteCarloConfig, name)


def _check_consistency(study: Study) -> None:
    """Rules that span several keys."""
    _check_aircraft(study.aircraft)
    if "paper" not in study.objectives.priorities:
        raise StudyError("objectives.priorities needs a 'paper' entry")
    if "nominal" not in study.perturbation.cases:
        raise StudyError("perturbation.cases needs a 'nominal' entry")
    _check_monte_carlo(study.monte_carlo)
    for key in ("scale_bounds", "offset_bounds"):
        lo, hi = getattr(study.calibration, key)
        if not lo < hi:
            raise StudyError(f"calibration.{key} must be [min, max] with min < max")
    for channel in study.calibration.channels:
        if channel not in study.calibration.noise_floor:
            raise StudyError(f"calibration.noise_floor needs a value for channel {channel!r}")
    for table, known in (("release_state", RELEASE_STATE_OFFSETS),
                         ("stage_entry", STAGE_ENTRY_OFFSETS)):  # fmt: skip
        for name in getattr(study.calibration, table):
            if name not in known:
                raise StudyError(
                    f"calibration.{table} has no correction {name!r}; the corrections are "
                    + ", ".join(known)
                )


def _check_aircraft(aircraft: AircraftConfig) -> None:
    folder, name = aircraft.folder, aircraft.name
    if (folder / f"{folder.name}.xml").is_file():
        return
    if is_aircraft_path(name):
        raise StudyError(f"aircraft.name = {name!r} is not an aircraft folder (it holds no "
                         f"{folder.name}.xml)")  # fmt: skip
    raise StudyError(f"aircraft.name = {name!r} is neither a shipped aircraft "
                     f"({', '.join(shipped_aircraft())}) nor a folder path (write ./{name} for "
                     "a folder beside the study file)")  # fmt: skip


def _check_monte_carlo(mc: MonteCarloConfig) -> None:
    for name in ("factor", "wind_mps", "turbulence_mps", "turbulence_start_s"):
        lo, hi = getattr(mc, name)
        if lo > hi:
            raise StudyError(f"monte_carlo.{name} must be [min, max] with min <= max")


def _key(where: str, name: str) -> str:
    return f"{where}.{name}" if where else name
