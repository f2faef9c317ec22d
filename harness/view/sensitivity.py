"""The page of a `sensitivity` folder: the indices of every output as bars with their 95 %
intervals (the method's two indices, and the Monte Carlo filtering's KS distance for
success), Morris' μ*–σ plane, the convergence of the indices against the sample size, and
the table of indices.csv. Everything is read from the folder's files."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from harness.runs.sensitivity.methods import CONVERGENCE_COLUMNS, INDEX_COLUMNS
from harness.runs.sensitivity.outputs import FILTER_SHOWN, SHOWN, label
from harness.view.page import (
    TEMPLATE,
    Page,
    Section,
    fmt,
    html_table,
    paragraph,
    read_json,
    read_table,
    rounded,
)

COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c")
TABLE_COLUMNS = ("output", "parameter", "S1", "S1_conf", "ST", "ST_conf", "mu_star",
                 "mu_star_conf", "sigma", "delta", "delta_conf", "ks", "ks_pvalue")  # fmt: skip


def build(folder: Path, study_path: Path | None) -> Page:
    """The sensitivity page of `folder` (indices.csv, convergence.csv, summary.json)."""
    names = ("method", "output", "parameter")
    indices = read_table(folder / "indices.csv", INDEX_COLUMNS, complete=names,
                         text=(*names, "note"))  # fmt: skip
    steps = read_table(folder / "convergence.csv", CONVERGENCE_COLUMNS, complete=("n",),
                       text=(*names, "index"))  # fmt: skip
    summary = read_json(folder / "summary.json")
    method = str(indices["method"].iloc[0])
    outputs = list(dict.fromkeys(indices["output"]))
    binary = [o for o in outputs if indices.loc[indices["output"] == o, "ks"].notna().any()]
    figures = {"indices": indices_figure(indices, method, outputs, binary),
               "convergence": convergence_figure(steps, method, outputs, binary)}  # fmt: skip
    sections = [
        Section(
            "indices of every output",
            paragraph(_what(method) + " Error bars: 95 % bootstrap intervals."),
            ["indices"],
        )
    ]
    if method == "morris":
        figures["morris_plane"] = morris_plane(indices, outputs)
        sections.append(Section(
            "Morris: μ* against σ",
            paragraph("Far right: a parameter that matters; high: one that acts through "
                      "interactions or non-linearly (σ ≥ μ*)."),
            ["morris_plane"],
        ))  # fmt: skip
    sections += [
        Section(
            "convergence against the sample size",
            paragraph("The main index of each parameter over the first k units of the sample "
                      "(base samples, trajectories or rows), with its 95 % interval."),
            ["convergence"],
        ),
        Section("indices.csv", html_below=indices_table(indices)),
    ]  # fmt: skip
    rows = summary.get("rows", len(indices))
    parameters = len(dict.fromkeys(indices["parameter"]))
    title = f"sensitivity ({method}): {parameters} parameters, {rows} rows"
    wall = summary.get("wall_s")
    subtitle = f"{folder} — study {summary.get('study', '?')}" + (
        f", wall time {float(wall):.0f} s" if isinstance(wall, (int, float)) else ""
    )
    return Page(title, subtitle, sections, figures)


def _what(method: str) -> str:
    return {
        "sobol": "S1: the share of the output's variance a parameter causes alone; ST: with "
        "all its interactions (ST − S1: the interaction share).",
        "morris": "μ*: the mean size of a parameter's elementary effect (output change per "
        "whole range); σ: their spread (interactions, non-linearity).",
        "rsa": "δ: the moment-independent importance (Plischke); S1 its first-order estimate.",
    }[method] + " For success also the Kolmogorov–Smirnov distance of the passing and failing rows."


def indices_figure(indices: pd.DataFrame, method: str, outputs: list[str], binary: list[str]):
    """One panel per output; per parameter a bar for each index of the method (with its
    interval) and, for a pass/fail output, the KS distance."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    fig = make_subplots(rows=len(outputs), cols=1, subplot_titles=[label(o) for o in outputs],
                        vertical_spacing=0.35 / max(1, len(outputs)))  # fmt: skip
    for k, output in enumerate(outputs):
        rows = indices[indices["output"] == output]
        shown = [s for s in SHOWN[method] if rows[s[0]].notna().any()]
        shown += [FILTER_SHOWN] if output in binary else []
        for j, (column, conf, text) in enumerate(shown):
            error = dict(type="data", array=rounded(rows[conf])) if conf else None
            fig.add_trace(
                go.Bar(
                    x=rows["parameter"].tolist(), y=rounded(rows[column]), error_y=error,
                    name=text, legendgroup=text, showlegend=k == 0 or column == "ks",
                    marker_color=COLORS[j % len(COLORS)],
                    hovertemplate=f"%{{x}}<br>{text} = %{{y:.3g}}<extra>{output}</extra>",
                ),
                row=k + 1, col=1,
            )  # fmt: skip
    fig.update_layout(template=TEMPLATE, barmode="group", height=300 * len(outputs) + 80,
                      margin=dict(t=60, b=40))  # fmt: skip
    return fig


