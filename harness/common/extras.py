"""The optional extras (pyproject.toml, `[project.optional-dependencies]`) and the one check a
command makes before any work that each one it will need is installed: a missing extra is one
sentence naming it and the `pip install` that adds it (exit 2), never an ImportError at the end
of a long run. The check looks the modules up without importing them."""

from __future__ import annotations

from importlib.util import find_spec

from harness.common.errors import UserError

#: extra -> the modules it provides, each with the package that installs it
EXTRAS: dict[str, dict[str, str]] = {
    "logs": {"pyulog": "pyulog", "pymavlink": "pymavlink"},
    "dask": {"distributed": "dask[distributed]"},
    "study": {"pymoo": "pymoo"},
    "schema": {"lxml": "lxml"},
    "sensitivity": {"SALib": "SALib", "threadpoolctl": "threadpoolctl"},
    "aerogen": {
        "aerosandbox": "aerosandbox",
        "neuralfoil": "neuralfoil",
        "casadi": "casadi",
        "optvl": "optvl",
        "pythrust": "setuav-pythrust",
    },
}


class MissingExtra(UserError):
    """An optional extra a command needs is not installed."""


def require_extra(extra: str, needed_by: str, modules: tuple[str, ...] | None = None) -> None:
    """Raise MissingExtra, before any work, when a module of `extra` (or only `modules` of
    it) that `needed_by` (e.g. "study priority") imports is not installed."""
    wanted = modules if modules is not None else tuple(EXTRAS[extra])
    missing = [EXTRAS[extra][m] for m in wanted if not _installed(m)]
    if missing:
        raise MissingExtra(
            f"{needed_by} needs the '{extra}' extra ({', '.join(missing)} is not installed): "
            f"pip install 'pullup-jsb[{extra}]'"
        )


def _installed(module: str) -> bool:
    try:
        return find_spec(module) is not None
    except (ImportError, ValueError):  # a broken parent package or a module without spec
        return False
