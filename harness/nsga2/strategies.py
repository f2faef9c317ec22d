"""Operator sets, mode policies and the two strategies of the paper.

A strategy is a mode policy (which mode runs this generation) plus one operator set per mode.
Strategy A has one mode, "normal"; Strategy B adds "priority" and the rp-based switch.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from harness.nsga2.fitness import ComprehensiveFitness
from harness.nsga2.selection import (
    BinaryTournament,
    FitnessSurvival,
    PriorityTournament,
    RankCrowdingSurvival,
)
from harness.nsga2.settings import ModeSettings, NSGA2Settings
from harness.nsga2.sorting import ConstrainedRanking, ParetoRanking
from harness.nsga2.variation import (
    OneBitMutation,
    PerBitMutation,
    SinglePointCrossover,
    UniformCrossover,
)

NORMAL = "normal"
PRIORITY = "priority"


class Selection(Protocol):
    needs_fitness: bool

    def select(
        self,
        rng: np.random.Generator,
        rank: np.ndarray,
        crowding: np.ndarray,
        fc: np.ndarray,
        n_pairs: int,
    ) -> np.ndarray: ...


class Crossover(Protocol):
    def __call__(
        self, rng: np.random.Generator, a: np.ndarray, b: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]: ...


class Mutation(Protocol):
    def __call__(self, rng: np.random.Generator, x: np.ndarray) -> np.ndarray: ...


class Survival(Protocol):
    def select(
        self,
        F: np.ndarray,
        fronts: list[np.ndarray],
        rank: np.ndarray,
        crowding: np.ndarray,
        size: int,
    ) -> np.ndarray:
        """Population indices of the `size` rows kept as Ps, in Ps order."""
        ...


class Ranking(Protocol):
    def fronts(self, F: np.ndarray) -> list[np.ndarray]:
        """Non-dominated fronts of F (row indices, best front first)."""
        ...


class ModePolicy(Protocol):
    def choose(self, F: np.ndarray) -> str:
        """Mode for breeding from the evaluated population F (n, n_obj)."""
        ...


@dataclass(frozen=True)
class OperatorSet:
    """Selection, crossover and mutation used together in one mode, and the survival that
    chooses Ps when this mode is chosen for the next breeding."""

    selection: Selection
    crossover: Crossover
    mutation: Mutation
    survival: Survival = field(default_factory=RankCrowdingSurvival)

    @property
    def needs_fitness(self) -> bool:
        return self.selection.needs_fitness


@dataclass(frozen=True)
class FixedMode:
    """Always the same mode (Strategy A)."""

    mode: str

    def choose(self, F: np.ndarray) -> str:
        return self.mode


@dataclass(frozen=True)
class RpAdaptivePolicy:
    """Paper §3: normal while 0 < n ≤ N/2, priority when n = 0 or n > N/2, where n counts the
    individuals whose objective `rp_index` equals `rp_best` (exact comparison)."""

    rp_index: int
    rp_best: float

    def count_best(self, F: np.ndarray) -> int:
        return int(np.count_nonzero(F[:, self.rp_index] == self.rp_best))

    def choose(self, F: np.ndarray) -> str:
        n = self.count_best(F)
        return NORMAL if 0 < n <= len(F) / 2 else PRIORITY


@dataclass(frozen=True)
class Strategy:
    """A mode policy, the operator set of each mode, the fitness used by modes needing it, and
    the ranking into fronts."""

    policy: ModePolicy
    operators: dict[str, OperatorSet]
    fitness: ComprehensiveFitness | None = None
    ranking: Ranking = field(default_factory=ParetoRanking)

    def __post_init__(self) -> None:
        if self.fitness is None and any(o.needs_fitness for o in self.operators.values()):
            raise ValueError("a mode needs comprehensive fitness but the strategy has none")


def make_crossover(kind: str, prob: float) -> Crossover:
    kinds = {"single_point": SinglePointCrossover, "uniform": UniformCrossover}
    return kinds[kind](prob)


def make_mutation(kind: str, prob: float) -> Mutation:
    kinds = {"one_bit": OneBitMutation, "per_bit": PerBitMutation}
    return kinds[kind](prob)


def _operator_set(
    selection: Selection, mode: ModeSettings, s: NSGA2Settings, survival: Survival | None = None
) -> OperatorSet:
    return OperatorSet(
        selection,
        make_crossover(s.crossover, mode.crossover_prob),
        make_mutation(s.mutation, mode.mutation_prob),
        survival or RankCrowdingSurvival(),
    )


def make_ranking(s: NSGA2Settings) -> Ranking:
    """Plain domination ("paper") or constrained domination on rp ("constrained")."""
    if s.failed_dominance == "constrained":
        assert s.failed_value is not None
        return ConstrainedRanking(s.rp_index, s.failed_value)
    return ParetoRanking()


def strategy_a(s: NSGA2Settings) -> Strategy:
    """Standard NSGA-II: binary tournament on (rank, crowding) in every generation."""
    normal = _operator_set(BinaryTournament(), s.normal, s)
    return Strategy(FixedMode(NORMAL), {NORMAL: normal}, ranking=make_ranking(s))


def strategy_b(s: NSGA2Settings) -> Strategy:
    """The paper's adaptive strategy: Strategy A plus the priority mode and the rp switch; with
    fc_role "survival" the priority mode's Ps is chosen by (rank, fc, crowding)."""
    assert s.priority and s.tournament_fraction and s.importance and s.segment_scores
    assert s.rp_best is not None
    fitness = ComprehensiveFitness(s.importance, s.segment_scores, s.segments)  # type: ignore[arg-type]
    survival = FitnessSurvival(fitness) if s.fc_role == "survival" else RankCrowdingSurvival()
    priority = _operator_set(PriorityTournament(s.tournament_fraction), s.priority, s, survival)
    return Strategy(
        RpAdaptivePolicy(s.rp_index, s.rp_best),
        {NORMAL: _operator_set(BinaryTournament(), s.normal, s), PRIORITY: priority},
        fitness,
        make_ranking(s),
    )


def make_strategy(s: NSGA2Settings) -> Strategy:
    return {"A": strategy_a, "B": strategy_b}[s.strategy](s)
