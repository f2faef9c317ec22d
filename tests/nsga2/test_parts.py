"""Unit tests of each part on its own."""

from __future__ import annotations

import numpy as np
import pytest

from harness.nsga2.crowding import crowding_distance
from harness.nsga2.encoding import BinaryEncoding
from harness.nsga2.fitness import comprehensive_fitness, segment_scores
from harness.nsga2.selection import BinaryTournament, PriorityTournament, breeding_half
from harness.nsga2.sorting import fast_non_dominated_sort, ranks_from_fronts
from harness.nsga2.strategies import NORMAL, PRIORITY, RpAdaptivePolicy
from harness.nsga2.variation import (
    OneBitMutation,
    PerBitMutation,
    SinglePointCrossover,
    UniformCrossover,
)


def test_encoding_round_trip_codes() -> None:
    enc = BinaryEncoding((-2.0, 0.5), (3.0, 0.9), 9)
    codes = np.array([[0, 511], [1, 510], [255, 256], [37, 400]])
    x = enc.lower + codes / 511 * (np.array(enc.upper) - enc.lower)
    bits = enc.encode(x)
    assert bits.shape == (4, 18) and bits.dtype == np.uint8
    np.testing.assert_array_equal(enc.codes(bits), codes)
    np.testing.assert_allclose(enc.decode(bits), x)


def test_encoding_truncates_per_eq13_and_msb_first() -> None:
    enc = BinaryEncoding((0.0,), (1.0,), 3)
    x = np.array([[0.0], [0.99 / 7], [1.0 / 7], [6.99 / 7], [1.0]])
    np.testing.assert_array_equal(enc.codes(enc.encode(x)).ravel(), [0, 0, 1, 6, 7])
    np.testing.assert_array_equal(enc.encode([[6 / 7]]), [[1, 1, 0]])


def test_encoding_decode_error_below_one_step() -> None:
    enc = BinaryEncoding((0.0, -1.0), (10.0, 1.0), 9)
    x = np.random.default_rng(0).uniform(enc.lower, enc.upper, size=(200, 2))
    step = (np.array(enc.upper) - enc.lower) / 511
    err = x - enc.decode(enc.encode(x))
    assert np.all(err >= -1e-12) and np.all(err < step)


def test_sort_hand_example_with_duplicates() -> None:
    F = np.array([[1, 4], [2, 2], [4, 1], [2, 2], [3, 3], [5, 5], [2, 5]], dtype=float)
    fronts = fast_non_dominated_sort(F)
    assert [f.tolist() for f in fronts] == [[0, 1, 2, 3], [4, 6], [5]]
    np.testing.assert_array_equal(ranks_from_fronts(fronts, 7), [0, 0, 0, 0, 1, 2, 1])


def test_crowding_hand_example() -> None:
    F = np.array([[0.0, 4.0], [1.0, 3.0], [3.0, 1.0], [4.0, 0.0]])
    d = crowding_distance(F)
    assert np.isinf(d[[0, 3]]).all()
    np.testing.assert_allclose(d[1:3], [3 / 4 + 3 / 4, 3 / 4 + 3 / 4])


def test_crowding_ties_at_boundary_and_zero_range() -> None:
    # objective 0 ties at its minimum (rows 0, 1); objective 1 has zero range
    F = np.array([[0.0, 5.0], [0.0, 5.0], [1.0, 5.0], [2.0, 5.0]])
    d = crowding_distance(F)
    assert np.isinf(d[0]) and np.isinf(d[3])  # lowest index at min, highest at max
    np.testing.assert_allclose(d[[1, 2]], [1 / 2, 2 / 2])
    assert crowding_distance(np.ones((3, 2))).tolist() == [0.0, 0.0, 0.0]
    assert np.isinf(crowding_distance(np.ones((2, 2)))).all()


def test_breeding_half_ties_go_to_lower_index() -> None:
    rank = np.array([1, 0, 0, 0, 0])
    crowding = np.array([np.inf, 1.0, np.inf, np.inf, 2.0])
    np.testing.assert_array_equal(breeding_half(rank, crowding, 4), [2, 3, 4, 1])


def test_binary_tournament_picks_better_of_two() -> None:
    rank = np.array([0, 0, 1, 2])
    crowding = np.array([np.inf, 0.5, np.inf, np.inf])
    pairs = BinaryTournament().select(np.random.default_rng(3), rank, crowding, rank * 0.0, 500)
    assert pairs.shape == (500, 2)
    assert not np.isin(3, pairs)  # the worst can never win a tournament of two distinct members
    assert np.isin([0, 1, 2], pairs).all()


