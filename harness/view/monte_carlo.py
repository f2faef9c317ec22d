"""The page of a `monte-carlo` folder: the envelope of every run (the paper's Fig. 15), the
success map over steady wind and turbulence, Table 9, and the selected sample: its draws and
metrics, its trajectory over the envelope and the `run-drop --mc-seed … --mc-index …` command
that re-flies it. The trajectories are the ones `monte-carlo` saved (trajectories.csv, 50 Hz):
the page shows what was flown, with no simulation of its own."""

from __future__ import annotations

import json
import shlex
from pathlib import Path

import numpy as np
import pandas as pd

from harness.common.paths import default_gains_path, default_study_path
from harness.config.gains import DEFAULT_LAW
from harness.config.study import load_study
from harness.flight.laws import load_gains
from harness.runs.monte_carlo import METRICS, summarise
from harness.tuning.plots import METRIC_PANELS
from harness.view.page import (
    NUMBER,
    TEMPLATE,
    Page,
    Record,
    Section,
    Selection,
    TraceUpdate,
    fmt,
    html_table,
    paragraph,
    read_json,
    read_table,
    require_keys,
    rounded,
    rows_of,
    series_of,
)
from harness.view.panels import (
    DROP_PANELS,
    Style,
    add_side,
    panels_figure,
    stage_shapes,
)
from harness.view.trajectory import (
    Side,
    has_track,
    track_series,
    trajectory_figure,
    trajectory_updates,
)

SAMPLES_NEEDED = ("index", "success", "reason", *METRICS, "wind_mps", "wind_from", "turbulence_mps")
TRAJECTORY_NEEDED = ("index", "t_s", "stage", *(c for c, _ in DROP_PANELS))
LABELS = dict(METRIC_PANELS)
OK_COLOR, FAILED_COLOR, SELECTED_COLOR = "#1f77b4", "#d62728", "black"


def build(folder: Path, study_path: Path | None) -> Page:
    """The Monte Carlo page of `folder` (samples.csv, summary.json, trajectories.csv)."""
    samples = read_table(
        folder / "samples.csv",
        SAMPLES_NEEDED,
        complete=("index", "success"),
        text=("success", "reason", "wind_from"),
    )
    samples["success"] = samples["success"].astype(str).str.lower().eq("true")
    samples["reason"] = samples["reason"].fillna("")
    summary = read_json(folder / "summary.json")
    kinds = {"runs": NUMBER, "seed": NUMBER, "noise": (str,)}
    require_keys(summary, folder / "summary.json", kinds)
    traces = _trajectories(folder, samples)
    figures = {
        "envelope": envelope_figure(samples, traces),
        "success_map": success_map_figure(samples),
    }
    selection = sample_selection(samples, summary, traces)
    three_d = any(has_track(frame) for frame in traces.values())
    if three_d:
        every = [selection.series[k] for k in selection.series]
        figures["trajectory"] = trajectory_figure([Side("selected sample", None)], selectable=every)
        selection.updates += trajectory_updates("trajectory")
    paper = load_study(study_path).monte_carlo.paper
    n, ok = len(samples), int(samples["success"].sum())
    seed, noise = summary.get("seed", "?"), summary.get("noise", "?")
    note = (
        ""
        if traces
        else (
            " This folder has no trajectories.csv (written by monte-carlo from this version on): "
            "the envelope is empty; the commands re-fly each sample."
        )
    )
    sections = [
        Section(
            "envelope of every run (Fig. 15)",
            paragraph(
                f"{n} runs, successful in blue, failed in red; the selected sample in black.{note}"
            ),
            ["envelope"],
        ),
        Section(
            "success over steady wind and turbulence; the selected sample",
            paragraph(
                "Each run at its steady wind (positive from ahead, negative from behind) and "
                "its Dryden reference wind at 6 m. Click a run, or choose it in the list, to "
                "draw its trajectory over the envelope."
            ),
            ["success_map"],
            selection.panel(),
            beside=True,
        ),
        Section("Table 9: extremes over the runs", html_below=table9(samples, paper)),
    ]
    if three_d:
        note = "The selected sample's free flight, coloured by stage; a glyph every 0.5 s."
        sections.insert(2, Section("the selected sample in 3-D", paragraph(note), ["trajectory"]))
    title = f"Monte Carlo: {ok}/{n} runs successful, seed {seed}, noise {noise}"
    return Page(title, str(folder), sections, figures, selection)


