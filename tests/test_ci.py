"""CI (.ci/run) checks the code's form before the tests, and the mypy baseline check reads
mypy's summary line right."""

from __future__ import annotations

import importlib.util

import pytest

from tests.conftest import REPO

RUN = (REPO / ".ci" / "run").read_text(encoding="utf-8").strip().splitlines()


def _check_types():
    spec = importlib.util.spec_from_file_location("check_types", REPO / ".ci" / "check_types.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_ci_checks_ruff_and_mypy_then_ends_with_the_test_command():
    assert RUN[-1].endswith("&& .venv/bin/pytest")
    checks = "\n".join(RUN[:-1])
    for command in ("ruff check .", "ruff format --check .", ".ci/check_types.py"):
        assert command in checks, command


@pytest.mark.parametrize(
    ("output", "count"),
    [
        ("a.py:1: error: x  [misc]\nFound 136 errors in 45 files (checked 107 source files)", 136),
        ("Found 1 error in 1 file (checked 3 source files)", 1),
        ("Success: no issues found in 107 source files", 0),
    ],
)
def test_the_mypy_summary_is_read(output, count):
    assert _check_types().error_count(output) == count


def test_the_baseline_is_a_count():
    assert int((REPO / ".ci" / "mypy-baseline.txt").read_text().split()[0]) >= 0
