"""Aircraft generation from geometry files (harness/design): the geometry file read
against hand calculations and the committed tandem UAV, the generated systems equal to the
tandem's hand-made ones, the starter study, the shipped wing-and-tail aircraft, bad geometry."""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from harness.cli import app
from harness.common.paths import aircraft_dir, data_dir
from harness.config.study import load_study, study_digest
from harness.design import systems, writers
from harness.design.airframe import groups, inertia, mass_components
from harness.design.folder import (
    aircraft_reference,
    stage4_over_stall,
    starter_study,
    study_speeds,
)
from harness.design.geometry import GeometryError, load_geometry, parse_geometry
from harness.model.aircraft_check import check_aircraft
from tests.model.regeneration import BLAS_VARIANTS, assert_same_file, environment

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

GEOMETRY = data_dir() / "geometry"
TANDEM = GEOMETRY / "tandem_uav.toml"
WINGTAIL = GEOMETRY / "wingtail_uav.toml"
TANDEM_JSON = json.loads((data_dir() / "aero" / "geometry.json").read_text())
runner = CliRunner()


def _has(*modules: str) -> bool:
    return all(importlib.util.find_spec(m) is not None for m in modules)


def test_tandem_reference_values_are_those_of_its_committed_model() -> None:
    """S_ref = front + rear planform, b_ref = front span, c_ref their area-weighted chord (by
    hand: 1.357*0.070 + 0.990*0.057 = 0.15142 m^2), equal to the committed geometry.json."""
    geo = load_geometry(TANDEM)
    assert geo.s_ref == pytest.approx(1.357 * 0.070 + 0.990 * 0.057, rel=1e-12)
    assert geo.s_ref == pytest.approx(TANDEM_JSON["S_ref_m2"], rel=1e-9)
    assert geo.b_ref == 1.357
    c = (1.357 * 0.070**2 + 0.990 * 0.057**2) / geo.s_ref
    assert geo.c_ref == pytest.approx(c, rel=1e-12) == pytest.approx(TANDEM_JSON["c_ref_m"])
    assert geo.downwash is not None and [s.name for s in geo.downwash] == ["front", "rear"]
    assert [g.name for g in groups(geo)] == ["elevon_left", "elevon_right"]


def test_mass_buildup_lands_the_cg_on_the_target_and_matches_the_committed_tandem() -> None:
    geo = load_geometry(TANDEM)
    for target in (0.30, 0.354325258):
        mp = inertia(mass_components(geo, target))
        assert mp["mass_kg"] == pytest.approx(5.65, rel=1e-12)
        assert mp["x_cg_m"] == pytest.approx(target, abs=1e-12)
    mp = inertia(mass_components(geo, TANDEM_JSON["x_cg_m"]))
    for key, ref in (("ixx", "Ixx_kg_m2"), ("iyy", "Iyy_kg_m2"), ("izz", "Izz_kg_m2")):
        assert mp[key] == pytest.approx(TANDEM_JSON[ref], rel=1e-6)


def test_generated_systems_are_the_tandem_uavs_own() -> None:
    """The servo and ESC systems generated for the tandem geometry are byte for byte the ones
    the tandem UAV flies (so a generated aircraft gets the same servo, dead zone and ESC)."""
    geo = load_geometry(TANDEM)
    folder = aircraft_dir("tandem_uav") / "Systems"
    assert systems.elevons_xml(geo) == (folder / "elevons.xml").read_text()
    if _has("pythrust"):
        assert systems.esc_xml(geo) == (folder / "esc.xml").read_text()


