"""The law seam: a new law is one module and its `[laws.NAME]` table. A toy law written to a
temporary folder, outside the package, registered by an entry point (as an installed package
of laws would be), flies `run-drop`, `tune` and `export-fcs` from the command line with nothing
else changed; it reads an extra sensed signal (α) by declaring it."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from harness.common.paths import default_study_path
from harness.flight import laws
from harness.model.signals import SignalError

REPO = Path(__file__).resolve().parents[2]

TOY = '''"""A toy law: a proportional pitch loop with an alpha term, for the seam's test."""

from dataclasses import dataclass

from harness.config.study import gene_bounds
from harness.flight.laws.base import ControlLaw, gene_property
from harness.model.fcs_xml import clip, fcs_function, num, prop, sensor


@dataclass(frozen=True)
class Section:
    kp: tuple[float, ...] = gene_bounds("deg elevator per deg", 0.0, 100.0)
    ka: tuple[float, ...] = gene_bounds("deg elevator per deg", 0.0, 100.0)


class Loop:
    def __init__(self, kp, ka, limit):
        self.kp, self.ka, self.limit = kp, ka, limit

    def update(self, error_deg, error_rate_dps, s):
        (alpha,) = s.extra
        e = -self.kp * error_deg + self.ka * alpha
        return max(-self.limit, min(self.limit, e))


class ToyLaw(ControlLaw):
    name = "toy-p"
    title = "toy proportional law"
    Section = Section
    signals = ("alpha_deg",)

    def pitch_loop(self, gains, study):
        self.section(study)
        return Loop(gains["kp"], gains["ka"], study.servo.elevon_limit_deg)

    def fcs_body(self, study):
        lim = study.servo.elevon_limit_deg
        kp, ka = prop(gene_property("kp")), prop(gene_property("ka"))
        body = (
            f"<sum> <product> <value>-1</value> {kp} <difference>"
            f" <property>pullup/cmd/theta-deg</property> {prop(sensor('theta_deg'))}"
            f" </difference> </product> <product> {ka} {prop(sensor('alpha_deg'))} </product>"
            " </sum>"
        )
        return fcs_function("pullup/pid/elevator-deg", body, "toy", clip(num(-lim), num(lim)))


LAW = ToyLaw()
'''


@pytest.fixture(scope="module")
def toy(tmp_path_factory) -> Path:
    """A folder holding the toy law's module, an entry point naming it, a study with its
    table and a gains file."""
    root = tmp_path_factory.mktemp("toy")
    (root / "toy_law.py").write_text(TOY)
    meta = root / "toy_law-0.1.dist-info"
    meta.mkdir()
    (meta / "METADATA").write_text("Metadata-Version: 2.1\nName: toy-law\nVersion: 0.1\n")
    (meta / "entry_points.txt").write_text("[pullup_jsb.laws]\ntoy = toy_law\n")
    study = default_study_path().read_text("utf-8")
    (root / "study.toml").write_text(study + "\n[laws.toy-p]\nkp = [0.0, 1.0]\nka = [0.0, 1.0]\n")
    (root / "gains.json").write_text(json.dumps({"law": "toy-p", "kp": 0.05, "ka": 0.1}))
    return root


def cli(toy: Path, *args: str) -> subprocess.CompletedProcess:
    env = os.environ | {"PYTHONPATH": os.pathsep.join([str(REPO), str(toy)])}
    return subprocess.run(
        [sys.executable, "-m", "harness.cli", *args], cwd=toy, env=env,
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip


@pytest.mark.slow
def test_the_toy_law_flies_tunes_and_exports_from_the_command_line(toy):
    drop = cli(toy, "run-drop", "--study", "study.toml", "--law", "toy-p", "--gains",
               "gains.json", "--json", "--no-plot", "--out", "drop")  # fmt: skip
    assert drop.returncode in (0, 1), drop.stderr
    summary = json.loads(drop.stdout)
    assert summary["t_pullup_s"] is not None and summary["az_max_mps2"] > 9.0  # it flew stage 3
    tune = cli(toy, "tune", "--study", "study.toml", "--law", "toy-p", "--pop", "4", "--gens",
               "2", "--workers", "1", "--out", "tune")  # fmt: skip
    assert tune.returncode in (0, 1), tune.stderr
    header = (toy / "tune" / "history.csv").read_text().splitlines()[0].split(",")
    assert {"kp", "ka"} <= set(header) and "kd" not in header
    export = cli(toy, "export-fcs", "--study", "study.toml", "--law", "toy-p", "--gains",
                 "gains.json", "--out", "fcs")  # fmt: skip
    assert export.returncode == 0, export.stderr
    script = (toy / "fcs" / "scripts" / "pullup_drop.xml").read_text()
    assert "sensors/on/alpha-deg" in script  # its declared signal switched on


def test_discover_finds_an_entry_point_law_and_a_bad_declaration_is_one_sentence(toy, monkeypatch):
    monkeypatch.syspath_prepend(str(toy))
    try:
        assert "toy-p" in laws.discover() and laws.LAW_GENES["toy-p"] == ("kp", "ka")
        bad = toy / "bad_law.py"
        bad.write_text(TOY.replace('"toy-p"', '"bad"').replace('("alpha_deg",)', '("aoa",)'))
        with pytest.raises(SignalError, match=r"^no sensed signal 'aoa'; the signals are"):
            __import__("bad_law")
    finally:
        monkeypatch.undo()
        sys.modules.pop("toy_law", None)
        laws.discover()
    assert "toy-p" not in laws.LAWS
