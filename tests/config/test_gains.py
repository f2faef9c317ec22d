"""Gains files: validated on load, bounds checked against the study's Table 1."""

from __future__ import annotations

import json

import pytest

from harness.config.gains import GainsError, PitchGains, load_gains, save_gains

PAPER = {"kp": 0.254, "ki": 0.00058, "kd": 0.0137, "ka": 0.0, "kb": 30.0, "kc": 0.5}


def test_round_trip(tmp_path):
    path = tmp_path / "g.json"
    save_gains(PitchGains(**PAPER), path, comment="paper PID")
    assert load_gains(path) == PitchGains(**PAPER)
    assert json.loads(path.read_text())["comment"] == "paper PID"


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("{not json", "not valid JSON"),
        ("[1, 2]", "JSON object"),
        (json.dumps({k: v for k, v in PAPER.items() if k != "kd"}), "missing gain kd"),
        (json.dumps({**PAPER, "kx": 1}), "unknown key 'kx'"),
        (json.dumps({**PAPER, "kp": "big"}), "kp must be a number"),
    ],
)
def test_malformed_files(tmp_path, content, message):
    path = tmp_path / "g.json"
    path.write_text(content)
    with pytest.raises(GainsError, match=message):
        load_gains(path)


def test_missing_file(tmp_path):
    with pytest.raises(GainsError, match="does not exist"):
        load_gains(tmp_path / "nope.json")


def test_bounds_of_table_1(study):
    PitchGains(**PAPER).check_bounds(study.genes)
    with pytest.raises(GainsError, match=r"gain ka = 0.2 is outside its bounds \[-0.03, 0.1\]"):
        PitchGains(**{**PAPER, "ka": 0.2}).check_bounds(study.genes)
