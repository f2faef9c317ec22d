"""Figures written as files: matplotlib on its file-only backend, loaded only when a figure is
drawn, and PNGs written atomically."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from harness.common.files import write_atomic

if TYPE_CHECKING:
    import matplotlib.pyplot as plt


def pyplot():
    """matplotlib's pyplot on the file-only Agg backend, imported when a figure is drawn (so
    that a run without figures never loads matplotlib)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot

    return matplotlib.pyplot


def save_figure(fig: plt.Figure, path: Path) -> None:
    """Save a figure as PNG atomically and release its memory."""
    write_atomic(Path(path), lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
    pyplot().close(fig)
