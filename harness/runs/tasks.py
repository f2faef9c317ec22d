"""A drop the farm flies and what it reports back: the task (a control law, its decoded genes,
the case, its perturbation factor or a whole scenario drop) and the case's outcome (pass/fail,
the reason, the four metrics of Table 2)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from harness.config.gains import DEFAULT_LAW, PitchGains
from harness.config.study import OBJECTIVE_NAMES
from harness.flight.laws import law_named
from harness.flight.simulation import DropResult, DropSetup

METRIC_NAMES = OBJECTIVE_NAMES[1:]
"""The four metrics (a_z m/s², V_I m/s, H_d m, α deg) that follow rp in the objectives."""


@dataclass(frozen=True)
class CaseOutcome:
    """One simulated case: pass/fail, the failure reason ('' on success) and the metrics
    (a_z,max m/s², V_I,max m/s, H_d,max m, α_max deg; NaN when not simulated)."""

    success: bool
    reason: str
    az_max_mps2: float = float("nan")
    vi_max_mps: float = float("nan")
    hd_max_m: float = float("nan")
    alpha_max_deg: float = float("nan")

    @classmethod
    def from_result(cls, result: DropResult) -> CaseOutcome:
        m = result.metrics
        return cls(
            result.success, result.reason, m.az_max_mps2, m.vi_max_mps, m.hd_max_m, m.alpha_max_deg
        )

    @classmethod
    def failed(cls, reason: str) -> CaseOutcome:
        """An evaluation that produced no simulation result (e.g. its worker died twice)."""
        return cls(False, reason)

    def metrics(self) -> tuple[float, ...]:
        return tuple(getattr(self, name) for name in METRIC_NAMES)

    def to_dict(self) -> dict[str, object]:
        return {
            "success": self.success,
            "reason": self.reason,
            **{name: getattr(self, name) for name in METRIC_NAMES},
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> CaseOutcome:
        """Inverse of to_dict; None (a NaN in JSON) reads back as NaN."""
        metrics = {k: float("nan") if data[k] is None else float(data[k]) for k in METRIC_NAMES}
        return cls(bool(data["success"]), str(data["reason"]), **metrics)


@dataclass(frozen=True)
class SimTask:
    """One drop to fly: decoded genes (in the order of `law`'s genes), the case name and its
    perturbation factor; `setup` the whole drop of a robust scenario (None: the case's factor
    alone); `law` the control law (harness/flight/laws/)."""

    genes: tuple[float, ...]
    case: str
    factor: float
    setup: DropSetup | None = None
    law: str = DEFAULT_LAW

    def gains(self) -> PitchGains:
        return law_named(self.law).gains(self.genes)


FollowUp = Callable[[SimTask, CaseOutcome], Sequence[SimTask]]
Runner = Callable[[Sequence[SimTask], FollowUp], list[list[CaseOutcome]]]
"""Flies first tasks and the follow-ups each asks for once its outcome is known; returns one
chain of outcomes per first task (the farm's `run_staged`)."""
