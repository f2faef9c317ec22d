"""The page of a `run-drop` folder: the paper's Fig. 16 panels of the drop (zoomable, stage
changes marked, hover with units), its metrics against the success limits (Table 2) and its
stage entry times."""

from __future__ import annotations

import json
from pathlib import Path

from harness.config.study import load_study
from harness.tuning.plots import METRIC_PANELS
from harness.view.page import (
    NUMBER,
    Page,
    Section,
    code_block,
    fmt,
    html_table,
    paragraph,
    read_json,
    read_table,
    require_keys,
)
from harness.view.panels import DROP_PANELS, Style, drop_panels
from harness.view.trajectory import Side, has_track, trajectory_figure

TRAJECTORY_NOTE = (
    "North, east (integrated from the ground velocity, release at the origin) and altitude of "
    "the free flight, coloured by stage; an attitude glyph every 0.5 s: the long stroke is the "
    "nose, the short one the wings. Drag to turn, scroll to zoom."
)
STAGE_KEYS = (
    ("stage 2 entry (pull-up preparation)", "t_prep_s"),
    ("stage 3 entry (pull-up control)", "t_pullup_s"),
    ("stage 4 entry (mission cruise)", "t_cruise_s"),
    ("end", "t_end_s"),
)


def build(folder: Path, study_path: Path | None) -> Page:
    """The drop page of `folder` (timeseries.csv, summary.json)."""
    frame = read_table(
        folder / "timeseries.csv",
        ("t_s", "stage", *(c for c, _ in DROP_PANELS)),
        complete=("t_s", "stage"),
    )
    summary = read_json(folder / "summary.json")
    maybe = (*NUMBER, type(None))
    require_keys(summary, folder / "summary.json", {"success": (bool,), "reason": (str,)}
                 | {key: maybe for key, _ in METRIC_PANELS})  # fmt: skip
    limits = load_study(study_path).success
    fig = drop_panels(Style("drop"), frame=frame)
    verdict = "success" if summary.get("success") else f"failed: {summary.get('reason', '?')}"
    metrics = html_table(
        ("metric", "value", "limit", "at t (s)"),
        [
            (
                label,
                fmt(summary.get(key)),
                f"< {getattr(limits, key):g}",
                fmt(summary.get("t_" + key.rsplit("_", 1)[0] + "_s")),
            )
            for (key, label) in METRIC_PANELS
        ]
        + [(label, "", "", fmt(summary.get(key))) for label, key in STAGE_KEYS],
        "metrics",
    )
    gains = summary.get("gains")
    below = ""
    if isinstance(gains, dict):
        law = summary.get("law")
        text = json.dumps(({"law": law} if law else {}) | gains)
        below = "<h3>gains</h3>" + code_block(text)
    sections = [
        Section("the drop (Fig. 16 panels a–g)", figures=["drop"]),
        Section("metrics (Table 2 limits) and stages", html_below=metrics + below),
    ]
    figures = {"drop": fig}
    if has_track(frame):
        sections.insert(1, Section("the drop in 3-D", paragraph(TRAJECTORY_NOTE), ["trajectory"]))
        figures["trajectory"] = trajectory_figure([Side("drop", frame)])
    return Page(
        f"pull-up drop: {verdict}", f"{folder} — timeseries.csv, {len(frame)} samples",
        sections, figures,
    )  # fmt: skip
