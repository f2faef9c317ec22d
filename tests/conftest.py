"""Shared fixtures: the paper's study, the shipped gains, one reused simulator per session."""

from __future__ import annotations

from pathlib import Path

import pytest

from harness.config.gains import PitchGains
from harness.config.study import Study, load_study
from harness.flight.laws import load_gains
from harness.flight.simulation import DropSimulator

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"


@pytest.fixture(scope="session")
def study() -> Study:
    return load_study()


@pytest.fixture(scope="session")
def default_gains() -> PitchGains:
    return load_gains()


@pytest.fixture(scope="session")
def simulator(study: Study) -> DropSimulator:
    return DropSimulator(study)


SLOW_FIXTURES = {"quick_out", "finished", "shipped", "installed"}
"""Fixtures that run a whole study or install a wheel (a minute or more each)."""


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Mark `slow` what the everyday loop (`pytest -m "not slow"`) leaves to CI: tests on a
    study run end to end or on an installed wheel, the aircraft regenerations (`aerogen`) and
    the browser tests (tests/view/test_browser.py)."""
    for item in items:
        heavy = SLOW_FIXTURES & set(getattr(item, "fixturenames", ()))
        if heavy or item.get_closest_marker("aerogen") or "test_browser" in item.nodeid:
            item.add_marker(pytest.mark.slow)
