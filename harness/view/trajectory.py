"""The drop in 3-D: north, east and altitude of each side's path, coloured by stage, with an
attitude glyph every 0.5 s (harness/flight/track.py: the path integrated from the ground
velocity, release at the origin).

A glyph is the aircraft's body x axis (the nose, long) and y axis (the right wing, short) drawn
from its position with the Euler angles (φ, θ, ψ; JSBSim's 3-2-1 convention, NED), so that the
nose-down hang, the pull-up and a yaw or roll read at a glance. A replay draws both sides, the
flight log wide and light under the simulation.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from harness.flight.track import attitude_marks, track
from harness.view.page import TEMPLATE, TraceUpdate, rounded

STAGE_COLORS = {1: "#7f7f7f", 2: "#ff7f0e", 3: "#1f77b4", 4: "#2ca02c"}
STAGE_NAMES = {1: "release standby", 2: "pull-up preparation", 3: "pull-up control",
               4: "mission cruise"}  # fmt: skip
GLYPH_EVERY_S = 0.5
TRACK_NEEDS = ("t_s", "alt_m", "vn_mps", "ve_mps", "phi_deg", "theta_deg", "psi_deg")
"""The columns a time series needs for its 3-D path (a drop's timeseries.csv has them)."""


@dataclass(frozen=True)
class Side:
    """One flown path on the figure: its name, time series, glyph colour, line width and dash."""

    name: str
    frame: pd.DataFrame | None
    color: str = "#222222"
    width: float = 7.0
    dash: str = "solid"
    opacity: float = 1.0


def has_track(frame: pd.DataFrame) -> bool:
    """Whether a time series holds what its 3-D path needs."""
    return all(c in frame for c in TRACK_NEEDS)


def body_axes(phi_deg, theta_deg, psi_deg) -> tuple[np.ndarray, np.ndarray]:
    """The body x (nose) and y (right wing) axes in (east, north, up) of Euler angles in deg
    (arrays): the first two columns of the body-to-NED rotation, NED turned to ENU."""
    phi, theta, psi = (np.radians(np.asarray(a, float)) for a in (phi_deg, theta_deg, psi_deg))
    cphi, sphi, cth, sth, cpsi, spsi = (
        np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi),
    )  # fmt: skip
    nose_ned = np.stack([cth * cpsi, cth * spsi, -sth], axis=-1)
    wing_ned = np.stack(
        [cpsi * sth * sphi - spsi * cphi, spsi * sth * sphi + cpsi * cphi, cth * sphi], axis=-1
    )
    enu = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # rows: E, N, U
    return nose_ned @ enu.T, wing_ned @ enu.T


def track_series(frame: pd.DataFrame) -> dict[str, list]:
    """The 3-D drawing of one time series as plain lists (the page's JSON): the free flight's
    path `track_east_m`, `track_north_m`, `track_alt_m` with its `track_stage`, and the glyph
    segments `glyph_e`, `glyph_n`, `glyph_u` (null between segments)."""
    path = track(frame[frame["t_s"] >= 0.0])
    if path.empty:
        return {k: [] for k in SERIES_KEYS}
    out = {
        "track_east_m": rounded(path["east_m"], 2),
        "track_north_m": rounded(path["north_m"], 2),
        "track_alt_m": rounded(path["alt_m"], 2),
        "track_stage": [int(s) if math.isfinite(s) else 0 for s in path["stage"]],
    }
    marks = attitude_marks(path, GLYPH_EVERY_S)
    size = _glyph_size_m(path)
    nose, wing = body_axes(marks["phi_deg"], marks["theta_deg"], marks["psi_deg"])
    at = marks[["east_m", "north_m", "alt_m"]].to_numpy(float)
    glyph: list[list[float | None]] = [[], [], []]
    for p, n, w in zip(at, nose, wing):
        for a, b in ((p, p + size * n), (p - 0.35 * size * w, p + 0.35 * size * w)):
            for axis in range(3):
                glyph[axis] += [_r(a[axis]), _r(b[axis]), None]
    return out | {"glyph_e": glyph[0], "glyph_n": glyph[1], "glyph_u": glyph[2]}


SERIES_KEYS = ("track_east_m", "track_north_m", "track_alt_m", "track_stage", "glyph_e",
               "glyph_n", "glyph_u")  # fmt: skip


