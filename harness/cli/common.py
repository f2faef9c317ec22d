"""What every command shares: the user-error boundary and the console."""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, TypeVar

import typer
from rich.console import Console
from rich.markup import escape

from harness.errors import UserError

console = Console()
err_console = Console(stderr=True)

F = TypeVar("F", bound=Callable[..., object])

# Options several commands share.
StudyOption = Annotated[Path | None, typer.Option(help="Study TOML (default: the paper's).")]
GainsOption = Annotated[
    Path | None, typer.Option(help="Gains JSON {kp, ki, kd, ka, kb, kc} (default: shipped).")
]
WorkersOption = Annotated[
    int | None, typer.Option(help="Local worker processes (default: all cores).")
]
SchedulerOption = Annotated[
    str | None,
    typer.Option(help="Dask scheduler address, e.g. tcp://host:8786 (instead of local workers)."),
]


def user_errors(func: F) -> F:
    """Turn a user mistake into one sentence on stderr and exit code 2 (no traceback)."""

    @functools.wraps(func)
    def wrapper(*args: object, **kwargs: object) -> object:
        try:
            return func(*args, **kwargs)
        except UserError as exc:  # anything else is a bug and keeps its traceback
            message = escape(str(exc))  # a "[min, max]" in the text is not markup
            err_console.print(f"[bold red]error:[/] {message}", highlight=False, soft_wrap=True)
            raise typer.Exit(2) from None
        except KeyboardInterrupt:
            err_console.print("interrupted")
            sys.exit(130)

    return wrapper  # type: ignore[return-value]
