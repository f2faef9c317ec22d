"""The declared signal table: every signal the harness senses, in one place (docs/laws.md).

Each `Signal` names a sensed quantity in SI and degrees (its name carries its unit: `alpha_deg`,
`qbar_pa`, ...), says what it is, where JSBSim's truth of it comes from, its sensor model and its
noise channel, and the canonical flight-log column it corresponds to (harness/logs/schema.py),
if any. From the table come:

- the aircraft's sensors system, `Systems/sensors.xml` (`sensors_xml`; the committed file of
  every aircraft is this text, tests/model/test_signals.py);
- the properties the adapter reads (harness/model/jsbsim_adapter.py: `SENSED`, `LOOP_SENSED`
  and a law's declared signals, `property_of`);
- the fields of the controller's `Sensed` record (harness/flight/controller.py: the frame
  signals, then the law's declared ones in its `extra`);
- the log columns the replay feeds the stage machine (harness/runs/replay.py, `log_column`);
- the sensed inputs of an exported FCS (harness/flight/export_fcs.py).

The first seven signals (`FRAME`) are the stage machine's and the fixed loops': always computed,
their noise drawn in table order behind one switch (a noisy run takes the same draws whichever of
them carries noise). Every other signal is computed only when a control law declares it (its
channel's `execute` switch, `sensors/on/NAME`, which the adapter sets), so a law reads only
the signals it declares and the paper's law pays for none of them; its noise is drawn only while
its own standard deviation is above zero, so declaring a signal never moves the frame's draws
(noise on an extra signal draws from the same generator after the frame's, so the frame's later
draws then differ, as with another seed).
"""

from __future__ import annotations

from dataclasses import dataclass

from harness.common.errors import UserError

#: Time constant of the first-order filter of the q-dot estimate and of the filtered elevator
#: position (s): a derivative of q through 1/(tau s + 1), cut at 25 rad/s, below the servo's
#: 40 rad/s (data/geometry/tandem_uav.toml [servo]) and far above the pull-up's short period.
QDOT_FILTER_S = 0.04

R2D = "57.29577951308232"  # deg per rad
PSF = "47.88025898033584"  # Pa per lbf/ft^2
FT = "0.3048"  # m per ft
G = "9.80665"  # m/s^2 per g


def _p(name: str) -> str:
    return f"<property>{name}</property>"


def _times(name: str, factor: str) -> str:
    return f"<product> {_p(name)} <value>{factor}</value> </product>"


@dataclass(frozen=True)
class Signal:
    """One sensed signal: `name` (SI, its unit as suffix: the `Sensed` field and the key a
    law declares), `unit`, `what` it is, JSBSim's truth of it (`truth`: the XML of a function
    body, converted to SI), the sensor `model` in words, whether it has a Gaussian `noise`
    channel of its own (standard deviation `noise_property`, default 0), the canonical log
    column it matches ("" when logs carry none), and `derived`: XML components that compute it
    instead of `truth` (the filtered estimates)."""

    name: str
    unit: str
    what: str
    truth: str
    model: str = "true value + zero-mean Gaussian noise"
    noise: bool = True
    log_column: str = ""
    derived: str = ""

    @property
    def prop(self) -> str:
        """The JSBSim property the sensors system writes (`sensors/theta-deg`)."""
        return "sensors/" + self.name.replace("_", "-")

    @property
    def noise_property(self) -> str:
        """The property of its noise's standard deviation (`sensors/noise/theta-sd-deg`)."""
        base, unit = self.name.rsplit("_", 1)
        return f"sensors/noise/{base.replace('_', '-')}-sd-{unit}"

    @property
    def switch(self) -> str:
        """The property that runs its channel (an extra signal's; 1 = computed)."""
        return "sensors/on/" + self.name.replace("_", "-")


def _filtered(name: str, source: str, what: str) -> str:
    """A first-order lag of `source` (time constant QDOT_FILTER_S) into `name`."""
    return (
        f"    <!-- {what} -->\n"
        f'    <lag_filter name="{name}">\n'
        f"      <input>{source}</input>\n"
        f"      <c1>{1.0 / QDOT_FILTER_S:g}</c1>\n"
        "    </lag_filter>\n"
    )


_ELEVATOR_TRUTH = (
    "<product> <value>0.5</value> <sum> <property>fcs/elevon-left-pos-deg</property>"
    " <property>fcs/elevon-right-pos-deg</property> </sum> </product>"
)

