"""The drop panels of the paper's Fig. 16 (a–g) as one zoomable plotly figure: shared time
axis, hover with units, stage changes as labelled vertical lines (channels and labels from
`harness.flight.plots.DROP_PANELS`)."""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from harness.flight.plots import DROP_PANELS
from harness.view.page import TEMPLATE

Channel = tuple[str, str]  # (column, axis label with its unit in parentheses)

#: The replay compares roll too: Fig. 16 plus φ fills the eighth panel.
ROLL: Channel = ("phi_deg", "roll φ (°)")
TIME_LABEL = "time since release (s)"


def unit_of(label: str) -> str:
    """The unit in an axis label's trailing parentheses ('' when it has none)."""
    found = re.search(r"\(([^()]*)\)\s*$", label)
    return found.group(1) if found else ""


def name_of(label: str) -> str:
    """An axis label without its unit."""
    return re.sub(r"\s*\([^()]*\)\s*$", "", label)


@dataclass(frozen=True)
class Style:
    """How one side's traces look: legend name, colour, width, opacity, dash."""

    name: str
    color: str = "#1f77b4"
    width: float = 1.6
    opacity: float = 1.0
    dash: str = "solid"


def panels_figure(channels: Sequence[Channel] = DROP_PANELS, height_px: int = 900):
    """An empty figure with one panel per channel on a two-column grid, time axes shared."""
    from plotly.subplots import make_subplots

    rows = math.ceil(len(channels) / 2)
    fig = make_subplots(
        rows=rows,
        cols=2,
        shared_xaxes="all",
        vertical_spacing=0.07,
        horizontal_spacing=0.07,
        subplot_titles=[label for _, label in channels],
    )
    fig.update_layout(
        template=TEMPLATE,
        height=height_px,
        hovermode="closest",
        margin=dict(t=60, b=50),
        legend=dict(orientation="h", y=1.06, x=0),
        uirevision="keep",
    )
    for k in range(len(channels)):
        row, col = _cell(k)
        fig.update_xaxes(showticklabels=True, row=row, col=col)
        if k >= len(channels) - 2:
            fig.update_xaxes(title_text=TIME_LABEL, row=row, col=col)
    return fig


def _cell(k: int) -> tuple[int, int]:
    return k // 2 + 1, k % 2 + 1


def add_side(
    fig, frame: pd.DataFrame | None, channels: Sequence[Channel], style: Style, legend: bool = True
) -> list[int]:
    """One trace per channel (the frame's `t_s` against the channel; empty when `frame` is
    None, for a trace the page fills on selection); return the new traces' indices."""
    import plotly.graph_objects as go

    indices = []
    for k, (column, label) in enumerate(channels):
        row, col = _cell(k)
        has = frame is not None and column in frame
        fig.add_trace(
            go.Scatter(
                x=frame["t_s"].to_numpy(float) if has else [],
                y=frame[column].to_numpy(float) if has else [],
                mode="lines",
                name=style.name,
                legendgroup=style.name,
                showlegend=legend and k == 0,
                opacity=style.opacity,
                line=dict(color=style.color, width=style.width, dash=style.dash),
                hovertemplate=_hover(style.name, label),
            ),
            row=row,
            col=col,
        )
        indices.append(len(fig.data) - 1)
    return indices


def add_command(fig, frame: pd.DataFrame | None, channels: Sequence[Channel]) -> int:
    """θc (dashed, on the θ panel) from the frame's `theta_cmd_deg`; return its index."""
    import plotly.graph_objects as go

    k = [c for c, _ in channels].index("theta_deg")
    row, col = _cell(k)
    has = frame is not None and "theta_cmd_deg" in frame
    fig.add_trace(
        go.Scatter(
            x=frame["t_s"].to_numpy(float) if has else [],
            y=frame["theta_cmd_deg"].to_numpy(float) if has else [],
            mode="lines",
            name="θc command",
            line=dict(color="black", width=1.1, dash="dash"),
            hovertemplate=_hover("θc command", "pitch θc (°)"),
        ),
        row=row,
        col=col,
    )
    return len(fig.data) - 1


def _hover(name: str, label: str) -> str:
    unit = unit_of(label)
    return f"{name}<br>t = %{{x:.2f}} s<br>{name_of(label)} = %{{y:.2f}} {unit}<extra></extra>"


def stage_times(frame: pd.DataFrame) -> dict[int, float]:
    """The entry time (s) of every stage the `stage` column changes to."""
    stage, t = frame["stage"].to_numpy(float), frame["t_s"].to_numpy(float)
    ok = np.isfinite(stage)
    stage, t = stage[ok], t[ok]
    changes = np.flatnonzero(stage[1:] != stage[:-1]) + 1
    return {int(stage[i]): float(t[i]) for i in changes}


def drop_panels(style: Style, frame: pd.DataFrame | None = None):
    """The Fig. 16 panels of one drop: its traces in `style`, θc, and its stage changes (empty
    traces the page fills when `frame` is None)."""
    fig = panels_figure(DROP_PANELS)
    add_side(fig, frame, DROP_PANELS, style)
    add_command(fig, frame, DROP_PANELS)
    if frame is not None:
        fig.update_layout(shapes=stage_shapes(frame, len(DROP_PANELS)))
    return fig


def stage_shapes(
    frame: pd.DataFrame, n_panels: int = len(DROP_PANELS), color: str = "#888", prefix: str = ""
) -> list[dict]:
    """A dotted vertical line per stage entry of `frame` on every panel, labelled on the
    first."""
    shapes = []
    for stage, t in sorted(stage_times(frame).items()):
        if not math.isfinite(t):
            continue
        for k in range(n_panels):
            axis = "" if k == 0 else str(k + 1)
            shape = {
                "type": "line",
                "xref": f"x{axis}",
                "yref": f"y{axis} domain",
                "x0": t,
                "x1": t,
                "y0": 0,
                "y1": 1,
                "line": {"color": color, "width": 1, "dash": "dot"},
            }
            if k == 0:
                shape["label"] = {
                    "text": f"{prefix}stage {stage}",
                    "textangle": -90,
                    "textposition": "end",
                    "font": {"size": 10, "color": color},
                    "xanchor": "right",
                }
            shapes.append(shape)
    return shapes
