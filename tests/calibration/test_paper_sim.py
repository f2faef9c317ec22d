"""The shipped calibration to the paper's simulation (data/calibration/paper-sim/, flown by
data/studies/paper-sim.toml): its aircraft is the generated tandem UAV with only the
calibration's factors changed, and it flies the metrics its calibration.json reports."""

from __future__ import annotations

import json
import re

import pytest

from harness.calibration.targets import drop_metrics, read_targets
from harness.common.paths import aircraft_dir, data_dir
from harness.config.study import load_study
from harness.flight.simulation import DropSimulator

FOLDER = data_dir() / "calibration" / "paper-sim"
CALIBRATED = FOLDER / "tandem_uav_calibrated"


def test_the_calibrated_aircraft_is_the_generated_one_with_its_factors() -> None:
    generated = aircraft_dir("tandem_uav")
    for path in generated.rglob("*"):
        if path.is_file() and path.name not in ("calibration.xml", ".pullup-jsb.json"):
            name = "tandem_uav_calibrated.xml" if path.name == "tandem_uav.xml" else path.name
            copy = CALIBRATED / path.relative_to(generated).with_name(name)
            assert copy.read_bytes() == path.read_bytes(), path
    data = json.loads((FOLDER / "calibration.json").read_text())
    flown = {n: f["value"] for n, f in data["factors"].items() if f["value"] is not None}
    text = (CALIBRATED / "Systems" / "calibration.xml").read_text()
    for name, value in flown.items():
        prop = f"pullup/calib/{name.replace('_', '-')}"
        assert float(re.search(rf'value="([^"]+)"> {prop} <', text).group(1)) == value


def test_the_paper_sim_study_flies_the_metrics_the_calibration_reports() -> None:
    study = load_study(data_dir() / "studies" / "paper-sim.toml")
    assert study.aircraft.folder == CALIBRATED.absolute()
    targets = read_targets(data_dir() / "calibration" / "paper-sim.toml", study)
    result = DropSimulator(study).run(targets.gains, targets.setup, record=True)
    reported = json.loads((FOLDER / "calibration.json").read_text())["metrics"]["after"]
    got = drop_metrics(result)
    assert {k: got[k] for k in targets.targets} == pytest.approx(
        {k: reported[k] for k in targets.targets}, rel=1e-9
    )
