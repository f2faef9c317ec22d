"""Figures of a tuning run in the paper's style: Fig. 7 (rp counts per generation), Fig. 8
(fitness of the final Ps), Fig. 10 (mean and min of each objective of Ps per generation, the
priority-mode generations shaded)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.collections import PolyCollection

from harness.common.figures import save_figure

# (column, label) of the four physical objectives, in the order of Figs. 8 and 10.
METRIC_PANELS = (
    ("az_max_mps2", "a_z,max (m/s²)"),
    ("vi_max_mps", "V_I,max (m/s)"),
    ("hd_max_m", "H_d,max (m)"),
    ("alpha_max_deg", "α_max (°)"),
)
RP_VALUES = (1.0, 1.5, 3.0)
SHADE = "#f6d7b0"  # the paper's skin colour for adaptive-mode generations
MEAN_COLOR, MIN_COLOR = "tab:blue", "tab:red"
BAR_WIDTH = 0.85  # generations


def _titled(text: str, conditions: str) -> str:
    """A figure's title, after the run's conditions when given ("tune: Strategy B, ...")."""
    return f"{conditions}\n{text}" if conditions else text


def rp_counts_figure(
    history: pd.DataFrame, failed_value: float, conditions: str = ""
) -> plt.Figure:
    """Fig. 7: number of individuals per rp value in each generation (stacked bars): the
    paper's 1, 1.5, 3 and the failed value, and any other rp a robust run produces. Each rp
    value's bars are one collection (a patch per bar would cost half a second to draw)."""
    gens = np.sort(history["generation"].unique())
    fig, ax = plt.subplots(figsize=(9, 4))
    bottom = np.zeros(len(gens))
    values = sorted({*RP_VALUES, *history["rp"].unique()} - {failed_value})
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    left, right = gens - 0.5 * BAR_WIDTH, gens + 0.5 * BAR_WIDTH
    for i, value in enumerate((*values, failed_value)):
        counts = (
            history[history["rp"] == value]
            .groupby("generation")
            .size()
            .reindex(gens, fill_value=0)
            .to_numpy()
        )
        top = bottom + counts
        corners = [(left, bottom), (left, top), (right, top), (right, bottom)]
        bars = np.stack([np.column_stack(corner) for corner in corners], axis=1)
        color = colors[i % len(colors)]
        ax.add_collection(PolyCollection(bars, facecolor=color, lw=0, label=f"rp = {value:g}"))
        bottom = top
    ax.autoscale_view()
    ax.set_ylim(0.0, max(bottom.max(), 1.0))  # the population fills the axes, as bars would
    ax.set_xlabel("generation")
    ax.set_ylabel("N_r (individuals)")
    ax.set_title(_titled("individuals per robustness value rp", conditions))
    ax.legend(fontsize=8, ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.15))
    fig.tight_layout()
    return fig


def final_ps_figure(history: pd.DataFrame, failed_value: float, conditions: str = "") -> plt.Figure:
    """Fig. 8: each objective of the final generation's Ps members; the mean line and the
    title's mean and min are over the members that passed their nominal drop (a failed one's
    objectives are the failed value, not a flight's)."""
    last = history[history["generation"] == history["generation"].max()]
    ps = last[last["ps_position"] >= 0].sort_values("ps_position")
    passed = ps["rp"].to_numpy() < failed_value
    fig, axes = plt.subplots(1, 4, figsize=(12, 3.6))
    for ax, (column, label) in zip(axes, METRIC_PANELS):
        values = ps[column].to_numpy()
        robust = ps["rp"].to_numpy() == 1.0
        groups = ((robust, MEAN_COLOR, "rp = 1"), (passed & ~robust, "tab:orange", "rp > 1"))
        for mask, color, name in groups:
            ax.plot(ps["ps_position"][mask], values[mask], "o", color=color, ms=4, label=name)
        if passed.any():
            ok = values[passed]
            ax.axhline(ok.mean(), color=MIN_COLOR, lw=1.0, ls="--", label="mean")
            stats = f"mean {ok.mean():.3f}, min {ok.min():.3f}"
        else:
            stats = "no member passed"
        ax.set_title(f"{label}\n{stats}", fontsize=9)
        ax.set_ylabel(label)
        ax.set_xlabel("Ps member")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8)
    generation = int(last["generation"].iloc[0])
    fig.suptitle(_titled(
        f"fitness of Ps in the final generation ({generation}): {int(passed.sum())} of "
        f"{len(ps)} passed their nominal drop; mean and min over those (failed members not shown)",
        conditions,
    ))  # fmt: skip
    fig.tight_layout()
    return fig


