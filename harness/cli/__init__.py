"""The `pullup-jsb` command line: thin commands that parse, call the library and render.

Each command group lives in its own module and registers itself on `app`. A command imports
the library it calls inside its body, so `pullup-jsb --help` loads none of it. The command
modules do not use `from __future__ import annotations`: typer reads every command's signature
on every invocation, and string annotations would be compiled and evaluated each time (typer
built the commands in 48 ms with them, 15 ms without, measured); names imported only for type
checking are quoted instead.

May import (the map: `LAYERS` in harness/__init__.py): `common`, `config`, `model`, `flight`,
`logs`, `runs`, `nsga2`, `tuning`, `calibration`, `design`, `studies`, `view`, `api`.
"""

import signal
import sys
import threading

import typer
from typer.core import TyperGroup

from harness.cli.common import print_error

# click's exceptions, or the copy typer vendors (typer >= 0.26), found from a public name
_errors = sys.modules[typer.BadParameter.__module__]


class OneSentenceGroup(TyperGroup):
    """The root command: a usage mistake typer or click catches (an unknown choice, text for a
    number, a missing argument) exits 2 with one sentence on stderr, like every other user
    mistake, instead of a usage box; no arguments still show the help."""

    def main(self, *args, standalone_mode: bool = True, **kwargs):  # type: ignore[override]
        if not standalone_mode:
            return super().main(*args, standalone_mode=False, **kwargs)
        if threading.current_thread() is not threading.main_thread():
            return self._main(*args, **kwargs)  # only the main thread may set a handler
        previous = signal.signal(signal.SIGTERM, _terminate_as_interrupt)
        try:
            return self._main(*args, **kwargs)
        finally:
            signal.signal(signal.SIGTERM, previous)

    def _main(self, *args, **kwargs):
        try:
            code = super().main(*args, standalone_mode=False, **kwargs)
        except getattr(_errors, "NoArgsIsHelpError", ()):
            code = super().main(*args, **kwargs)  # typer's help page (exits)
        except _errors.UsageError as exc:
            where = f" (see {exc.ctx.command_path} --help)" if exc.ctx else ""
            print_error(f"{exc.format_message()}{where}")
            sys.exit(2)
        except typer.Abort:
            typer.echo("Aborted!", err=True)
            sys.exit(1)
        except _errors.ClickException as exc:
            exc.show()
            sys.exit(exc.exit_code)
        sys.exit(code if isinstance(code, int) else 0)


def _terminate_as_interrupt(signum: int, frame: object) -> None:
    """SIGTERM (`kill PID`, a scheduler's stop) ends a command as Ctrl-C does: its output
    folder as it was, no hidden partial folder, its workers stopped, exit 130."""
    raise KeyboardInterrupt


app = typer.Typer(
    name="pullup-jsb",
    help="JSBSim study harness for air-dropped UAVs that pull up on their own.",
    cls=OneSentenceGroup,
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
    calibrate,  # noqa: F401  (calibrate)
    drop,  # noqa: F401  (run-drop)
    monte_carlo,  # noqa: F401  (monte-carlo)
    replay,  # noqa: F401  (replay)
    sensitivity,  # noqa: F401  (sensitivity)
    study,  # noqa: F401  (study paper)
    tune,  # noqa: F401  (tune)
    view,  # noqa: F401  (view)
)
