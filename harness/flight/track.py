"""A drop's path in 3-D: north and east from the NED ground velocity, altitude and attitude.

The recorded time series and the canonical flight log (docs/log-schema.md) carry the ground
velocity (vn, ve m/s) but no horizontal position: the track integrates it by the trapezoid rule
from the first row (the release point at north = east = 0). Both the view's 3-D panel and the
Tacview ACMI export (harness/runs/acmi.py) read it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pandas as pd

TRACK_COLUMNS = (
    "t_s", "north_m", "east_m", "alt_m", "phi_deg", "theta_deg", "psi_deg", "stage",
)  # fmt: skip
"""The track's columns: time since release (s), position (m north and east of the first row,
altitude m), attitude (deg) and stage (NaN where the source has none)."""


def track(frame: pd.DataFrame) -> pd.DataFrame:
    """The 3-D track of a time series with t_s, alt_m, vn_mps, ve_mps and the Euler angles
    (a drop's timeseries, a log's canonical frame): TRACK_COLUMNS, rows with a finite time."""
    import numpy as np
    import pandas as pd

    frame = frame[np.isfinite(frame["t_s"].to_numpy(float))]
    t = frame["t_s"].to_numpy(float)
    out = {"t_s": t}
    for name, column in (("north_m", "vn_mps"), ("east_m", "ve_mps")):
        v = np.nan_to_num(frame[column].to_numpy(float)) if column in frame else np.zeros_like(t)
        steps = 0.5 * (v[1:] + v[:-1]) * np.diff(t)
        out[name] = np.concatenate(([0.0], np.cumsum(steps)))
    for column in ("alt_m", "phi_deg", "theta_deg", "psi_deg", "stage"):
        out[column] = frame[column].to_numpy(float) if column in frame else np.full_like(t, np.nan)
    return pd.DataFrame(out, columns=list(TRACK_COLUMNS))


def attitude_marks(path: pd.DataFrame, every_s: float = 0.5) -> pd.DataFrame:
    """The rows of a track nearest to every `every_s` seconds from its first (the 3-D panel's
    attitude glyphs)."""
    import numpy as np

    t = path["t_s"].to_numpy(float)
    if len(t) == 0:
        return path
    marks = np.arange(t[0], t[-1] + 1e-9, every_s)
    rows = np.unique(np.clip(np.searchsorted(t, marks), 0, len(t) - 1))
    return path.iloc[rows]