def evolution_figure(
    history: pd.DataFrame, failed_value: float, conditions: str = ""
) -> plt.Figure:
    """Fig. 10: mean (left axis, blue) and min (right axis, red) of each objective over the Ps
    members that passed their nominal drop, per generation (markers, so that a lone generation
    shows); priority-mode generations shaded; a note when no member ever passed."""
    ps = history[(history["ps_position"] >= 0) & (history["rp"] < failed_value)]
    stats = ps.groupby("generation")[[c for c, _ in METRIC_PANELS]].agg(["mean", "min"])
    modes = history.groupby("generation")["mode"].first()
    # constrained layout leaves each panel room for both its axes' labels (tight_layout let
    # a right axis's label run into the next panel's left one)
    fig, axes = plt.subplots(2, 2, figsize=(13, 7), sharex=True, layout="constrained")
    for ax, (column, label) in zip(axes.ravel(), METRIC_PANELS):
        _shade(ax, modes)
        ax.plot(stats.index, stats[(column, "mean")], "o-", color=MEAN_COLOR, lw=1.4, ms=6)
        ax.set_ylabel(f"mean {label}", color=MEAN_COLOR)
        twin = ax.twinx()
        twin.plot(stats.index, stats[(column, "min")], ".-", color=MIN_COLOR, lw=1.2, ms=4)
        twin.set_ylabel(f"min {label}", color=MIN_COLOR)
        for axis, color in ((ax, MEAN_COLOR), (twin, MIN_COLOR)):
            axis.ticklabel_format(axis="y", useOffset=False)  # 25.2, not 0.2 with +2.5e1
            axis.tick_params(axis="y", colors=color)
        ax.set_xlim(modes.index.min() - 0.5, modes.index.max() + 0.5)
        if stats.empty:
            ax.text(0.5, 0.5, "no Ps member passed its nominal drop\nin any generation",
                    ha="center", va="center", transform=ax.transAxes, color="0.3")  # fmt: skip
        ax.grid(True, alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("generation")
    fig.suptitle(_titled(
        "Ps objectives per generation, over the members that passed their nominal drop "
        "(shaded: priority mode)",
        conditions,
    ))  # fmt: skip
    return fig


def _shade(ax: plt.Axes, modes: pd.Series) -> None:
    """One span per run of consecutive priority-mode generations."""
    priority = (modes == "priority").to_numpy()
    edges = np.flatnonzero(np.diff(np.concatenate([[0], priority.astype(int), [0]])))
    generations = modes.index.to_numpy()
    for start, stop in zip(edges[::2], edges[1::2]):
        ax.axvspan(generations[start] - 0.5, generations[stop - 1] + 0.5, color=SHADE, lw=0)


def write_tuning_figures(
    history: pd.DataFrame, out: Path, failed_value: float, conditions: str = ""
) -> list[Path]:
    """Write fig7_rp_counts.png, fig8_final_ps.png and fig10_objectives.png into `out`, each
    titled with the run's `conditions` when given."""
    figures = {
        "fig7_rp_counts.png": rp_counts_figure(history, failed_value, conditions),
        "fig8_final_ps.png": final_ps_figure(history, failed_value, conditions),
        "fig10_objectives.png": evolution_figure(history, failed_value, conditions),
    }
    paths = []
    for name, fig in figures.items():
        save_figure(fig, out / name)
        paths.append(out / name)
    return paths
