"""The paper's law: the variable-parameter pitch PID (§2.3, Fig. 4, Eq. 11, Table 1).

δe = -K(V)·(Kp e + Ki ∫e dt + Kd de/dt) with the gain schedule K(V) = Ka (V - Kb)² + Kc on the
sensed IAS V, clamped below at the stall speed and, when Ka >= 0, above at `ias_max_mps`
(with Ka < 0 the parabola's own zero bounds V); K >= 0. Six genes, bounds of Table 1 in the
study's `[laws.variable-pid]` table.
"""

from __future__ import annotations

from dataclasses import dataclass

from harness.config.gains import PitchGains
from harness.config.study import Study, StudyError, gene_bounds, table_field
from harness.flight.controller import Sensed
from harness.flight.laws.base import ControlLaw, gene_property, law_property
from harness.flight.laws.pid import Pid, pid_gains_at, pid_xml
from harness.model.fcs_xml import fcs_function, prop, sensor


@dataclass(frozen=True)
class Section:
    """[laws.variable-pid]: the genes' [min, max] (Table 1) and the IAS clamp of K(V)."""

    kp: tuple[float, ...] = gene_bounds("deg elevator per deg", 0.0, 100.0)
    ki: tuple[float, ...] = gene_bounds("deg elevator per deg s", 0.0, 100.0)
    kd: tuple[float, ...] = gene_bounds("deg elevator per deg/s", 0.0, 100.0)
    ka: tuple[float, ...] = gene_bounds("1/(m/s)^2", -1.0, 1.0)
    kb: tuple[float, ...] = gene_bounds("m/s", 0.0, 200.0)
    kc: tuple[float, ...] = gene_bounds("1", 0.0, 100.0)
    ias_min_mps: float = table_field(0.0, 200.0)
    ias_max_mps: float = table_field(0.0, 200.0)


def gain_schedule(
    ias_mps: float, ka: float, kb: float, kc: float, ias_min_mps: float, ias_max_mps: float
) -> float:
    """Eq. 11: K = Ka (V - Kb)^2 + Kc with V = IAS clamped below at the stall speed and, when
    Ka >= 0, above at `ias_max_mps`; with Ka < 0 the parabola's own zero bounds V. K >= 0."""
    v = ias_min_mps if ias_mps < ias_min_mps else ias_mps
    if ka >= 0.0 and v > ias_max_mps:
        v = ias_max_mps
    d = v - kb
    k = ka * d * d + kc
    return k if k > 0.0 else 0.0


class VariablePid(Pid):
    """The pitch loop: the PID scaled by K(V) of the step's sensed IAS."""

    def __init__(self, gains: PitchGains, section: Section, limit_deg: float) -> None:
        super().__init__(gains, limit_deg)
        self.ka, self.kb, self.kc = gains["ka"], gains["kb"], gains["kc"]
        self.ias_min, self.ias_max = section.ias_min_mps, section.ias_max_mps

    def update(self, error_deg: float, error_rate_dps: float, s: Sensed) -> float:
        k = gain_schedule(s.ias_mps, self.ka, self.kb, self.kc, self.ias_min, self.ias_max)
        return self.command(k, error_deg, error_rate_dps, s.dt_s)


class VariablePidLaw(ControlLaw):
    name = "variable-pid"
    title = "variable-parameter pitch PID"
    Section = Section

    def check(self, section: Section) -> None:
        if section.ias_max_mps <= section.ias_min_mps:
            raise StudyError(
                f"laws.{self.name}.ias_max_mps must exceed laws.{self.name}.ias_min_mps"
            )

    def pitch_loop(self, gains: PitchGains, study: Study) -> VariablePid:
        return VariablePid(gains, self.section(study), study.servo.elevon_limit_deg)

    def airspeed_gains(self, gains: PitchGains, study: Study, ias_mps: float) -> dict[str, float]:
        s = self.section(study)
        k = gain_schedule(
            ias_mps, gains["ka"], gains["kb"], gains["kc"], s.ias_min_mps, s.ias_max_mps
        )
        return pid_gains_at(gains, k)

    def fcs_body(self, study: Study) -> str:
        return schedule_xml() + pid_xml(study.servo.elevon_limit_deg, prop("pullup/pid/k"), "K(V)")


def schedule_xml() -> str:
    """Eq. 11 as JSBSim components setting `pullup/pid/k` from the sensed IAS."""
    ias = prop(sensor("ias_mps"))
    vmin, vmax = prop(law_property("ias_min_mps")), prop(law_property("ias_max_mps"))
    ka, kb, kc = (prop(gene_property(k)) for k in ("ka", "kb", "kc"))
    return fcs_function(
        "pullup/pid/ias-clamped-mps",
        f"<ifthen> <ge> {ka} <value>0</value> </ge> <min> <max> {ias} {vmin} </max>"
        f" {vmax} </min> <max> {ias} {vmin} </max> </ifthen>",
        "V of Eq. 11: IAS clamped below at the stall speed, above only when Ka >= 0, m/s",
    ) + fcs_function(
        "pullup/pid/k",
        f"<max> <value>0</value> <sum> <product> {ka} <pow> <difference>"
        f" <property>pullup/pid/ias-clamped-mps</property> {kb} </difference>"
        f" <value>2</value> </pow> </product> {kc} </sum> </max>",
        "Eq. 11 gain schedule K = Ka (V - Kb)^2 + Kc, floored at 0",
    )


LAW = VariablePidLaw()
