"""Crowding distance per front (paper Eq. 18)."""

from __future__ import annotations

import numpy as np


def crowding_distance(F: np.ndarray) -> np.ndarray:
    """Crowding distance of the rows of one front F (n, n_obj).

    Per objective the rows are ordered by value with a stable sort (ties keep row order). The
    first and last row of that order get ∞ — with tied extreme values only those two, the
    lowest-index row at the minimum and the highest-index row at the maximum. Every other row
    adds ``(f[next] − f[prev]) / (max − min)``. An objective with zero range adds 0 to every row,
    boundaries included (it marks no boundary).
    Fronts of one or two rows are all ∞. Not divided by n_obj (pymoo divides; order is equal).
    """
    F = np.asarray(F, dtype=float)
    n, n_obj = F.shape
    d = np.zeros(n)
    if n <= 2:
        return np.full(n, np.inf)
    for m in range(n_obj):
        order = np.argsort(F[:, m], kind="stable")
        values = F[order, m]
        span = values[-1] - values[0]
        if span > 0:
            d[order[1:-1]] += (values[2:] - values[:-2]) / span
            d[order[[0, -1]]] = np.inf
    return d


def crowding_per_front(F: np.ndarray, fronts: list[np.ndarray]) -> np.ndarray:
    """Crowding distance of every row of F, computed within its own front."""
    d = np.empty(len(F))
    for front in fronts:
        d[front] = crowding_distance(F[front])
    return d
