"""The shared parts of every view page: reading a run's files, the HTML shell (plotly's
JavaScript embedded once, figures as JSON, the selection wiring of `assets/wiring.js`),
HTML tables and the selection panel."""

from __future__ import annotations

import html
import json
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from harness.view.detect import ViewError

ASSETS = Path(__file__).with_name("assets")
PLOT_CONFIG = {"displaylogo": False, "responsive": True}
TEMPLATE = "plotly_white"


# -- reading a run's files ----------------------------------------------------------------------
def read_table(
    path: Path, required: Sequence[str], complete: Sequence[str] = (), text: Sequence[str] = ()
) -> pd.DataFrame:
    """A CSV a command wrote, with at least the `required` columns (extra ones are kept); the
    `complete` columns must have a value in every row (a row cut short by a truncated file has
    none); the `text` columns are read as text, every other required column must hold numbers;
    the file must end with its last line's end (a command writes it whole). Any problem is a
    ViewError naming the file."""
    if not path.is_file():
        raise ViewError(f"{path} is missing")
    if not _ends_with_newline(path):
        raise ViewError(f"{path} is truncated: its last line is cut short")
    try:
        frame = pd.read_csv(path, dtype=dict.fromkeys(text, str))
    except pd.errors.EmptyDataError:
        raise ViewError(f"{path} is empty") from None
    except (pd.errors.ParserError, UnicodeDecodeError, ValueError) as exc:
        raise ViewError(f"{path} is not a readable CSV ({_first_line(exc)})") from None
    missing = [c for c in required if c not in frame.columns]
    if missing:
        raise ViewError(f"{path} has no '{missing[0]}' column: it is not the file view expects")
    if frame.empty:
        raise ViewError(f"{path} has no rows")
    for column in (c for c in required if c not in text):
        _check_numeric(path, frame, column)
    for column in complete:
        gaps = np.flatnonzero(frame[column].isna().to_numpy())
        if len(gaps):
            raise ViewError(
                f"{path} is truncated or damaged: row {gaps[0] + 1} has no '{column}' value"
            )
    return frame


def _ends_with_newline(path: Path) -> bool:
    with path.open("rb") as f:
        f.seek(0, 2)
        if f.tell() == 0:
            return True  # empty: said as such by the reader
        f.seek(-1, 2)
        return f.read(1) == b"\n"


def _check_numeric(path: Path, frame: pd.DataFrame, column: str) -> None:
    """ViewError naming the first cell of `column` that holds text instead of a number."""
    if pd.api.types.is_numeric_dtype(frame[column]):
        return
    values = frame[column]
    text = pd.to_numeric(values, errors="coerce").isna() & values.notna()
    bad = np.flatnonzero(text.to_numpy())
    if len(bad):
        cell = str(values.iloc[bad[0]])[:40]
        raise ViewError(
            f"{path} is damaged: row {bad[0] + 1} holds {cell!r} in '{column}', not a number"
        )


NUMBER = (int, float)
"""A JSON number (not a bool) in `require_keys`' kinds; add type(None) where null is allowed."""


def require_keys(data: dict[str, Any], path: Path, kinds: dict[str, tuple[type, ...]]) -> None:
    """ViewError when the JSON object of `path` lacks a key of `kinds` or holds a value of
    another type there: not the file its command writes."""
    for key, allowed in kinds.items():
        if key not in data:
            raise ViewError(f"{path} has no '{key}': it is not the file view expects")
        value = data[key]
        fits = bool in allowed if isinstance(value, bool) else isinstance(value, allowed)
        if not fits:
            raise ViewError(f"{path} is damaged: '{key}' holds {str(value)[:40]!r}")


def read_json(path: Path) -> dict[str, Any]:
    """A JSON object a command wrote, or a ViewError naming the file."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ViewError(f"{path} is missing") from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ViewError(f"{path} is not readable JSON ({_first_line(exc)})") from None
    if not isinstance(data, dict):
        raise ViewError(f"{path} does not hold a JSON object")
    return data


def rows_of(frame: pd.DataFrame) -> list[dict[str, Any]]:
    """A frame's rows as dicts (column → value), much faster to walk than `iterrows`."""
    return frame.to_dict("records")


