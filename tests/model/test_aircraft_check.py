"""`aircraft check`: each kind of planted error in a broken copy of the model is found, with its
file and line; the shipped model is clean (also against JSBSim's schema when it is at hand)."""

from __future__ import annotations

import importlib.util
import shutil
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from harness.cli import app
from harness.common.paths import aircraft_dir
from harness.model.aircraft_check import (
    Finding,
    check_aircraft,
    mass_problems,
    parse,
    property_reads,
    table_axes,
)

REPO = Path(__file__).resolve().parents[2]
SCHEMA = REPO.parent / "shared" / "jsbsim-schema"
NAME = "tandem_uav"
needs_schema = pytest.mark.skipif(
    not (SCHEMA / "JSBSim.xsd").is_file() or importlib.util.find_spec("lxml") is None,
    reason="JSBSim schema folder ../shared/jsbsim-schema or lxml not available",
)


@pytest.fixture()
def copy(tmp_path: Path) -> Path:
    """A copy of the aircraft in a JSBSim root of its own; returns the aircraft folder."""
    folder = tmp_path / "aircraft" / NAME
    shutil.copytree(aircraft_dir(NAME), folder, ignore=shutil.ignore_patterns("output"))
    return folder


def lines_of(path: Path) -> list[str]:
    return path.read_text(encoding="utf-8").split("\n")


def write_lines(path: Path, lines: list[str]) -> None:
    path.write_text("\n".join(lines), encoding="utf-8")


def line_after(lines: list[str], start: int, needle: str) -> int:
    """Index (0-based) of the first line at or after `start` containing `needle`."""
    return next(i for i in range(start, len(lines)) if needle in lines[i])


def insert_before(path: Path, needle: str, text: str) -> int:
    """Insert a line before the first line containing `needle`; return its 1-based number."""
    lines = lines_of(path)
    i = line_after(lines, 0, needle)
    write_lines(path, [*lines[:i], text, *lines[i:]])
    return i + 1


def replace_line(path: Path, needle: str, text: str) -> tuple[int, list[str]]:
    """Replace the first line containing `needle`; return its 1-based number and the lines."""
    lines = lines_of(path)
    i = line_after(lines, 0, needle)
    lines[i] = text
    write_lines(path, lines)
    return i + 1, lines


def found(findings: list[Finding], check: str, path: Path, line: int | None) -> list[Finding]:
    return [f for f in findings if f.check == check and f.path == path and f.line == line]


def test_shipped_model_is_clean():
    report = check_aircraft(aircraft_dir(NAME))
    assert report.ok, "\n".join(map(str, report.findings))
    roles = sorted(report.files.values())
    assert roles.count("system") >= 5 and roles.count("engine") == 2
    assert {"main", "aerodynamics"} <= set(roles)


@needs_schema
def test_shipped_model_is_clean_against_the_schema():
    report = check_aircraft(aircraft_dir(NAME), SCHEMA)
    assert report.ok, "\n".join(map(str, report.findings))
    # JSBSim.xsd has no global engine or propeller element: those files are noted, not checked.
    assert any("brushless_dc_motor" in n for n in report.notes)


@needs_schema
def test_planted_schema_error(copy: Path):
    main = copy / f"{NAME}.xml"
    line = insert_before(main, "<wingarea", "    <bogus_element> 1 </bogus_element>")
    report = check_aircraft(copy, SCHEMA)
    hits = found(report.findings, "schema", main, line)
    assert hits and "bogus_element" in hits[0].message
    assert not check_aircraft(copy).findings  # JSBSim itself ignores unknown elements


def test_planted_missing_system_file(copy: Path):
    main = copy / f"{NAME}.xml"
    line = insert_before(main, '<system file="esc"/>', '  <system file="no_such_system"/>')
    report = check_aircraft(copy)
    hits = found(report.findings, "loads", main, line)
    assert any("no_such_system" in f.message for f in hits), report.findings