def test_the_servo_table_sets_every_servo() -> None:
    """A 20 rad/s, zeta 0.5 servo is the filter 400 / (s^2 + 20 s + 400); rate, travel and dead
    zone land in every channel and in the unit command's degrees."""
    raw = _raw(WINGTAIL)
    raw["servo"] = {
        "natural_frequency_rad_s": 20.0,
        "damping_ratio": 0.5,
        "rate_limit_dps": 250.0,
        "travel_deg": 25.0,
        "deadzone_deg": 0.8,
    }
    root = ET.fromstring(systems.elevons_xml(parse_geometry(raw, str(WINGTAIL))))
    filters = list(root.iter("second_order_filter"))
    assert len(filters) == 2  # aileron and elevator
    for f in filters:
        assert [float(f.findtext(c)) for c in ("c1", "c2", "c3", "c4", "c5", "c6")] == [
            0,
            0,
            400,
            1,
            20,
            400,
        ]
    for a in root.iter("actuator"):
        assert float(a.findtext("rate_limit")) == 250.0
        assert (float(a.findtext("clipto/min")), float(a.findtext("clipto/max"))) == (-25, 25)
    assert {
        float(g.findtext("gain"))
        for g in root.iter("pure_gain")
        if g.get("name").endswith("-cmd-deg")
    } == {25.0}
    dead_zone = next(p for p in root.iter("property") if "deadzone" in p.text)
    assert float(dead_zone.get("value")) == 0.8


def test_wingtail_servos_drive_elevator_and_ailerons_and_log_equivalent_elevons() -> None:
    geo = load_geometry(WINGTAIL)
    root = ET.fromstring(systems.elevons_xml(geo))
    actuators = [a.findtext("output") for a in root.iter("actuator")]
    assert actuators == ["fcs/aileron-pos-deg", "fcs/elevator-pos-deg"]
    summers = {s.get("name"): [i.text for i in s.findall("input")] for s in root.iter("summer")}
    assert summers["fcs/elevon-left-pos-deg"] == ["fcs/elevator-pos-deg", "fcs/aileron-pos-deg"]
    assert summers["fcs/elevon-right-pos-deg"] == ["fcs/elevator-pos-deg", "-fcs/aileron-pos-deg"]


def test_shipped_wingtail_uav_is_clean_and_calibrated() -> None:
    """The committed wing-and-tail aircraft passes every check, the interface included; its
    tables give the 10 % target static margin, positive breakpoint to breakpoint over alpha
    -2..7 deg, within 2 points of AVL's independent vortex-lattice neutral point, and a 2-6 kg
    mass."""
    report = check_aircraft(aircraft_dir("wingtail_uav"))
    assert report.ok, "\n".join(map(str, report.findings))
    geo = json.loads((aircraft_dir("wingtail_uav") / "data" / "geometry.json").read_text())
    assert 2.0 <= geo["mass_kg"] <= 6.0
    assert geo["static_margin_mac"] == pytest.approx(0.10, abs=0.005)
    assert geo["x_np_m"] > geo["x_cg_m"]
    assert geo["static_margin_avl_mac"] == pytest.approx(geo["static_margin_mac"], abs=0.02)
    local = [v for a, v in geo["local_static_margin_mac"].items() if -2 <= float(a) <= 7]
    assert len(local) == 9 and min(local) > 0.03  # mid-points -1.5 .. 6.5 deg
    assert abs(geo["trim_22_m_s"]["elevon_deg"]) < 10.0


SCHEMA = Path(__file__).resolve().parents[2].parent / "shared" / "jsbsim-schema"


@pytest.mark.skipif(
    not (SCHEMA / "JSBSim.xsd").is_file() or not _has("lxml"),
    reason="JSBSim schema folder ../shared/jsbsim-schema or lxml not available",
)
def test_shipped_wingtail_uav_is_schema_valid() -> None:
    report = check_aircraft(aircraft_dir("wingtail_uav"), SCHEMA)
    assert report.ok, "\n".join(map(str, report.findings))


def test_write_rule_rounds_each_table_at_its_scale() -> None:
    """6 significant digits at the table's largest |entry| (0.987654321: step 1e-6), so smaller
    entries keep fewer digits and round-off (3e-13) is 0; a mirrored table stays the exact
    mirror; a table of round-off alone (largest 2e-17) is 0 throughout and its text prints the
    rounded decimals exactly."""
    table = np.array([0.987654321, -0.0123456789, 3e-13, -4.9e-7, 5.1e-7])
    assert writers.quantize(table).tolist() == [0.987654, -0.012346, 0.0, -0.0, 1e-06]
    assert np.array_equal(writers.quantize(-table), -writers.quantize(table))
    assert [writers.fmt(v) for v in writers.quantize(table)] == [
        "0.987654",
        "-0.012346",
        "0",
        "0",
        "1e-06",
    ]
    assert not np.any(writers.quantize(np.array([2e-17, -1e-17, 0.0])))
    assert writers.quantize(np.array([123.4567891])).tolist() == [123.457]