def _first_line(exc: Exception) -> str:
    return str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__


# -- data for the page --------------------------------------------------------------------------
def rounded(values: Iterable[float], digits: int = 4) -> list[float | None]:
    """Plain JSON numbers (NaN → null, a gap in a plotted line) rounded to `digits` decimals."""
    return [None if not math.isfinite(v) else round(float(v), digits) for v in values]


def series_of(frame: pd.DataFrame, columns: Sequence[str], shapes: list[dict]) -> dict[str, Any]:
    """One trajectory as the page's JavaScript replays it: a list per column and the shapes
    (stage lines) of its panels."""
    data: dict[str, Any] = {c: rounded(frame[c].to_numpy(float)) for c in columns if c in frame}
    data["shapes"] = shapes
    return data


def decimated(frame: pd.DataFrame, dt_s: float, max_rate_hz: float = 50.0) -> pd.DataFrame:
    """Every k-th row of a time series sampled every `dt_s` seconds, so that at most
    `max_rate_hz` samples per second remain."""
    step = max(1, math.ceil(1.0 / (max_rate_hz * dt_s) - 1e-9))
    return frame.iloc[::step].reset_index(drop=True)


def fmt(value: object, digits: int = 2) -> str:
    """A table cell: numbers to `digits` decimals, missing values as a dash."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return f"{float(value):.{digits}f}"
    return str(value)


class Raw(str):
    """A table cell that is already HTML (a link): not escaped."""


def html_table(header: Sequence[str], rows: Iterable[Sequence[object]], table_id: str = "") -> str:
    """An HTML table of already formatted cells (escaped here, unless Raw)."""
    attr = f' id="{table_id}"' if table_id else ""
    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{_cell(c)}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table{attr}><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _cell(value: object) -> str:
    return value if isinstance(value, Raw) else html.escape(str(value))


# -- the selection panel ------------------------------------------------------------------------
@dataclass
class Record:
    """One selectable individual or sample: its title, a table of its values, an optional JSON
    text (its gains) with a file name to save it under, the command that re-flies it, and the
    key of its trajectory in the page's series (None: no trajectory embedded, `note` says why)."""

    title: str
    rows: list[tuple[str, str]]
    command: str
    json_text: str = ""
    json_name: str = ""
    series: str | None = None
    note: str = ""

    def as_dict(self) -> dict[str, Any]:
        return {
            "title": self.title,
            "rows": self.rows,
            "command": self.command,
            "json": self.json_text,
            "jsonName": self.json_name,
            "series": self.series,
            "note": self.note,
        }


@dataclass(frozen=True)
class TraceUpdate:
    """Traces `traces` of figure `figure` show the selected record's series: x from column
    `x`, y from the columns `y` (one per trace), and for a 3-D figure z from the columns `z`
    and the line colours from the columns `color`; with `shapes`, the record's shapes (stage
    lines) replace the figure's."""

    figure: str
    traces: tuple[int, ...]
    x: str
    y: tuple[str, ...]
    z: tuple[str, ...] = ()
    color: tuple[str, ...] = ()
    shapes: bool = True

    def as_dict(self) -> dict[str, Any]:
        return {"figure": self.figure, "traces": list(self.traces), "x": self.x, "y": list(self.y),
                "z": list(self.z), "color": list(self.color), "shapes": self.shapes}  # fmt: skip


