"""`export-fcs`: the XML controller, flown by the jsbsim program with no Python in the loop,
flies the nominal drop as the Python controller does (every metric within 2 %); the output
directives work (CSV read back, FlightGear packets on 127.0.0.1)."""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import shutil
import socket
import subprocess
import sys
from pathlib import Path

import pytest
from defusedxml import ElementTree as SafeET
from typer.testing import CliRunner

from harness.cli import app
from harness.common.paths import aircraft_dir
from harness.config.gains import PitchGains
from harness.flight.export_fcs import (
    CONTROLLER,
    PARAMETERS,
    ExportError,
    export_fcs,
    include_controller,
    log_metrics,
    metric_values,
    param,
    read_drop_log,
)
from harness.flight.laws import load_gains
from harness.flight.simulation import DropSetup, DropSimulator
from harness.model.aircraft_check import check_aircraft

REPO = Path(__file__).resolve().parents[2]
SCHEMA = REPO.parent / "shared" / "jsbsim-schema"
JSBSIM = shutil.which("jsbsim", path=str(Path(sys.executable).parent)) or shutil.which("jsbsim")
REL_TOL = 0.02  # README, export-fcs: every metric within 2 % of the Python loop
needs_jsbsim = pytest.mark.skipif(JSBSIM is None, reason="the jsbsim program is not installed")


def fly(root: Path, script: str, *options: str) -> subprocess.CompletedProcess:
    """Run the jsbsim program on a script of an exported root (from another folder)."""
    cmd = [JSBSIM, f"--root={root}", f"--script={script}", "--nohighlight", *options]
    done = subprocess.run(cmd, cwd=root.parent, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    return done


@pytest.fixture(scope="module")
def exported(tmp_path_factory, study, default_gains):
    return export_fcs(study, default_gains, tmp_path_factory.mktemp("export") / "root")


@pytest.fixture(scope="module")
def python_drop(simulator, default_gains):
    return simulator.run(default_gains, DropSetup())


@needs_jsbsim
def test_xml_controller_flies_the_nominal_drop_like_the_python_one(exported, study, python_drop):
    rate = round(1.0 / study.simulation.dt_s)
    fly(exported.root, exported.script, f"--simulation-rate={rate}")
    frame = read_drop_log(exported.log)
    xml = metric_values(log_metrics(frame, study.release.altitude_m))
    py = metric_values(python_drop.metrics)
    assert set(xml) == set(py) and python_drop.success
    for key, value in py.items():
        assert math.isfinite(xml[key]), key
        assert xml[key] == pytest.approx(value, rel=REL_TOL), key
    assert frame["stage"].iloc[-1] == 4 and frame["done"].iloc[-1] == 1
    assert frame["t_s"].iloc[-1] == pytest.approx(
        python_drop.end_s, abs=1.5 * study.simulation.dt_s
    )


@needs_jsbsim
def test_a_user_checks_the_2_percent_with_replay(exported, study, tmp_path):
    """The CSV JSBSim writes is a flight log `replay` reads (SI, t_s from the release): in
    closed loop the Python controller flies the same drop, every Table 10 bias within 2 %."""
    from typer.testing import CliRunner

    from harness.cli import app

    rate = round(1.0 / study.simulation.dt_s)
    fly(exported.root, exported.script, f"--simulation-rate={rate}")
    out = tmp_path / "replay"
    result = CliRunner().invoke(app, ["replay", str(exported.log), "--out", str(out)])
    assert result.exit_code == 0, result.output
    import pandas as pd

    table = pd.read_csv(out / "comparison.csv")
    assert len(table) == 11 and table["bias_pct"].abs().max() < 100 * REL_TOL, table


@needs_jsbsim
def test_the_plain_command_flies_the_drop_at_the_program_default_rate(
    tmp_path, study, default_gains, python_drop
):
    """`jsbsim --root=DIR --script=...` alone: the program's own 120 Hz overrides the script's
    step, and the drop still flies through the four stages close to the 200 Hz Python one."""
    export = export_fcs(study, default_gains, tmp_path / "root")
    done = fly(export.root, export.script)
    assert "120 Hz" in done.stdout
    frame = read_drop_log(export.log)
    xml = metric_values(log_metrics(frame, study.release.altitude_m))
    py = metric_values(python_drop.metrics)
    for key, value in py.items():
        if key == "t_stage2_s":  # release detection: a few steps, so bounded in steps, not %
            assert abs(xml[key] - value) <= 3.0 / 120.0
        else:
            assert xml[key] == pytest.approx(value, rel=REL_TOL), key


def test_exported_root_is_self_contained_and_clean(exported, study):
    folder = exported.root / "aircraft" / study.aircraft.name
    with_schema = (SCHEMA / "JSBSim.xsd").is_file() and importlib.util.find_spec("lxml")
    report = check_aircraft(folder, SCHEMA if with_schema else None)
    assert report.ok, "\n".join(map(str, report.findings))
    assert folder / "Systems" / f"{CONTROLLER}.xml" in report.files
    main = (folder / f"{study.aircraft.name}.xml").read_text(encoding="utf-8")
    assert main.index(f'file="{CONTROLLER}"') < main.index('file="sensors"')
    assert (exported.root / exported.script).is_file()
    shipped = {p.relative_to(aircraft_dir()) for p in aircraft_dir().rglob("*") if p.is_file()}
    copied = {p.relative_to(folder) for p in folder.rglob("*") if p.is_file()}
    assert shipped <= copied


def _parameters(path: Path) -> dict[str, float]:
    root = SafeET.parse(path).getroot()
    return {p.text.strip(): float(p.get("value")) for p in root.findall("property")}


def test_controller_numbers_come_from_the_study_and_the_gains(tmp_path, study):
    """Change every number the controller uses: the exported XML carries the new ones."""
    stages = dataclasses.replace(study.stages, prep_q_cmd_dps=12.5, pullup_theta_deg=-65.0)
    laws = {**study.laws, "variable-pid": {**study.laws["variable-pid"], "ias_min_mps": 21.0}}
    other = dataclasses.replace(study, stages=stages, laws=laws)
    values = {"kp": 0.3, "ki": 0.001, "kd": 0.01, "ka": -0.002, "kb": 30.0, "kc": 0.4}
    gains = PitchGains.of("variable-pid", values)
    export = export_fcs(other, gains, tmp_path / "root")
    params = _parameters(export.root / "aircraft" / study.aircraft.name / "Systems"
                         / f"{CONTROLLER}.xml")  # fmt: skip
    assert params["pullup/param/stages/prep-q-cmd-dps"] == 12.5
    assert params["pullup/param/stages/pullup-theta-deg"] == -65.0
    assert params["pullup/param/laws/ias-min-mps"] == 21.0
    assert params["pullup/param/laws/ias-max-mps"] == study.laws["variable-pid"]["ias_max_mps"]
    assert params["pullup/param/pitch_command/period-s"] == study.pitch_command.period_s
    for section, key in PARAMETERS:  # and every other number is the study's
        if (section, key) not in {("stages", "prep_q_cmd_dps"), ("stages", "pullup_theta_deg")}:
            assert params[param(section, key)] == getattr(getattr(study, section), key)
    for name, value in values.items():
        assert params[f"pullup/gains/{name}"] == value


def test_include_controller_needs_the_sensors_system(tmp_path):
    with pytest.raises(ExportError, match="sensors"):
        include_controller("<fdm_config> </fdm_config>", tmp_path / "x.xml")


def test_export_refuses_the_projects_own_root(study, default_gains):
    with pytest.raises(ExportError, match="own JSBSim root"):
        export_fcs(study, default_gains, aircraft_dir().parents[1])


def test_cli_export_prints_how_to_fly_it(tmp_path):
    result = CliRunner().invoke(app, ["export-fcs", "--out", str(tmp_path / "r")])
    assert result.exit_code == 0, result.output
    assert "--script=scripts/pullup_drop.xml" in result.output.replace("\n", "")
    assert (tmp_path / "r" / "scripts" / "pullup_drop.xml").is_file()


def test_cli_export_user_error_on_bad_gains(tmp_path):
    bad = tmp_path / "g.json"
    bad.write_text('{"kp": 1}')
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["export-fcs", "--out", str(out), "--gains", str(bad)])
    assert result.exit_code == 2 and "missing gain" in result.output


