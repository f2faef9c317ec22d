"""The run-drop job's files (harness/runs/drop.py): timeseries.csv, written without pandas, is
the file pandas wrote, byte for byte; the summary and the flight-log sidecar beside it (that a
simulated run replays as a flight log: tests/runs/test_replay.py)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from harness.common.files import write_csv_atomic
from harness.config.study import load_study, study_digest
from harness.flight.simulation import DropSetup
from harness.runs.drop import TIMESERIES_COLUMNS, DropJob, run_drop_job, write_drop_outputs


@pytest.mark.parametrize("case", ["nominal", "plus", "minus"])
def test_timeseries_csv_is_pandas_to_csv_of_the_drop(tmp_path: Path, case: str) -> None:
    """On a real drop of each case: timeseries.csv against pandas' own `to_csv` of the
    recorded frame (as `write_csv_atomic` wrote it before), the reference implementation."""
    outcome = run_drop_job(DropJob(case=case))
    paths = write_drop_outputs(outcome, tmp_path / "drop", title=case, plot=False)
    assert [p.name for p in paths] == [
        "timeseries.csv",
        "timeseries.meta.json",
        "summary.json",
        "study.resolved.toml",
    ]
    frame = outcome.result.timeseries
    assert frame is not None
    write_csv_atomic(tmp_path / "pandas.csv", frame[list(TIMESERIES_COLUMNS)])
    assert paths[0].read_bytes() == (tmp_path / "pandas.csv").read_bytes()
    assert len(frame) == outcome.result.steps > 1000
    summary = json.loads(paths[2].read_text())
    inputs = summary.pop("inputs")
    assert summary == outcome.result.summary() | {
        "law": outcome.gains.law, "gains": outcome.gains.as_dict(),
    }  # fmt: skip
    study = load_study()
    expected_factor = {"nominal": 0.0, "plus": 0.2, "minus": -0.2}[case]  # the paper's ±20 %
    assert inputs["case"] == case and inputs["factor"] == pytest.approx(expected_factor)
    assert inputs["release_alt_m"] == study.release.altitude_m == 620.0
    assert inputs["hang_time_s"] == study.release.hang_time_s
    assert inputs["study_sha256"] == study_digest(study) and inputs["monte_carlo"] is None


def test_a_run_records_its_conditions_and_its_figure_names_them(tmp_path: Path) -> None:
    """A 5 m/s tailwind, turbulence, seed and hang time as given: summary.json keeps each,
    and the figure's title and the table's name them (not "nominal case" alone)."""
    setup = DropSetup(wind_speed_mps=5.0, wind_from="tail", turbulence_mps=3.0, seed=7,
                      hang_time_s=2.0, release_alt_m=500.0)  # fmt: skip
    outcome = run_drop_job(DropJob(setup=setup))
    paths = write_drop_outputs(outcome, tmp_path / "drop", plot=False)
    inputs = json.loads(paths[2].read_text())["inputs"]
    assert {k: inputs[k] for k in ("wind_speed_mps", "wind_from", "turbulence_mps", "seed",
                                   "hang_time_s", "release_alt_m", "law")} == {
        "wind_speed_mps": 5.0, "wind_from": "tail", "turbulence_mps": 3.0, "seed": 7,
        "hang_time_s": 2.0, "release_alt_m": 500.0, "law": "variable-pid"}  # fmt: skip
    assert outcome.conditions() == (
        "nominal case, wind 5 m/s from behind, turbulence 3 m/s, seed 7, hang 2 s, "
        "release 500 m, law variable-pid"
    )
