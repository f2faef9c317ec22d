"""Fixtures for the NSGA-II tests."""

from __future__ import annotations

import pytest

from harness.nsga2 import NSGA2Settings

from .helpers import make_settings


@pytest.fixture
def settings() -> NSGA2Settings:
    return make_settings()
