"""The run-drop job's files (harness/runs/drop.py): timeseries.csv, written without pandas, is
the file pandas wrote, byte for byte; the summary and the flight-log sidecar beside it (that a
simulated run replays as a flight log: tests/runs/test_replay.py)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from harness.common.files import write_csv_atomic
from harness.runs.drop import TIMESERIES_COLUMNS, DropJob, run_drop_job, write_drop_outputs


@pytest.mark.parametrize("case", ["nominal", "plus", "minus"])
def test_timeseries_csv_is_pandas_to_csv_of_the_drop(tmp_path: Path, case: str) -> None:
    """On a real drop of each case: timeseries.csv against pandas' own `to_csv` of the
    recorded frame (as `write_csv_atomic` wrote it before), the reference implementation."""
    outcome = run_drop_job(DropJob(case=case))
    paths = write_drop_outputs(outcome, tmp_path / "drop", title=case, plot=False)
    assert [p.name for p in paths] == [
        "timeseries.csv", "timeseries.meta.json", "summary.json", "study.resolved.toml"
    ]
    frame = outcome.result.timeseries
    assert frame is not None
    write_csv_atomic(tmp_path / "pandas.csv", frame[list(TIMESERIES_COLUMNS)])
    assert paths[0].read_bytes() == (tmp_path / "pandas.csv").read_bytes()
    assert len(frame) == outcome.result.steps > 1000
    summary = json.loads(paths[2].read_text())
    assert summary == outcome.result.summary() | {
        "law": outcome.gains.law, "gains": outcome.gains.as_dict(),
    }  # fmt: skip

