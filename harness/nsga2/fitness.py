"""Comprehensive fitness of the priority mode (paper Eq. 19, Tables 3–4)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

Scores = tuple[float, float, float]
"""Segment scores (best, middle, worst third); the paper's Table 4 uses (3, 2, 1)."""


def segment_scores(F: np.ndarray, scores: Scores) -> np.ndarray:
    """Per value, scores[0] / [1] / [2] for the best / middle / worst third of its column's range.

    Minimisation: with lo, span = min, max − min of the column, a value v is in the best third
    when v − lo ≤ span/3, the middle when v − lo ≤ 2·span/3, else the worst (boundaries go to
    the better segment). Equal values share a score; a zero-range column is all best.
    """
    F = np.asarray(F, dtype=float)
    offset = F - F.min(axis=0)
    span = F.max(axis=0) - F.min(axis=0)
    best, middle, worst = scores
    return np.where(offset <= span / 3, best, np.where(offset <= 2 * span / 3, middle, worst))


def comprehensive_fitness(
    F: np.ndarray, importance: tuple[float, ...], scores: Scores
) -> np.ndarray:
    """``fc_i = Σ_r I_r · R_r,i`` over the rows of F (higher is better)."""
    weights = np.asarray(importance, dtype=float)
    if weights.shape != (np.shape(F)[1],):
        raise ValueError("importance needs one weight per objective")
    return segment_scores(F, scores) @ weights


@dataclass(frozen=True)
class ComprehensiveFitness:
    """Eq. 19 with fixed importance and segment scores, applied to the objectives of Ps."""

    importance: tuple[float, ...]
    scores: Scores

    def __call__(self, F: np.ndarray) -> np.ndarray:
        return comprehensive_fitness(F, self.importance, self.scores)
