"""`pullup-jsb export-fcs`: the pull-up controller as a JSBSim `<system>` and a standalone root.

`export_fcs(study, gains, out)` writes a self-contained JSBSim root at `out`:

- `aircraft/<name>/`: a copy of the aircraft whose main file also includes
  `Systems/pullup_controller.xml` (generated from the study and the gains: stage logic, rate
  loops, the half-cosine command, the gains' control law as it writes itself (its
  `fcs_channel`, harness/flight/laws/), roll hold, cruise airspeed hold; the stage is
  `pullup/stage`), and `reset_drop.xml`, the release state;
- `scripts/pullup_drop.xml`: the nominal drop (tethered hang, release, four stages, end of run)
  logging CSV through `aircraft/<name>/output/csv.xml`.

JSBSim's own property names come from harness/model/fcs_xml.py. The XML controller reproduces
`harness.flight.controller.PullUpController` step for step: it
runs ahead of the sensors system, so it reads the sensed signals of the previous step exactly as
the Python loop does (commands set before `run()` from the sensors the previous step computed),
and it sends zero commands on the first step after the initial conditions.
"""

from __future__ import annotations

import math
import re
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from defusedxml import ElementTree as SafeET

from harness.common.errors import UserError
from harness.common.files import write_atomic, write_text_atomic
from harness.config.gains import PitchGains
from harness.config.study import StagesConfig, Study
from harness.flight.laws import law_named
from harness.flight.metrics import DropMetrics
from harness.flight.simulation import DropSetup, DropSimulator
from harness.model.fcs_xml import (
    COMMAND_NORM,
    SIM_DT,
    SIM_TIME,
    TERMINATE,
    climbing,
    clip,
    fcs_function,
    ground_strike,
    latch,
    num,
    prop,
    select,
    sensor,
)
from harness.model.jsbsim_adapter import (
    InitialState,
    Scales,
    elevon_norm_deg,
    release_properties,
    si_log_frame,
)
from harness.model.signals import switches_on

THETA, IAS, AX, Q, P, PHI = (
    sensor(n) for n in ("theta_deg", "ias_mps", "ax_mps2", "q_dps", "p_dps", "phi_deg")
)
CONTROLLER = "pullup_controller"
SCRIPT = "pullup_drop"
INITIAL = "reset_drop"
CSV_DIRECTIVE = "output/csv.xml"

# Controller channels of the CSV directive (already SI) and their column names.
LOG_CHANNELS = {
    "pullup/tether/engaged": "tethered",
    "pullup/stage": "stage",
    "pullup/done": "done",
    "pullup/cmd/theta-deg": "theta_cmd_deg",
    "pullup/elevator-cmd-deg": "elevator_cmd_deg",
    "pullup/aileron-cmd-deg": "aileron_cmd_deg",
    "pullup/throttle-cmd": "throttle_cmd",
}


class ExportError(UserError):
    """An aircraft folder or output folder the export cannot use."""


@dataclass(frozen=True)
class Export:
    """An exported root: the root, its script (relative to the root), the CSV log the script
    writes (where the jsbsim program of the Python package puts it) and the files written."""

    root: Path
    script: str
    log: Path
    files: tuple[Path, ...]


# -- the controller ---------------------------------------------------------------------------


# The study's numbers the controller uses, as (section, key); each becomes the declared property
# pullup/param/<section>/<key with dashes>.
PARAMETERS = (
    ("stages", "release_ax_mps2"),
    ("stages", "pullup_theta_deg"),
    ("stages", "cruise_theta_deg"),
    ("stages", "cruise_ias_mps"),
    ("stages", "standby_throttle"),
    ("stages", "prep_throttle"),
    ("stages", "pullup_throttle"),
    ("stages", "prep_q_cmd_dps"),
    ("stages", "prep_p_cmd_dps"),
    ("rate_loop", "q_kp_deg_per_dps"),
    ("rate_loop", "p_kp_deg_per_dps"),
    ("pitch_command", "period_s"),
    ("roll_hold", "kp"),
    ("roll_hold", "ki"),
    ("roll_hold", "kd"),
    ("cruise", "theta_cmd_deg"),
    ("cruise", "ias_cmd_mps"),
    ("cruise", "throttle_kp_per_mps"),
    ("cruise", "throttle_ki_per_m"),
    ("servo", "elevon_limit_deg"),
    ("simulation", "cruise_hold_s"),
)