@needs_jsbsim
def test_flightgear_directive_sends_native_fdm_packets_to_localhost(exported):
    """The FlightGear directive, on a free port, streams UDP packets to 127.0.0.1."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        sock.settimeout(20.0)
        port = sock.getsockname()[1]
        shipped = aircraft_dir() / "output" / "flightgear.xml"
        directive = exported.root.parent / "fg.xml"
        text = shipped.read_text(encoding="utf-8")
        assert 'name="127.0.0.1"' in text and 'type="FLIGHTGEAR"' in text
        directive.write_text(text.replace('port="5500"', f'port="{port}"'), encoding="utf-8")
        fly(exported.root, exported.script, f"--logdirectivefile={directive}", "--end=1")
        packet, sender = sock.recvfrom(65536)
    assert sender[0] == "127.0.0.1" and len(packet) > 100


@needs_jsbsim
def test_a_stage_3_airspeed_minimum_is_exported_and_delays_the_pull_up_as_in_python(
    tmp_path, study, default_gains
):
    """The study option `stages.pullup_min_ias_mps` (0 in the paper's study: no test in the
    XML): with 30 m/s the XML controller enters stage 3 when the Python one does, later than
    without the minimum."""
    assert "sensors/ias-mps ge" not in controller_text(study, default_gains, tmp_path / "paper")
    gated = dataclasses.replace(
        study, stages=dataclasses.replace(study.stages, pullup_min_ias_mps=30.0)
    )
    export = export_fcs(gated, default_gains, tmp_path / "root")
    fly(export.root, export.script, f"--simulation-rate={round(1.0 / study.simulation.dt_s)}")
    xml = log_metrics(read_drop_log(export.log), study.release.altitude_m).stage_times_s[3]
    py = DropSimulator(gated).run(default_gains, DropSetup()).metrics.stage_times_s[3]
    paper = DropSimulator(study).run(default_gains, DropSetup()).metrics.stage_times_s[3]
    assert py > paper + 0.2
    assert xml == pytest.approx(py, abs=2 * study.simulation.dt_s)


def controller_text(study, gains, out: Path) -> str:
    export = export_fcs(study, gains, out)
    path = export.root / "aircraft" / study.aircraft.name / "Systems" / f"{CONTROLLER}.xml"
    return path.read_text(encoding="utf-8")


@needs_jsbsim
def test_a_stage_3_entry_on_airspeed_alone_is_exported_as_in_python(tmp_path, study, default_gains):
    """`stages.pullup_any_theta_ias_mps` = 15 m/s enters stage 3 before θ passes −70° in the
    nominal drop; the XML controller (nested OR test) enters when the Python one does."""
    stages = dataclasses.replace(study.stages, pullup_any_theta_ias_mps=15.0)
    early = dataclasses.replace(study, stages=stages)
    export = export_fcs(early, default_gains, tmp_path / "root")
    fly(export.root, export.script, f"--simulation-rate={round(1.0 / study.simulation.dt_s)}")
    xml = log_metrics(read_drop_log(export.log), study.release.altitude_m).stage_times_s[3]
    py = DropSimulator(early).run(default_gains, DropSetup()).metrics.stage_times_s[3]
    paper = DropSimulator(study).run(default_gains, DropSetup()).metrics.stage_times_s[3]
    assert py < paper - 0.2
    assert xml == pytest.approx(py, abs=2 * study.simulation.dt_s)


FIXED = PitchGains.of("fixed-pid", {"kp": 0.044, "ki": 0.009, "kd": 0.02})


def test_the_fixed_law_writes_its_own_system_without_a_schedule(tmp_path, study):
    """The fixed-gain law's channel: the same PID with no K(V) (no airspeed in its pitch
    loop), its three genes and none of the variable law's parameters."""
    text = controller_text(study, FIXED, tmp_path / "root")
    assert '<channel name="fixed-gain pitch PID">' in text
    assert "pullup/pid/k" not in text and "ias-clamped" not in text
    params = _parameters(tmp_path / "root" / "aircraft" / study.aircraft.name / "Systems"
                         / f"{CONTROLLER}.xml")  # fmt: skip
    genes = {k.rsplit("/", 1)[1]: v for k, v in params.items() if k.startswith("pullup/gains/")}
    assert genes == FIXED.as_dict()
    assert not any(k.startswith("pullup/param/laws/") for k in params)


