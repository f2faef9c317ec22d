"""Comprehensive fitness of the priority mode (paper Eq. 19, Tables 3–4)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

Scores = tuple[float, float, float]
"""Segment scores (best, middle, worst third); the paper's Table 4 uses (3, 2, 1)."""

Segmenter = Callable[[np.ndarray, Scores], np.ndarray]
"""Objectives (n, n_obj) and the three scores → the segment score of every value (n, n_obj)."""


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


def rank_segment_scores(F: np.ndarray, scores: Scores) -> np.ndarray:
    """Per value, scores[0] / [1] / [2] for the best / middle / worst third of its column by rank.

    Minimisation: with r the number of rows of the column strictly better (smaller) than the
    value and n the rows, the segment is ``floor(3·r/n)`` (0 best, 1 middle, 2 worst); n = 20
    gives thirds of 7 / 7 / 6 rows. Equal values share r, hence a score; a constant column is
    all best. Unlike thirds of the range, one outlier moves no other row's segment.
    """
    F = np.asarray(F, dtype=float)
    n = len(F)
    better = np.sum(F[None, :, :] < F[:, None, :], axis=1)
    segment = (3 * better) // max(n, 1)
    return np.asarray(scores, dtype=float)[segment]


SEGMENTERS: dict[str, Segmenter] = {"range": segment_scores, "rank": rank_segment_scores}
"""The two readings of Table 4's thirds, by the names of the study key `ga.segments`."""


def comprehensive_fitness(
    F: np.ndarray,
    importance: tuple[float, ...],
    scores: Scores,
    segmenter: Segmenter = segment_scores,
) -> np.ndarray:
    """``fc_i = Σ_r I_r · R_r,i`` over the rows of F (higher is better)."""
    weights = np.asarray(importance, dtype=float)
    if weights.shape != (np.shape(F)[1],):
        raise ValueError("importance needs one weight per objective")
    return segmenter(F, scores) @ weights


@dataclass(frozen=True)
class ComprehensiveFitness:
    """Eq. 19 with fixed importance and segment scores, applied to the rows it is given (Ps in
    the tournament; the whole population when fc also decides survival). `segments` names the
    reading of Table 4's thirds: "range" (of the values) or "rank"."""

    importance: tuple[float, ...]
    scores: Scores
    segments: str = "range"

    def __post_init__(self) -> None:
        if self.segments not in SEGMENTERS:
            raise ValueError(f"segments must be one of {', '.join(SEGMENTERS)}")

    def __call__(self, F: np.ndarray) -> np.ndarray:
        return comprehensive_fitness(F, self.importance, self.scores, SEGMENTERS[self.segments])