def param(section: str, key: str) -> str:
    """The controller property holding the study's `[section] key`."""
    return f"pullup/param/{section}/{key.replace('_', '-')}"


def _parameters(study: Study, gains: PitchGains) -> list[tuple[str, float, str]]:
    """(property, value, comment) of every number the controller uses."""
    rows = [
        (param(section, key), getattr(getattr(study, section), key), f"{section}.{key}")
        for section, key in PARAMETERS
    ]
    return rows + law_named(gains.law).fcs_parameters(gains, study)


def _pullup_entry(stages: StagesConfig) -> str:
    """The stage-3 entry conditions after `stage-prev eq 2`: θ above the threshold (the paper),
    and the study's airspeed options (0 = off): a minimum sensed IAS with it, or a sensed IAS
    that enters stage 3 whatever θ (nested OR)."""
    theta = f"{THETA} gt pullup/param/stages/pullup-theta-deg"
    if stages.pullup_min_ias_mps > 0.0:
        theta += f"\n        {IAS} ge {num(stages.pullup_min_ias_mps)}"
    if stages.pullup_any_theta_ias_mps <= 0.0:
        return f"        {theta}\n"
    nested = theta.replace("\n        ", "\n            ")
    return (
        '        <test logic="OR">\n'
        f'          <test logic="AND">\n            {nested}\n          </test>\n'
        f'          <test logic="AND">\n            {IAS} ge '
        f"{num(stages.pullup_any_theta_ias_mps)}\n          </test>\n"
        "        </test>\n"
    )


def _stage_channel(stages: StagesConfig) -> str:
    """The stage switch (the entry conditions of stage 3: `_pullup_entry`)."""
    entering = "pullup/stage eq {new}; pullup/stage-prev eq {old}"
    return (
        '  <channel name="stage logic">\n'
        + fcs_function(
            "pullup/active",
            f"<gt> <property>{SIM_TIME}</property>"
            f" <product> <value>1.5</value> <property>{SIM_DT}</property> </product> </gt>",
            "1 from the second step on: the first step after the initial conditions sends zero"
            " commands (the sensors are valid only after one step)",
        )
        + fcs_function(
            "pullup/stage-prev",
            "<max> <value>1</value> <property>pullup/stage</property> </max>",
            "the stage of the previous step (1 before the first)",
        )
        + "    <!-- The four stages (paper §2.2), on the sensed signals of the previous step. -->\n"
        '    <switch name="pullup/stage">\n'
        '      <default value="pullup/stage-prev"/>\n'
        '      <test logic="AND" value="2">\n'
        "        pullup/active eq 1\n        pullup/stage-prev eq 1\n"
        f"        {AX} gt pullup/param/stages/release-ax-mps2\n      </test>\n"
        '      <test logic="AND" value="3">\n'
        "        pullup/active eq 1\n        pullup/stage-prev eq 2\n"
        + _pullup_entry(stages)
        + "      </test>\n"
        '      <test logic="AND" value="4">\n'
        "        pullup/active eq 1\n        pullup/stage-prev eq 3\n"
        f"        {THETA} gt pullup/param/stages/cruise-theta-deg\n"
        f"        {IAS} gt pullup/param/stages/cruise-ias-mps\n      </test>\n"
        "    </switch>\n"
        + latch(
            "pullup/theta0-deg",
            entering.format(new=3, old=2),
            f"{THETA}",
            "theta at stage-3 entry, deg (theta0 of the half-cosine)",
        )
        + latch(
            "pullup/t3-s",
            entering.format(new=3, old=2),
            f"{SIM_TIME}",
            "simulation time of stage-3 entry, s",
        )
        + latch(
            "pullup/t4-s",
            entering.format(new=4, old=3),
            f"{SIM_TIME}",
            "simulation time of stage-4 entry, s",
        )
        + fcs_function(
            "pullup/done",
            "<and> <eq> <property>pullup/stage</property> <value>4</value> </eq>"
            f" <ge> <sum> <difference> <property>{SIM_TIME}</property>"
            f" <property>pullup/t4-s</property> </difference> <property>{SIM_DT}</property>"
            " </sum> <property>pullup/param/simulation/cruise-hold-s</property> </ge>"
            f" {climbing()} </and>",
            "1 once cruise has lasted simulation.cruise_hold_s and the climb rate is >= 0"
            " (the end of a run; the script stops on it)",
        )
        + "  </channel>\n"
    )