def test_starter_study_is_an_overlay_of_the_papers_flying_its_folder(tmp_path: Path) -> None:
    """Stall 12.85 -> clamp 12.9 (to 0.1 m/s, half up), stage 4 at 25/22 x 12.85 = 14.6, cruise at
    the trim speed; the aircraft is the folder beside the study file; every other key is the
    paper's (the same resolved study once those four are set back)."""
    speeds = study_speeds(12.85, 22.0, stage4_over_stall(load_study(None)))
    assert (speeds.ias_min_mps, speeds.cruise_ias_mps, speeds.ias_cmd_mps) == (12.9, 14.6, 22.0)
    shutil.copytree(aircraft_dir("wingtail_uav"), tmp_path / "ac" / "wingtail_uav")
    path = tmp_path / "studies" / "study.toml"
    path.parent.mkdir()
    path.write_text(
        starter_study(
            aircraft_reference(tmp_path / "ac" / "wingtail_uav", path.parent), speeds, "test"
        )
    )
    assert tomllib.loads(path.read_text())["aircraft"]["name"] == "../ac/wingtail_uav"
    new, paper = load_study(path), load_study(None)
    assert new.aircraft.folder == tmp_path / "ac" / "wingtail_uav"
    assert new.laws["variable-pid"]["ias_min_mps"] == 12.9
    assert (new.stages.cruise_ias_mps, new.cruise.ias_cmd_mps) == (14.6, 22.0)
    laws = {**new.laws, "variable-pid": {**new.laws["variable-pid"], "ias_min_mps": 22.0}}
    back = dataclasses.replace(
        new, aircraft=paper.aircraft, laws=laws, source=paper.source,
        stages=dataclasses.replace(new.stages, cruise_ias_mps=25.0),
        cruise=dataclasses.replace(new.cruise, ias_cmd_mps=28.0),
    )  # fmt: skip
    assert back == paper


def test_shipped_wingtail_study_loads_and_follows_its_aircraft() -> None:
    study = load_study(data_dir() / "studies" / "wingtail_uav.toml")
    assert study.aircraft.name == "wingtail_uav"
    assert study.laws["variable-pid"]["ias_min_mps"] < 22.0  # its own, slower stall
    paper = load_study(None)
    assert study.success == paper.success and study.ga == paper.ga


def _raw(path: Path) -> dict:
    return tomllib.loads(path.read_text())


@pytest.mark.parametrize(
    ("change", "key"),
    [
        (lambda r: r.pop("surface"), "missing key surface"),
        (lambda r: r["reference"].update(surfaces=["front", "canard"]), "reference.surfaces"),
        (lambda r: r["surface"][1].update(downwash_from="canard"), "surface.downwash_from"),
        (lambda r: r["surface"][0].update(span_m=-1.357), "surface[0].span_m"),
        (lambda r: r["surface"][0].pop("root_chord_m"), "surface[0].root_chord_m"),
        (lambda r: r["surface"][1]["control"][0].update(role="flap"), "control[0].role"),
        (lambda r: r["surface"][1]["control"][0].update(y_inner_m=0.6), "y_outer_m"),
        (lambda r: r["aircraft"].update(wingspan=2.0), "aircraft.wingspan"),
        (lambda r: r["mass"][-1].update(balance=False), "balance"),
        (lambda r: r["aircraft"].update(mass_kg=2.0), "aircraft.mass_kg"),
        (lambda r: r.pop("servo"), "missing key servo"),
        (lambda r: r["servo"].update(damping_ratio=0.0), "servo.damping_ratio"),
        (lambda r: r["servo"].update(travel=30.0), "unknown key servo.travel"),
    ],
)
def test_bad_geometry_names_the_key(change, key: str) -> None:
    raw = _raw(TANDEM)
    change(raw)
    with pytest.raises(GeometryError, match=re.escape(key)):
        parse_geometry(raw)


