"""Every page kind in a real headless Chromium (Debian's, driven by Playwright; never a
downloaded browser): it loads from file:// with no console error and no network request, its
plots render, selecting a Pareto member or a Monte Carlo sample replays that one's trajectory
(checked against history.csv / samples.csv), and a screenshot is taken."""

from __future__ import annotations

import shutil
from pathlib import Path

import pandas as pd
import pytest

from harness.flight.laws import LAWS
from harness.view import write_view
from harness.view.tune import final_ps_of, read_history

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
ARGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
]  # fmt: skip
pytestmark = pytest.mark.skipif(
    not Path(CHROMIUM).exists(), reason="Debian's chromium is not installed (.ci/run installs it)"
)

# The y array of a trace: plotly keeps a figure's numpy arrays as {dtype, bdata} (base64).
DECODE_Y = """([f, i]) => {
  const y = document.getElementById(f).data[i].y;
  if (y && y.bdata) {
    const bytes = Uint8Array.from(atob(y.bdata), (c) => c.charCodeAt(0));
    const types = {f8: Float64Array, f4: Float32Array, i4: Int32Array, i2: Int16Array,
                   i1: Int8Array, u1: Uint8Array, u2: Uint16Array, u4: Uint32Array};
    return Array.from(new types[y.dtype](bytes.buffer), Number);
  }
  return Array.from(y, (v) => (v === null ? null : Number(v)));
}"""


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    """One Chromium for the module, with a fresh user-data folder."""
    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as playwright:
        context = playwright.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium-profile")), executable_path=CHROMIUM,
            args=ARGS, headless=True, viewport={"width": 1400, "height": 1000},
        )  # fmt: skip
        yield context
        context.close()


class Loaded:
    """A page opened from file://, with every console message and request it made."""

    def __init__(self, browser, path: Path) -> None:
        self.page = browser.new_page()
        self.page.set_default_timeout(600_000)  # a loaded 2-core machine parses plotly slowly
        self.errors: list[str] = []
        self.requests: list[str] = []
        self.page.on("console", lambda m: m.type == "error" and self.errors.append(m.text))
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("request", lambda r: self.requests.append(r.url))
        self.url = path.resolve().as_uri()
        self.page.goto(self.url, wait_until="commit")
        self.page.wait_for_selector("body[data-ready='1']")

    def check_clean(self) -> None:
        assert self.errors == []
        assert self.requests == [self.url]  # the page itself, nothing from the network

    def plots(self) -> int:
        return self.page.locator(".js-plotly-plot").count()

    def traces(self, figure: str) -> int:
        return self.page.locator(f"#{figure} .scatterlayer .trace").count()

    def y(self, figure: str, trace: int) -> list[float]:
        """The y values a trace holds in the browser (plotly's typed-array form decoded; the
        gaps between runs left out)."""
        values = self.page.evaluate(DECODE_Y, [figure, trace])
        return [v for v in values if v is not None]

    def select(self, key: str) -> None:
        self.page.select_option("#pick", key)
        self.page.wait_for_selector(f"body[data-selected='{key}']")

    def shot(self, path: Path) -> None:
        self.page.screenshot(path=str(path), full_page=True)
        assert path.stat().st_size > 20_000
        self.page.close()


def test_drop_page(browser, runs, tmp_path):
    page = Loaded(browser, write_view(runs.drop, tmp_path / "drop.html").path)
    page.check_clean()
    assert page.plots() == 2  # the Fig. 16 panels, the 3-D path (tests/view/test_trajectory.py)
    assert page.traces("drop") == 8  # seven Fig. 16 panels and θc
    frame = pd.read_csv(runs.drop / "timeseries.csv")
    assert page.y("drop", 1) == pytest.approx(frame["ias_mps"].tolist())
    assert page.page.locator("#drop .shapelayer path").count() >= 3 * 7  # stage lines
    page.shot(tmp_path / "drop.png")