@needs_jsbsim
def test_xml_fixed_law_flies_the_nominal_drop_like_the_python_one(tmp_path, study):
    """Standalone JSBSim with the fixed-gain law's system: every metric within 2 % of the
    Python loop flying the same law."""
    export = export_fcs(study, FIXED, tmp_path / "root")
    fly(export.root, export.script, f"--simulation-rate={round(1.0 / study.simulation.dt_s)}")
    frame = read_drop_log(export.log)
    xml = metric_values(log_metrics(frame, study.release.altitude_m))
    python = DropSimulator(study).run(FIXED, DropSetup())
    assert python.success and frame["stage"].iloc[-1] == 4
    for key, value in metric_values(python.metrics).items():
        assert xml[key] == pytest.approx(value, rel=REL_TOL), key


PROTECTED = PitchGains.of(
    "protected-pid",
    load_gains().as_dict() | {"alpha_on": 4.0, "k_alpha": 2.0, "az_on": 15.0, "k_az": 0.2},
)
INDI = PitchGains.of("indi", {"k_theta": 2.0, "k_q": 6.0, "q_max": 20.0})


@needs_jsbsim
@pytest.mark.parametrize("gains", [PROTECTED, INDI], ids=lambda g: g.law)
def test_xml_laws_reading_extra_signals_fly_the_nominal_drop_like_the_python_one(
    tmp_path, study, gains
):
    """Standalone JSBSim with the envelope-protected PID's or INDI's system (their sensed α,
    a_z, q̄, q̇ estimate and filtered elevator switched on by the script): every metric within
    2 % of the Python loop flying the same law, and the protection does act."""
    export = export_fcs(study, gains, tmp_path / "root")
    script = (export.root / export.script).read_text()
    assert all(f"sensors/on/{s.replace('_', '-')}" in script for s in ("alpha_deg",))
    fly(export.root, export.script, f"--simulation-rate={round(1.0 / study.simulation.dt_s)}")
    frame = read_drop_log(export.log)
    xml = metric_values(log_metrics(frame, study.release.altitude_m))
    python = DropSimulator(study).run(gains, DropSetup(), record=True)
    assert python.success and frame["stage"].iloc[-1] == 4
    for key, value in metric_values(python.metrics).items():
        assert xml[key] == pytest.approx(value, rel=REL_TOL), key
    if gains.law == "protected-pid":  # the protection acted: the law is not the paper's there
        paper = DropSimulator(study).run(load_gains(), DropSetup())
        assert python.metrics.hd_max_m != pytest.approx(paper.metrics.hd_max_m, rel=1e-3)
