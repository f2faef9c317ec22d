"""Choosing the breeding half Ps (survival) and parents from it (selection).

Selections return parent pairs as positions into Ps, which is ordered by its survival key:
(rank ascending, crowding descending, population index ascending), or with the `survival`
reading of the priority mode (rank ascending, fc descending, crowding descending, index).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


def breeding_half(rank: np.ndarray, crowding: np.ndarray, size: int) -> np.ndarray:
    """Population indices of the best `size` rows by (rank, −crowding, index).

    Ties in rank and crowding (typically several ∞) go to the lower population index.
    """
    order = np.lexsort((np.arange(len(rank)), -np.asarray(crowding), np.asarray(rank)))
    return order[:size]


@dataclass(frozen=True)
class RankCrowdingSurvival:
    """NSGA-II survival: Ps = the best `size` rows by (rank, −crowding, index)."""

    def select(
        self,
        F: np.ndarray,
        fronts: list[np.ndarray],
        rank: np.ndarray,
        crowding: np.ndarray,
        size: int,
    ) -> np.ndarray:
        return breeding_half(rank, crowding, size)


@dataclass(frozen=True)
class FitnessSurvival:
    """Priority-mode survival of the `survival` reading of §3.5: Ps = the best `size` rows by
    (rank ↑, fc ↓, crowding ↓, index ↑). fc is computed within each front, as crowding is (the
    paper calls it "a supplementary approach to the crowding distance mechanism"), so it decides
    which members of the front that does not fit whole into Ps survive."""

    fitness: Callable[[np.ndarray], np.ndarray]

    def select(
        self,
        F: np.ndarray,
        fronts: list[np.ndarray],
        rank: np.ndarray,
        crowding: np.ndarray,
        size: int,
    ) -> np.ndarray:
        fc = np.empty(len(F))
        for front in fronts:
            fc[front] = self.fitness(F[front])
        order = np.lexsort((np.arange(len(rank)), -np.asarray(crowding), -fc, np.asarray(rank)))
        return order[:size]


def round_half_up(x: float) -> int:
    """Round to the nearest integer, halves upwards (6.5 → 7), unlike Python's round."""
    return int(np.floor(x + 0.5))


@dataclass(frozen=True)
class BinaryTournament:
    """Each parent is the better of two distinct Ps members drawn uniformly.

    Better = lower rank, then higher crowding, then lower Ps position.
    """

    needs_fitness = False

    def select(
        self,
        rng: np.random.Generator,
        rank: np.ndarray,
        crowding: np.ndarray,
        fc: np.ndarray,
        n_pairs: int,
    ) -> np.ndarray:
        k = len(rank)
        a = rng.integers(0, k, size=2 * n_pairs)
        b = (a + rng.integers(1, k, size=2 * n_pairs)) % k
        a_wins = _better(a, b, rank, crowding)
        return np.where(a_wins, a, b).reshape(n_pairs, 2)


def _better(a: np.ndarray, b: np.ndarray, rank: np.ndarray, crowding: np.ndarray) -> np.ndarray:
    """True where position a beats position b on (rank, −crowding, position)."""
    same_rank = rank[a] == rank[b]
    same_crowding = crowding[a] == crowding[b]
    return (rank[a] < rank[b]) | (
        same_rank & ((crowding[a] > crowding[b]) | (same_crowding & (a < b)))
    )


@dataclass(frozen=True)
class PriorityTournament:
    """Draw round_half_up(fraction · |Ps|) distinct Ps members (at least 2); the two with the
    highest comprehensive fitness fc are the parents (ties: lower Ps position first)."""

    fraction: float
    needs_fitness = True

    def __post_init__(self) -> None:
        if not 0 < self.fraction <= 1:
            raise ValueError("tournament fraction must be in (0, 1]")

    def tournament_size(self, k: int) -> int:
        return min(k, max(2, round_half_up(self.fraction * k)))

    def select(
        self,
        rng: np.random.Generator,
        rank: np.ndarray,
        crowding: np.ndarray,
        fc: np.ndarray,
        n_pairs: int,
    ) -> np.ndarray:
        k = len(fc)
        size = self.tournament_size(k)
        pairs = np.empty((n_pairs, 2), dtype=np.int64)
        for p in range(n_pairs):
            drawn = np.sort(rng.choice(k, size=size, replace=False))
            pairs[p] = drawn[np.argsort(-fc[drawn], kind="stable")[:2]]
        return pairs
