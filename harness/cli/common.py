"""What every command shares: the user-error boundary and the consoles (rich's, loaded on first
use: `run-drop --json` prints without it)."""

import functools
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, TypeVar

import typer

from harness.common.errors import UserError
from harness.common.paths import shadowed_checkout_note

if TYPE_CHECKING:
    from rich.console import Console
    from rich.table import Table

    from harness.config.study import Study

EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE: what a shell reports for a reader that went away


@functools.cache
def console() -> "Console":
    """rich's console on stdout, but a closed stdout (`| head`) exits 141, not 1 (a failed
    pull-up)."""
    from rich.console import Console

    class StdoutConsole(Console):
        def on_broken_pipe(self) -> None:
            _quiet_exit_on_broken_pipe()

    return StdoutConsole()


@functools.cache
def err_console() -> "Console":
    """rich's console on stderr."""
    from rich.console import Console

    return Console(stderr=True)


def _quiet_exit_on_broken_pipe() -> None:
    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no error at the exit flush
    sys.exit(EXIT_BROKEN_PIPE)


F = TypeVar("F", bound=Callable[..., object])

# Options several commands share.
StudyOption = Annotated[Path | None, typer.Option(help="Study TOML (default: the paper's).")]
AircraftOption = Annotated[
    Path | None,
    typer.Option(help="Aircraft folder to fly instead of the study's (NAME/NAME.xml, anywhere)."),
]
GainsOption = Annotated[
    Path | None,
    typer.Option(help="Gains JSON {law, genes...} (default: the law's shipped gains)."),
]
LawOption = Annotated[
    str | None,
    typer.Option(
        help="Pitch control law (docs/laws.md; default variable-pid, the paper's; an unknown "
        "name lists them all)."
    ),
]
PolicyOption = Annotated[
    str | None,
    typer.Option(
        help="--law policy: the callable from observation to action, module:function or "
        "file.py:function (docs/gym.md)."
    ),
]
WorkersOption = Annotated[
    int | None, typer.Option(help="Local worker processes (default: all cores).")
]
SchedulerOption = Annotated[
    str | None,
    typer.Option(help="Dask scheduler address, e.g. tcp://host:8786 (instead of local workers)."),
]


AcmiOption = Annotated[
    Path | None,
    typer.Option(help="Also write the flight as a Tacview ACMI 2.2 file (--force replaces it)."),
]
ForceOption = Annotated[
    bool, typer.Option("--force", help="Replace an earlier run of this command in OUT.")
]


def titled_table(title: str, columns: Sequence[str] = ()) -> "Table":
    """A rich table with its title on the left and `columns`, the first (the row's name)
    left-aligned, the others right-aligned (rich.table is loaded when a command draws one,
    not by `--help`)."""
    from rich.table import Table

    table = Table(title=title, title_justify="left")
    for k, column in enumerate(columns):
        table.add_column(column, justify="left" if k == 0 else "right")
    return table


def user_errors(
    func: F | None = None, *, interrupted: Callable[..., str] | None = None
) -> F | Callable[[F], F]:
    """Turn a user mistake into one sentence on stderr and exit code 2 (no traceback), Ctrl-C
    into exit 130 with one line (`interrupted(**options)` says how to go on), and a closed
    stdout (`| head`) into a quiet exit 141."""
    if func is None:
        return lambda f: user_errors(f, interrupted=interrupted)

    @functools.wraps(func)
    def wrapper(*args: object, **kwargs: object) -> object:
        try:
            result = func(*args, **kwargs)
            sys.stdout.flush()
            return result
        except UserError as exc:  # anything else is a bug and keeps its traceback
            print_error(str(exc))
            raise typer.Exit(2) from None
        except KeyboardInterrupt:
            hint = f"; {interrupted(**kwargs)}" if interrupted else ""
            typer.echo(f"interrupted{hint}", err=True)
            sys.exit(130)
        except BrokenPipeError:
            _quiet_exit_on_broken_pipe()

    return wrapper  # type: ignore[return-value]


LONGEST_WORD = 160
"""The most characters of one word (a value, a path) an error sentence echoes: a longer one is
cut, saying how long it was."""


def readable(message: str) -> str:
    """`message` on one line, every word of more than LONGEST_WORD characters cut (a 10 000
    character value is not echoed whole)."""
    words = message.split()
    return " ".join(
        w if len(w) <= LONGEST_WORD else f"{w[: LONGEST_WORD - 40]}…({len(w)} characters)"
        for w in words
    )


def verbatim(text: str) -> str:
    """`text` for a rich print, shown as it is: a "[min, max]" in it is not markup (rich is
    imported here, on first use, not when the command modules load)."""
    from rich.markup import escape

    return escape(text)


def print_error(message: str) -> None:
    """A user mistake's one sentence on stderr, `error: ...`, on one line and of a readable
    length (`readable`)."""
    text = verbatim(readable(message))
    err_console().print(f"[bold red]error:[/] {text}", highlight=False, soft_wrap=True)


def out_untouched(out: Path | None = None, **_: object) -> str:
    """The Ctrl-C line of a command that writes OUT whole at its end."""
    return f"{out or 'the output folder'} was left as it was"


def print_sources(study: "Study", folder: Path | None = None, stderr: bool = False) -> None:
    """Say (on stdout, or `stderr`) which study file and aircraft folder (default: the study's)
    a command uses, and when an installed copy hides a checkout's edited one."""
    folder = folder if folder is not None else study.aircraft.folder
    typer.echo(f"study {study.source}, aircraft {folder}", err=stderr)
    note = shadowed_checkout_note(Path(study.source))
    if note:
        typer.echo(f"note: {note}", err=stderr)
