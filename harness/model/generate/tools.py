"""The generation tools of the `aerogen` extra, imported only when a generator runs."""

from __future__ import annotations

import importlib

from harness.common.errors import UserError

#: Module -> the pinned package that provides it (pyproject.toml, extra `aerogen`).
PACKAGES = {"aerosandbox": "aerosandbox==4.2.10", "optvl": "optvl==2.5.0",
            "pythrust": "setuav-pythrust==0.2.3"}


class ToolMissing(UserError):
    """A generation tool is not installed."""


def require(module: str):
    """The imported module, or ToolMissing saying how to install it in one sentence."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise ToolMissing(
            f"aircraft generation needs {PACKAGES[module]} (install the tools with "
            "pip install 'pullup-jsb[aerogen]')") from None
