"""The page of a `replay` folder: every compared channel with the simulation over the flight
log (the paper's Fig. 16 panels and roll, each side's stage entries marked), Table 10 and the
fit statistics per channel."""

from __future__ import annotations

from pathlib import Path

from harness.runs.replay import COMPARISON_COLUMNS, FIT_CHANNELS, TABLE10
from harness.view.detect import ViewError
from harness.view.page import Page, Section, fmt, html_table, paragraph, read_json, read_table
from harness.view.panels import (
    DROP_PANELS,
    ROLL,
    Style,
    add_command,
    add_side,
    panels_figure,
    stage_shapes,
)
from harness.view.trajectory import Side, has_track, trajectory_figure

CHANNELS = (*DROP_PANELS, ROLL)
SIDE_NEEDED = ("t_s", "stage", "theta_cmd_deg", *FIT_CHANNELS)  # older folders lack the track
FIT_COLUMNS = ("channel", "samples", "rmse", "nrmse", "theil_u")
LOG_COLOR, SIM_COLOR = "#d62728", "#1f77b4"


def build(folder: Path, study_path: Path | None) -> Page:
    """The replay page of `folder` (comparison.csv, fit.csv, sim.csv, log.csv, replay.json)."""
    if not (folder / "sim.csv").exists() or not (folder / "log.csv").exists():
        raise ViewError(
            f"{folder} holds a replay without its time series (sim.csv, log.csv): run the "
            "replay again with this version of pullup-jsb"
        )
    comparison = read_table(
        folder / "comparison.csv", COMPARISON_COLUMNS, complete=("metric",), text=("metric",)
    )
    fit = read_table(folder / "fit.csv", FIT_COLUMNS, complete=("channel",), text=("channel",))
    sides = {
        name: read_table(folder / f"{name}.csv", SIDE_NEEDED, complete=("t_s",))
        for name in ("log", "sim")
    }
    info = read_json(folder / "replay.json") if (folder / "replay.json").exists() else {}
    mode = info.get("mode", "?")
    fig = panels_figure(CHANNELS)
    add_side(fig, sides["log"], CHANNELS, Style("flight log", LOG_COLOR, 3.0, 0.5))
    what = "our controller (closed loop)" if mode == "closed" else "the log's commands (open)"
    add_side(fig, sides["sim"], CHANNELS, Style(f"simulation, {what}", SIM_COLOR))
    add_command(fig, sides["sim"], CHANNELS)
    fig.update_layout(
        shapes=stage_shapes(sides["log"], len(CHANNELS), LOG_COLOR, "log ")
        + stage_shapes(sides["sim"], len(CHANNELS), SIM_COLOR, "sim ")
    )
    verdict = "" if info.get("success", True) else f" (simulation: {info.get('reason')})"
    name = info.get("name", folder.name)
    figures, three_d = {"overlay": fig}, []
    if all(has_track(side) for side in sides.values()):
        figures["trajectory"] = trajectory_figure([
            Side("flight log", sides["log"], LOG_COLOR, 9.0, "solid", 0.45),
            Side("simulation", sides["sim"], SIM_COLOR),
        ])  # fmt: skip
        note = "Both sides from the log's release: the log wide and light, the simulation over it."
        three_d = [Section("the drop in 3-D", paragraph(note), ["trajectory"])]
    return Page(
        f"replay of {name}, {mode} loop{verdict}",
        f"{folder} — the simulation started from the log's release state",
        [
            Section("simulation against the log, per channel", figures=["overlay"]),
            *three_d,
            Section(
                "Table 10",
                paragraph("bias = (log − sim) / |sim|: negative when the log is below"),
                html_below=table10(comparison),
            ),
            Section(
                "fit on the log's time grid",
                paragraph(
                    "RMSE in the channel's unit; NRMSE: RMSE over the log's range; "
                    "Theil's U: 0 a perfect fit, 1 the worst."
                ),
                html_below=fit_table(fit),
            ),
        ],
        figures,
    )


def table10(comparison) -> str:
    """Table 10 from comparison.csv, rows labelled with their units."""
    labels = {key: f"{label} ({unit})" for key, label, unit in TABLE10}
    rows = [
        (
            labels.get(r.metric, r.metric),
            fmt(r.sim),
            fmt(r.log),
            "—" if fmt(r.bias_pct) == "—" else f"{r.bias_pct:+.1f} %",
            fmt(r.t_max_sim_s),
            fmt(r.t_max_log_s),
        )
        for r in comparison.itertuples(index=False)
    ]
    header = ("metric", "sim", "log", "bias", "t sim (s)", "t log (s)")
    return html_table(header, rows, "table10")


def fit_table(fit) -> str:
    """The fit statistics of fit.csv."""
    rows = [
        (r.channel, fmt(r.samples), fmt(r.rmse, 3), fmt(r.nrmse, 3), fmt(r.theil_u, 3))
        for r in fit.itertuples(index=False)
    ]
    return html_table(("channel", "samples", "RMSE", "NRMSE", "Theil's U"), rows, "fit")
