"""Gains files: validated on load (against each law's genes), bounds checked against the
law's table of the study (Table 1 for the paper's law)."""

from __future__ import annotations

import json

import pytest

from harness.common.paths import data_dir
from harness.config.gains import GainsError, PitchGains, save_gains
from harness.flight.laws import check_gains, load_gains

PAPER = {"kp": 0.254, "ki": 0.00058, "kd": 0.0137, "ka": 0.0, "kb": 30.0, "kc": 0.5}
FIXED = {"kp": 0.3, "ki": 0.002, "kd": 0.01}


def test_round_trip_carries_the_law(tmp_path):
    path = tmp_path / "g.json"
    gains = PitchGains.of("variable-pid", PAPER)
    save_gains(gains, path, comment="paper PID")
    assert load_gains(path) == gains
    data = json.loads(path.read_text())
    assert data["comment"] == "paper PID" and data["law"] == "variable-pid"
    fixed = PitchGains.of("fixed-pid", FIXED)
    save_gains(fixed, path)
    assert load_gains(path) == fixed and load_gains(path).names == ("kp", "ki", "kd")


def test_a_file_without_law_is_the_papers_law(tmp_path):
    """Every gains file written before the laws keeps loading as the variable PID."""
    for name in ("default.json", "robust.json"):
        gains = load_gains(data_dir() / "gains" / name)
        assert gains.law == "variable-pid"
        assert gains.names == ("kp", "ki", "kd", "ka", "kb", "kc")
    path = tmp_path / "old.json"
    path.write_text(json.dumps(PAPER))
    assert load_gains(path).as_dict() == PAPER


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("{not json", "not valid JSON"),
        ("[1, 2]", "JSON object"),
        (json.dumps({k: v for k, v in PAPER.items() if k != "kd"}), "missing gain kd"),
        (json.dumps({**PAPER, "kx": 1}), "unknown key 'kx'"),
        (json.dumps({**PAPER, "kp": "big"}), "kp must be a number"),
        (json.dumps({**FIXED, "law": "fixed-pid", "ka": 1.0}), "unknown key 'ka'"),
        (json.dumps({**FIXED, "law": "bang-bang"}), "unknown law 'bang-bang'; the laws are"),
        (json.dumps(FIXED), "missing gain ka"),  # no law: the paper's six genes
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


def test_a_file_of_another_law_than_asked(tmp_path):
    path = tmp_path / "g.json"
    save_gains(PitchGains.of("fixed-pid", FIXED), path)
    with pytest.raises(GainsError, match="holds law fixed-pid, not variable-pid"):
        load_gains(path, "variable-pid")


def test_bounds_of_table_1(study):
    check_gains(study, PitchGains.of("variable-pid", PAPER))
    with pytest.raises(GainsError, match=r"gain ka = 0.2 is outside its bounds \[-0.03, 0.1\]"):
        check_gains(study, PitchGains.of("variable-pid", {**PAPER, "ka": 0.2}))
    check_gains(study, PitchGains.of("fixed-pid", FIXED))
    with pytest.raises(GainsError, match=r"gain kd = 0.03 is outside its bounds \[0.0001, 0.02\]"):
        check_gains(study, PitchGains.of("fixed-pid", {**FIXED, "kd": 0.03}))