def test_planted_unknown_property(copy: Path):
    esc = copy / "Systems" / "esc.xml"
    needle = "<property>propulsion/engine[0]/propeller-rpm</property>"
    line, _ = replace_line(esc, needle, "<property>pullup/no-such-property</property>")
    report = check_aircraft(copy)
    hits = found(report.findings, "properties", esc, line)
    assert hits and "pullup/no-such-property" in hits[0].message


def test_planted_decreasing_breakpoint(copy: Path):
    aero = copy / "aerodynamics.xml"
    lines = lines_of(aero)
    start = line_after(lines, 0, 'name="aero/coefficient/CL_alpha"')
    second = line_after(lines, start, "<tableData>") + 2
    first_key = float(lines[second - 1].split()[0])
    lines[second] = f"  {first_key - 1:g} " + " ".join(lines[second].split()[1:])
    write_lines(aero, lines)
    report = check_aircraft(copy)
    hits = found(report.findings, "breakpoints", aero, second + 1)
    assert hits and "CL_alpha" in hits[0].message, report.findings


def test_planted_short_alpha_table(copy: Path):
    aero = copy / "aerodynamics.xml"
    lines = lines_of(aero)
    start = line_after(lines, 0, 'name="aero/coefficient/Cm_q"')
    table = line_after(lines, start, "<table>")
    first_row = line_after(lines, table, "<tableData>") + 1
    assert float(lines[first_row].split()[0]) == -180.0
    write_lines(aero, lines[:first_row] + lines[first_row + 1 :])
    report = check_aircraft(copy)
    hits = found(report.findings, "alpha-range", aero, table + 1)
    assert hits and "-170" in hits[0].message


def test_planted_negative_inertia(copy: Path):
    main = copy / f"{NAME}.xml"
    line, lines = replace_line(main, "<iyy ", '    <iyy unit="KG*M2"> -0.5 </iyy>')
    report = check_aircraft(copy)
    assert found(report.findings, "mass", main, line)
    # The total Iyy is then negative: the loaded tensor is not positive definite.
    balance = line_after(lines, 0, "<mass_balance>") + 1
    assert any(
        "not all positive" in f.message for f in found(report.findings, "mass", main, balance)
    )


def test_planted_impossible_inertia(copy: Path):
    """Ixx larger than Iyy + Izz: no mass distribution has it (the triangle inequality)."""
    main = copy / f"{NAME}.xml"
    _, lines = replace_line(main, "<ixx ", '    <ixx unit="KG*M2"> 2.0 </ixx>')
    report = check_aircraft(copy)
    balance = line_after(lines, 0, "<mass_balance>") + 1
    hits = found(report.findings, "mass", main, balance)
    assert hits and "triangle" in hits[0].message


def test_planted_output_element(copy: Path, tmp_path: Path):
    main = copy / f"{NAME}.xml"
    log = tmp_path / "planted.csv"
    text = f'  <output name="{log}" type="CSV"> <property>position/h-sl-ft</property> </output>'
    line = insert_before(main, "</fdm_config>", text)
    report = check_aircraft(copy)
    assert found(report.findings, "output", main, line)


def test_planted_entity_is_refused(copy: Path):
    esc = copy / "Systems" / "esc.xml"
    text = esc.read_text(encoding="utf-8")
    head, rest = text.split("\n", 1)
    esc.write_text(f'{head}\n<!DOCTYPE system [<!ENTITY x "1">]>\n{rest}', encoding="utf-8")
    report = check_aircraft(copy)
    assert found(report.findings, "xml", esc, 2)


def test_cli_reports_file_and_line_and_exits_1(copy: Path):
    esc = copy / "Systems" / "esc.xml"
    esc.write_text(
        esc.read_text(encoding="utf-8").replace(
            "propulsion/engine[0]/propeller-rpm", "pullup/no-such-property", 1
        ),
        encoding="utf-8",
    )
    result = CliRunner().invoke(app, ["aircraft", "check", str(copy)])
    assert result.exit_code == 1
    assert f"{esc}:" in result.output.replace("\n", "") and "properties" in result.output