def _trajectories(folder: Path, samples: pd.DataFrame) -> dict[int, pd.DataFrame]:
    """Each sample's saved time series by index ({} when the folder has none)."""
    path = folder / "trajectories.csv"
    if not path.exists():
        return {}
    frame = read_table(path, TRAJECTORY_NEEDED, complete=("index", "t_s"))
    known = set(samples["index"].astype(int))
    return {int(i): g for i, g in frame.groupby("index") if int(i) in known}


def signed_wind(samples: pd.DataFrame) -> np.ndarray:
    """Steady wind along the release heading, m/s: positive from ahead, negative from behind."""
    sign = np.where(samples["wind_from"].astype(str) == "tail", -1.0, 1.0)
    return sign * samples["wind_mps"].to_numpy(float)


# -- figures ------------------------------------------------------------------------------------
def joined(frames: list[pd.DataFrame], column: str) -> list[float | None]:
    """Several runs as one line trace: their values with a gap (null) between runs."""
    parts = []
    for frame in frames:
        parts += rounded(frame[column].to_numpy(float))
        parts.append(None)
    return parts


def envelope_figure(samples: pd.DataFrame, traces: dict[int, pd.DataFrame]):
    """Fig. 15: every run on the drop panels (one trace per outcome and panel), then the
    selected sample's traces (filled by the page)."""
    import plotly.graph_objects as go

    fig = panels_figure()
    outcome = dict(zip(samples["index"].astype(int), samples["success"]))
    for success, color, name in ((True, OK_COLOR, "successful"), (False, FAILED_COLOR, "failed")):
        frames = [f for i, f in traces.items() if outcome[i] == success]
        for k, (column, _label) in enumerate(DROP_PANELS):
            fig.add_trace(
                go.Scatter(
                    x=joined(frames, "t_s"),
                    y=joined(frames, column),
                    mode="lines",
                    name=f"{name} ({len(frames)})",
                    legendgroup=name,
                    showlegend=k == 0,
                    line=dict(color=color, width=0.8),
                    opacity=0.35 if success else 0.6,
                    hoverinfo="skip",
                ),
                row=k // 2 + 1,
                col=k % 2 + 1,
            )
    add_side(fig, None, DROP_PANELS, Style("selected sample", SELECTED_COLOR, 2.0))
    return fig


def success_map_figure(samples: pd.DataFrame):
    """Each run at (signed steady wind, turbulence): successful or failed, hover: metrics."""
    import plotly.graph_objects as go

    fig = go.Figure()
    wind = signed_wind(samples)
    for success, color, symbol, name in (
        (True, "#2ca02c", "circle", "successful"),
        (False, FAILED_COLOR, "x", "failed"),
    ):
        mask = (samples["success"] == success).to_numpy()
        rows = samples[mask]
        text = [_hover_text(r) for r in rows_of(rows)]
        fig.add_trace(
            go.Scatter(
                x=wind[mask],
                y=rows["turbulence_mps"],
                mode="markers",
                name=f"{name} ({len(rows)})",
                customdata=[str(int(i)) for i in rows["index"]],
                text=text,
                marker=dict(color=color, symbol=symbol, size=10),
                hovertemplate="%{text}<extra></extra>",
            )
        )
    fig.update_layout(
        template=TEMPLATE,
        height=460,
        xaxis_title="steady wind (m/s): > 0 from ahead, < 0 from behind",
        yaxis_title="Dryden reference wind at 6 m (m/s)",
    )
    return fig


def _hover_text(row: dict) -> str:
    metrics = "<br>".join(f"{LABELS[m]} {fmt(row[m])}" for m in METRICS)
    verdict = "successful" if row["success"] else f"failed: {row['reason']}"
    return f"sample {int(row['index'])}: {verdict}<br>{metrics}"