def test_tune_page_selecting_a_member_shows_its_drop(browser, runs, tmp_path):
    page = Loaded(browser, write_view(runs.tune, tmp_path / "tune.html").path)
    page.check_clean()
    assert page.plots() == 5  # parallel coordinates, scatter, drop panels, 3-D path, Fig. 7
    assert page.page.locator("#parcoords .parcoords").count() >= 1
    assert page.page.locator("#rp_counts .barlayer .trace").count() == 4
    ps = final_ps_of(read_history(runs.tune / "history.csv", LAWS["variable-pid"].genes))
    passing = ps[ps["rp"] < 100]
    for row in passing.iloc[[0, -1]].itertuples():
        key = f"{row.generation}-{row.individual}"
        page.select(key)
        altitude, ias = page.y("member_drop", 0), page.y("member_drop", 1)
        assert max(ias) == pytest.approx(row.vi_max_mps, abs=0.05)
        assert altitude[0] - min(altitude) == pytest.approx(row.hd_max_m, abs=0.2)
        assert f'"kp": {row.kp!r}' in page.page.inner_text("#sel-json")
        assert "pullup-jsb run-drop --gains" in page.page.inner_text("#sel-command")
    page.page.get_by_text("every generation", exact=True).click()  # the parcoords toggle
    visible = page.page.evaluate("document.getElementById('parcoords').data.map(t => t.visible)")
    assert visible == [False, True]
    page.shot(tmp_path / "tune.png")


def test_monte_carlo_page_selecting_a_sample_shows_its_trajectory(browser, runs, tmp_path):
    page = Loaded(browser, write_view(runs.monte_carlo, tmp_path / "mc.html").path)
    page.check_clean()
    assert page.plots() == 3  # envelope, success map, the selected sample's 3-D path
    samples = pd.read_csv(runs.monte_carlo / "samples.csv")
    assert page.page.locator("#success_map .scatterlayer .point").count() == len(samples)
    assert page.page.locator("#table9 tbody tr").count() == 5
    first_selected = 2 * 7  # the envelope's background traces come first
    for row in samples.iloc[[1, 3]].itertuples():
        page.select(str(row.index))
        ias = page.y("envelope", first_selected + 1)
        assert max(ias) == pytest.approx(row.vi_max_mps, abs=0.3)
        command = page.page.inner_text("#sel-command")
        assert f"--mc-seed 0 --mc-noise mems --mc-index {row.index}" in command
    point = page.page.locator("#success_map .scatterlayer .point").first  # a click selects
    point.click(force=True)
    page.page.wait_for_function("document.body.dataset.selected !== '3'")
    page.shot(tmp_path / "mc.png")


def test_replay_page(browser, runs, tmp_path):
    page = Loaded(browser, write_view(runs.replay, tmp_path / "replay.html").path)
    page.check_clean()
    assert page.plots() == 2  # the overlay, the 3-D paths
    assert page.traces("overlay") == 2 * 8 + 1  # log and sim on eight channels, θc
    comparison = pd.read_csv(runs.replay / "comparison.csv")
    assert page.page.locator("#table10 tbody tr").count() == len(comparison)
    cell = page.page.inner_text("#table10 tbody tr:first-child td:nth-child(2)")
    assert float(cell) == pytest.approx(comparison["sim"].iloc[0], abs=0.01)
    assert page.page.locator("#fit tbody tr").count() == 8
    page.shot(tmp_path / "replay.png")


def test_study_index_links_each_sub_run_page(browser, runs, tmp_path):
    study = tmp_path / "study"
    shutil.copytree(runs.study, study)
    page = Loaded(browser, write_view(study).path)
    page.check_clean()
    assert page.page.locator("a[href$='view.html']").count() == 3
    page.page.click("a[href='runs/monte-carlo-mems/view.html']")
    page.page.wait_for_selector("body[data-ready='1']")
    assert page.page.url.endswith("runs/monte-carlo-mems/view.html")
    assert page.plots() == 3 and page.errors == []
    assert all(url.startswith("file://") for url in page.requests)
    page.shot(tmp_path / "study.png")
