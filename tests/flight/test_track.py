"""The 3-D track (harness/flight/track.py) against hand-integrated motions."""

import numpy as np
import pandas as pd
import pytest

from harness.flight.track import TRACK_COLUMNS, attitude_marks, track


def _frame(t: np.ndarray, vn: np.ndarray, ve: np.ndarray) -> pd.DataFrame:
    columns = {"t_s": t, "alt_m": 600.0 - 5.0 * t, "vn_mps": vn, "ve_mps": ve}
    return pd.DataFrame(
        columns | {"phi_deg": 0.0, "theta_deg": -90.0, "psi_deg": 90.0, "stage": 2.0}
    )


def test_constant_and_linear_velocities_integrate_exactly() -> None:
    t = np.arange(0.0, 2.0001, 0.01)
    path = track(_frame(t, np.full_like(t, 10.0), 3.0 * t))  # north 10 t, east 1.5 t²
    assert tuple(path.columns) == TRACK_COLUMNS
    assert path["north_m"].iloc[-1] == pytest.approx(20.0, abs=1e-9)
    assert path["east_m"].iloc[-1] == pytest.approx(1.5 * 4.0, abs=1e-9)  # trapezoid: exact
    assert path["alt_m"].iloc[-1] == pytest.approx(590.0)


def test_a_frame_without_velocities_stays_at_the_release_point() -> None:
    path = track(pd.DataFrame({"t_s": [0.0, 1.0], "alt_m": [10.0, 9.0]}))
    assert path["north_m"].tolist() == [0.0, 0.0] and path["stage"].isna().all()


def test_attitude_marks_every_half_second() -> None:
    t = np.arange(0.0, 3.0001, 0.005)
    marks = attitude_marks(track(_frame(t, t * 0, t * 0)), 0.5)
    assert marks["t_s"].round(6).tolist() == [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]
