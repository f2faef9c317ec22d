"""The 3-D panel (harness/view/trajectory.py): the attitude glyphs' axes against hand-worked
rotations, and every page kind with a trajectory drawing it in headless Chromium, its lowest
point at the drop's H_d,max below the release (summary.json, samples.csv, history.csv)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from harness.flight.laws import LAWS
from harness.view import write_view
from harness.view.trajectory import GLYPH_EVERY_S, body_axes, track_series
from harness.view.tune import final_ps_of, read_history
from tests.view.test_browser import Loaded, browser  # noqa: F401 - the module's Chromium

RELEASE_ALT_M = 620.0


@pytest.mark.parametrize(
    ("phi", "theta", "psi", "nose", "wing"),
    [
        (0.0, -90.0, 90.0, (0, 0, -1), (0, -1, 0)),  # hanging nose-down, heading east
        (0.0, 0.0, 90.0, (1, 0, 0), (0, -1, 0)),  # level, east: the right wing points south
        (0.0, 0.0, 0.0, (0, 1, 0), (1, 0, 0)),  # level, north: the right wing points east
        (90.0, 0.0, 0.0, (0, 1, 0), (0, 0, -1)),  # rolled right 90°: the right wing down
        (0.0, 30.0, 0.0, (0, np.cos(np.pi / 6), 0.5), (1, 0, 0)),  # climbing 30° north
    ],
)
def test_body_axes_in_east_north_up(phi, theta, psi, nose, wing) -> None:
    n, w = body_axes([phi], [theta], [psi])
    assert n[0] == pytest.approx(nose, abs=1e-12) and w[0] == pytest.approx(wing, abs=1e-12)


def test_a_glyph_every_half_second_of_the_free_flight() -> None:
    t = np.arange(-0.5, 3.0001, 0.005)
    attitude = {"phi_deg": 0.0, "theta_deg": -45.0, "psi_deg": 90.0, "stage": 3.0}
    frame = pd.DataFrame({"t_s": t, "alt_m": 620.0 - t.clip(0), "vn_mps": 0.0, "ve_mps": 5.0})
    frame = frame.assign(**attitude)
    series = track_series(frame)
    assert len(series["glyph_e"]) == 7 * 2 * 3  # t = 0, 0.5, ... 3: nose and wings, 3 entries
    assert series["track_east_m"][0] == 0.0 and series["track_alt_m"][0] == 620.0
    assert set(series["track_stage"]) == {3}
    assert GLYPH_EVERY_S == 0.5


def _z(page, figure: str, trace: int) -> list[float]:
    values = page.page.evaluate(f"document.getElementById('{figure}').data[{trace}].z")
    if isinstance(values, dict):  # plotly's typed-array form
        return page.page.evaluate(
            f"""() => {{ const z = document.getElementById('{figure}').data[{trace}].z;
            const b = Uint8Array.from(atob(z.bdata), (c) => c.charCodeAt(0));
            return Array.from(new Float64Array(b.buffer)); }}"""
        )
    return [v for v in values if v is not None]


def test_the_drop_page_draws_the_path_and_glyphs(browser, runs, tmp_path):  # noqa: F811
    page = Loaded(browser, write_view(runs.drop, tmp_path / "drop.html").path)
    page.check_clean()
    summary = json.loads((runs.drop / "summary.json").read_text())
    z = _z(page, "trajectory", 0)
    assert RELEASE_ALT_M - min(z) == pytest.approx(summary["hd_max_m"], abs=0.01)
    glyphs = _z(page, "trajectory", 1)
    assert len(glyphs) == 4 * (int(summary["t_end_s"] / GLYPH_EVERY_S) + 1)  # 2 strokes each
    page.page.locator("#trajectory").screenshot(path=str(tmp_path / "trajectory.png"))
    assert (tmp_path / "trajectory.png").stat().st_size > 20_000


def test_the_replay_page_draws_both_sides(browser, runs, tmp_path):  # noqa: F811
    page = Loaded(browser, write_view(runs.replay, tmp_path / "replay.html").path)
    page.check_clean()
    assert page.page.evaluate("document.getElementById('trajectory').data.length") == 4
    for trace, side in ((0, "log"), (2, "sim")):
        frame = pd.read_csv(runs.replay / f"{side}.csv")
        free = frame[frame["t_s"] >= 0.0]
        assert min(_z(page, "trajectory", trace)) == pytest.approx(free["alt_m"].min(), abs=0.01)


def test_selecting_a_sample_or_member_draws_its_path(browser, runs, tmp_path):  # noqa: F811
    page = Loaded(browser, write_view(runs.monte_carlo, tmp_path / "mc.html").path)
    page.check_clean()
    samples = pd.read_csv(runs.monte_carlo / "samples.csv")
    for row in samples.iloc[[0, 2]].itertuples():
        page.select(str(row.index))
        z = _z(page, "trajectory", 0)  # every 4th step: the lowest point within 0.5 m
        assert RELEASE_ALT_M - min(z) == pytest.approx(row.hd_max_m, abs=0.5)
        assert len(_z(page, "trajectory", 1)) > 0
    page = Loaded(browser, write_view(runs.tune, tmp_path / "tune.html").path)
    page.check_clean()
    ps = final_ps_of(read_history(runs.tune / "history.csv", LAWS["variable-pid"].genes))
    row = ps[ps["rp"] < 100].iloc[0]
    page.select(f"{int(row.generation)}-{int(row.individual)}")
    z = _z(page, "member_trajectory", 0)
    assert RELEASE_ALT_M - min(z) == pytest.approx(row.hd_max_m, abs=0.5)
