"""Tacview ACMI 2.2 files (harness/runs/acmi.py) against the format's rules: the two header
lines first, global properties on object 0, time frames `#t` in increasing order, object lines
`hexid,T=lon|lat|alt|roll|pitch|yaw` (degrees, metres) with the object named on its first
line, and commas inside values escaped."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from harness import api
from harness.common.errors import UserError
from harness.config.study import load_study
from harness.runs.acmi import EARTH_RADIUS_M, acmi_text

OBJECT = re.compile(r"^([0-9a-f]+),T=([^,]*)((?:,[A-Za-z]+=(?:[^,\\]|\\.)*)*)$")


def parse(text: str) -> tuple[list[str], dict[str, str], list[tuple[float, str, list[float], str]]]:
    """Check the rules while reading: (header, globals, [(t, id, T values, properties)])."""
    lines = text.splitlines()
    assert lines[:2] == ["FileType=text/acmi/tacview", "FileVersion=2.2"]
    globals_, objects, t, named = {}, [], None, set()
    for line in lines[2:]:
        if line.startswith("0,"):
            assert t is None, "global properties come before the first frame here"
            key, value = line[2:].split("=", 1)
            globals_[key] = value
        elif line.startswith("#"):
            now = float(line[1:])
            assert t is None or now > t, "time frames increase"
            t = now
        else:
            match = OBJECT.match(line)
            assert match and t is not None, line
            oid, transform, props = match.groups()
            values = [float(v) for v in transform.split("|")]
            assert len(values) == 6  # lon|lat|alt|roll|pitch|yaw
            if oid not in named:
                assert "Name=" in props and "Type=Air+FixedWing" in props
                named.add(oid)
            objects.append((t, oid, values, props))
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", globals_["ReferenceTime"])
    return lines[:2], globals_, objects


def test_a_straight_dive_lands_where_hand_arithmetic_puts_it() -> None:
    t = np.arange(-0.5, 2.0001, 0.005)  # the hang before 0 is not written
    frame = pd.DataFrame({"t_s": t, "alt_m": 620.0 - 10.0 * t.clip(0), "vn_mps": 0.0,
                          "ve_mps": np.where(t >= 0, 8.0, 0.0), "phi_deg": 1.0,
                          "theta_deg": -80.0, "psi_deg": 90.0})  # fmt: skip
    _, globals_, objects = parse(acmi_text([("sim, nominal", frame)], load_study(), "a, b"))
    assert globals_["Title"] == "a\\, b"
    assert objects[0][0] == 0.0 and objects[-1][0] == pytest.approx(2.0)
    lon, lat, alt, roll, pitch, yaw = objects[-1][2]
    east = 0.5 * 8.0 * 0.005 + 8.0 * 2.0  # the trapezoid of the step onto 8 m/s, then 2 s
    assert lon == pytest.approx(math.degrees(east / EARTH_RADIUS_M), rel=1e-6)
    assert lat == 0.0 and alt == pytest.approx(600.0)
    assert (roll, pitch, yaw) == (1.0, -80.0, 90.0)
    assert "Name=sim\\, nominal" in objects[0][3]
    assert len({o[0] for o in objects}) == len(objects)  # one object, one line a frame


def test_run_drop_and_replay_write_one_object_per_side(tmp_path: Path) -> None:
    drop = api.fly(out=tmp_path / "drop", plot=False, acmi=tmp_path / "drop.acmi")
    _, _, objects = parse((tmp_path / "drop.acmi").read_text())
    assert {o[1] for o in objects} == {"101"}
    alt = [o[2][2] for o in objects]
    assert 620.0 - min(alt) == pytest.approx(drop.metrics["hd_max_m"], abs=1.0)
    with pytest.raises(UserError, match="exists; pass --force"):
        api.fly(acmi=tmp_path / "drop.acmi")
    api.replay(tmp_path / "drop" / "timeseries.csv", acmi=tmp_path / "replay.acmi")
    _, _, objects = parse((tmp_path / "replay.acmi").read_text())
    assert {o[1] for o in objects} == {"101", "102"}


def test_monte_carlo_writes_the_named_samples_trace(tmp_path: Path) -> None:
    mc = api.monte_carlo(runs=2, seed=3, workers=1, acmi=tmp_path / "s1.acmi", mc_index=1)
    _, globals_, objects = parse((tmp_path / "s1.acmi").read_text())
    assert globals_["Title"] == "Monte Carlo seed 3 sample 1"
    lowest = min(o[2][2] for o in objects)
    assert 620.0 - lowest == pytest.approx(mc.samples["hd_max_m"].iloc[1], abs=0.5)
    with pytest.raises(UserError, match="go together"):
        api.monte_carlo(runs=2, workers=1, acmi=tmp_path / "x.acmi")
    with pytest.raises(UserError, match="is not a sample of the 2 runs"):
        api.monte_carlo(runs=2, workers=1, acmi=tmp_path / "x.acmi", mc_index=2)
