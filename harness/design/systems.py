"""The generated systems of an aircraft: the control-surface servos (`Systems/elevons.xml`) and
the zero-throttle ESC (`Systems/esc.xml`); docs/aircraft-interface.md says what each provides.

Every servo is the geometry file's `[servo]` (data/geometry/: the paper's, §2.1, Fig. 2): second
order, a rate limit and stops, behind a dead zone of width pullup/servo/deadzone-deg.
"""

from __future__ import annotations

from harness.design.geometry import Control, Geometry, Servo
from harness.design.propulsion import motor_data
from harness.design.writers import fmt

HEADER = """<?xml version="1.0" encoding="utf-8"?>
<!--
{title}
  Inputs are JSBSim's standard pilot commands with JSBSim's signs:
    fcs/elevator-cmd-norm  +1 = {travel} deg trailing edge down on both elevons (pitches nose down)
    fcs/aileron-cmd-norm   +1 = left elevon {travel} deg down, right {travel} deg up (rolls right)
  plus the trims fcs/pitch-trim-cmd-norm and fcs/roll-trim-cmd-norm.
{outputs}
-->
<system name="elevons">
  <!-- Servo dead-zone total width, deg (nominal {dz} deg; the perturbation cases scale it). -->
  <property value="{dz}"> pullup/servo/deadzone-deg </property>

  <channel name="pilot commands">
    <summer name="fcs/pitch-sum-norm">
      <input>fcs/elevator-cmd-norm</input>
      <input>fcs/pitch-trim-cmd-norm</input>
      <clipto> <min>-1</min> <max>1</max> </clipto>
    </summer>
    <pure_gain name="fcs/elevator-cmd-deg">
      <input>fcs/pitch-sum-norm</input>
      <gain>{travel}</gain>
    </pure_gain>
    <summer name="fcs/roll-sum-norm">
      <input>fcs/aileron-cmd-norm</input>
      <input>fcs/roll-trim-cmd-norm</input>
      <clipto> <min>-1</min> <max>1</max> </clipto>
    </summer>
    <pure_gain name="fcs/aileron-cmd-deg">
      <input>fcs/roll-sum-norm</input>
      <gain>{travel}</gain>
    </pure_gain>
  </channel>
"""

ELEVON_TITLE = (
    "  Elevons of the {surface}: mixer, servo dead zone, servo dynamics and limits (pullup-jsb)."
)
ELEVON_OUTPUTS = (
    "  Outputs: fcs/{name}-left-pos-deg / -rad and fcs/{name}-right-pos-deg / -rad, positive\n"
    """  trailing edge down. The paper's Eq. 10 (dl = de - da, dr = de + da) holds with its aileron
  sign reversed from JSBSim's: da_paper = -da_JSBSim."""
)
SERVO_TITLE = (
    "  Control-surface servos (pullup-jsb): servo dead zone, servo dynamics and "
    "limits of each\n  control surface."
)
SERVO_OUTPUTS = """  Outputs: {outputs}, positive trailing edge down
  ({aileron}). The harness logs fcs/elevon-left-pos-deg and fcs/elevon-right-pos-deg: here the
  equivalent elevons, elevator +- aileron (paper Eq. 10 with JSBSim's aileron sign)."""

SERVO_COMMENT = (
    "    <!-- Servo dynamics: second order, wn = {wn} rad/s, zeta = {zeta} "
    "(docs/design.md §3.1, paper Fig. 2). -->"
)
SERVO = """
  <channel name="{channel}">
    <!-- {mix_comment} -->
    <summer name="fcs/{stem}-cmd-deg">
{inputs}      <clipto> <min>-{travel}</min> <max>{travel}</max> </clipto>
    </summer>
    <!-- Servo dead zone of total width pullup/servo/deadzone-deg. -->
    <deadband name="fcs/{stem}-deadzone-deg">
      <input>fcs/{stem}-cmd-deg</input>
      <width>pullup/servo/deadzone-deg</width>
    </deadband>
{servo_comment}
    <second_order_filter name="fcs/{stem}-servo-deg">
      <input>fcs/{stem}-deadzone-deg</input>
      <c1>0</c1> <c2>0</c2> <c3>{wn2}</c3>
      <c4>1</c4> <c5>{two_zeta_wn}</c5> <c6>{wn2}</c6>
    </second_order_filter>
    <!-- Horn travel: {rate} deg/s rate limit, +/-{travel} deg stops. -->
    <actuator name="fcs/{stem}-actuator">
      <input>fcs/{stem}-servo-deg</input>
      <rate_limit>{rate}</rate_limit>
      <clipto> <min>-{travel}</min> <max>{travel}</max> </clipto>
      <output>fcs/{stem}-pos-deg</output>
    </actuator>
    <pure_gain name="fcs/{stem}-pos-rad">
      <input>fcs/{stem}-pos-deg</input>
      <gain>0.017453292519943295</gain>
    </pure_gain>
  </channel>
"""

EQUIVALENT = """
  <channel name="equivalent elevons">
    <!-- The harness's logged surface deflections: elevator + aileron (left), elevator -
         aileron (right), deg, as an elevon pair would deflect. -->
    <summer name="fcs/elevon-left-pos-deg">
      <input>fcs/{elevator}-pos-deg</input>
      <input>fcs/{aileron}-pos-deg</input>
    </summer>
    <summer name="fcs/elevon-right-pos-deg">
      <input>fcs/{elevator}-pos-deg</input>
      <input>-fcs/{aileron}-pos-deg</input>
    </summer>
  </channel>
"""