FRAME = (
    Signal(
        "ax_mps2",
        "m/s²",
        "body-x specific force (accelerometer; hanging nose-down reads -9.81)",
        _times("accelerations/Nx", G),
        log_column="ax_mps2",
    ),
    Signal(
        "az_mps2",
        "m/s²",
        "body-z specific force (accelerometer; level flight reads -9.81)",
        _times("accelerations/Nz", "-" + G),
        log_column="az_mps2",
    ),
    Signal(
        "theta_deg",
        "deg",
        "pitch angle θ, positive nose-up",
        _p("attitude/theta-deg"),
        log_column="theta_deg",
    ),
    Signal(
        "phi_deg",
        "deg",
        "roll angle φ, positive right wing down",
        _p("attitude/phi-deg"),
        log_column="phi_deg",
    ),
    Signal(
        "q_dps",
        "deg/s",
        "body pitch rate q (gyro)",
        _times("velocities/q-rad_sec", R2D),
        log_column="q_dps",
    ),
    Signal(
        "p_dps",
        "deg/s",
        "body roll rate p (gyro)",
        _times("velocities/p-rad_sec", R2D),
        log_column="p_dps",
    ),
    Signal(
        "ias_mps",
        "m/s",
        "indicated (calibrated) airspeed V_I (pitot)",
        _times("velocities/vc-fps", FT),
        log_column="ias_mps",
    ),
)

EXTRA = (
    Signal(
        "ay_mps2",
        "m/s²",
        "body-y specific force (accelerometer)",
        _times("accelerations/Ny", G),
        log_column="ay_mps2",
    ),
    Signal(
        "r_dps",
        "deg/s",
        "body yaw rate r (gyro)",
        _times("velocities/r-rad_sec", R2D),
        log_column="r_dps",
    ),
    Signal("psi_deg", "deg", "heading ψ, true", _p("attitude/psi-deg"), log_column="psi_deg"),
    Signal("alpha_deg", "deg", "angle of attack α (vane)", _p("aero/alpha-deg")),
    Signal("beta_deg", "deg", "sideslip β (vane)", _p("aero/beta-deg")),
    Signal("tas_mps", "m/s", "true airspeed", _times("velocities/vt-fps", FT)),
    Signal("qbar_pa", "Pa", "dynamic pressure (pitot-static)", _times("aero/qbar-psf", PSF)),
    Signal(
        "alt_m",
        "m",
        "altitude above sea level (barometer)",
        _times("position/h-sl-ft", FT),
        log_column="alt_m",
    ),
    Signal("hagl_m", "m", "height above ground (rangefinder)", _times("position/h-agl-ft", FT)),
    Signal(
        "elevator_deg",
        "deg",
        "elevator position: the mean of the elevon deflections, positive trailing edge down",
        _ELEVATOR_TRUTH,
        model="true value (servo feedback)",
        noise=False,
    ),
    Signal(
        "aileron_deg",
        "deg",
        "aileron position: half the left minus the right elevon deflection, positive rolls right",
        "<product> <value>0.5</value> <difference> <property>fcs/elevon-left-pos-deg"
        "</property> <property>fcs/elevon-right-pos-deg</property> </difference> </product>",
        model="true value (servo feedback)",
        noise=False,
    ),
    Signal(
        "throttle_norm",
        "1",
        "throttle position 0..1",
        _p("fcs/throttle-pos-norm"),
        model="true value (ESC command)",
        noise=False,
    ),
    Signal(
        "qdot_dps2",
        "deg/s²",
        "pitch acceleration estimate: the sensed q (its noise "
        "included) differentiated through 1/(τs + 1)",
        "",
        model=f"filtered derivative of sensed q, τ = {QDOT_FILTER_S:g} s",
        noise=False,
        derived=_filtered(
            "sensors/filter/q-lag-dps", "sensors/q-dps", "sensed q through 1/(tau s + 1), deg/s"
        )
        + "    <!-- q-dot estimate (q - lag(q)) / tau = s/(tau s + 1) q, deg/s2 -->\n"
        '    <fcs_function name="sensors/qdot-dps2">\n      <function>\n'
        "        <product> <difference> <property>sensors/q-dps</property>"
        " <property>sensors/filter/q-lag-dps</property> </difference>"
        f" <value>{1.0 / QDOT_FILTER_S:g}</value> </product>\n"
        "      </function>\n    </fcs_function>\n",
    ),
    Signal(
        "elevator_lag_deg",
        "deg",
        "elevator position through the q-dot estimate's filter "
        "1/(τs + 1), in step with it (an incremental law's surface reference)",
        "",
        model=f"elevator position through 1/(τs + 1), τ = {QDOT_FILTER_S:g} s",
        noise=False,
        derived="    <!-- elevator position, deg -->\n"
        '    <fcs_function name="sensors/filter/elevator-deg">\n      <function>\n'
        f"        {_ELEVATOR_TRUTH}\n      </function>\n    </fcs_function>\n"
        + _filtered(
            "sensors/elevator-lag-deg",
            "sensors/filter/elevator-deg",
            "elevator position through 1/(tau s + 1), deg",
        ),
    ),
)

SIGNALS = {s.name: s for s in (*FRAME, *EXTRA)}
#: The frame signals every command source gets as fields of `Sensed` (all of FRAME but a_z,
#: which no stage uses: a law that reads it declares it).
SENSED_FIELDS = tuple(s.name for s in FRAME if s.name != "az_mps2")


