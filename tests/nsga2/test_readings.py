"""The readings of §3.5 as parts: rank segments, fc survival, constrained domination — each
against a hand-worked case, and wired into the loop."""

from __future__ import annotations

import numpy as np
import pytest

from harness.nsga2 import NSGA2
from harness.nsga2.crowding import crowding_per_front
from harness.nsga2.fitness import ComprehensiveFitness, rank_segment_scores, segment_scores
from harness.nsga2.selection import FitnessSurvival, RankCrowdingSurvival, breeding_half
from harness.nsga2.sorting import (
    ConstrainedRanking,
    ParetoRanking,
    constrained_dominance_matrix,
    ranks_from_fronts,
)
from harness.nsga2.strategies import PRIORITY, make_strategy
from tests.nsga2.helpers import drop_like, make_settings

SCORES = (3.0, 2.0, 1.0)
LINE = np.array([[0, 10], [2, 8], [4, 6], [6, 4], [8, 2], [10, 0]], dtype=float)
"""One front of six rows; crowding: rows 0 and 5 are ∞, rows 1–4 each (2 + 2)/10 · 2 = 0.8."""


def test_rank_segments_by_hand_and_against_range_with_an_outlier() -> None:
    column = np.array([[5.0], [1.0], [3.0], [3.0], [100.0], [2.0]])
    # strictly better counts r = 4, 0, 2, 2, 5, 1 → floor(3r/6) = 2, 0, 1, 1, 2, 0
    np.testing.assert_array_equal(rank_segment_scores(column, SCORES).ravel(), [1, 3, 2, 2, 1, 3])
    # thirds of the range [1, 100]: the outlier leaves every other row in the best third
    np.testing.assert_array_equal(segment_scores(column, SCORES).ravel(), [3, 3, 3, 3, 1, 3])


def test_rank_segments_twenty_rows_split_7_7_6_and_constant_is_best() -> None:
    column = np.arange(20, dtype=float)[::-1, None]
    counts = np.unique(rank_segment_scores(column, SCORES), return_counts=True)
    assert dict(zip(*counts)) == {1.0: 6, 2.0: 7, 3.0: 7}
    assert set(rank_segment_scores(np.ones((5, 2)), SCORES).ravel()) == {3.0}


def test_fitness_names_its_segments() -> None:
    column = np.array([[5.0], [1.0], [3.0], [3.0], [100.0], [2.0]])
    fc = ComprehensiveFitness((10.0,), SCORES, "rank")(column)
    np.testing.assert_array_equal(fc, [10, 30, 20, 20, 10, 30])
    with pytest.raises(ValueError, match="segments"):
        ComprehensiveFitness((10.0,), SCORES, "quartiles")


def test_fitness_survival_follows_the_important_objective_by_hand() -> None:
    fronts = [np.arange(6)]
    rank = np.zeros(6, dtype=np.int64)
    crowding = crowding_per_front(LINE, fronts)
    np.testing.assert_allclose(crowding, [np.inf, 0.8, 0.8, 0.8, 0.8, np.inf])
    # (rank, crowding): both boundaries, then the lowest index of the 0.8 tie
    assert RankCrowdingSurvival().select(LINE, fronts, rank, crowding, 3).tolist() == [0, 5, 1]
    # importance (100, 1): fc = 301, 301, 202, 202, 103, 103 → rows 0, 1, then 2 (index tie)
    first = FitnessSurvival(ComprehensiveFitness((100.0, 1.0), SCORES))
    assert first.select(LINE, fronts, rank, crowding, 3).tolist() == [0, 1, 2]
    # importance (1, 100): fc = 103, 103, 202, 202, 301, 303 → rows 5, 4, then 2
    second = FitnessSurvival(ComprehensiveFitness((1.0, 100.0), SCORES))
    assert second.select(LINE, fronts, rank, crowding, 3).tolist() == [5, 4, 2]


def test_fitness_survival_keeps_rank_first() -> None:
    F = np.vstack([LINE, LINE + 1])  # the shifted copy is dominated: front 1
    fronts = ParetoRanking().fronts(F)
    rank = ranks_from_fronts(fronts, len(F))
    crowding = crowding_per_front(F, fronts)
    survival = FitnessSurvival(ComprehensiveFitness((1.0, 100.0), SCORES))
    ps = survival.select(F, fronts, rank, crowding, 8)
    assert ps[:6].tolist() == [5, 4, 2, 3, 0, 1] and set(ps[6:]) <= set(range(6, 12))


FAILED = 100.0
PASS_HIGH_HD = [1.0, 20.0, 40.0, 150.0, 5.0]  # passes, but H_d 150 m > the failed 100
FAIL = [FAILED] * 5
PASS_OTHER = [1.5, 25.0, 45.0, 120.0, 6.0]


def test_failures_share_the_first_front_by_plain_but_not_by_constrained_domination() -> None:
    F = np.array([PASS_HIGH_HD, FAIL, PASS_OTHER])
    assert [f.tolist() for f in ParetoRanking().fronts(F)] == [[0, 1, 2]]
    constrained = ConstrainedRanking(0, FAILED)
    assert constrained.feasible(F).tolist() == [True, False, True]
    assert [f.tolist() for f in constrained.fronts(F)] == [[0, 2], [1]]
    D = constrained_dominance_matrix(F, constrained.feasible(F))
    assert D[0, 1] and D[2, 1] and not D[1].any() and not D[0, 2] and not D[2, 0]


def test_constrained_ranking_keeps_plain_domination_within_each_side() -> None:
    F = np.array([FAIL, PASS_OTHER, FAIL, [1.0, 20.0, 40.0, 110.0, 5.0]])
    # row 3 dominates row 1; the two identical failures share the last front
    assert [f.tolist() for f in ConstrainedRanking(0, FAILED).fronts(F)] == [[3], [1], [0, 2]]


def _always_priority(**readings: object) -> NSGA2:
    settings = make_settings(rp_best=-1.0, failed_value=100.0, **readings)  # n = 0: priority
    return NSGA2(settings, (0.0,) * 3, (1.0,) * 3, drop_like)


@pytest.mark.parametrize("fc_role", ["parents", "survival"])
def test_the_loop_chooses_ps_by_the_configured_survival(fc_role: str) -> None:
    algo = _always_priority(fc_role=fc_role)
    state = algo.step(algo.initialize(5))
    assert state.mode == PRIORITY
    fronts = ParetoRanking().fronts(state.F)
    if fc_role == "parents":
        expected = breeding_half(state.rank, state.crowding, 6)
    else:
        fitness = ComprehensiveFitness((1000.0, 100.0, 10.0), SCORES)
        expected = FitnessSurvival(fitness).select(state.F, fronts, state.rank, state.crowding, 6)
    assert state.ps.tolist() == expected.tolist()


def test_the_loop_ranks_failures_last_with_constrained_domination() -> None:
    algo = _always_priority(failed_dominance="constrained")
    state = algo.initialize(2)
    failed = state.F[:, 0] >= FAILED
    assert failed.any() and (~failed).any()
    assert state.rank[~failed].max() < state.rank[failed].min()


def test_the_default_strategy_is_the_papers_reading() -> None:
    strategy = make_strategy(make_settings())
    assert strategy.ranking == ParetoRanking()
    assert strategy.operators[PRIORITY].survival == RankCrowdingSurvival()
    assert strategy.fitness is not None and strategy.fitness.segments == "range"


def test_settings_reject_unknown_readings() -> None:
    with pytest.raises(ValueError, match="fc_role"):
        make_settings(fc_role="elites")
    with pytest.raises(ValueError, match="failed_value"):
        make_settings(failed_dominance="constrained")
