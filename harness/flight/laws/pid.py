"""The PID both laws are made of (paper §2.3, Fig. 4): δe = -k·(Kp e + Ki ∫e dt + Kd de/dt),
e = θc - θ in deg, δe in deg, k the law's gain factor of the step (K(V) of Eq. 11, or 1), with
conditional integration (anti-windup): the integrator holds while the command is saturated and
the error would drive it further into the limit. `pid_xml` is the same PID as JSBSim
components."""

from __future__ import annotations

from harness.config.gains import PitchGains
from harness.flight.laws.base import gene_property
from harness.model.fcs_xml import SIM_DT, clip, fcs_function, num, prop, sensor, value


class Pid:
    """The PID core; a law's pitch loop calls `command` with its gain factor."""

    def __init__(self, gains: PitchGains, limit_deg: float) -> None:
        self.kp, self.ki, self.kd = gains["kp"], gains["ki"], gains["kd"]
        self.limit = limit_deg
        self.integral = 0.0

    def command(self, k: float, error_deg: float, error_rate_dps: float, dt_s: float) -> float:
        """The elevator command of one step (deg, clipped), then the integrator's update."""
        elevator = -k * (self.kp * error_deg + self.ki * self.integral + self.kd * error_rate_dps)
        saturated = abs(elevator) >= self.limit
        # A positive error demands nose-up, i.e. negative elevator: integrate unless that
        # would push an already saturated command further.
        if not saturated or (elevator > 0.0) == (error_deg > 0.0):
            self.integral += error_deg * dt_s
        lim = self.limit
        return lim if elevator > lim else (-lim if elevator < -lim else elevator)


def pid_gains_at(gains: PitchGains, k: float) -> dict[str, float]:
    """The PID's gains scaled by the gain factor `k` of a step (`ControlLaw.airspeed_gains`)."""
    return {
        "Kp·k (deg elevator per deg)": k * gains["kp"],
        "Ki·k (deg elevator per deg s)": k * gains["ki"],
        "Kd·k (deg elevator per deg/s)": k * gains["kd"],
    }


def pid_xml(
    limit: float, k: str | None, k_text: str, out: str = "pullup/pid/elevator-deg", hold: str = ""
) -> str:
    """The PID as JSBSim components setting `out` (the law's command unless a law adds to
    it); `k` the XML of the gain factor (None: 1), `k_text` its name in the comments; `hold`
    an XML condition under which the integrator also holds (computed before these)."""
    raw, err = prop("pullup/pid/raw-deg"), prop("pullup/pid/error-deg")
    kp, ki, kd = (prop(gene_property(g)) for g in ("kp", "ki", "kd"))
    factor = f" {k}" if k else ""
    allowed = (
        "<and> <ge> <property>pullup/stage</property> <value>3</value> </ge>"
        f" <or> <lt> <abs> {raw} </abs> {value(limit)} </lt>"
        f" <eq> <gt> {raw} <value>0</value> </gt> <gt> {err} <value>0</value> </gt> </eq> </or>"
        + (f" <not> {hold} </not>" if hold else "")
        + " </and>"
    )
    return (
        fcs_function(
            "pullup/pid/error-deg",
            f"<difference> <property>pullup/cmd/theta-deg</property>"
            f" {prop(sensor('theta_deg'))} </difference>",
            "pitch error e = theta_c - theta, deg",
        )
        + fcs_function(
            "pullup/pid/error-rate-dps",
            f"<difference> <property>pullup/cmd/theta-rate-dps</property>"
            f" {prop(sensor('q_dps'))} </difference>",
            "de/dt = d(theta_c)/dt - q (the gyro's q stands for d(theta)/dt), deg/s",
        )
        + fcs_function(
            "pullup/pid/raw-deg",
            f"<product> <value>-1</value>{factor} <sum>"
            f" <product> {kp} {err} </product>"
            f" <product> {ki} {prop('pullup/pid/integral')} </product>"
            f" <product> {kd} {prop('pullup/pid/error-rate-dps')} </product>"
            " </sum> </product>",
            f"-{k_text} (Kp e + Ki int(e) + Kd de/dt), deg, on the integral of the previous steps",
        )
        + fcs_function(
            out,
            raw,
            "the PID's elevator command, clipped to the elevon limit, deg",
            clip(num(-limit), num(limit)),
        )
        + fcs_function(
            "pullup/pid/integral",
            f"<sum> {prop('pullup/pid/integral')} <product> <ifthen> {allowed} <value>1</value>"
            f" <value>0</value> </ifthen> {err} {prop(SIM_DT)} </product>"
            " </sum>",
            "int(e) dt, deg s, in stages 3-4 (conditional integration: held while the command"
            " saturates and the error would drive it further)",
        )
    )