def _rate_channel(limit: float) -> str:
    lim = clip(num(-limit), num(limit))
    return (
        '  <channel name="stage 2 rate loops">\n'
        + fcs_function(
            "pullup/rate/elevator-deg",
            "<product> <value>-1</value>"
            " <property>pullup/param/rate_loop/q-kp-deg-per-dps</property> <difference>"
            " <property>pullup/param/stages/prep-q-cmd-dps</property>"
            f" <property>{Q}</property> </difference> </product>",
            "pitch-rate P loop: nose-up rate demand gives trailing-edge-up (negative) elevator",
            lim,
        )
        + fcs_function(
            "pullup/rate/aileron-deg",
            "<product> <property>pullup/param/rate_loop/p-kp-deg-per-dps</property> <difference>"
            " <property>pullup/param/stages/prep-p-cmd-dps</property>"
            f" <property>{P}</property> </difference> </product>",
            "roll-rate P loop, aileron deg (+ = roll right)",
            lim,
        )
        + "  </channel>\n"
    )


def _command_channel() -> str:
    tau = "<property>pullup/cmd/tau-s</property>"
    period = "<property>pullup/param/pitch_command/period-s</property>"
    half = f"<product> <value>0.5</value> {period} </product>"
    w = f"<quotient> <product> <value>2</value> <pi/> </product> {period} </quotient>"
    in_stage3 = "<eq> <property>pullup/stage</property> <value>3</value> </eq>"
    cosine = (
        f"<product> <value>0.5</value> {prop('pullup/theta0-deg')}"
        f" <sum> <value>1</value> <cos> <product> {w} {tau} </product> </cos> </sum> </product>"
    )
    rate = (
        f"<product> <value>-0.5</value> {prop('pullup/theta0-deg')} {w}"
        f" <sin> <product> {w} {tau} </product> </sin> </product>"
    )
    return (
        '  <channel name="pitch command">\n'
        + fcs_function(
            "pullup/cmd/tau-s",
            f"<difference> <property>{SIM_TIME}</property>"
            " <property>pullup/t3-s</property> </difference>",
            "time since stage-3 entry, s",
        )
        + fcs_function(
            "pullup/cmd/theta-deg",
            f"<ifthen> {in_stage3} <ifthen> <lt> {tau} {half} </lt> {cosine} <value>0</value>"
            f" </ifthen> {prop('pullup/param/cruise/theta-cmd-deg')} </ifthen>",
            "Eq. 12 half-cosine from theta0 to 0 over T/2 in stage 3; the cruise pitch in stage 4",
        )
        + fcs_function(
            "pullup/cmd/theta-rate-dps",
            f"<ifthen> <and> {in_stage3} <lt> {tau} {half} </lt> </and> {rate}"
            " <value>0</value> </ifthen>",
            "time derivative of the pitch command, deg/s",
        )
        + "  </channel>\n"
    )


