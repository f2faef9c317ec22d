"""Drop-panel figures show what is there: no θc in the legend of a trace without one, the
replay's stage changes of both sides in the legend, successful Monte Carlo runs visible."""

from __future__ import annotations

import numpy as np
import pandas as pd

from harness.common.paths import data_dir
from harness.flight.plots import Trace, drop_figure
from harness.runs.monte_carlo import SampleOutcome, envelope_figure
from harness.runs.replay import Wind, overlay_figure, read_replay_log, replay


def _frame(command: float) -> pd.DataFrame:
    t = np.linspace(0.0, 2.0, 21)
    return pd.DataFrame({"t_s": t, "stage": 2, "theta_deg": -t, "theta_cmd_deg": command})


def _legend_labels(ax) -> list[str]:
    legend = ax.get_legend()
    return [] if legend is None else [t.get_text() for t in legend.get_texts()]


def test_no_command_no_theta_c_in_the_legend() -> None:
    open_loop = drop_figure([Trace(_frame(np.nan), "open loop")])
    assert "θc" not in _legend_labels(open_loop.axes[3])
    closed = drop_figure([Trace(_frame(-10.0), "closed loop")])
    assert "θc" in _legend_labels(closed.axes[3])


def test_the_open_loop_overlay_lists_both_sides_stage_changes(study, default_gains) -> None:
    log = read_replay_log(data_dir() / "logs" / "sample_drop.csv")
    rp = replay(log, study, default_gains, "open", Wind(), "sample_drop.csv")
    fig = overlay_figure(rp)
    labels = _legend_labels(fig.axes[0])
    assert "simulation: stage changes" in labels and "flight log: stage changes" in labels
    assert "θc" not in _legend_labels(fig.axes[3])


def test_the_smaller_group_of_the_envelope_is_drawn_last_and_visible() -> None:
    def outcome(success: bool) -> SampleOutcome:
        frame = _frame(0.0).assign(alt_m=600.0)
        return SampleOutcome({"success": success}, frame)

    fig = envelope_figure([outcome(False)] * 40 + [outcome(True)] * 2, "t")
    lines = fig.axes[0].get_lines()
    assert [ln.get_color() for ln in lines[-2:]] == ["C0", "C0"]  # the 2 successes on top
    assert lines[-1].get_alpha() == 0.9 and lines[0].get_alpha() == 0.25
