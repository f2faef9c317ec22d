"""The page of a calibration folder in headless Chromium (as the other pages,
tests/view/test_browser.py): it loads with no console error and no network request, shows the
residuals per channel before and after (checked against series.csv), the factors with their
intervals and the correlation matrix."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from harness.calibration.synthetic import known_answer_log
from harness.cli import app
from harness.config.study import load_study
from harness.flight.laws import load_gains
from harness.logs import write_csv
from harness.view import write_view
from tests.view.test_browser import Loaded, browser  # noqa: F401  (the module's browser)


@pytest.fixture(scope="module")
def calibration(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("calibration")
    log = known_answer_log(load_study(), load_gains(), {"lift": 1.1}, duration_s=4.0,
                           rate_hz=100.0, seed=5)  # fmt: skip
    path = write_csv(log, root / "drop.csv")
    out = root / "cal"
    result = CliRunner().invoke(app, ["calibrate", str(path), "--factors", "lift,elevon_pitch",
                                      "--workers", "1", "--out", str(out)])  # fmt: skip
    assert result.exit_code == 0, result.output
    return out


def test_calibration_page(browser, calibration, tmp_path):  # noqa: F811
    page = Loaded(browser, write_view(calibration, tmp_path / "calibration.html").path)
    page.check_clean()
    assert page.plots() == 3  # residuals, factors, correlation
    series = pd.read_csv(calibration / "series.csv")
    channels = [c.removeprefix("log_") for c in series.columns if c.startswith("log_")]
    assert page.traces("residuals") == 2 * len(channels)  # before and after per channel
    k = channels.index("theta_deg")
    after = (series["after_theta_deg"] - series["log_theta_deg"]).tolist()
    assert page.y("residuals", len(channels) + k) == pytest.approx(after)
    assert page.page.locator("#correlation .heatmaplayer, #correlation .hm").count() >= 1
    assert "lift" in page.page.locator("table").first.inner_text()
    page.shot(tmp_path / "calibration.png")
