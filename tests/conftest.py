"""Shared fixtures: the paper's study, the shipped gains, one reused simulator per session."""

from __future__ import annotations

from pathlib import Path

import pytest

from harness.gains import PitchGains, load_gains
from harness.paths import default_gains_path
from harness.simulation import DropSimulator
from harness.study import Study, load_study

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"


@pytest.fixture(scope="session")
def study() -> Study:
    return load_study()


@pytest.fixture(scope="session")
def default_gains() -> PitchGains:
    return load_gains(default_gains_path())


@pytest.fixture(scope="session")
def simulator(study: Study) -> DropSimulator:
    return DropSimulator(study)
