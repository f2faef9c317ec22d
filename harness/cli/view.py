"""`pullup-jsb view`: a run folder as one self-contained HTML page (plotly, offline)."""

import shlex
from pathlib import Path
from typing import Annotated

import typer

from harness.cli import app
from harness.cli.common import StudyOption, console, user_errors


def print_view_hint(folder: Path) -> None:
    """Print the line a long command ends with: how to look at its folder in a browser (never
    wrapped, so that it can be copied)."""
    line = f"look at it in a browser: pullup-jsb view {shlex.quote(str(folder))}"
    console().print(line, soft_wrap=True, highlight=False, markup=False)


@app.command("view")
@user_errors
def view(
    run_dir: Annotated[
        Path,
        typer.Argument(
            help="A folder of run-drop, tune, monte-carlo, replay, sensitivity or study."
        ),
    ],
    out: Annotated[
        Path | None,
        typer.Option(help="HTML file (default: RUN_DIR/view.html; a study's RUN_DIR/index.html)."),
    ] = None,
    open_page: Annotated[
        bool, typer.Option("--open", help="Open the page in the default browser.")
    ] = False,
    study: StudyOption = None,
) -> None:
    """Write one self-contained HTML page (works offline) to explore a run: a drop's Fig. 16
    panels; a tuning's Pareto set (parallel coordinates, objective scatter, Fig. 7) with the
    nominal drop of every final Ps member; a Monte Carlo's envelope (Fig. 15), success map
    and Table 9 with every sample's trajectory; a replay's overlay, Table 10 and fit; a
    sensitivity analysis's indices, μ*–σ plane and convergence; a study's index of its
    sub-runs. --study: the tuning's study, to fly its Ps members."""
    from harness.view import write_view

    result = write_view(run_dir, out, study)
    for page in (*result.pages, result):
        size = f"{page.size_bytes / 1e6:.1f} MB"
        took = f"{page.seconds:.1f} s, CPU {page.cpu_seconds:.1f} s"
        line = f"wrote {page.path} ({page.kind}, {size}, {took})"
        console().print(line, soft_wrap=True, highlight=False, markup=False)
    if open_page:
        import webbrowser

        webbrowser.open(result.path.resolve().as_uri())
