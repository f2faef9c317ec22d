"""The `pullup-jsb` command line: thin commands that parse, call the library and render.

Each command group lives in its own module and registers itself on `app`. A command imports
the library it calls inside its body, so `pullup-jsb --help` loads none of it.

May import: every layer.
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


# Each module registers its commands on `app`.
from harness.cli import (  # noqa: E402
    aircraft,  # noqa: F401  (aircraft check/info, export-fcs)
    drop,  # noqa: F401  (run-drop)
    monte_carlo,  # noqa: F401  (monte-carlo)
    replay,  # noqa: F401  (replay)
    study,  # noqa: F401  (study paper)
    tune,  # noqa: F401  (tune)
    view,  # noqa: F401  (view)
)