# -- Table 9 ------------------------------------------------------------------------------------
def table9(samples: pd.DataFrame, paper) -> str:
    """The extremes over all runs and over the successful ones, beside the paper's, and the
    success rate with its 95 % Wilson interval (harness.runs.monte_carlo.summarise)."""
    s = summarise(samples)
    every = {e.metric: e for e in s.extremes}
    ok = {e.metric: e for e in s.extremes_successful}

    def cells(e):
        return (fmt(e.value), str(e.index)) if e else ("—", "—")

    rows = [
        (LABELS[m], *cells(every.get(m)), *cells(ok.get(m)), f"{getattr(paper, m):g}")
        for m in METRICS
    ]
    rows.append(
        (
            "success",
            f"{s.successes}/{s.runs} = {s.rate:.0%}",
            "",
            f"95 % CI {s.rate_low:.0%}–{s.rate_high:.0%}",
            "",
            f"{paper.success_rate:.0%}",
        )
    )
    header = (
        "metric",
        "max, all runs",
        "run",
        "max, successful",
        "run",
        f"paper ({paper.runs} runs)",
    )
    return html_table(header, rows, "table9")


# -- the selection ------------------------------------------------------------------------------
def sample_selection(
    samples: pd.DataFrame, summary: dict, traces: dict[int, pd.DataFrame]
) -> Selection:
    """Every sample is a record; its trajectory replaces the envelope's selected traces."""
    command, gains_text = rerun_command(summary)
    records, series = {}, {}
    columns = ("t_s", *(c for c, _ in DROP_PANELS))
    for row in rows_of(samples):
        index = int(row["index"])
        key = str(index)
        frame = traces.get(index)
        if frame is not None:
            shapes = stage_shapes(frame)
            series[key] = series_of(frame, columns, shapes)
            if has_track(frame):
                series[key] |= track_series(frame)
        rows = [(str(k), fmt(v, 4)) for k, v in row.items() if k != "index"]
        note = "" if frame is not None else "No saved trajectory: the command re-flies it."
        records[key] = Record(
            f"sample {index}: " + ("successful" if row["success"] else f"failed, {row['reason']}"),
            rows,
            f"{command} --mc-index {index}",
            gains_text,
            "mc-gains.json",
            key if frame is not None else None,
            note,
        )
    choices = [
        (
            str(int(r["index"])),
            f"{int(r['index'])}: "
            + ("ok" if r["success"] else "failed")
            + f", H_d {fmt(r['hd_max_m'], 1)} m, a_z {fmt(r['az_max_mps2'])} m/s²",
        )
        for r in rows_of(samples)
    ]
    first = len(DROP_PANELS) * 2  # the envelope's background traces come first
    updates = [
        TraceUpdate(
            "envelope",
            tuple(range(first, first + len(DROP_PANELS))),
            "t_s",
            tuple(c for c, _ in DROP_PANELS),
        )
    ]
    return Selection(records, choices, ["success_map"], series, updates, "sample")


def rerun_command(summary: dict) -> tuple[str, str]:
    """The `run-drop --mc-seed --mc-noise` command of the run (without its --mc-index), with
    --study when the run's study is not the paper's and --gains (a file saved from the shown
    JSON) when its gains are not the shipped ones; the gains JSON text ('' when shipped)."""
    command = (
        f"pullup-jsb run-drop --mc-seed {summary.get('seed', 0)} "
        f"--mc-noise {shlex.quote(str(summary.get('noise', 'snr')))}"
    )
    study = summary.get("study")
    if study and Path(study).resolve() != default_study_path().resolve():
        command += f" --study {shlex.quote(str(study))}"
    gains = summary.get("gains")
    law = summary.get("law", DEFAULT_LAW)
    shipped = load_gains(default_gains_path()).as_dict()
    if isinstance(gains, dict) and (law != DEFAULT_LAW or gains != shipped):
        text = json.dumps({"law": law} | gains)
        return f"echo '{text}' > mc-gains.json && {command} --gains mc-gains.json", text
    return command, ""
