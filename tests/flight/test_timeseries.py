"""The recorded time series (harness/flight/timeseries.py): plain rows, a DataFrame on demand."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from harness.flight.simulation import RECORD_COLUMNS, DropSetup
from harness.flight.timeseries import TimeSeries


def test_select_picks_columns_by_name_in_the_order_asked() -> None:
    series = TimeSeries(("t_s", "alt_m", "q_dps"), [[0.0, 620.0, 1.5], [0.005, 619.9, math.nan]])
    assert len(series) == 2
    picked = series.select(["q_dps", "t_s"])
    assert picked[0] == (1.5, 0.0) and picked[1][1] == 0.005 and math.isnan(picked[1][0])
    assert series.select(["alt_m"]) == [(620.0,), (619.9,)]
    with pytest.raises(KeyError, match="theta_deg"):
        series.select(["theta_deg"])


def test_frame_is_the_float_dataframe_of_the_rows_built_once() -> None:
    rows = [[1, 0.5, math.nan], [2, -0.0, 1e300]]
    series = TimeSeries(("stage", "a", "b"), rows)
    expected = pd.DataFrame({"stage": [1.0, 2.0], "a": [0.5, -0.0], "b": [math.nan, 1e300]})
    pd.testing.assert_frame_equal(series.frame, expected)
    assert series.frame is series.frame  # cached: built on first use only


def test_a_recorded_drop_keeps_every_step_as_a_row(simulator, default_gains) -> None:
    """The record holds one row per step with the record's columns; its frame is that of the
    rows (what the drop recorded before the record existed: a DataFrame of `loop.rows`)."""
    result = simulator.run(default_gains, DropSetup(), record=True)
    series = result.series
    assert series is not None and series.columns == RECORD_COLUMNS
    assert len(series) == result.steps
    assert result.timeseries is series.frame
    t = series.frame["t_s"].to_numpy()
    assert t[0] < 0.0 < t[-1] and np.all(np.diff(t) > 0)
    assert simulator.run(default_gains, DropSetup()).series is None


def test_every_kth_step_and_each_stages_entry_row(simulator, default_gains) -> None:
    """`record_every=k` keeps rows 0, k, 2k, ... of the full record (the Monte Carlo's figure
    traces), and each stage's entry row is the full record's first row of that stage (the
    state at stage-3 entry of samples.csv) whatever k."""
    setup = DropSetup(factor=0.2)
    full = simulator.run(default_gains, setup, record=True)
    sparse = simulator.run(default_gains, setup, record=True, record_every=4)
    assert sparse.series.rows == full.series.rows[::4]
    first_rows = {}
    for row in full.series.rows:
        first_rows.setdefault(int(row[0]), row)
    assert sorted(first_rows) == [1, 2, 3, 4]
    assert sparse.entry_rows == full.entry_rows == first_rows
    assert sparse.summary() == full.summary()
    assert simulator.run(default_gains, setup).entry_rows == {}  # nothing recorded
    with pytest.raises(ValueError, match="record_every"):
        simulator.run(default_gains, setup, record=True, record_every=0)
