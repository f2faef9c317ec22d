"""The index of a `study paper` folder: index.html beside REPORT.md, linking the page of each
sub-run under runs/ (each written into its sub-run's folder; they share plotly.min.js beside
the index)."""

from __future__ import annotations

import html
import os
from pathlib import Path

from harness.common.files import write_text_atomic
from harness.studies.framework import DONE, RUNS_DIR
from harness.view.detect import ViewError
from harness.view.page import Page, Raw, Section, html_table, paragraph, read_json
from harness.view.write import ViewResult, save_page, write_view

PLOTLY_FILE = "plotly.min.js"


def write_study(
    folder: Path, out: Path, study_path: Path | None, started: tuple[float, float]
) -> ViewResult:
    """Write the page of every sub-run and the index linking them (and REPORT.md) at `out`.
    A sub-run view cannot show (unfinished, damaged) is listed with the reason. The sub-run
    pages share one copy of plotly's JavaScript, PLOTLY_FILE beside the index (each would
    embed its own 4.6 MB: 13 pages of a study were 71 MB), so the study folder is the thing
    to copy."""
    from plotly.offline import get_plotlyjs

    rows, pages = [], []
    plotly = out.parent / PLOTLY_FILE
    write_text_atomic(plotly, get_plotlyjs())
    for sub in sorted(p for p in (folder / RUNS_DIR).iterdir() if p.is_dir()):
        marker = _marker(sub)
        try:
            page = write_view(sub, None, study_path, plotly)  # else the run's own study
        except ViewError as exc:
            rows.append((sub.name, "—", _status(marker), str(exc)))
            continue
        pages.append(page)
        link = os.path.relpath(page.path, out.parent)
        anchor = f'<a href="{html.escape(link)}">{html.escape(page.path.name)}</a>'
        rows.append((sub.name, page.kind, _status(marker), Raw(anchor)))
    report = os.path.relpath(folder / "REPORT.md", out.parent)
    intro = (
        paragraph(f"{len(pages)} of {len(rows)} sub-runs have a page. The report:")
        + f'<p><a href="{html.escape(report)}">REPORT.md</a></p>'
    )
    page = Page(
        "study: the paper's studies, sub-runs",
        str(folder),
        [
            Section(
                "sub-runs",
                intro,
                html_below=html_table(("sub-run", "kind", "status", "page"), rows),
            )
        ],
    )
    return save_page("study", page.render(), out, started, pages)


def _marker(sub: Path) -> dict:
    try:
        return read_json(sub / DONE)
    except ViewError:
        return {}


def _status(marker: dict) -> str:
    if not marker:
        return "not finished"
    wall = marker.get("wall_s")
    return f"done, {wall:.0f} s" if isinstance(wall, (int, float)) else "done"
