"""Flight logs: the canonical schema (see docs/log-schema.md) and readers into it.

    from harness.logs import read_log
    log = read_log("flight.ulg")          # or .BIN (ArduPilot DataFlash) or .csv
    log.data["theta_deg"], log.metadata.channel_sources

The readers (and pandas, which they need) are imported when a log is read: the schema and
its sidecar alone, e.g. for writing a simulated run's log, load neither.

May import (the map: `LAYERS` in harness/__init__.py): `common`.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import TYPE_CHECKING

from harness.logs.schema import (
    COLUMNS,
    COMMANDS,
    REQUIRED,
    FlightLog,
    LogError,
    LogMetadata,
    read_canonical_csv,
    resample,
    validate,
    write_csv,
)

if TYPE_CHECKING:
    from harness.logs.csv_reader import read_csv_log
    from harness.logs.dataflash import read_dataflash
    from harness.logs.mapping import SurfaceChannel, SurfaceMapping
    from harness.logs.ulog import read_ulog

__all__ = [
    "COLUMNS",
    "COMMANDS",
    "FORMATS",
    "REQUIRED",
    "FlightLog",
    "LogError",
    "LogMetadata",
    "SurfaceChannel",
    "SurfaceMapping",
    "detect_format",
    "read_canonical_csv",
    "read_csv_log",
    "read_dataflash",
    "read_log",
    "read_ulog",
    "resample",
    "validate",
    "write_csv",
]

FORMATS = ("ulog", "dataflash", "csv")
_LAZY = {  # name: the module defining it, imported on first use
    "read_csv_log": "csv_reader", "read_dataflash": "dataflash", "read_ulog": "ulog",
    "SurfaceChannel": "mapping", "SurfaceMapping": "mapping",
}  # fmt: skip


def __getattr__(name: str) -> object:
    """A reader or the surface mapping, imported from its module on first use."""
    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)


_EXTENSIONS = {".ulg": "ulog", ".bin": "dataflash", ".csv": "csv"}


def _require_file(path: Path) -> None:
    if path.is_dir():
        raise LogError(f"the log {path} is a folder, not a file.")
    if not path.is_file():
        raise LogError(f"the log file {path} does not exist.")


def detect_format(path: str | Path) -> str:
    """'ulog', 'dataflash' or 'csv' from the magic bytes, else from the extension."""
    from harness.logs import dataflash, ulog

    path = Path(path)
    _require_file(path)
    with path.open("rb") as fh:
        head = fh.read(len(ulog.MAGIC))
    if head.startswith(ulog.MAGIC):
        return "ulog"
    if head.startswith(dataflash.MAGIC):
        return "dataflash"
    fmt = _EXTENSIONS.get(path.suffix.lower())
    if fmt is None:
        raise LogError(
            f"the format of {path.name} is unknown: expected a PX4 ULog (.ulg), "
            "an ArduPilot DataFlash log (.bin) or a CSV (.csv)."
        )
    return fmt


def read_log(
    path: str | Path,
    format: str = "auto",
    mapping: SurfaceMapping | dict[str, str] | None = None,
    rate_hz: float | None = None,
) -> FlightLog:
    """Read a flight log into the canonical schema.

    format: "auto" (magic bytes, then extension), "ulog", "dataflash" or "csv".
    mapping: a SurfaceMapping for ULog/DataFlash commands, or a {canonical: csv column} dict.
    rate_hz: output rate (Hz); binary logs default to 50 Hz, CSVs are kept as written.
    """
    from harness.logs.assemble import DEFAULT_RATE_HZ
    from harness.logs.csv_reader import read_csv_log
    from harness.logs.dataflash import read_dataflash
    from harness.logs.ulog import read_ulog

    fmt = detect_format(path) if format == "auto" else format
    if fmt not in FORMATS:
        raise LogError(f"the log format '{format}' is unknown: use one of {FORMATS} or 'auto'.")
    _require_file(Path(path))
    if fmt == "csv":
        if mapping is not None and not isinstance(mapping, dict):
            raise LogError("a CSV log takes a {canonical: column} dict as mapping.")
        return read_csv_log(path, mapping, rate_hz)
    if isinstance(mapping, dict):
        raise LogError(f"a {fmt} log takes a SurfaceMapping as mapping, not a dict.")
    reader = read_ulog if fmt == "ulog" else read_dataflash
    return reader(path, mapping, rate_hz or DEFAULT_RATE_HZ)