class SignalError(UserError):
    """A signal the harness does not sense, or one an aircraft lacks."""


def signal_named(name: str) -> Signal:
    """The signal called `name`, or SignalError listing the signals."""
    try:
        return SIGNALS[name]
    except KeyError:
        raise SignalError(
            f"no sensed signal {name!r}; the signals are {', '.join(SIGNALS)}"
        ) from None


def check_declared(names: tuple[str, ...], who: str) -> tuple[str, ...]:
    """`names` as an extra-signal declaration of `who` (a law): known, not a field of `Sensed`
    (those every law gets), no repeats; SignalError naming the first that is not."""
    for name in names:
        signal_named(name)
        if name in SENSED_FIELDS:
            raise SignalError(f"{who} declares {name}, a frame signal every law gets")
    if len(set(names)) != len(names):
        raise SignalError(f"{who} declares a signal twice: {', '.join(names)}")
    return names


# -- Systems/sensors.xml --------------------------------------------------------------------------
HEADER = """<?xml version="1.0" encoding="utf-8"?>
<!--
  Sensed signals of the flight controller, in SI units and degrees (pullup-jsb).
  Written from the harness's signal table (harness/model/signals.py): edit the table, not this
  file. Each channel is the true value plus zero-mean Gaussian noise whose standard deviation is a
  property (sensors/noise/*, default 0). The noise draws come from the FDM's own random generator
  (seeded by simulation/randomseed), so a seed reproduces a run exactly.
  The first seven signals (imu, air data) are always computed. Their draws are made only while
  one of their standard deviations is above zero (sensors/noise/on); then every one of them
  draws, in channel order, whether its own deviation is zero or not, so a noisy run takes the
  same draws whichever of them carries noise. Without noise a channel is its true value, the
  value the noisy sum gives with a zero deviation (but for the sign of an exact zero).
  Every other signal is computed only while its switch sensors/on/NAME is 1 (the harness sets
  the switches of the signals a control law declares) and draws only while its own deviation
  is above zero, so without noise of its own it never moves the draws of the first seven.
  Accelerations are body-axis specific forces at the CG (accelerometer readings: hanging nose-down
  reads ax = -9.81 m/s2, level flight reads az = -9.81 m/s2).
-->
<system name="sensors">
"""


def _noisy(s: Signal, switch: str) -> str:
    return (
        f"        <ifthen>\n          {switch}\n          <sum>\n            {s.truth}\n"
        f"            <product> {_p(s.noise_property)} <random/> </product>\n"
        f"          </sum>\n          {s.truth}\n        </ifthen>"
    )


def _channel_component(s: Signal, switch: str) -> str:
    if s.derived:
        return s.derived
    body = _noisy(s, switch) if s.noise else f"        {s.truth}"
    return (
        f"    <!-- {s.name}: {s.what}, {s.unit}; {s.model} -->\n"
        f'    <fcs_function name="{s.prop}">\n      <function>\n{body}\n'
        "      </function>\n    </fcs_function>\n"
    )


def sensors_xml() -> str:
    """The text of every aircraft's `Systems/sensors.xml`."""
    noisy = [s for s in (*FRAME, *EXTRA) if s.noise]
    out = [HEADER]
    out += [f'  <property value="0"> {s.noise_property} </property>\n' for s in noisy]
    out += [f'  <property value="0"> {s.switch} </property>\n' for s in EXTRA]
    sums = "".join(f"            {_p(s.noise_property)}\n" for s in FRAME if s.noise)
    out.append(
        '\n  <channel name="noise switch">\n    <fcs_function name="sensors/noise/on">\n'
        "      <function>\n        <gt>\n          <sum>\n"
        f"{sums}          </sum>\n          <value>0</value>\n        </gt>\n"
        "      </function>\n    </fcs_function>\n  </channel>\n"
    )
    on = _p("sensors/noise/on")
    imu = "".join(_channel_component(s, on) for s in FRAME if s.name != "ias_mps")
    out.append(f'\n  <channel name="imu">\n{imu}  </channel>\n')
    air = _channel_component(SIGNALS["ias_mps"], on)
    out.append(f'\n  <channel name="air data">\n{air}  </channel>\n')
    for s in EXTRA:
        own = f"<gt> {_p(s.noise_property)} <value>0</value> </gt>"
        out.append(
            f'\n  <channel name="{s.name}" execute="{s.switch}">\n'
            f"{_channel_component(s, own)}  </channel>\n"
        )
    out.append("</system>\n")
    return "".join(out)


def switches_on(names: tuple[str, ...]) -> dict[str, float]:
    """The switch properties (value 1) that compute the extra signals `names`."""
    return {SIGNALS[n].switch: 1.0 for n in names if SIGNALS[n] in EXTRA}


def property_of(name: str) -> str:
    """The sensors-system property of the signal `name`."""
    return signal_named(name).prop