def _inputs(*props: str) -> str:
    return "".join(f"      <input>{p}</input>\n" for p in props)


def _servo_numbers(servo: Servo) -> dict[str, str]:
    """The servo's numbers as written in the XML: wn^2 and 2 zeta wn of the second-order
    filter's s-domain coefficients, the rate limit [deg/s], the travel and the dead zone [deg]."""
    wn, zeta = servo.natural_frequency_rad_s, servo.damping_ratio
    return {
        "wn2": fmt(wn * wn),
        "two_zeta_wn": fmt(2 * zeta * wn),
        "rate": fmt(servo.rate_limit_dps),
        "travel": fmt(servo.travel_deg),
        "dz": fmt(servo.deadzone_deg),
    }


def _servo_channels(c: Control, servo: Servo) -> str:
    """The servo channel(s) of one control surface."""
    numbers = _servo_numbers(servo)
    comment = SERVO_COMMENT.format(
        wn=fmt(servo.natural_frequency_rad_s), zeta=fmt(servo.damping_ratio)
    )
    if c.role == "elevon":
        return "".join(
            SERVO.format(
                channel=f"{side} {c.name}",
                stem=f"{c.name}-{side}",
                servo_comment=comment,
                **numbers,
                mix_comment=f"Mixer (paper Eq. 10 with JSBSim's aileron sign): {side} = elevator "
                f"{sign} aileron, deg.",
                inputs=_inputs(
                    "fcs/elevator-cmd-deg", f"{'' if sign == '+' else '-'}fcs/aileron-cmd-deg"
                ),
            )
            for side, sign in (("left", "+"), ("right", "-"))
        )
    command = "elevator" if c.role == "elevator" else "aileron"
    return SERVO.format(
        channel=c.name,
        stem=c.name,
        servo_comment=comment,
        **numbers,
        mix_comment=f"{c.name.capitalize()} command = the {command} command, deg.",
        inputs=_inputs(f"fcs/{command}-cmd-deg"),
    )


def elevons_xml(geo: Geometry) -> str:
    """Systems/elevons.xml: pilot-command scaling, then one servo per control surface."""
    controls = [(s, c) for s, c in geo.controls]
    servo = _servo_numbers(geo.servo)
    if all(c.role == "elevon" for _, c in controls):
        s, c = controls[0]
        head = HEADER.format(
            title=ELEVON_TITLE.format(surface=s.title),
            outputs=ELEVON_OUTPUTS.format(name=c.name),
            **servo,
        )
        tail = ""
    else:
        outs = ", ".join(f"fcs/{c.name}-pos-deg / -rad" for _, c in controls)
        ail = next(c.name for _, c in controls if c.role == "aileron")
        elev = next(c.name for _, c in controls if c.role == "elevator")
        head = HEADER.format(
            title=SERVO_TITLE,
            outputs=SERVO_OUTPUTS.format(
                outputs=outs, aileron=f"fcs/{ail}-pos-deg: left trailing edge down, right up"
            ),
            **servo,
        )
        tail = EQUIVALENT.format(elevator=elev, aileron=ail)
    body = "".join(_servo_channels(c, geo.servo) for _, c in controls)
    return head + body + tail + "</system>\n"


ESC = """<?xml version="1.0" encoding="utf-8"?>
<!--
  Electronic speed controller at zero throttle (pullup-jsb).
  JSBSim's brushless_dc_motor at throttle 0 shorts the coil, a strong regenerative brake that
  stops the propeller within 0.5 s of release (and a stopped JSBSim propeller has no drag).
  A real ESC at zero throttle switches its bridge off: the motor freewheels until the back-EMF
  exceeds the pack voltage, when the FET body diodes rectify into the pack and brake.
  Modelled by driving the motor at its own back-EMF plus the no-load drop (I = I0, no shaft
  torque), clamped at the pack voltage: pos = min((rpm/Kv + I0*R)/Vmax, 1), with the motor's
  Kv = {kv} rpm/V, I0*R = {i0} A * {r} ohm, Vmax = {volts} V (Engines/{motor}.xml).
  Above zero throttle JSBSim's voltage model stands (an active-freewheeling ESC).
-->
<system name="esc">
  <channel name="esc">
    <!-- One function: the throttle command while above zero, else the freewheel drive (the
         back-EMF formula is evaluated only then). -->
    <fcs_function name="fcs/esc-throttle-norm">
      <function>
        <ifthen>
          <le> <property>fcs/throttle-cmd-norm</property> <value>0</value> </le>
          <min>
            <value>1</value>
            <quotient>
              <sum>
                <quotient>
                  <property>propulsion/engine[0]/propeller-rpm</property>
                  <value>{kv}</value>
                </quotient>
                <value>{i0r}</value>
              </sum>
              <value>{volts}</value>
            </quotient>
          </min>
          <property>fcs/throttle-cmd-norm</property>
        </ifthen>
      </function>
      <output>fcs/throttle-pos-norm</output>
    </fcs_function>
  </channel>
</system>
"""


def esc_xml(geo: Geometry) -> str:
    """Systems/esc.xml for the geometry's motor."""
    md = motor_data(geo.motor)
    return ESC.format(
        kv=f"{md.kv:g}",
        i0=f"{md.i0_a:g}",
        r=f"{md.r_ohm:g}",
        volts=f"{geo.motor.volts:g}",
        motor=geo.motor.jsbsim_name,
        i0r=f"{md.i0_a * md.r_ohm:g}",
    )
