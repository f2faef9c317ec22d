"""JSBSim flight-control XML: the components a generated `<system>` is made of, and the JSBSim
properties it reads and writes, so that no JSBSim property name or English unit lives outside
this layer (harness/flight/export_fcs.py and the control laws of harness/flight/laws/ build
their systems from these).

The controller's own properties (`pullup/...`) and the aircraft's sensed signals
(`sensors/...`, SI, computed by the aircraft's Systems/sensors.xml) are the harness's names;
`sensor("theta_deg")` names a sensed signal by its name in the signal table
(harness/model/signals.py).
"""

from __future__ import annotations

from harness.model.signals import property_of

SIM_TIME = "simulation/sim-time-sec"  # s
SIM_DT = "simulation/dt"  # s
TERMINATE = "simulation/terminate"
COMMAND_NORM = {
    "elevator": "fcs/elevator-cmd-norm",
    "aileron": "fcs/aileron-cmd-norm",
    "throttle": "fcs/throttle-cmd-norm",
}
"""The normalised commands the aircraft's FCS reads (elevator and aileron: deflection over the
elevon mixer's `norm_deg`; throttle 0..1)."""


def sensor(name: str) -> str:
    """The property of a sensed signal named as in SI (`theta_deg`, `q_dps`, `alpha_deg`, ...)."""
    return property_of(name)


def climbing() -> str:
    """XML condition: the climb rate is >= 0 (JSBSim's is in ft/s; the sign is unit-free)."""
    return "<ge> <property>velocities/h-dot-fps</property> <value>0</value> </ge>"


def ground_strike() -> str:
    """Script condition: the aircraft has reached the ground (height above it <= 0)."""
    return "position/h-agl-ft le 0"


def num(x: float) -> str:
    """A float as XML text that reads back to the same double."""
    return repr(float(x))


def prop(name: str) -> str:
    return f"<property>{name}</property>"


def value(x: float) -> str:
    return f"<value>{num(x)}</value>"


def fcs_function(name: str, body: str, comment: str, extra: str = "") -> str:
    """An fcs_function component (`extra`: e.g. a `clip` after the function)."""
    return (
        f"    <!-- {comment} -->\n"
        f'    <fcs_function name="{name}">\n'
        f"      <function>\n        {body}\n      </function>{extra}\n"
        f"    </fcs_function>\n"
    )


def clip(lo: str, hi: str) -> str:
    return f"\n      <clipto> <min>{lo}</min> <max>{hi}</max> </clipto>"


def latch(name: str, when: str, value_of: str, comment: str) -> str:
    """A switch that keeps its own previous value until `when` (AND of `;`-separated
    conditions) holds, then takes `value_of`."""
    tests = "\n".join(f"        {c}" for c in when.split(";"))
    return (
        f"    <!-- {comment} -->\n"
        f'    <switch name="{name}">\n'
        f'      <default value="{name}"/>\n'
        f'      <test logic="AND" value="{value_of}">\n{tests}\n      </test>\n'
        f"    </switch>\n"
    )


def select(name: str, default: str, cases: list[tuple[str, str]], comment: str) -> str:
    """A switch picking a value by condition; `cases` are (condition; ..., value)."""
    tests = "".join(
        f'      <test logic="AND" value="{v}">\n'
        + "".join(f"        {c.strip()}\n" for c in cond.split(";"))
        + "      </test>\n"
        for cond, v in cases
    )
    return (
        f"    <!-- {comment} -->\n"
        f'    <switch name="{name}">\n      <default value="{default}"/>\n{tests}'
        "    </switch>\n"
    )


def channel(name: str, body: str) -> str:
    return f'  <channel name="{name}">\n{body}  </channel>\n'
