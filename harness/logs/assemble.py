"""Merge per-topic channels, each on its own clock, into one uniformly sampled FlightLog."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from harness.logs.mapping import SurfaceMapping
from harness.logs.schema import (
    COLUMNS,
    REQUIRED,
    FlightLog,
    LogError,
    LogMetadata,
    resample_channel,
    uniform_grid,
)

DEFAULT_RATE_HZ = 50.0


@dataclass(frozen=True)
class Channel:
    """One canonical channel as logged: times (s, source clock), values (SI), and its origin."""

    t_s: np.ndarray
    values: np.ndarray
    source: str


def channel(t_s: np.ndarray, values: np.ndarray, source: str) -> Channel:
    """Build a Channel, sorted by time with duplicate and non-finite times dropped."""
    t = np.asarray(t_s, dtype=float)
    v = np.asarray(values, dtype=float)
    ok = np.isfinite(t)
    t, v = t[ok], v[ok]
    t, idx = np.unique(t, return_index=True)
    return Channel(t, v[idx], source)


Lookup = Callable[[str], "tuple[np.ndarray, np.ndarray] | None"]


def commands(lookup: Lookup, mapping: SurfaceMapping) -> dict[str, Channel]:
    """Surface and throttle commands from a source -> (t_s, raw) lookup, converted by mapping."""
    out: dict[str, Channel] = {}
    for name, ch, conv in (
        ("elevator_cmd_deg", mapping.elevator, "to_deg"),
        ("aileron_cmd_deg", mapping.aileron, "to_deg"),
        ("throttle_cmd", mapping.throttle, "to_throttle"),
    ):
        found = lookup(ch.source) if ch is not None else None
        if found is not None:
            out[name] = channel(found[0], getattr(ch, conv)(found[1]), ch.source)
    return out


def _span(channels: dict[str, Channel]) -> tuple[float, float]:
    """Time span (s) covered by every required channel."""
    spans = []
    for name in REQUIRED[1:]:
        ch = channels.get(name)
        ok = np.isfinite(ch.values) if ch is not None else np.zeros(0, bool)
        if ok.sum() < 2:
            raise LogError(f"the log has no usable samples for the required channel '{name}'.")
        spans.append((ch.t_s[ok][0], ch.t_s[ok][-1]))
    start, end = max(s[0] for s in spans), min(s[1] for s in spans)
    if end <= start:
        raise LogError("the required channels (altitude and attitude) never overlap in time.")
    return start, end


def assemble(
    channels: dict[str, Channel],
    *,
    source_file: str,
    source_format: str,
    mapping: SurfaceMapping,
    rate_hz: float = DEFAULT_RATE_HZ,
    notes: tuple[str, ...] = (),
) -> FlightLog:
    """Resample channels onto a uniform rate_hz grid over the span of the required channels."""
    start, end = _span(channels)
    grid = uniform_grid(start, end, rate_hz)
    cols = {"t_s": grid - start}
    for name in COLUMNS[1:]:
        ch = channels.get(name)
        cols[name] = (
            resample_channel(name, ch.t_s, ch.values, grid)
            if ch is not None
            else np.full(grid.shape, np.nan)
        )
    meta = LogMetadata(
        source_file=source_file,
        source_format=source_format,
        surface_mapping=mapping.to_dict(),
        sample_rate_hz=float(rate_hz),
        time_offset_s=float(start),
        channel_sources={k: v.source for k, v in sorted(channels.items())},
        notes=notes,
    )
    return FlightLog(pd.DataFrame(cols), meta)
