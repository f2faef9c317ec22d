"""Settings of a run. No paper number has a default here: the study TOML supplies them."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal


@dataclass(frozen=True)
class ModeSettings:
    """Variation probabilities of one mode: crossover per pair, mutation per chromosome
    (or per bit with mutation = "per_bit")."""

    crossover_prob: float
    mutation_prob: float


@dataclass(frozen=True)
class NSGA2Settings:
    """Everything that shapes a run.

    `priority`, `importance`, `segment_scores`, `tournament_fraction` and `rp_best` are
    required by strategy "B" only. `crossover` / `mutation` name operators (docs/nsga2.md);
    the paper-faithful choices are "single_point" and "one_bit".

    Readings of §3.5 (docs/nsga2.md), each defaulting to the first: `fc_role` "parents" (fc
    only orders the priority tournament) or "survival" (fc also chooses Ps in the priority
    mode); `segments` "range" or "rank" (Table 4's thirds); `failed_dominance` "paper" (plain
    domination) or "constrained" (a row whose objective `rp_index` is at least `failed_value`
    is infeasible and never dominates or shares a front with a feasible one).
    """

    pop_size: int
    n_generations: int
    bits: int
    strategy: Literal["A", "B"]
    normal: ModeSettings
    crossover: Literal["single_point", "uniform"]
    mutation: Literal["one_bit", "per_bit"]
    priority: ModeSettings | None = None
    importance: tuple[float, ...] | None = None
    segment_scores: tuple[float, float, float] | None = None
    tournament_fraction: float | None = None
    rp_index: int = 0
    rp_best: float | None = None
    fc_role: Literal["parents", "survival"] = "parents"
    segments: Literal["range", "rank"] = "range"
    failed_dominance: Literal["paper", "constrained"] = "paper"
    failed_value: float | None = None

    def __post_init__(self) -> None:
        if self.pop_size < 4 or self.pop_size % 2:
            raise ValueError("pop_size must be even and >= 4")
        if self.n_generations < 1:
            raise ValueError("n_generations must be >= 1")
        needed = (
            self.priority,
            self.importance,
            self.segment_scores,
            self.tournament_fraction,
            self.rp_best,
        )
        if self.strategy == "B" and None in needed:
            raise ValueError(
                "strategy B needs priority, importance, segment_scores, "
                "tournament_fraction and rp_best"
            )
        if self.failed_dominance == "constrained" and self.failed_value is None:
            raise ValueError("constrained failed_dominance needs failed_value")
        choices = {
            "fc_role": ("parents", "survival"),
            "segments": ("range", "rank"),
            "failed_dominance": ("paper", "constrained"),
        }
        for name, allowed in choices.items():
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name} must be one of {', '.join(allowed)}")

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> NSGA2Settings:
        """Build from a plain mapping (e.g. a TOML table); mode tables become ModeSettings."""
        d = dict(data)
        d["normal"] = ModeSettings(**d["normal"])
        if d.get("priority") is not None:
            d["priority"] = ModeSettings(**d["priority"])
        for key in ("importance", "segment_scores"):
            if d.get(key) is not None:
                d[key] = tuple(float(v) for v in d[key])
        return cls(**d)
