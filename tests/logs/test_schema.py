"""Canonical schema: validation, NaN-filled optional channels, resampling, CSV + sidecar I/O."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest

from harness.logs import (
    COLUMNS,
    FlightLog,
    LogError,
    LogMetadata,
    read_log,
    resample,
    validate,
    write_csv,
)
from harness.logs.schema import sidecar_path, uniform_grid


def _minimal(n: int = 5) -> pd.DataFrame:
    t = np.arange(n) * 0.1
    return pd.DataFrame(
        {"t_s": t, "alt_m": 100 - t, "phi_deg": 0 * t, "theta_deg": -60 + t, "psi_deg": 0 * t + 10}
    )


def test_missing_optional_channels_become_nan_and_are_listed():
    log = FlightLog(_minimal())
    assert list(log.data.columns) == list(COLUMNS)
    assert log.data["ias_mps"].isna().all()
    assert set(log.missing_channels) == set(COLUMNS) - set(_minimal().columns)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d.drop(columns="theta_deg"), "no 'theta_deg' column"),
        (lambda d: d.assign(t_s=[0, 0.1, 0.1, 0.2, 0.3]), "not strictly increasing"),
        (lambda d: d.assign(alt_m=[1, 2, np.nan, 4, 5]), "'alt_m' holds non-finite"),
        (lambda d: d.iloc[:1], "fewer than two samples"),
    ],
)
def test_validation_errors_name_the_problem(edit, message):
    with pytest.raises(LogError, match=message):
        validate(edit(_minimal()))


def test_resample_linear_for_states_hold_for_commands():
    d = _minimal(3).assign(
        t_s=[0.0, 1.0, 3.0],
        alt_m=[0.0, 10.0, 30.0],
        elevator_cmd_deg=[1.0, 2.0, 3.0],
        psi_deg=[350.0, 10.0, 30.0],
    )
    out = resample(FlightLog(d), 2.0).data
    np.testing.assert_allclose(out["t_s"], [0, 0.5, 1, 1.5, 2, 2.5, 3])
    np.testing.assert_allclose(out["alt_m"], [0, 5, 10, 15, 20, 25, 30])
    np.testing.assert_allclose(out["elevator_cmd_deg"], [1, 1, 2, 2, 2, 2, 3])
    np.testing.assert_allclose(out["psi_deg"], [350, 0, 10, 15, 20, 25, 30])  # through north


def test_csv_and_sidecar_round_trip(tmp_path, drop):
    meta = LogMetadata(
        source_file="x.ulg",
        source_format="ulog",
        aircraft="tandem_uav",
        sample_rate_hz=50.0,
        notes=("hand-made",),
    )
    path = write_csv(FlightLog(drop, meta), tmp_path / "drop.csv")
    assert sidecar_path(path).name == "drop.meta.json"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["drop.csv", "drop.meta.json"]
    back = read_log(path)
    pd.testing.assert_frame_equal(back.data, FlightLog(drop).data, rtol=1e-8)
    assert back.metadata == dataclasses.replace(meta, missing_channels=())


def test_metadata_json_round_trip_and_bad_sidecar(tmp_path):
    meta = LogMetadata(channel_sources={"alt_m": "BARO.Alt"}, missing_channels=("ias_mps",))
    assert LogMetadata.from_json(meta.to_json()) == meta
    with pytest.raises(LogError, match="not valid log metadata JSON"):
        LogMetadata.from_json('{"colour": "red"}')


def test_csv_with_column_mapping(tmp_path):
    raw = _minimal().rename(columns={"t_s": "time", "alt_m": "h"})
    raw.to_csv(tmp_path / "raw.csv", index=False)
    log = read_log(
        tmp_path / "raw.csv",
        mapping={
            "t_s": "time",
            "alt_m": "h",
            "phi_deg": "phi_deg",
            "theta_deg": "theta_deg",
            "psi_deg": "psi_deg",
        },
    )
    assert log.data["alt_m"].iloc[-1] == pytest.approx(99.6)
    assert log.metadata.channel_sources["alt_m"] == "h"
    with pytest.raises(LogError, match="no column 'height', which the mapping names"):
        read_log(tmp_path / "raw.csv", mapping={"alt_m": "height"})


def test_csv_missing_required_column(tmp_path):
    _minimal().drop(columns="alt_m").to_csv(tmp_path / "a.csv", index=False)
    with pytest.raises(LogError, match="no 'alt_m' column"):
        read_log(tmp_path / "a.csv")


def test_uniform_grid_never_rounds_past_its_end():
    # 1.0 + 457 / 50 = 10.140000000000001 > 10.14: the last point would fall outside the data
    grid = uniform_grid(1.0, 10.14, 50.0)
    assert len(grid) == 458 and grid[-1] == 10.14
    assert np.allclose(np.diff(grid), 0.02)