def _new(tmp_path: Path, geometry: Path) -> object:
    out = tmp_path / "tandem_uav"
    return runner.invoke(app, ["aircraft", "new", "--geometry", str(geometry), "--out", str(out)])


@pytest.mark.skipif(not _has("pythrust"), reason="setuav-pythrust not installed")
def test_cli_propeller_not_in_the_database_is_exit_2(tmp_path: Path) -> None:
    geo = tmp_path / "bad.toml"
    geo.write_text(TANDEM.read_text().replace('apc = "APC_14x8.5E"', 'apc = "APC_99x9E"'))
    result = _new(tmp_path, geo)
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert "propeller.apc = 'APC_99x9E' is not in the setuav-pythrust" in result.stderr
    assert not (tmp_path / "tandem_uav").exists()


@pytest.mark.skipif(not _has("aerosandbox", "optvl", "pythrust"), reason="needs [aerogen]")
def test_cli_unreachable_static_margin_is_exit_2(tmp_path: Path) -> None:
    """A 0.5 c_ref margin with a 0.2 kg balance item would need it ~0.7 m ahead of the nose."""
    text = TANDEM.read_text().replace("static_margin = 0.10", "static_margin = 0.5")
    geo = tmp_path / "bad.toml"
    geo.write_text(text.replace("mass_kg = 1.50", "mass_kg = 0.20"))
    result = _new(tmp_path, geo)
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert "aircraft.static_margin = 0.5 is unreachable" in result.stderr
    assert "battery_6s" in result.stderr and not (tmp_path / "tandem_uav").exists()


@pytest.mark.aerogen
@pytest.mark.skipif(not _has("aerosandbox", "optvl", "pythrust"), reason="needs [aerogen]")
@pytest.mark.parametrize("variant", list(BLAS_VARIANTS))
def test_wingtail_regenerates_from_its_geometry_file(tmp_path: Path, variant: str) -> None:
    """`aircraft new` on the shipped geometry file rewrites the committed folder: every file
    byte for byte (propeller.png by its pixels) but the main file's creation date, and the same
    starter study; under the default BLAS and under one thread on another kernel."""
    out = tmp_path / "wingtail_uav"
    study = tmp_path / "study.toml"
    cmd = [
        sys.executable,
        "-m",
        "harness.cli",
        "aircraft",
        "new",
        "--geometry",
        str(WINGTAIL),
        "--out",
        str(out),
        "--study-out",
        str(study),
    ]
    result = subprocess.run(cmd, capture_output=True, text=True, env=environment(variant))
    assert result.returncode == 0, result.stdout + result.stderr
    committed = aircraft_dir("wingtail_uav")
    names = sorted(
        p.relative_to(committed)
        for p in committed.rglob("*")
        if p.is_file() and p.name != ".pullup-jsb.json"
    )
    assert names == sorted(
        p.relative_to(out) for p in out.rglob("*") if p.is_file() and p.name != ".pullup-jsb.json"
    )
    date = re.compile(r"<filecreationdate>.*</filecreationdate>")
    for rel in names:
        if rel.name == "wingtail_uav.xml":
            a, b = (date.sub("", p.read_text()) for p in (committed / rel, out / rel))
            assert a == b, rel
        else:
            assert_same_file(committed / rel, out / rel)
    committed = load_study(data_dir() / "studies" / "wingtail_uav.toml", aircraft=out)
    assert study_digest(load_study(study)) == study_digest(committed)


def test_a_missing_generation_tool_is_one_sentence(monkeypatch: pytest.MonkeyPatch) -> None:
    from harness.common import extras
    from harness.design import tools

    monkeypatch.setattr(extras, "find_spec", lambda name: None)
    with pytest.raises(extras.MissingExtra, match=r"needs the 'aerogen' extra \(aerosandbox is"):
        tools.require("aerosandbox")
