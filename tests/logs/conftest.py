"""Shared fixtures for the flight-log tests."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from tests.logs.writers import synthetic_drop

FIXTURE_DIR = Path(__file__).resolve().parents[2].parent / "shared" / "fixtures" / "logs"


@pytest.fixture
def drop() -> pd.DataFrame:
    """The canonical synthetic drop written by the test writers."""
    return synthetic_drop()


@pytest.fixture
def fixture_log():
    """Path to a real fixture log in ../shared; skips when it is absent."""

    def get(name: str) -> Path:
        path = FIXTURE_DIR / name
        if not path.is_file():
            pytest.skip(f"fixture log {name} not available (../shared absent)")
        return path

    return get