def _roll_channel(limit: float) -> str:
    err = f"<product> <value>-1</value> <property>{PHI}</property> </product>"
    return (
        '  <channel name="roll hold">\n'
        + fcs_function(
            "pullup/roll/integral",
            "<sum> <property>pullup/roll/integral</property> <product> <ge>"
            f" <property>pullup/stage</property> <value>3</value> </ge> {err}"
            f" <property>{SIM_DT}</property> </product> </sum>",
            "integral of the roll error -phi in stages 3-4, deg s",
        )
        + fcs_function(
            "pullup/roll/aileron-deg",
            f"<sum> <product> {prop('pullup/param/roll_hold/kp')} {err} </product>"
            f" <product> {prop('pullup/param/roll_hold/ki')}"
            f" {prop('pullup/roll/integral')} </product>"
            f" <product> <value>-1</value> {prop('pullup/param/roll_hold/kd')}"
            f" {prop(P)} </product> </sum>",
            "wings-level roll PID, aileron deg",
            clip(num(-limit), num(limit)),
        )
        + "  </channel>\n"
    )


def _speed_channel() -> str:
    raw = prop("pullup/speed/throttle-raw")
    err = (
        "<difference> <property>pullup/param/cruise/ias-cmd-mps</property>"
        f" <property>{IAS}</property> </difference>"
    )
    return (
        '  <channel name="cruise airspeed hold">\n'
        + fcs_function(
            "pullup/speed/throttle-raw",
            f"<sum> {prop('pullup/param/stages/pullup-throttle')} <product>"
            f" {prop('pullup/param/cruise/throttle-kp-per-mps')} {err} </product> <product>"
            f" {prop('pullup/param/cruise/throttle-ki-per-m')} {prop('pullup/speed/integral')}"
            " </product> </sum>",
            "throttle PI around the pull-up throttle, on the integral of the previous steps",
        )
        + fcs_function(
            "pullup/speed/integral",
            f"<sum> {prop('pullup/speed/integral')} <product> <and> <eq>"
            f" <property>pullup/stage</property> <value>4</value> </eq>"
            f" <gt> {raw} <value>0</value> </gt> <lt> {raw} <value>1</value> </lt> </and>"
            f" {err} <property>{SIM_DT}</property> </product> </sum>",
            "integral of the airspeed error in stage 4 while the throttle is unsaturated, m",
        )
        + fcs_function(
            "pullup/speed/throttle",
            raw,
            "cruise throttle, 0..1",
            clip("0", "1"),
        )
        + "  </channel>\n"
    )


def _output_channel(norm_deg: float) -> str:
    active = "pullup/active eq 1"
    surfaces = [
        (f"{active}; pullup/stage eq 2", "pullup/rate/{0}-deg"),
        (f"{active}; pullup/stage ge 3", "{1}"),
    ]

    def surface(axis: str, stage3: str) -> str:
        cases = [(c, v.format(axis, stage3)) for c, v in surfaces]
        return select(f"pullup/{axis}-cmd-deg", "0", cases, f"{axis} command by stage, deg")

    def to_norm(axis: str) -> str:
        return (
            f'    <pure_gain name="pullup/{axis}-cmd-norm">\n'
            f"      <input>pullup/{axis}-cmd-deg</input>\n"
            f"      <gain>{num(1.0 / norm_deg)}</gain>\n"
            f"      <output>{COMMAND_NORM[axis]}</output>\n    </pure_gain>\n"
        )

    throttle = select(
        "pullup/throttle-cmd",
        "0",
        [
            (f"{active}; pullup/stage eq 1", "pullup/param/stages/standby-throttle"),
            (f"{active}; pullup/stage eq 2", "pullup/param/stages/prep-throttle"),
            (f"{active}; pullup/stage eq 3", "pullup/param/stages/pullup-throttle"),
            (f"{active}; pullup/stage eq 4", "pullup/speed/throttle"),
        ],
        "throttle by stage (stage 1 idles the motor so the propeller windmills later)",
    )
    throttle = throttle.replace(
        "    </switch>\n", f"      <output>{COMMAND_NORM['throttle']}</output>\n    </switch>\n"
    )
    return (
        '  <channel name="commands">\n'
        + surface("elevator", "pullup/pid/elevator-deg")
        + to_norm("elevator")
        + surface("aileron", "pullup/roll/aileron-deg")
        + to_norm("aileron")
        + throttle
        + "  </channel>\n"
    )


