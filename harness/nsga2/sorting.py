"""Fast non-dominated sort (Deb et al. 2002), all objectives minimised, by plain or constrained
domination (the study key `ga.failed_dominance`: "paper" or "constrained")."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def dominance_matrix(F: np.ndarray) -> np.ndarray:
    """``D[i, j]`` is True when i dominates j: no worse in every objective, better in one."""
    le = np.all(F[:, None, :] <= F[None, :, :], axis=2)
    lt = np.any(F[:, None, :] < F[None, :, :], axis=2)
    return le & lt


def constrained_dominance_matrix(F: np.ndarray, feasible: np.ndarray) -> np.ndarray:
    """Deb's constrained domination (Deb et al. 2002, §V): a feasible row dominates every
    infeasible one; two rows of the same feasibility compare by plain domination (the drop
    problem's failed rows carry no violation measure, so infeasible rows compare as equals do)."""
    feasible = np.asarray(feasible, dtype=bool)
    same = feasible[:, None] == feasible[None, :]
    return (dominance_matrix(F) & same) | (feasible[:, None] & ~feasible[None, :])


def fast_non_dominated_sort(F: np.ndarray) -> list[np.ndarray]:
    """Fronts as arrays of row indices, best front first; indices ascending within a front.

    Identical objective vectors do not dominate each other and share a front.
    """
    return fronts_of(dominance_matrix(np.asarray(F, dtype=float)))


def fronts_of(dominates: np.ndarray) -> list[np.ndarray]:
    """Fronts (Deb's fast sort) of a dominance matrix ``dominates[i, j]`` (i dominates j)."""
    n_dominators = dominates.sum(axis=0)
    fronts: list[np.ndarray] = []
    current = np.flatnonzero(n_dominators == 0)
    while current.size:
        fronts.append(current)
        n_dominators = n_dominators - dominates[current].sum(axis=0)
        n_dominators[current] = -1
        current = np.flatnonzero(n_dominators == 0)
    return fronts


def ranks_from_fronts(fronts: list[np.ndarray], n: int) -> np.ndarray:
    """Front index (0 = best) of each of the n rows."""
    rank = np.empty(n, dtype=np.int64)
    for r, front in enumerate(fronts):
        rank[front] = r
    return rank


@dataclass(frozen=True)
class ParetoRanking:
    """Fronts by plain domination (the paper's reading: a failed run is a vector of 100s)."""

    def fronts(self, F: np.ndarray) -> list[np.ndarray]:
        return fast_non_dominated_sort(F)


@dataclass(frozen=True)
class ConstrainedRanking:
    """Fronts by constrained domination: a row is infeasible (its nominal case failed) when its
    objective `index` is at least `failed_value`; infeasible rows come after every feasible one
    and never share a front with one."""

    index: int
    failed_value: float

    def feasible(self, F: np.ndarray) -> np.ndarray:
        return np.asarray(F, dtype=float)[:, self.index] < self.failed_value

    def fronts(self, F: np.ndarray) -> list[np.ndarray]:
        F = np.asarray(F, dtype=float)
        return fronts_of(constrained_dominance_matrix(F, self.feasible(F)))
