"""Drop metrics and the success criteria of the paper (Table 2, §3.2)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from harness.config.study import SuccessConfig


@dataclass
class DropMetrics:
    """Running extremes of one drop, updated every step after release.

    az_max_mps2: max |body-z specific force| (1 g included); vi_max_mps: max indicated airspeed;
    hd_max_m: release altitude minus the lowest altitude; alpha_max_deg: max |α| over stages 3–4;
    `theta_track_rms_deg` the RMS of the pitch-command error θc − θ over stage 3.
    The `t_*_s` fields are the simulation times (s) at which each extreme occurred.
    """

    release_alt_m: float
    az_max_mps2: float = 0.0
    vi_max_mps: float = 0.0
    hd_max_m: float = 0.0
    alpha_max_deg: float = 0.0
    t_az_max_s: float = math.nan
    t_vi_max_s: float = math.nan
    t_hd_max_s: float = math.nan
    t_alpha_max_s: float = math.nan
    stage_times_s: dict[int, float] = field(default_factory=dict)
    track_sq_sum_deg2: float = 0.0
    track_samples: int = 0

    def update(
        self, t_s: float, alt_m: float, ias_mps: float, az_mps2: float, alpha_deg: float
    ) -> None:
        """Fold in one sample; pass α = 0 before stage 3 (α is meaningless near zero airspeed)."""
        if abs(az_mps2) > self.az_max_mps2:
            self.az_max_mps2, self.t_az_max_s = abs(az_mps2), t_s
        if ias_mps > self.vi_max_mps:
            self.vi_max_mps, self.t_vi_max_s = ias_mps, t_s
        drop = self.release_alt_m - alt_m
        if drop > self.hd_max_m:
            self.hd_max_m, self.t_hd_max_s = drop, t_s
        if abs(alpha_deg) > self.alpha_max_deg:
            self.alpha_max_deg, self.t_alpha_max_s = abs(alpha_deg), t_s

    def update_tracking(self, error_deg: float) -> None:
        """Fold in one stage-3 sample of the pitch-command error θc − θ (deg)."""
        self.track_sq_sum_deg2 += error_deg * error_deg
        self.track_samples += 1

    @property
    def theta_track_rms_deg(self) -> float:
        """RMS pitch-command error over stage 3 (deg); NaN before stage 3."""
        if not self.track_samples:
            return math.nan
        return math.sqrt(self.track_sq_sum_deg2 / self.track_samples)


def violated_criterion(m: DropMetrics, limits: SuccessConfig) -> str | None:
    """The first Table 2 criterion the metrics break, as a sentence; None when all hold."""
    checks = (
        ("a_z,max", m.az_max_mps2, limits.az_max_mps2, "m/s²"),
        ("V_I,max", m.vi_max_mps, limits.vi_max_mps, "m/s"),
        ("H_d,max", m.hd_max_m, limits.hd_max_m, "m"),
        ("α_max", m.alpha_max_deg, limits.alpha_max_deg, "°"),
    )
    for name, value, limit, unit in checks:
        if not value < limit:
            return f"{name} {value:.1f} {unit} reached the limit {limit:g} {unit}"
    return None
