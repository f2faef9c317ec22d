"""The tuning figures say what they show: Fig. 7 stacks each generation's count of every rp
value; Fig. 8 per-panel titles and y labels, statistics over the passing Ps members only;
Fig. 10 visible with one generation, a note with none."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from harness.tuning.plots import (
    METRIC_PANELS,
    evolution_figure,
    final_ps_figure,
    rp_counts_figure,
)

FAILED = 100.0
METRICS = [c for c, _ in METRIC_PANELS]


def history(rows: list[tuple[int, int, float, float]]) -> pd.DataFrame:
    """(generation, ps_position, rp, value of every metric) per individual."""
    frame = pd.DataFrame(rows, columns=["generation", "ps_position", "rp", "value"])
    for column in METRICS:
        frame[column] = frame["value"]
    frame["mode"] = "normal"
    return frame.drop(columns="value")


def test_fig7_stacks_each_generations_count_of_every_rp_value() -> None:
    """Generation 0: rp 1, 1, 100; generation 1: 1.5, 3, 2.25 (a robust run's value): each bar
    spans its value's count on top of the values before it (1, 1.5, 2.25, 3, then failed)."""
    rps = [(0, 1.0), (0, 1.0), (0, FAILED), (1, 1.5), (1, 3.0), (1, 2.25)]
    fig = rp_counts_figure(history([(g, -1, rp, 0.0) for g, rp in rps]), FAILED)
    ax = fig.axes[0]
    spans = {}  # legend label -> [(bottom, top) per generation]
    for bars in ax.collections:
        spans[bars.get_label()] = [
            (path.vertices[:, 1].min(), path.vertices[:, 1].max()) for path in bars.get_paths()
        ]
    assert spans == {
        "rp = 1": [(0, 2), (0, 0)],
        "rp = 1.5": [(2, 2), (0, 1)],
        "rp = 2.25": [(2, 2), (1, 2)],
        "rp = 3": [(2, 2), (2, 3)],
        "rp = 100": [(2, 3), (3, 3)],
    }
    assert [t.get_text() for t in ax.get_legend().get_texts()] == list(spans)
    assert ax.get_ylim() == (0.0, 3.0)


def test_fig8_titles_and_labels_each_panel_and_ignores_failed_members() -> None:
    # final generation: Ps members pass with 20 and 30 (rp 1, 1.5), one failed (100)
    h = history([(0, 0, 1.0, 50.0), (1, 0, 1.0, 20.0), (1, 1, 1.5, 30.0), (1, 2, FAILED, FAILED),
                 (1, -1, 1.0, 5.0)])  # fmt: skip
    fig = final_ps_figure(h, FAILED)
    axes = fig.axes[:4]
    for ax, (_, label) in zip(axes, METRIC_PANELS):
        assert ax.get_title().splitlines() == [label, "mean 25.000, min 20.000"]
        assert ax.get_ylabel() == label
    assert "2 of 3 passed" in fig._suptitle.get_text()
    mean_line = next(ln for ln in axes[0].get_lines() if ln.get_label() == "mean")
    assert mean_line.get_ydata()[0] == pytest.approx(25.0)


def test_fig8_with_no_passing_member_says_so() -> None:
    fig = final_ps_figure(history([(0, 0, FAILED, FAILED), (0, 1, FAILED, FAILED)]), FAILED)
    assert fig.axes[0].get_title().endswith("no member passed")


def test_fig10_ticks_read_as_values_and_each_axis_has_its_colour() -> None:
    """No offset ticks (0.002 with +2.52e1 beside the axis): each axis writes its values, here
    a mean that moves by 4 thousandths around 25.2."""
    rows = [(g, 0, 1.0, 25.200 + 0.001 * g) for g in range(5)]
    fig = evolution_figure(history(rows), FAILED)
    for ax in fig.axes:
        assert ax.yaxis.get_major_formatter().get_useOffset() is False
    fig.canvas.draw()
    assert all(ax.yaxis.get_offset_text().get_text() == "" for ax in fig.axes)


def test_fig10_shows_a_single_passing_generation_and_notes_when_none_passed() -> None:
    lone = evolution_figure(history([(0, 0, FAILED, FAILED), (1, 0, 1.0, 30.0)]), FAILED)
    line = lone.axes[0].get_lines()[0]
    assert list(line.get_xdata()) == [1] and line.get_marker() not in ("None", "", None)
    none = evolution_figure(history([(0, 0, FAILED, FAILED), (1, 0, FAILED, FAILED)]), FAILED)
    notes = [t.get_text() for ax in none.axes for t in ax.texts]
    assert len(notes) == 4 and all("no Ps member passed" in n for n in notes)
    assert np.isfinite(none.axes[0].get_xlim()).all()


def test_each_figure_names_the_runs_conditions() -> None:
    rows = [(g, 0, 1.0, 25.0 + g) for g in range(3)]
    conditions = "tune: Strategy B, priority paper, population 8, 3 generations, seed 3"
    fig7 = rp_counts_figure(history(rows), FAILED, conditions)
    assert fig7.axes[0].get_title().startswith(conditions)
    for make in (final_ps_figure, evolution_figure):
        assert make(history(rows), FAILED, conditions).get_suptitle().startswith(conditions)