def test_cli_user_error_on_a_missing_folder(tmp_path: Path):
    result = CliRunner().invoke(app, ["aircraft", "check", str(tmp_path / "nothing")])
    assert result.exit_code == 2
    assert "does not exist" in result.output


# -- the pieces, against hand-made inputs ------------------------------------------------------


def test_property_reads_of_a_hand_made_system(tmp_path: Path):
    path = tmp_path / "s.xml"
    path.write_text(
        "<system>\n"
        '  <property value="1"> a/declared </property>\n'
        '  <channel name="c" execute="a/gate">\n'
        '    <switch name="a/out">\n'
        '      <default value="a/default"/>\n'
        '      <test value="2">\n        a/left gt a/right\n        a/x eq 3\n      </test>\n'
        "    </switch>\n"
        '    <pure_gain name="a/g"> <input>-a/in</input> <gain>2</gain>'
        " <output>a/written</output> </pure_gain>\n"
        "  </channel>\n</system>\n"
    )
    reads = dict(property_reads(parse(path)))
    assert reads == {
        "a/gate": 3, "a/default": 5, "a/left": 7, "a/right": 7, "a/x": 8, "a/in": 11,
    }  # fmt: skip


def test_table_axes_of_a_2d_table(tmp_path: Path):
    path = tmp_path / "t.xml"
    path.write_text(
        "<table>\n"
        '  <independentVar lookup="row">aero/alpha-deg</independentVar>\n'
        '  <independentVar lookup="column">fcs/x</independentVar>\n'
        "  <tableData>\n      -1 0 1\n  -180 1 2 3\n   180 4 5 6\n  </tableData>\n</table>\n"
    )
    axes = dict(table_axes(parse(path)))
    assert axes["fcs/x"] == [(-1.0, 5), (0.0, 5), (1.0, 5)]
    assert axes["aero/alpha-deg"] == [(-180.0, 6), (180.0, 7)]


def test_mass_problems_against_textbook_cases():
    rod = np.diag([0.0, 1.0, 1.0])  # a thin rod: Ixx = 0
    plate = np.diag([1.0, 2.0, 3.0])  # a flat plate: Izz = Ixx + Iyy, just possible
    assert "not all positive" in mass_problems(1.0, rod)[0]
    assert mass_problems(1.0, plate) == []
    assert "triangle" in mass_problems(1.0, np.diag([1.0, 1.0, 2.5]))[0]
    assert "total mass" in mass_problems(0.0, plate)[0]


def test_planted_interface_gaps(copy: Path):
    """A term that skips the aerodynamic perturbation is reported at its own line; a model
    without the harness's sensors system at the main file's system list, naming the system
    that provides each missing property (docs/aircraft-interface.md)."""
    aero = copy / "aerodynamics.xml"
    lines = lines_of(aero)
    fn = line_after(lines, 0, 'name="aero/coefficient/CL_alpha"')
    shared = line_after(lines, fn, "pullup/aero/qS-lbs")
    lines[shared] = lines[shared].replace("pullup/aero/qS-lbs", "aero/qbar-psf")
    write_lines(aero, lines)
    main = copy / f"{NAME}.xml"
    replace_line(main, '<system file="sensors"/>', "")
    report = check_aircraft(copy)
    gaps = [f for f in report.findings if f.check == "interface"]
    assert [f.line for f in gaps if f.path == aero] == [fn + 1]
    assert "aero/coefficient/CL_alpha is not multiplied by pullup/scale/aero" in gaps[0].message
    missing = [f.message for f in gaps if f.path == main]
    assert any("no sensors/theta-deg" in m and "Systems/sensors.xml" in m for m in missing)
    assert any('no <system file="sensors"/>' in m for m in missing)