def trajectory_figure(
    sides: Sequence[Side], height_px: int = 640, selectable: Sequence[dict[str, list]] = ()
):
    """The 3-D figure of the sides: per side its path (coloured by stage) and its glyphs (in
    the side's colour); a side's frame None leaves its two traces empty, for the page to fill
    with a selected record's `track_series` (one of `selectable`, which sets the axes' ranges
    then)."""
    import plotly.graph_objects as go

    fig = go.Figure()
    drawn = [track_series(side.frame) for side in sides if side.frame is not None]
    for k, side in enumerate(sides):
        series = track_series(side.frame) if side.frame is not None else {}
        fig.add_trace(_path_trace(go, series, side, colorbar=k == 0))
        fig.add_trace(
            go.Scatter3d(
                x=series.get("glyph_e", []),
                y=series.get("glyph_n", []),
                z=series.get("glyph_u", []),
                mode="lines",
                name=f"{side.name}: attitude every {GLYPH_EVERY_S:g} s (nose, wings)",
                line=dict(color=side.color, width=2),
                opacity=side.opacity,
                hoverinfo="skip",
            )
        )
    fig.update_layout(
        template=TEMPLATE,
        height=height_px,
        margin=dict(l=0, r=0, t=30, b=0),
        legend=dict(orientation="h", y=1.02, x=0),
        scene=_scene([*drawn, *selectable]),
        uirevision="keep",
    )
    return fig


MIN_SPAN = 0.3  # each axis spans at least this share of the largest extent


def _scene(series: Sequence[dict[str, list]]) -> dict:
    """Axes in true proportions around every path of `series`, each axis at least MIN_SPAN of
    the largest extent (a drop straight along its heading is not drawn as a flat sheet)."""
    keys = ("track_east_m", "track_north_m", "track_alt_m")
    values = [[v for s in series for v in s.get(k, []) if v is not None] for k in keys]
    scene = dict(
        xaxis_title="east (m)", yaxis_title="north (m)", zaxis_title="altitude (m)",
        camera=dict(eye=dict(x=1.05, y=-1.05, z=0.5)),
    )  # fmt: skip
    if not all(values):
        return scene | {"aspectmode": "cube"}
    lo, hi = np.array([min(v) for v in values]), np.array([max(v) for v in values])
    half = np.maximum(0.5 * (hi - lo), 0.5 * MIN_SPAN * float(np.max(hi - lo))) + 1.0
    mid = 0.5 * (lo + hi)
    for axis, m, h in zip(("xaxis", "yaxis", "zaxis"), mid, half):
        scene[axis] = dict(title=scene.pop(f"{axis}_title"), range=[m - h, m + h])
    ratio = half / half.max()
    return scene | {"aspectmode": "manual",
                    "aspectratio": dict(x=ratio[0], y=ratio[1], z=ratio[2])}  # fmt: skip


def _path_trace(go, series: dict[str, list], side: Side, colorbar: bool):
    """A side's path, one line coloured by stage (a discrete colour scale over stages 1-4)."""
    scale = []
    for k in range(1, 5):
        scale += [((k - 1) / 4, STAGE_COLORS[k]), (k / 4, STAGE_COLORS[k])]
    return go.Scatter3d(
        x=series.get("track_east_m", []),
        y=series.get("track_north_m", []),
        z=series.get("track_alt_m", []),
        mode="lines",
        name=f"{side.name}: path, coloured by stage",
        opacity=side.opacity,
        line=dict(
            color=series.get("track_stage", []), colorscale=scale, cmin=0.5, cmax=4.5,
            width=side.width, dash=side.dash, showscale=colorbar,
            colorbar=dict(title="stage", tickvals=[1, 2, 3, 4], len=0.6,
                          ticktext=[f"{k} {STAGE_NAMES[k]}" for k in range(1, 5)]),
        ),
        hovertemplate=f"{side.name}<br>east %{{x}} m, north %{{y}} m<br>altitude %{{z}} m"
        "<extra></extra>",
    )  # fmt: skip


def _glyph_size_m(path: pd.DataFrame) -> float:
    """A glyph's nose length: 6 % of the path's largest extent, at least 2 m."""
    extent = max(float(np.ptp(path[c].to_numpy(float))) for c in ("north_m", "east_m", "alt_m"))
    return max(2.0, 0.06 * extent)


def _r(value: float) -> float | None:
    return round(float(value), 2) if math.isfinite(value) else None


def trajectory_updates(figure: str) -> list[TraceUpdate]:
    """The trace updates that draw a selected record's `track_series` on the two traces of a
    one-side `trajectory_figure` whose frame was None."""
    return [
        TraceUpdate(figure, (0,), "track_east_m", ("track_north_m",), ("track_alt_m",),
                    ("track_stage",), shapes=False),
        TraceUpdate(figure, (1,), "glyph_e", ("glyph_n",), ("glyph_u",), shapes=False),
    ]  # fmt: skip
