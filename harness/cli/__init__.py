"""The `pullup-jsb` command line: thin commands that parse, call the library and render.

Each command group lives in its own module and registers itself on `app`.
"""

from __future__ import annotations

import typer

app = typer.Typer(
    name="pullup-jsb",
    help="JSBSim study harness for air-dropped UAVs that pull up on their own.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


@app.callback()
def main() -> None:
    """JSBSim study harness for air-dropped UAVs that pull up on their own."""


from harness.cli import drop  # noqa: E402, F401  (registers run-drop)
from harness.cli import tune  # noqa: E402, F401  (registers tune)
