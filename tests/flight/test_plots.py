"""Drop-panel figures show what is there: no θc in the legend of a trace without one, the
replay's stage changes of both sides in the legend, successful Monte Carlo runs visible."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.colors import to_rgb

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
    failed, successful = fig.axes[0].collections  # one collection of lines per group
    assert len(failed.get_segments()) == 40 and len(successful.get_segments()) == 2
    assert to_rgb(successful.get_edgecolor()[0]) == to_rgb("C0")  # the 2 successes on top
    assert successful.get_alpha() == 0.9 and failed.get_alpha() == 0.25
    assert _legend_labels(fig.axes[0]) == ["failed (40)", "successful (2)"]


def test_a_bundle_of_traces_is_drawn_as_its_lines_would_be() -> None:
    """Alike traces are one collection: the same points, colour, opacity, width and line ends
    as a line per trace, and the same axis limits."""
    frames = [_frame(0.0).assign(theta_deg=lambda f, k=k: f.theta_deg * k) for k in (1, 2, 3)]
    one_each = drop_figure([Trace(f, name, "C3", 0.5, 1.0) for f, name in zip(frames, "abc")])
    bundle = drop_figure([Trace(f, "a" if i == 0 else "", "C3", 0.5, 1.0) for i, f in
                          enumerate(frames)])  # fmt: skip
    assert len(one_each.axes[3].collections) == 0  # labelled traces stay lines
    (lines,) = bundle.axes[3].collections
    for segment, frame in zip(lines.get_segments(), frames):
        np.testing.assert_array_equal(segment, frame[["t_s", "theta_deg"]].to_numpy())
    assert lines.get_alpha() == 0.5 and list(lines.get_linewidth()) == [1.0]
    assert lines.get_capstyle() == "projecting" and lines.get_joinstyle() == "round"
    for panel in range(7):
        assert bundle.axes[panel].get_xlim() == one_each.axes[panel].get_xlim()
        assert bundle.axes[panel].get_ylim() == one_each.axes[panel].get_ylim()