def controller_xml(study: Study, gains: PitchGains, norm_deg: float) -> str:
    """The pull-up controller as a JSBSim `<system>`; `norm_deg` is the surface deflection of a
    unit normalised surface command (the elevon mixer's gain)."""
    limit = study.servo.elevon_limit_deg
    params = "".join(
        f'  <property value="{num(value)}"> {name} </property>  <!-- {key} -->\n'
        for name, value, key in _parameters(study, gains)
    )
    header = (
        '<?xml version="1.0" encoding="utf-8"?>\n'
        "<!--\n"
        "  The four-stage pull-up controller of pullup-jsb as a JSBSim system, GENERATED by\n"
        "  `pullup-jsb export-fcs` from the study and the gains below (edit those, not this).\n"
        "  It must run before Systems/sensors.xml: it then reads the sensed signals of the\n"
        "  previous step, as the Python controller does. Inputs: the sensed signals; outputs:\n"
        f"  {', '.join(COMMAND_NORM.values())}; the stage is\n"
        "  pullup/stage (1 standby, 2 preparation, 3 pull-up, 4 cruise).\n"
        f"  Study: {Path(study.source).name or 'built-in'}; gains: {_gain_text(gains)}.\n"
        "-->\n"
    )
    return (
        header
        + f'<system name="{CONTROLLER}">\n'
        + params
        + '  <property value="1"> pullup/stage </property>\n'
        + _stage_channel(study.stages)
        + _rate_channel(limit)
        + _command_channel()
        + law_named(gains.law).fcs_channel(gains, study)
        + _roll_channel(limit)
        + _speed_channel()
        + _output_channel(norm_deg)
        + "</system>\n"
    )


def _gain_text(gains: PitchGains) -> str:
    return f"law {gains.law}, " + ", ".join(f"{k} = {v:.6g}" for k, v in gains.items)


# -- the root: aircraft copy, initial conditions, script ----------------------------------------


def release_state(study: Study) -> InitialState:
    """The nominal release state of a study (as the Python runner sets it)."""
    return DropSimulator(study).initial_state(DropSetup())


def initial_xml(state: InitialState) -> str:
    """A JSBSim initialisation file (v1) for a release state (SI through unit attributes)."""
    rows = [
        ("latitude", "DEG", 0.0),
        ("longitude", "DEG", 0.0),
        ("elevation", "M", state.ground_alt_m),
        ("altitude", "M", state.altitude_m),
        ("phi", "DEG", state.phi_deg),
        ("theta", "DEG", state.theta_deg),
        ("psi", "DEG", state.psi_deg),
        ("ubody", "M/SEC", state.u_mps),
        ("vbody", "M/SEC", state.v_mps),
        ("wbody", "M/SEC", state.w_mps),
        ("p", "DEG/SEC", state.p_dps),
        ("q", "DEG/SEC", state.q_dps),
        ("r", "DEG/SEC", state.r_dps),
    ]
    body = "".join(f'  <{tag} unit="{unit}"> {num(v)} </{tag}>\n' for tag, unit, v in rows)
    return (
        '<?xml version="1.0" encoding="utf-8"?>\n'
        "<!-- Release state of the nominal drop (pullup-jsb export-fcs). -->\n"
        f'<initialize name="{INITIAL}">\n{body}</initialize>\n'
    )


