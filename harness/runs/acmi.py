"""Tacview ACMI 2.2 text files of drops: `--acmi FILE` of run-drop, monte-carlo and replay.

The format (Tacview's "Technical Reference – ACMI flight recordings 2.2"): the two header lines
`FileType=text/acmi/tacview` and `FileVersion=2.2`; global properties on object 0
(`ReferenceTime`, `ReferenceLongitude`, `ReferenceLatitude`, `Title`, ...); then time frames,
each a `#seconds` line (seconds after ReferenceTime, increasing) followed by one line per
object, `hexid,T=lon|lat|alt|roll|pitch|yaw,Property=value,...` with longitude and latitude in
degrees relative to the reference point, altitude in m, the Euler angles in degrees. An object's
first line names it (`Name`, `Type`, `Color`).

The drop has no geographic place: the release point sits at the reference point REFERENCE
(longitude, latitude deg), and north and east offsets (harness/flight/track.py) turn into
degrees on a sphere of the WGS-84 equatorial radius (10 decimals: 1 cm). Only the free flight
is written (t >= 0: the tethered hang does not move). Each side (a simulation, a flight log) is
one object.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from harness.common.files import write_text_atomic
from harness.config.study import Study
from harness.flight.track import track

if TYPE_CHECKING:
    import pandas as pd

HEADER = ("FileType=text/acmi/tacview", "FileVersion=2.2")
REFERENCE = (0.0, 0.0)  # longitude, latitude (deg) of the release point
REFERENCE_TIME = "2025-01-01T00:00:00Z"  # the drop has no date; Tacview needs one
EARTH_RADIUS_M = 6_378_137.0
FRAME_EVERY_S = 0.05  # one time frame every 50 ms (20 Hz)
COLORS = ("Blue", "Red", "Green", "Orange", "Violet")
FIRST_ID = 0x101


def acmi_text(sides: Sequence[tuple[str, pd.DataFrame]], study: Study, title: str) -> str:
    """The ACMI text of the sides [(name, time series)], one object each."""
    lines = [
        *HEADER,
        f"0,ReferenceTime={REFERENCE_TIME}",
        f"0,ReferenceLongitude={REFERENCE[0]:g}",
        f"0,ReferenceLatitude={REFERENCE[1]:g}",
        f"0,Title={_escape(title)}",
        f"0,DataSource={_escape(f'pullup-jsb, study {study.source}')}",
        f"0,Comments={_escape(f'aircraft {study.aircraft.folder.name}')}",
    ]
    frames: dict[float, list[str]] = {}
    for k, (name, series) in enumerate(sides):
        oid = f"{FIRST_ID + k:x}"
        for j, row in enumerate(_rows(series)):
            t, north, east, alt, phi, theta, psi = row
            lon = REFERENCE[0] + math.degrees(east / EARTH_RADIUS_M)
            lat = REFERENCE[1] + math.degrees(north / EARTH_RADIUS_M)
            line = f"{oid},T={lon:.10f}|{lat:.10f}|{alt:.2f}|{phi:.2f}|{theta:.2f}|{psi:.2f}"
            if j == 0:
                color = COLORS[k % len(COLORS)]
                line += f",Type=Air+FixedWing,Name={_escape(name)},Color={color}"
            frames.setdefault(t, []).append(line)
    for t in sorted(frames):
        lines.append(f"#{t:.3f}")
        lines.extend(frames[t])
    return "\n".join(lines) + "\n"


def _rows(series: pd.DataFrame):
    """(t, north, east, alt, φ, θ, ψ) of the free flight: the first finite row at or after
    every FRAME_EVERY_S from the release, at its own time (ms)."""
    path = track(series)
    columns = ("t_s", "north_m", "east_m", "alt_m", "phi_deg", "theta_deg", "psi_deg")
    due = 0.0
    for row in path[list(columns)].itertuples(index=False):
        t = row[0]
        if t < due - 1e-9 or not all(math.isfinite(v) for v in row):
            continue
        due = (math.floor(t / FRAME_EVERY_S + 1e-6) + 1) * FRAME_EVERY_S
        yield (round(t, 3), *row[1:])


def _escape(text: str) -> str:
    """A property value: commas escaped with a backslash, no line breaks (the format's rule)."""
    return str(text).replace("\\", "\\\\").replace(",", "\\,").replace("\n", " ")


def write_acmi(path: Path, sides: Sequence[tuple[str, pd.DataFrame]], study: Study,
               title: str) -> Path:  # fmt: skip
    """Write the ACMI file of the sides atomically; return its path."""
    write_text_atomic(path, acmi_text(sides, study, title))
    return path


def check_acmi_path(path: Path, force: bool = False) -> None:
    """Before the work: the ACMI file's folder writable, an existing file kept unless `force`
    (OutputError, one sentence)."""
    from harness.common.files import OutputError, check_writable

    path = Path(path)
    if path.is_dir():
        raise OutputError(f"ACMI file {path} is a folder")
    if path.exists() and not force:
        raise OutputError(f"ACMI file {path} exists; pass --force to replace it")
    check_writable(path.parent)
