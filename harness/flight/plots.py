"""Figures in the style of the paper: the drop panels of Fig. 16 (a–g)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from harness.common.figures import pyplot

if TYPE_CHECKING:
    import matplotlib.pyplot as plt
    import pandas as pd

# (column, axis label) of the seven panels of the paper's Fig. 16, a to g.
DROP_PANELS = (
    ("alt_m", "altitude (m)"),
    ("ias_mps", "IAS (m/s)"),
    ("q_dps", "pitch rate q (°/s)"),
    ("theta_deg", "pitch θ (°)"),
    ("az_mps2", "a_z (m/s²)"),
    ("elevator_cmd_deg", "elevator cmd (°)"),
    ("throttle_cmd", "throttle"),
)


@dataclass(frozen=True)
class Trace:
    """One time series drawn on every panel; `frame` has `t_s` and the panel columns."""

    frame: pd.DataFrame
    label: str = ""
    color: str = "C0"
    alpha: float = 1.0
    linewidth: float = 1.4
    show_command: bool = True  # draw θc on the θ panel and stage changes


def drop_figure(traces: Sequence[Trace], title: str = "") -> plt.Figure:
    """The seven panels (Fig. 16 a–g) with every trace overlaid, stage changes marked."""
    fig, axes = pyplot().subplots(4, 2, figsize=(11, 11), sharex=True)
    flat = axes.ravel()
    for ax, (column, label) in zip(flat, DROP_PANELS):
        for bundle in _bundles([tr for tr in traces if column in tr.frame]):
            _draw(ax, bundle, column)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    theta_ax = flat[3]
    for tr in traces:
        if _has_command(tr):
            theta_ax.plot(
                tr.frame["t_s"], tr.frame["theta_cmd_deg"], "--", color="k", lw=1.0, label="θc"
            )
    for tr in traces:
        if tr.show_command and "stage" in tr.frame:
            _mark_stages(flat[:7], tr.frame)
    _legend_once(flat, traces)
    flat[7].axis("off")
    flat[6].set_xlabel("time since release (s)")
    flat[5].tick_params(labelbottom=True)
    flat[5].set_xlabel("time since release (s)")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def _bundles(traces: Sequence[Trace]) -> list[list[Trace]]:
    """Runs of traces drawn alike: each a trace and the unlabelled ones after it in its colour,
    opacity and width (a Monte Carlo's hundreds of runs are a few bundles)."""

    def style(tr: Trace) -> tuple[str, float, float]:
        return tr.color, tr.alpha, tr.linewidth

    bundles: list[list[Trace]] = []
    for tr in traces:
        if bundles and not tr.label and style(bundles[-1][0]) == style(tr):
            bundles[-1].append(tr)
        else:
            bundles.append([tr])
    return bundles


def _draw(ax: plt.Axes, bundle: list[Trace], column: str) -> None:
    """A bundle's traces of `column` against time: one line, or one collection of lines (a
    line per trace costs a Monte Carlo's envelope most of its drawing time)."""
    head = bundle[0]
    style = {"color": head.color, "alpha": head.alpha, "label": head.label or None}
    if len(bundle) == 1:
        ax.plot(head.frame["t_s"], head.frame[column], lw=head.linewidth, **style)
        return
    import numpy as np
    from matplotlib.collections import LineCollection

    # column by column: a two-column selection costs pandas a new index and frame (1.5 ms)
    lines = [
        np.column_stack((tr.frame["t_s"].to_numpy(), tr.frame[column].to_numpy())) for tr in bundle
    ]
    ends = {"capstyle": "projecting", "joinstyle": "round"}  # as a line (Line2D) draws them
    ax.add_collection(LineCollection(lines, linewidths=head.linewidth, zorder=2, **ends, **style))
    ax.autoscale_view()


def _mark_stages(axes: Sequence[plt.Axes], frame: pd.DataFrame) -> None:
    stage = frame["stage"].to_numpy()
    changes = (stage[1:] != stage[:-1]).nonzero()[0] + 1
    for i in changes:
        t = frame["t_s"].iloc[i]
        for ax in axes:
            ax.axvline(t, color="0.5", ls=":", lw=0.9)
        axes[0].annotate(
            f"stage {int(stage[i])}",
            (t, 1.0),
            xycoords=("data", "axes fraction"),
            rotation=90,
            va="top",
            ha="right",
            fontsize=8,
            color="0.35",
        )


def _legend_once(axes: Sequence[plt.Axes], traces: Sequence[Trace]) -> None:
    labelled = [tr for tr in traces if tr.label]
    handles, _ = axes[0].get_legend_handles_labels()  # none when no trace has the first panel
    if 0 < len(labelled) <= 6 and handles:
        axes[0].legend(fontsize=8, loc="lower left")
    if any(map(_has_command, traces)):
        axes[3].legend(fontsize=8, loc="lower right")


def _has_command(trace: Trace) -> bool:
    """Whether a trace has a θc to draw (an open-loop replay has none: all NaN)."""
    frame = trace.frame
    return trace.show_command and "theta_cmd_deg" in frame and frame["theta_cmd_deg"].notna().any()
