"""The page of a `calibrate` folder (docs/calibration.md): per channel the residuals before and
after calibration (a log's; a targets file's metrics in tolerances), the factors with their 95 %
intervals inside their bounds, the correlation matrix of the estimates, the fit table."""

from __future__ import annotations

import math
from pathlib import Path

from harness.view.page import Page, Section, fmt, html_table, paragraph, read_json, read_table
from harness.view.panels import Style, add_side, panels_figure

BEFORE = Style("before (the aircraft as it was)", "#7f7f7f", 1.4)
AFTER = Style("calibrated", "#1f77b4", 1.6)
UNITS = {"theta_deg": "°", "q_dps": "°/s", "ias_mps": "m/s", "az_mps2": "m/s²", "alt_m": "m",
         "phi_deg": "°"}  # fmt: skip


def build(folder: Path, study_path: Path | None) -> Page:
    """The calibration page of `folder` (calibration.json, fit.csv, series.csv for a log)."""
    data = read_json(folder / "calibration.json")
    fit = read_table(folder / "fit.csv", ())
    figures = {"factors": factors_figure(data), "correlation": correlation_figure(data)}
    sections = []
    if (folder / "series.csv").exists():
        series = read_table(folder / "series.csv", ("t_s",), complete=("t_s",))
        figures["residuals"] = residuals_figure(series)
        sections.append(
            Section(
                "residuals (model − log) per channel, before and after",
                paragraph(
                    "Each channel in its unit; the log's noise sd is in the fit table below."
                ),
                figures=["residuals"],
            )
        )
    else:
        figures["residuals"] = targets_figure(fit)
        sections.append(
            Section(
                "each target before and after, in tolerances",
                paragraph("(model − target) / tolerance; the band is ±1."),
                figures=["residuals"],
            )
        )
    sections += [
        Section(
            "factors and their 95 % intervals",
            paragraph(
                "Each factor's value and 95 % interval (the Jacobian at the optimum, residual "
                "autocorrelation counted), its bounds as the grey bar; a factor the data do not "
                "constrain is listed below instead."
            ),
            figures=["factors"],
            html_below=factor_table(data),
        ),
        Section("correlation of the estimates", figures=["correlation"]),
        Section(
            "fit",
            html_below=html_table(
                list(fit.columns), [[fmt(v, 4) for v in row] for row in fit.itertuples(index=False)]
            ),
        ),
    ]
    state = "converged" if data.get("converged") else "did NOT converge"
    source = (data.get("log") or data.get("targets") or {}).get("file", "?")
    return Page(
        f"calibration of {data.get('model', {}).get('aircraft', '?')} to {Path(source).name}",
        f"{folder} — fit {state}; {data.get('flights', '?')} drops flown in "
        f"{fmt(data.get('wall_s', math.nan), 1)} s",
        sections,
        figures,
    )


def residuals_figure(series):
    """One panel per channel: model − log before and after."""
    channels = [c.removeprefix("log_") for c in series.columns if c.startswith("log_")]
    panels = [(c, f"{c} residual ({UNITS.get(c, '')})") for c in channels]
    fig = panels_figure(panels, height_px=300 * math.ceil(len(panels) / 2))
    for style, prefix in ((BEFORE, "before_"), (AFTER, "after_")):
        frame = series[["t_s"]].copy()
        for c in channels:
            frame[c] = series[prefix + c] - series["log_" + c]
        add_side(fig, frame, panels, style)
    return fig


def targets_figure(fit):
    """Each metric's residual in tolerances, before and after."""
    import plotly.graph_objects as go

    fig = go.Figure()
    names = [f"{m} ({fmt(t, 3)})" for m, t in zip(fit["metric"], fit["target"], strict=True)]
    for style, column in ((BEFORE, "residual_before"), (AFTER, "residual_after")):
        fig.add_trace(
            go.Bar(
                y=names, x=fit[column], name=style.name, orientation="h", marker_color=style.color
            )
        )
    fig.add_vrect(x0=-1, x1=1, fillcolor="#2ca02c", opacity=0.15, line_width=0)
    fig.update_layout(
        barmode="group", height=80 + 45 * len(names), xaxis_title="(model − target) / tolerance"
    )
    return fig


def factors_figure(data: dict):
    """The identifiable factors' values with their intervals over their bounds."""
    import plotly.graph_objects as go

    shown = {n: f for n, f in data["factors"].items() if f.get("identifiable")}
    names = list(shown)
    fig = go.Figure()
    fig.add_trace(
        go.Bar(
            x=names,
            y=[f["bounds"][1] - f["bounds"][0] for f in shown.values()],
            base=[f["bounds"][0] for f in shown.values()],
            name="bounds",
            marker_color="#dddddd",
            width=0.5,
        )
    )
    fig.add_trace(go.Scatter(
        x=names, y=[f["value"] for f in shown.values()], mode="markers", name="value, 95 %",
        marker=dict(color="#1f77b4", size=9),
        error_y=dict(type="data", symmetric=False,
                     array=[f["ci95"][1] - f["value"] for f in shown.values()],
                     arrayminus=[f["value"] - f["ci95"][0] for f in shown.values()]),
    ))  # fmt: skip
    fig.add_trace(
        go.Scatter(
            x=names,
            y=[f["start"] for f in shown.values()],
            mode="markers",
            name="start (the aircraft's own)",
            marker=dict(color="#7f7f7f", symbol="x", size=8),
        )
    )
    fig.update_layout(height=380, yaxis_title="factor value")
    return fig


def correlation_figure(data: dict):
    import plotly.graph_objects as go

    corr = data["correlation"]
    z = [[math.nan if v is None else v for v in row] for row in corr["matrix"]]
    fig = go.Figure(go.Heatmap(z=z, x=corr["factors"], y=corr["factors"], zmin=-1, zmax=1,
                               colorscale="RdBu", reversescale=True,
                               text=[[fmt(v, 2) for v in row] for row in z],
                               texttemplate="%{text}"))  # fmt: skip
    fig.update_layout(height=120 + 50 * len(z), yaxis_autorange="reversed")
    return fig


def factor_table(data: dict) -> str:
    rows = []
    for name, f in data["factors"].items():
        if f.get("at_bound"):
            rows.append([name, fmt(f["start"], 4), fmt(f["value"], 4), "—", f"no: {f['why']}"])
        elif f.get("identifiable"):
            lo, hi = f["ci95"]
            rows.append(
                [
                    name,
                    fmt(f["start"], 4),
                    fmt(f["value"], 4),
                    f"[{fmt(lo, 4)}, {fmt(hi, 4)}]",
                    "yes",
                ]
            )
        else:
            rows.append([name, fmt(f["start"], 4), "—", "—", f"no: {f.get('why', '')}"])
    return html_table(["factor", "start", "value", "95 % interval", "identifiable"], rows)
