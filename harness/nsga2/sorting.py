"""Fast non-dominated sort (Deb et al. 2002), all objectives minimised."""

from __future__ import annotations

import numpy as np


def dominance_matrix(F: np.ndarray) -> np.ndarray:
    """``D[i, j]`` is True when i dominates j: no worse in every objective, better in one."""
    le = np.all(F[:, None, :] <= F[None, :, :], axis=2)
    lt = np.any(F[:, None, :] < F[None, :, :], axis=2)
    return le & lt


def fast_non_dominated_sort(F: np.ndarray) -> list[np.ndarray]:
    """Fronts as arrays of row indices, best front first; indices ascending within a front.

    Identical objective vectors do not dominate each other and share a front.
    """
    F = np.asarray(F, dtype=float)
    dominates = dominance_matrix(F)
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
