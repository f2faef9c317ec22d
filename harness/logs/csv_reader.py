"""CSV reader: canonical CSV (with optional sidecar), or any SI CSV through a column mapping."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from harness.logs.schema import (
    COLUMNS,
    FlightLog,
    LogError,
    LogMetadata,
    read_canonical_csv,
    resample,
)


def read_csv_log(
    path: str | Path, columns: dict[str, str] | None = None, rate_hz: float | None = None
) -> FlightLog:
    """Read a CSV log; optionally resample to rate_hz (Hz).

    columns maps canonical names to the CSV's own column names (values must already be SI and
    follow the schema's signs), e.g. {"t_s": "time", "alt_m": "altitude"}. Without it the CSV
    must already be canonical; a `.meta.json` sidecar next to it is read when present.
    """
    path = Path(path)
    log = read_canonical_csv(path) if columns is None else _read_mapped(path, columns)
    return log if rate_hz is None else resample(log, rate_hz)


def _read_mapped(path: Path, columns: dict[str, str]) -> FlightLog:
    unknown = sorted(set(columns) - set(COLUMNS))
    if unknown:
        raise LogError(f"the CSV column mapping names non-canonical columns {unknown}.")
    try:
        raw = pd.read_csv(path)
    except FileNotFoundError as exc:
        raise LogError(f"the log file {path} does not exist.") from exc
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise LogError(f"the CSV file {path} is empty or corrupt ({exc}).") from exc
    absent = [src for src in columns.values() if src not in raw.columns]
    if absent:
        raise LogError(
            f"the CSV file {path.name} has no column '{absent[0]}', which the mapping names."
        )
    data = pd.DataFrame({canon: raw[src] for canon, src in columns.items()})
    meta = LogMetadata(
        source_file=path.name,
        source_format="csv",
        channel_sources={c: s for c, s in sorted(columns.items())},
    )
    return FlightLog(data, meta)
