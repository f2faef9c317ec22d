"""The page of a sensitivity folder in a real headless Chromium (tests/view/test_browser.py's
harness): it loads from file:// with no console error and no network request, its bars are
the values of indices.csv, its table holds every row of it, and a screenshot is taken."""

from __future__ import annotations

import pandas as pd
import pytest

from harness.view import detect_kind, write_view
from tests.view.test_browser import Loaded, browser, pytestmark  # noqa: F401  (the fixture)

pytest.importorskip("SALib")


@pytest.fixture(scope="module")
def analysed(tmp_path_factory):
    from harness.runs.sensitivity.job import SensitivityJob, run_sensitivity

    out = tmp_path_factory.mktemp("sensitivity") / "morris"
    picks = ("aero_scale", "wind_mps", "release_theta_deg")
    run_sensitivity(SensitivityJob(method="morris", n=4, params=picks), out, workers=1)
    return out


def test_a_sensitivity_folder_is_recognised(analysed):
    assert detect_kind(analysed) == "sensitivity"


def test_sensitivity_page_shows_the_indices_of_indices_csv(browser, analysed, tmp_path):  # noqa: F811
    page = Loaded(browser, write_view(analysed, tmp_path / "sensitivity.html").path)
    page.check_clean()
    assert page.plots() == 3  # indices, Morris' plane, convergence
    indices = pd.read_csv(analysed / "indices.csv")
    assert page.page.locator("#indices tbody tr").count() == len(indices)
    bars = page.page.evaluate(
        "document.getElementById('indices').data.map(t => [t.name, Array.from(t.y)])"
    )
    success = indices[indices["output"] == "success"]
    assert bars[0][0].startswith("μ*")
    assert bars[0][1] == pytest.approx(success["mu_star"].round(4).tolist())
    alpha = indices[indices["output"] == "alpha_max_deg"]
    shown = [values for name, values in bars if name.startswith("μ*")]
    assert shown[-1] == pytest.approx(alpha["mu_star"].round(4).tolist())
    assert page.page.locator("#indices .barlayer .trace").count() == len(bars)
    page.shot(tmp_path / "sensitivity.png")