def script_xml(
    study: Study, state: InitialState, directive: dict[str, str], signals: tuple[str, ...] = ()
) -> str:
    """The JSBSim script of the nominal drop: hang on the release fitting, release, end.
    `directive` holds the CSV directive's name, type and rate (JSBSimScript.xsd wants them on
    the script's `<output>` too; JSBSim lets them override the file's, so they are the same);
    `signals` the extra sensed signals the law reads (their sensors switched on)."""
    sim, name = study.simulation, study.aircraft.folder.name
    attrs = " ".join(f'{k}="{directive[k]}"' for k in ("name", "type", "rate"))
    log_name = directive["name"]
    hang, dt = study.release.hang_time_s, sim.dt_s
    props = release_properties(state, Scales(deadzone_deg=study.servo.deadzone_deg), tethered=True)
    props.update(switches_on(signals))
    declared = "".join(
        f'    <property value="{num(v)}"> {k} </property>\n' for k, v in props.items()
    )
    # Events are evaluated at the start of a step, after the clock advanced by one dt: the
    # release comes before the step that starts at t = hang (half a step of slack for rounding).
    release_at = hang + dt - 0.5 * dt
    return f"""<?xml version="1.0" encoding="utf-8"?>
<!--
  Nominal pull-up drop of {name} flown by the XML controller alone (pullup-jsb export-fcs):
  hang on the release fitting for {hang:g} s, release, four stages, stop a few seconds into
  cruise once no longer descending, on a ground strike or after {sim.time_limit_s:g} s.
  Run it with the jsbsim program, root ROOT, script scripts/{SCRIPT}.xml (README.md).
  It logs {log_name} (aircraft/{name}/{CSV_DIRECTIVE}) into JSBSim's output folder
  (ROOT for the jsbsim program of the Python package; its outputpath option moves it).
-->
<runscript name="{SCRIPT}">
  <use aircraft="{name}" initialize="{INITIAL}"/>
  <run start="0" end="{num(hang + sim.time_limit_s - dt)}" dt="{num(dt)}">
{declared}
    <event name="release">
      <condition> {SIM_TIME} ge {num(release_at)} </condition>
      <set name="pullup/tether/engaged" value="0"/>
      <notify/>
    </event>
    <event name="end of run">
      <condition> pullup/done eq 1 </condition>
      <set name="{TERMINATE}" value="1"/>
      <notify> <property>pullup/stage</property> </notify>
    </event>
    <event name="ground strike">
      <condition> {ground_strike()} </condition>
      <set name="{TERMINATE}" value="1"/>
      <notify> <property>pullup/stage</property> </notify>
    </event>
  </run>
  <output file="../aircraft/{name}/{CSV_DIRECTIVE}" {attrs}/>
</runscript>
"""


SENSORS_INCLUDE = re.compile(r'^([ \t]*)<system\s+file="sensors"\s*/>', re.MULTILINE)


def include_controller(main_text: str, source: Path) -> str:
    """The main aircraft file with the controller system included just before the sensors."""
    match = SENSORS_INCLUDE.search(main_text)
    if not match:
        raise ExportError(f'{source} does not include <system file="sensors"/>')
    indent = match.group(1)
    line = f'{indent}<system file="{CONTROLLER}"/>  <!-- pullup-jsb export-fcs -->\n'
    return main_text[: match.start()] + line + main_text[match.start() :]


def csv_directive(folder: Path) -> dict[str, str]:
    """The attributes of the aircraft's CSV output directive."""
    path = folder / CSV_DIRECTIVE
    if not path.is_file():
        raise ExportError(f"aircraft folder {folder} has no CSV output directive {CSV_DIRECTIVE}")
    root = SafeET.parse(path).getroot()
    missing = [k for k in ("name", "type", "rate") if not root.get(k)]
    if root.tag != "output" or missing:
        raise ExportError(f"{path} is not an <output> directive with name, type and rate")
    return dict(root.attrib)


def _copy(src: Path, dst: Path) -> None:
    write_atomic(dst, lambda tmp: shutil.copyfile(src, tmp))


