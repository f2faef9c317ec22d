"""Comprehensive fitness of the priority mode (paper Eq. 19, Tables 3–4)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def segment_scores(F: np.ndarray) -> np.ndarray:
    """Score 3 / 2 / 1 per value for the best / middle / worst third of each objective's range.

    Minimisation: with lo, span = min, max − min of the column, a value v scores 3 when
    v − lo ≤ span/3, 2 when v − lo ≤ 2·span/3, else 1 (boundaries go to the better segment).
    Equal values share a score; a zero-range column scores 3 everywhere.
    """
    F = np.asarray(F, dtype=float)
    offset = F - F.min(axis=0)
    span = F.max(axis=0) - F.min(axis=0)
    scores = np.where(offset <= span / 3, 3, np.where(offset <= 2 * span / 3, 2, 1))
    return scores.astype(np.int64)


def comprehensive_fitness(F: np.ndarray, importance: tuple[float, ...]) -> np.ndarray:
    """``fc_i = Σ_r I_r · R_r,i`` over the rows of F (higher is better)."""
    weights = np.asarray(importance, dtype=float)
    if weights.shape != (np.shape(F)[1],):
        raise ValueError("importance needs one weight per objective")
    return segment_scores(F) @ weights


@dataclass(frozen=True)
class ComprehensiveFitness:
    """Eq. 19 with a fixed importance vector, applied to the objectives of Ps."""

    importance: tuple[float, ...]

    def __call__(self, F: np.ndarray) -> np.ndarray:
        return comprehensive_fitness(F, self.importance)
