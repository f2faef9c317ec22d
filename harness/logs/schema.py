"""Canonical flight-log schema: a wide, SI, uniformly sampled DataFrame plus a JSON sidecar.

The column names and the sidecar need no pandas; it is imported by what builds or reads a frame.
"""

from __future__ import annotations

import dataclasses
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from harness.common.errors import UserError
from harness.common.files import write_csv_atomic, write_text_atomic

if TYPE_CHECKING:
    import pandas as pd


class LogError(UserError):
    """A flight log cannot be read or does not fit the canonical schema."""


#: Canonical columns in order; units are in the suffix (deg, dps = deg/s, mps, mps2, m, s).
COLUMNS: tuple[str, ...] = (
    "t_s",
    "alt_m",
    "ias_mps",
    "phi_deg",
    "theta_deg",
    "psi_deg",
    "p_dps",
    "q_dps",
    "r_dps",
    "ax_mps2",
    "ay_mps2",
    "az_mps2",
    "vn_mps",
    "ve_mps",
    "vd_mps",
    "elevator_cmd_deg",
    "aileron_cmd_deg",
    "throttle_cmd",
)
#: Columns that must exist and be finite on every row.
REQUIRED: tuple[str, ...] = ("t_s", "alt_m", "phi_deg", "theta_deg", "psi_deg")
#: Command channels: resampled with a zero-order hold, everything else linearly.
COMMANDS: tuple[str, ...] = ("elevator_cmd_deg", "aileron_cmd_deg", "throttle_cmd")

SIGN_CONVENTIONS: dict[str, str] = {
    "body_axes": "x forward, y right, z down (FRD)",
    "theta_deg": "positive nose up",
    "phi_deg": "positive right wing down",
    "psi_deg": "0..360, clockwise from true north",
    "p_q_r_dps": "body rates about x, y, z, right-hand rule",
    "a_mps2": "body specific force (accelerometer reading): (0, 0, -9.81) level at rest",
    "v_mps": "NED inertial velocity",
    "elevator_cmd_deg": "JSBSim sign: positive trailing edge down (nose-down moment)",
    "aileron_cmd_deg": "JSBSim sign: positive rolls right (right wing down)",
    "throttle_cmd": "0..1",
}