@dataclass
class Selection:
    """What the page lets the user select: the records by key, the keys offered in the list
    (with their labels), the figures whose points select a record (their `customdata` is the
    key), the trajectory series by key and the trace updates that show one."""

    records: dict[str, Record]
    choices: list[tuple[str, str]]
    pick_from: list[str]
    series: dict[str, dict[str, Any]] = field(default_factory=dict)
    updates: list[TraceUpdate] = field(default_factory=list)
    what: str = "individual"

    def data(self) -> dict[str, Any]:
        return {
            "records": {k: r.as_dict() for k, r in self.records.items()},
            "initial": self.choices[0][0] if self.choices else None,
            "pickFrom": self.pick_from,
            "series": self.series,
            "updates": [u.as_dict() for u in self.updates],
        }

    def panel(self) -> str:
        """The panel's HTML: the list, the title, the note, the values, the JSON, the command."""
        options = "".join(
            f'<option value="{html.escape(k)}">{html.escape(label)}</option>'
            for k, label in self.choices
        )
        return (
            f'<div class="panel"><label>{html.escape(self.what)}: '
            f'<select id="pick">{options}</select></label>'
            '<h3 id="sel-title"></h3><p id="sel-note" class="note"></p>'
            '<table id="sel-rows"><tbody></tbody></table>'
            '<div id="sel-json-box"><h4>gains <a id="sel-download" href="#">save as '
            '<span id="sel-json-name"></span></a></h4><pre id="sel-json"></pre></div>'
            '<h4>re-fly it</h4><pre id="sel-command"></pre></div>'
        )


# -- the page -----------------------------------------------------------------------------------
@dataclass
class Section:
    """A titled part of a page: an introduction (HTML), figures by id, more HTML below them
    (`beside`: the figures and that HTML side by side, on a wide screen)."""

    title: str
    intro: str = ""
    figures: list[str] = field(default_factory=list)
    html_below: str = ""
    beside: bool = False


@dataclass
class Page:
    """A whole page: title, a subtitle line, its sections, the figures (plotly) by id and what
    can be selected."""

    title: str
    subtitle: str
    sections: list[Section]
    figures: dict[str, Any] = field(default_factory=dict)
    selection: Selection | None = None

    def render(self, plotly_src: str | None = None) -> str:
        """The self-contained HTML text of the page; with `plotly_src` (a relative URL) the
        page loads plotly's JavaScript from that file instead of embedding it (a study's
        sub-run pages share one copy)."""
        from plotly.offline import get_plotlyjs

        body = "".join(_section_html(s) for s in self.sections)
        figures = ",".join(f"{json.dumps(k)}:{fig.to_json()}" for k, fig in self.figures.items())
        data = self.selection.data() if self.selection else {}
        shell = (ASSETS / "page.html").read_text(encoding="utf-8")
        parts = {
            "<!--TITLE-->": html.escape(self.title),
            "<!--SUBTITLE-->": html.escape(self.subtitle),
            "<!--BODY-->": body,
            "<!--FIGURES-->": "{" + figures.replace("</", "<\\/") + "}",
            "<!--CONFIG-->": _script_json(PLOT_CONFIG),
            "<!--DATA-->": _script_json(data),
            "<!--WIRING-->": (ASSETS / "wiring.js").read_text(encoding="utf-8"),
        }
        for marker, text in parts.items():
            shell = shell.replace(marker, text)
        if plotly_src is not None and self.figures:
            tag = f'<script src="{html.escape(plotly_src)}"></script>'
            return shell.replace("<script><!--PLOTLYJS--></script>", tag, 1)
        return shell.replace("<!--PLOTLYJS-->", get_plotlyjs() if self.figures else "", 1)


def _section_html(section: Section) -> str:
    plots = "".join(f'<div class="plot" id="{fid}"></div>' for fid in section.figures)
    content = plots + section.html_below
    if section.beside:
        content = f'<div class="beside"><div>{plots}</div><div>{section.html_below}</div></div>'
    return f"<section><h2>{html.escape(section.title)}</h2>{section.intro}{content}</section>"


def _script_json(data: object) -> str:
    """JSON safe inside a <script> element (no '</' can end it early)."""
    return json.dumps(data, allow_nan=False, separators=(",", ":")).replace("</", "<\\/")


def paragraph(text: str) -> str:
    return f"<p>{html.escape(text)}</p>"


def code_block(text: str) -> str:
    return f"<pre>{html.escape(text)}</pre>"