def morris_plane(indices: pd.DataFrame, outputs: list[str]):
    """Each parameter at (μ*, σ), one trace per output."""
    import plotly.graph_objects as go

    fig = go.Figure()
    for output in outputs:
        rows = indices[indices["output"] == output]
        scale = max(float(rows["mu_star"].max()), 1e-12)  # each output on its own scale
        fig.add_trace(go.Scatter(
            x=rounded(rows["mu_star"] / scale), y=rounded(rows["sigma"] / scale),
            mode="markers+text", text=rows["parameter"].tolist(), textposition="top center",
            name=label(output), hovertemplate="%{text}<br>μ*/max %{x:.2f}, σ/max μ* %{y:.2f}",
        ))  # fmt: skip
    fig.update_layout(template=TEMPLATE, height=520, xaxis_title="μ* / largest μ* of the output",
                      yaxis_title="σ / largest μ* of the output")  # fmt: skip
    return fig


def convergence_figure(steps: pd.DataFrame, method: str, outputs: list[str], binary: list[str]):
    """One panel per output: the main index of every parameter against the sample size."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    main = "ST" if method == "sobol" else ("mu_star" if method == "morris" else "delta")
    fig = make_subplots(rows=len(outputs), cols=1, vertical_spacing=0.35 / max(1, len(outputs)),
                        subplot_titles=[f"{label(o)}: {_index(o, method, main, binary)}"
                                        for o in outputs])  # fmt: skip
    for k, output in enumerate(outputs):
        index = _index(output, method, main, binary)
        part = steps[(steps["output"] == output) & (steps["index"] == index)]
        for j, (name, line) in enumerate(part.groupby("parameter", sort=False)):
            fig.add_trace(
                go.Scatter(
                    x=line["n"].tolist(), y=rounded(line["value"]), name=name, legendgroup=name,
                    showlegend=k == 0, mode="lines+markers",
                    error_y=dict(type="data", array=rounded(line["conf"]), visible=True),
                    line=dict(color=f"hsl({37 * j % 360},65%,45%)"),
                ),
                row=k + 1, col=1,
            )  # fmt: skip
        fig.update_xaxes(type="log", row=k + 1, col=1)
    fig.update_layout(template=TEMPLATE, height=300 * len(outputs) + 80)
    return fig


def _index(output: str, method: str, main: str, binary: list[str]) -> str:
    return "ks" if output in binary and method == "rsa" else main


def indices_table(indices: pd.DataFrame) -> str:
    rows = [[r["output"], r["parameter"], *(fmt(r[c], 3) for c in TABLE_COLUMNS[2:])]
            for r in indices.to_dict("records")]  # fmt: skip
    return html_table(TABLE_COLUMNS, rows, "indices")
