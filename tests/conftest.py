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