@dataclass(frozen=True)
class LogMetadata:
    """Sidecar describing where a canonical log came from and how it was converted."""

    source_file: str = ""
    source_format: str = "csv"
    aircraft: str = ""
    surface_mapping: dict[str, Any] = field(default_factory=dict)
    sign_conventions: dict[str, str] = field(default_factory=lambda: dict(SIGN_CONVENTIONS))
    sample_rate_hz: float = 0.0
    time_offset_s: float = 0.0  # source-log time (s) at t_s = 0
    channel_sources: dict[str, str] = field(default_factory=dict)
    missing_channels: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()

    def to_json(self) -> str:
        """Serialise to a JSON string."""
        return json.dumps(dataclasses.asdict(self), indent=2, sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> LogMetadata:
        """Parse a JSON string written by `to_json`; unknown keys are an error."""
        try:
            raw = json.loads(text)
            raw["missing_channels"] = tuple(raw.get("missing_channels", ()))
            raw["notes"] = tuple(raw.get("notes", ()))
            return cls(**raw)
        except (ValueError, TypeError, AttributeError) as exc:
            raise LogError(f"the metadata sidecar is not valid log metadata JSON ({exc}).") from exc


LARGEST_VALUE = 1e6
"""The largest magnitude any canonical channel may hold (its unit in its name: m, m/s, deg,
deg/s, m/s², s): 1000 km, 1000 km/s, 1e6 degrees are no flight's; a log holding more is
damaged, and a simulation started from it would diverge at once."""


def check_numbers(data: pd.DataFrame) -> None:
    """LogError naming the first canonical cell that is not a number (text in a numeric
    column) or whose magnitude exceeds LARGEST_VALUE; an empty cell is a missing value."""
    import pandas as pd

    for name in (c for c in COLUMNS if c in data.columns):
        column = data[name]
        numbers = pd.to_numeric(column, errors="coerce")
        text = column[numbers.isna() & column.notna()]
        if len(text):
            row = int(text.index[0])
            raise LogError(
                f"the log's column '{name}' holds {str(text.iloc[0])[:40]!r} at row {row + 1}, "
                "which is not a number."
            )
        big = numbers[numbers.abs() > LARGEST_VALUE]
        if len(big):
            raise LogError(
                f"the log's column '{name}' holds {big.iloc[0]:.4g} at row {int(big.index[0]) + 1}"
                f", beyond any flight's ±{LARGEST_VALUE:g}: the log is damaged."
            )


def validate(data: pd.DataFrame) -> tuple[str, ...]:
    """Check the schema; return optional channels that are absent or all-NaN.

    Raises LogError when a required column is missing, a cell is not a number or beyond any
    flight's magnitude (`check_numbers`), time is not strictly increasing, or a required
    column holds a non-finite value.
    """
    for name in REQUIRED:
        if name not in data.columns:
            raise LogError(f"the log has no '{name}' column, which the schema requires.")
    check_numbers(data)
    t = data["t_s"].to_numpy(dtype=float)
    if len(t) < 2:
        raise LogError("the log has fewer than two samples.")
    if not np.all(np.diff(t) > 0):
        raise LogError("the log's time column t_s is not strictly increasing.")
    for name in REQUIRED:
        if not np.all(np.isfinite(data[name].to_numpy(dtype=float))):
            raise LogError(f"the required column '{name}' holds non-finite values.")
    return tuple(
        c
        for c in COLUMNS
        if c not in data.columns or not np.isfinite(data[c].to_numpy(dtype=float)).any()
    )


def conform(data: pd.DataFrame) -> tuple[pd.DataFrame, tuple[str, ...]]:
    """Validate, add missing optional channels as NaN, keep canonical columns in order."""
    import pandas as pd

    missing = validate(data)
    out = pd.DataFrame({c: data[c].astype(float) if c in data else np.nan for c in COLUMNS})
    return out.reset_index(drop=True), missing


@dataclass(frozen=True)
class FlightLog:
    """Canonical data (see COLUMNS) plus its metadata sidecar; validated on construction."""

    data: pd.DataFrame
    metadata: LogMetadata = field(default_factory=LogMetadata)

    def __post_init__(self) -> None:
        data, missing = conform(self.data)
        object.__setattr__(self, "data", data)
        object.__setattr__(
            self, "metadata", dataclasses.replace(self.metadata, missing_channels=missing)
        )

    @property
    def missing_channels(self) -> tuple[str, ...]:
        """Optional channels that the source log did not provide (all NaN)."""
        return self.metadata.missing_channels


def _interp(t: np.ndarray, y: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Linear interpolation over finite samples; NaN outside their span."""
    ok = np.isfinite(y)
    if ok.sum() < 2:
        return np.full(grid.shape, np.nan)
    return np.interp(grid, t[ok], y[ok], left=np.nan, right=np.nan)


HOLD_TOLERANCE_S = 1e-6  # a sample within 1 µs after a grid time counts as "at" it


def _hold(t: np.ndarray, y: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Zero-order hold of the latest sample at or before each grid time; NaN before the first."""
    idx = np.searchsorted(t, grid + HOLD_TOLERANCE_S, side="right") - 1
    out = y[np.clip(idx, 0, len(y) - 1)].astype(float)
    out[idx < 0] = np.nan
    return out


def resample_channel(name: str, t: np.ndarray, y: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Resample one channel: hold for commands, heading unwrapped then wrapped to 0..360 deg."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if len(t) == 0:
        return np.full(grid.shape, np.nan)
    if name in COMMANDS:
        return _hold(t, y, grid)
    if name == "psi_deg":
        ok = np.isfinite(y)
        unwrapped = np.full(y.shape, np.nan)
        unwrapped[ok] = np.rad2deg(np.unwrap(np.deg2rad(y[ok])))
        return np.mod(_interp(t, unwrapped, grid), 360.0)
    return _interp(t, y, grid)


def uniform_grid(t_start: float, t_end: float, rate_hz: float) -> np.ndarray:
    """Times from t_start to t_end (inclusive within rounding) at rate_hz."""
    if rate_hz <= 0:
        raise LogError(f"the sample rate must be positive, not {rate_hz} Hz.")
    n = int(np.floor((t_end - t_start) * rate_hz + 1e-9)) + 1
    # t_start + k / rate may round past t_end by an ulp: clip, or the last sample reads NaN
    return np.minimum(t_start + np.arange(n) / rate_hz, t_end)


def resample(log: FlightLog, rate_hz: float) -> FlightLog:
    """Resample onto a uniform grid at rate_hz (Hz), from the first to the last sample."""
    import pandas as pd

    t = log.data["t_s"].to_numpy(dtype=float)
    grid = uniform_grid(t[0], t[-1], rate_hz)
    cols = {c: resample_channel(c, t, log.data[c].to_numpy(), grid) for c in COLUMNS[1:]}
    data = pd.DataFrame({"t_s": grid, **cols})
    return FlightLog(data, dataclasses.replace(log.metadata, sample_rate_hz=float(rate_hz)))


def sidecar_path(csv_path: str | os.PathLike[str]) -> Path:
    """The JSON sidecar next to a CSV: `drop.csv` -> `drop.meta.json`."""
    p = Path(csv_path)
    return p.with_name(p.stem + ".meta.json")


def write_csv(log: FlightLog, path: str | os.PathLike[str]) -> Path:
    """Write the canonical CSV and its `.meta.json` sidecar atomically; return the CSV path."""
    p = Path(path)
    write_csv_atomic(p, log.data, float_format="%.9g")
    write_text_atomic(sidecar_path(p), log.metadata.to_json() + "\n")
    return p


def read_canonical_csv(path: str | os.PathLike[str]) -> FlightLog:
    """Read a canonical CSV and, when present, its `.meta.json` sidecar."""
    import pandas as pd

    p = Path(path)
    try:
        data = pd.read_csv(p)
    except FileNotFoundError as exc:
        raise LogError(f"the log file {p} does not exist.") from exc
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise LogError(f"the CSV file {p} is empty or corrupt ({str(exc).strip()}).") from exc
    side = sidecar_path(p)
    meta = (
        LogMetadata.from_json(side.read_text("utf-8"))
        if side.exists()
        else LogMetadata(source_file=p.name, source_format="csv")
    )
    return FlightLog(data, meta)
