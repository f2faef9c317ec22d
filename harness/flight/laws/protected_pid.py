"""The paper's variable-parameter PID under an α / a_z envelope protection (docs/laws.md).

The pull-up fails on α: nearly every failed Monte Carlo drop of the paper's law exceeds the
α < 10° criterion of §3.2 (Table 2). This law flies the paper's law (§2.3, Eq. 11, Table 1)
and adds a soft envelope limiter, a nose-down elevator increment that grows with how far the
sensed α and |a_z| are past their onsets:

    δp = Kα · max(0, α − α_on) + Kz · max(0, |a_z| − a_on)       (deg, ≥ 0: nose-down)
    δe = clip(clip(δe_PID) + δp)

While the protection acts (δp > 0) the PID's integrator holds: the protection, not the
tracking error it causes, sets the elevator then, and the integrator does not wind up against
it. Ten genes: the paper's six and the protection's four (α_on deg, Kα deg/deg, a_on m/s²,
Kz deg per m/s²); bounds in the study's `[laws.protected-pid]` table. It reads the sensed α
and a_z (harness/model/signals.py).
"""

from __future__ import annotations

from dataclasses import dataclass

from harness.config.gains import PitchGains
from harness.config.study import Study, gene_bounds, table_field
from harness.flight.controller import Sensed
from harness.flight.laws.base import gene_property
from harness.flight.laws.pid import pid_xml
from harness.flight.laws.variable_pid import (
    VariablePid,
    VariablePidLaw,
    gain_schedule,
    schedule_xml,
)
from harness.model.fcs_xml import clip, fcs_function, num, prop, sensor


@dataclass(frozen=True)
class Section:
    """[laws.protected-pid]: the genes' [min, max] (the paper's six: Table 1) and the IAS clamp
    of K(V), as `[laws.variable-pid]`."""

    kp: tuple[float, ...] = gene_bounds("deg elevator per deg", 0.0, 100.0)
    ki: tuple[float, ...] = gene_bounds("deg elevator per deg s", 0.0, 100.0)
    kd: tuple[float, ...] = gene_bounds("deg elevator per deg/s", 0.0, 100.0)
    ka: tuple[float, ...] = gene_bounds("1/(m/s)^2", -1.0, 1.0)
    kb: tuple[float, ...] = gene_bounds("m/s", 0.0, 200.0)
    kc: tuple[float, ...] = gene_bounds("1", 0.0, 100.0)
    alpha_on: tuple[float, ...] = gene_bounds("deg", 0.0, 90.0)
    k_alpha: tuple[float, ...] = gene_bounds("deg elevator per deg", 0.0, 100.0)
    az_on: tuple[float, ...] = gene_bounds("m/s^2", 0.0, 1000.0)
    k_az: tuple[float, ...] = gene_bounds("deg elevator per m/s^2", 0.0, 100.0)
    ias_min_mps: float = table_field(0.0, 200.0)
    ias_max_mps: float = table_field(0.0, 200.0)


class ProtectedPid(VariablePid):
    """The pitch loop: the variable PID plus the envelope protection δp of the sensed α and
    a_z (`Sensed.extra` = (α deg, a_z m/s²))."""

    def __init__(self, gains: PitchGains, section: Section, limit_deg: float) -> None:
        super().__init__(gains, section, limit_deg)  # type: ignore[arg-type]
        self.alpha_on, self.k_alpha = gains["alpha_on"], gains["k_alpha"]
        self.az_on, self.k_az = gains["az_on"], gains["k_az"]

    def protection(self, alpha_deg: float, az_mps2: float) -> float:
        """δp (deg, ≥ 0, nose-down) of the sensed α (deg) and a_z (m/s²)."""
        over_alpha = alpha_deg - self.alpha_on
        over_az = abs(az_mps2) - self.az_on
        return self.k_alpha * (over_alpha if over_alpha > 0.0 else 0.0) + self.k_az * (
            over_az if over_az > 0.0 else 0.0
        )

    def update(self, error_deg: float, error_rate_dps: float, s: Sensed) -> float:
        alpha_deg, az_mps2 = s.extra
        bias = self.protection(alpha_deg, az_mps2)
        k = gain_schedule(s.ias_mps, self.ka, self.kb, self.kc, self.ias_min, self.ias_max)
        if bias <= 0.0:
            return self.command(k, error_deg, error_rate_dps, s.dt_s)
        held = self.integral
        elevator = self.command(k, error_deg, error_rate_dps, s.dt_s) + bias
        self.integral = held  # the protection acts: the integrator holds
        lim = self.limit
        return lim if elevator > lim else (-lim if elevator < -lim else elevator)


class ProtectedPidLaw(VariablePidLaw):
    """The paper's law with its schedule's check; its own table, loop and FCS."""

    name = "protected-pid"
    title = "envelope-protected variable pitch PID"
    Section = Section
    signals = ("alpha_deg", "az_mps2")

    def pitch_loop(self, gains: PitchGains, study: Study) -> ProtectedPid:
        return ProtectedPid(gains, self.section(study), study.servo.elevon_limit_deg)

    def fcs_body(self, study: Study) -> str:
        limit = study.servo.elevon_limit_deg
        alpha_on, k_alpha, az_on, k_az = (
            prop(gene_property(g)) for g in ("alpha_on", "k_alpha", "az_on", "k_az")
        )
        alpha, az = prop(sensor("alpha_deg")), prop(sensor("az_mps2"))
        bias = prop("pullup/prot/elevator-deg")
        return (
            fcs_function(
                "pullup/prot/elevator-deg",
                f"<sum> <product> {k_alpha} <max> <value>0</value> <difference> {alpha}"
                f" {alpha_on} </difference> </max> </product> <product> {k_az} <max>"
                f" <value>0</value> <difference> <abs> {az} </abs> {az_on} </difference>"
                " </max> </product> </sum>",
                "envelope protection: K_alpha max(0, alpha - alpha_on) + K_az max(0, |a_z| -"
                " a_on), deg nose-down",
            )
            + schedule_xml()
            + pid_xml(
                limit,
                prop("pullup/pid/k"),
                "K(V)",
                out="pullup/pid/tracking-deg",
                hold=f"<gt> {bias} <value>0</value> </gt>",
            )
            + fcs_function(
                "pullup/pid/elevator-deg",
                f"<sum> <property>pullup/pid/tracking-deg</property> {bias} </sum>",
                "the PID's clipped command plus the protection, clipped to the elevon limit, deg",
                clip(num(-limit), num(limit)),
            )
        )


LAW = ProtectedPidLaw()