def export_fcs(study: Study, gains: PitchGains, out: Path) -> Export:
    """Write the standalone JSBSim root at `out` and return what was written."""
    src = study.aircraft.folder
    name = src.name
    main = src / f"{name}.xml"
    if not main.is_file():
        raise ExportError(f"aircraft {name!r} has no main file {main}")
    out = Path(out)
    dst = out / "aircraft" / name
    if dst.resolve() == src.resolve():
        raise ExportError(f"{out} is the aircraft's own JSBSim root; pick another folder")
    written = []
    for path in sorted(p for p in src.rglob("*") if p.is_file()):
        target = dst / path.relative_to(src)
        if path == main:
            write_text_atomic(target, include_controller(main.read_text("utf-8"), main))
        else:
            _copy(path, target)
        written.append(target)
    state, directive = release_state(study), csv_directive(src)
    generated = {
        dst / "Systems" / f"{CONTROLLER}.xml": controller_xml(
            study, gains, elevon_norm_deg(src / "Systems")
        ),
        dst / f"{INITIAL}.xml": initial_xml(state),
        out / "scripts" / f"{SCRIPT}.xml": script_xml(
            study, state, directive, law_named(gains.law).signals
        ),
    }
    for path, text in generated.items():
        write_text_atomic(path, text)
        written.append(path)
    return Export(out, f"scripts/{SCRIPT}.xml", out / directive["name"], tuple(written))


# -- reading a standalone run back --------------------------------------------------------------


def read_drop_log(path: Path) -> pd.DataFrame:
    """The CSV of a standalone drop in SI, with `t_s` counted from the release as the Python
    runner counts it (the state after the release step is at t = dt) and `stage`; rows after the
    end of the run (`pullup/done`) are dropped. The step is the log's own."""
    try:
        raw = pd.read_csv(path, skipinitialspace=True)
    except (OSError, pd.errors.ParserError) as exc:
        raise ExportError(f"cannot read the drop log {path}: {exc}") from None
    frame = si_log_frame(raw, LOG_CHANNELS)
    missing = [c for c in ("t_s", "tethered", "stage", "done") if c not in frame]
    if missing or len(frame) < 3:
        raise ExportError(f"{path} is not a pull-up drop log (no {', '.join(missing) or 'rows'})")
    dt = log_step(frame)
    released = np.flatnonzero(frame["tethered"].to_numpy() < 0.5)
    if released.size:
        frame["t_s"] = frame["t_s"] - (frame["t_s"].iloc[released[0]] - dt)
    done = np.flatnonzero(frame["done"].to_numpy() > 0.5)
    return frame.iloc[: done[0] + 1] if done.size else frame


def log_step(frame: pd.DataFrame) -> float:
    """The time step of a log, s."""
    return float(np.median(np.diff(frame["t_s"].to_numpy())))


def log_metrics(frame: pd.DataFrame, release_alt_m: float) -> DropMetrics:
    """Drop metrics of a logged drop, by the rules of the Python runner: extremes over the steps
    after the release, α over stages 3–4; a stage's entry time is the start of the step whose
    commands it set (one step before the first row logged in it)."""
    dt = log_step(frame)
    metrics = DropMetrics(release_alt_m=release_alt_m)
    after = frame[frame["t_s"] > 0.5 * dt]
    for row in after.itertuples(index=False):
        alpha = row.alpha_deg if row.stage >= 3 else 0.0
        metrics.update(row.t_s, row.alt_m, row.ias_mps, row.az_mps2, alpha)
    for stage in (2, 3, 4):
        rows = frame.index[frame["stage"] == stage]
        if len(rows):
            metrics.stage_times_s[stage] = float(frame.loc[rows[0], "t_s"]) - dt
    return metrics


def metric_values(metrics: DropMetrics) -> dict[str, float]:
    """The compared metrics of a drop: extremes and stage entry times (NaN when not reached)."""
    out = {
        "az_max_mps2": metrics.az_max_mps2,
        "vi_max_mps": metrics.vi_max_mps,
        "hd_max_m": metrics.hd_max_m,
        "alpha_max_deg": metrics.alpha_max_deg,
    }
    for stage in (2, 3, 4):
        out[f"t_stage{stage}_s"] = metrics.stage_times_s.get(stage, math.nan)
    return out
