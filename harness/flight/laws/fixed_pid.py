"""A fixed-gain pitch PID, the baseline the paper argues against (§1, §2.3) but never tunes:
δe = -(Kp e + Ki ∫e dt + Kd de/dt), the paper's PID with K ≡ 1 (no airspeed schedule). Three
genes; their bounds in the study's `[laws.fixed-pid]` table (the paper's study: Table 1's
bounds of Kp, Ki, Kd, the space the paper searched them in).
"""

from __future__ import annotations

from dataclasses import dataclass

from harness.config.gains import PitchGains
from harness.config.study import Study, gene_bounds
from harness.flight.controller import Sensed
from harness.flight.laws.base import ControlLaw
from harness.flight.laws.pid import Pid, pid_gains_at, pid_xml


@dataclass(frozen=True)
class Section:
    """[laws.fixed-pid]: the genes' [min, max]."""

    kp: tuple[float, ...] = gene_bounds("deg elevator per deg", 0.0, 100.0)
    ki: tuple[float, ...] = gene_bounds("deg elevator per deg s", 0.0, 100.0)
    kd: tuple[float, ...] = gene_bounds("deg elevator per deg/s", 0.0, 100.0)


class FixedPid(Pid):
    """The pitch loop: the PID with a gain factor of 1 whatever the airspeed."""

    def update(self, error_deg: float, error_rate_dps: float, s: Sensed) -> float:
        return self.command(1.0, error_deg, error_rate_dps, s.dt_s)


class FixedPidLaw(ControlLaw):
    name = "fixed-pid"
    title = "fixed-gain pitch PID"
    Section = Section

    def pitch_loop(self, gains: PitchGains, study: Study) -> FixedPid:
        self.section(study)  # the study must define the law
        return FixedPid(gains, study.servo.elevon_limit_deg)

    def airspeed_gains(self, gains: PitchGains, study: Study, ias_mps: float) -> dict[str, float]:
        return pid_gains_at(gains, 1.0)

    def fcs_body(self, study: Study) -> str:
        return pid_xml(study.servo.elevon_limit_deg, None, "1")


LAW = FixedPidLaw()
