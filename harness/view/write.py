"""Write the page of a run folder: recognise its kind, check the output, build and save."""

from __future__ import annotations

import importlib
import os
import time
from dataclasses import dataclass
from pathlib import Path

from harness.common.files import OutputError, output_dir, write_text_atomic
from harness.view.detect import detect_kind

PAGE_NAME = "view.html"  # a run folder's page
INDEX_NAME = "index.html"  # a study folder's index, beside REPORT.md
MODULES = {
    "drop": "harness.view.drop",
    "tune": "harness.view.tune",
    "monte-carlo": "harness.view.monte_carlo",
    "replay": "harness.view.replay",
    "calibration": "harness.view.calibration",
    "sensitivity": "harness.view.sensitivity",
    "study": "harness.view.study",
}


@dataclass(frozen=True)
class ViewResult:
    """A written page: its kind and path, size (bytes), the wall-clock and CPU seconds it took,
    and for a study the pages of its sub-runs."""

    kind: str
    path: Path
    size_bytes: int
    seconds: float
    cpu_seconds: float
    pages: tuple[ViewResult, ...] = ()


def default_out(folder: Path, kind: str) -> Path:
    return Path(folder) / (INDEX_NAME if kind == "study" else PAGE_NAME)


def check_writable(path: Path) -> None:
    """Raise OutputError (one sentence) unless a file can be written at `path`."""
    path = Path(path)
    if path.is_dir():
        raise OutputError(f"cannot write {path}: it is a folder")
    parent = output_dir(path.parent)
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"cannot write {path}: the folder {parent} is not writable")


def write_view(
    folder: Path, out: Path | None = None, study: Path | None = None, plotly: Path | None = None
) -> ViewResult:
    """Write the page of run folder `folder` to `out` (default: view.html in the folder, or
    index.html beside a study's REPORT.md). `study` is the study file of a tuning run (default:
    the paper's), checked against the run's checkpoint, with which view flies the final Ps.
    `plotly`: a file of plotly's JavaScript the page loads instead of embedding its own."""
    started = (time.perf_counter(), time.process_time())
    folder = Path(folder)
    kind = detect_kind(folder)
    out = Path(out) if out is not None else default_out(folder, kind)
    check_writable(out)
    module = importlib.import_module(MODULES[kind])
    if kind == "study":
        return module.write_study(folder, out, study, started)
    page = module.build(folder, study)
    src = None if plotly is None else Path(os.path.relpath(plotly, out.parent)).as_posix()
    return save_page(kind, page.render(src), out, started)


def save_page(
    kind: str, text: str, out: Path, started: tuple[float, float], pages=()
) -> ViewResult:
    """Write a page's text atomically and describe it; `started`: the wall and CPU clocks
    (time.perf_counter, time.process_time) when its work began."""
    write_text_atomic(out, text)
    wall, cpu = time.perf_counter() - started[0], time.process_time() - started[1]
    return ViewResult(kind, out, out.stat().st_size, wall, cpu, tuple(pages))