def test_priority_tournament_of_a_third_takes_the_top_two() -> None:
    fc = np.array([5.0, 9.0, 1.0, 9.0, 7.0, 3.0, 2.0, 8.0, 0.0])
    tour = PriorityTournament(1 / 3)
    assert tour.tournament_size(9) == 3 and tour.tournament_size(20) == 7
    rng = np.random.default_rng(7)
    state = rng.bit_generator.state
    pairs = tour.select(rng, fc * 0, fc * 0, fc, 50)
    rng.bit_generator.state = state
    for pair in pairs:
        drawn = np.sort(rng.choice(9, size=3, replace=False))
        expected = drawn[np.argsort(-fc[drawn], kind="stable")[:2]]
        np.testing.assert_array_equal(pair, expected)
    assert PriorityTournament(1.0).select(rng, fc, fc, fc, 1).tolist() == [[1, 3]]


def test_segment_scores_hand_example() -> None:
    F = np.array([[0.0, 7.0], [3.0, 7.0], [3.1, 7.0], [6.0, 7.0], [9.0, 7.0], [6.1, 7.0]])
    # range 0..9: ≤3 → 3, ≤6 → 2, else 1; constant column → 3
    R = segment_scores(F, (3.0, 2.0, 1.0))
    np.testing.assert_array_equal(R[:, 0], [3, 3, 2, 2, 1, 1])
    np.testing.assert_array_equal(R[:, 1], [3] * 6)
    np.testing.assert_array_equal(segment_scores(F, (9.0, 5.0, 0.0))[:, 0], [9, 9, 5, 5, 0, 0])


def test_comprehensive_fitness_hand_example() -> None:
    F = np.array([[1.0, 10.0, 0.0], [1.5, 20.0, 5.0], [3.0, 40.0, 1.0], [1.0, 40.0, 5.0]])
    # rp 1..3: 1→3, 1.5→3, 3→1; a 10..40: 10→3, 20→3, 40→1; c 0..5: 0→3, 1→3, 5→1
    fc = comprehensive_fitness(F, (1000.0, 100.0, 10.0), (3.0, 2.0, 1.0))
    np.testing.assert_array_equal(fc, [3330, 3310, 1130, 3110])
    with pytest.raises(ValueError):
        comprehensive_fitness(F, (1.0, 2.0), (3.0, 2.0, 1.0))


def test_mode_policy_switches_at_zero_and_above_half() -> None:
    policy = RpAdaptivePolicy(rp_index=1, rp_best=1.0)

    def F_with(n_best: int) -> np.ndarray:
        rp = np.r_[np.ones(n_best), np.full(10 - n_best, 3.0)]
        return np.column_stack([np.zeros(10), rp])

    assert policy.choose(F_with(0)) == PRIORITY
    assert [policy.choose(F_with(n)) for n in range(1, 6)] == [NORMAL] * 5
    assert [policy.choose(F_with(n)) for n in range(6, 11)] == [PRIORITY] * 5


def test_one_bit_mutation_flips_exactly_one_bit_when_it_fires() -> None:
    x = np.zeros((2000, 90), dtype=np.uint8)
    out = OneBitMutation(0.3)(np.random.default_rng(1), x)
    flips = out.sum(axis=1)
    assert set(np.unique(flips)) == {0, 1}
    assert 0.25 < flips.mean() < 0.35
    assert OneBitMutation(1.0)(np.random.default_rng(2), x).sum(axis=1).tolist() == [1] * 2000


def test_per_bit_mutation_rate() -> None:
    out = PerBitMutation(0.1)(np.random.default_rng(1), np.ones((200, 100), dtype=np.uint8))
    assert 0.08 < 1 - out.mean() < 0.12 and out.dtype == np.uint8


def test_single_point_crossover_swaps_one_tail() -> None:
    a, b = np.zeros((300, 20), dtype=np.uint8), np.ones((300, 20), dtype=np.uint8)
    ca, cb = SinglePointCrossover(1.0)(np.random.default_rng(0), a, b)
    np.testing.assert_array_equal(ca + cb, 1)
    assert np.all(np.diff(ca.astype(int), axis=1) >= 0)  # 0…0 1…1: one cut
    assert np.all((ca[:, 0] == 0) & (ca[:, -1] == 1))  # cut in 1..n_bits−1
    same_a, _ = SinglePointCrossover(0.0)(np.random.default_rng(0), a, b)
    np.testing.assert_array_equal(same_a, a)


def test_uniform_crossover_complementary_children() -> None:
    a, b = np.zeros((100, 50), dtype=np.uint8), np.ones((100, 50), dtype=np.uint8)
    ca, cb = UniformCrossover(1.0)(np.random.default_rng(0), a, b)
    np.testing.assert_array_equal(ca + cb, 1)
    assert 0.45 < ca.mean() < 0.55
