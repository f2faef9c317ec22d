"""The generation tools of the `aerogen` extra, imported only when a generator runs."""

from __future__ import annotations

import importlib

from harness.common.extras import require_extra


def require(module: str):
    """The imported module of the `aerogen` extra, or MissingExtra saying how to install it in
    one sentence."""
    require_extra("aerogen", "aircraft generation", (module,))
    return importlib.import_module(module)
