"""Cross-checks against pymoo 0.6.2: sorting, crowding, and Strategy A's hypervolume.

The HV comparison uses operator-for-operator equivalents (uniform crossover ↔ UX, per-bit
mutation ↔ BitflipMutation(prob=1, prob_var=p)) and the same generation structure and budget:
the paper's scheme keeps Ps (N/2) and breeds N/2 children, i.e. a (N/2 + N/2) survival, so pymoo
runs pop_size = n_offsprings = N/2 without duplicate elimination (same 100 generations, ~2000
evaluations). docs/nsga2.md ("Comparison with pymoo") gives the figures, including pymoo's
default (N + N) survival, which the paper's scheme trails by design.
"""

from __future__ import annotations

import numpy as np
import pytest
from pymoo.algorithms.moo.nsga2 import NSGA2 as PymooNSGA2
from pymoo.core.problem import Problem
from pymoo.indicators.hv import HV
from pymoo.operators.crossover.ux import UX
from pymoo.operators.mutation.bitflip import BitflipMutation
from pymoo.operators.sampling.rnd import BinaryRandomSampling
from pymoo.operators.survival.rank_and_crowding.metrics import (
    get_crowding_function,
)
from pymoo.optimize import minimize
from pymoo.problems import get_problem
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

from harness.nsga2 import NSGA2, BinaryEncoding, ModeSettings, generation_blind
from harness.nsga2.crowding import crowding_distance
from harness.nsga2.sorting import fast_non_dominated_sort

from .helpers import make_settings

SEEDS = range(20)
POP = 40


def _objective_sets() -> list[np.ndarray]:
    rng = np.random.default_rng(123)
    sets = []
    for n, m, levels in [(30, 2, 6), (60, 3, 4), (80, 5, 3), (40, 2, 0), (50, 5, 0)]:
        F = rng.integers(0, levels, size=(n, m)).astype(float) if levels else rng.random((n, m))
        F[n // 2 : n // 2 + 5] = F[:5]  # exact duplicates
        sets.append(F)
    return sets


@pytest.mark.parametrize("F", _objective_sets())
def test_fronts_match_pymoo(F: np.ndarray) -> None:
    ours = fast_non_dominated_sort(F)
    theirs = NonDominatedSorting().do(F)
    assert [f.tolist() for f in ours] == [sorted(f.tolist()) for f in theirs]


@pytest.mark.parametrize("F", _objective_sets())
def test_crowding_matches_pymoo(F: np.ndarray) -> None:
    crowding = get_crowding_function("cd")
    for front in fast_non_dominated_sort(F):
        ours = crowding_distance(F[front])
        theirs = crowding.do(F[front])
        # pymoo divides by n_obj; infinities (incl. which tied row gets them) must coincide
        np.testing.assert_array_equal(np.isinf(ours), np.isinf(theirs))
        finite = np.isfinite(ours)
        np.testing.assert_allclose(ours[finite] / F.shape[1], theirs[finite], rtol=1e-12)


class _Binary(Problem):
    def __init__(self, inner: Problem, enc: BinaryEncoding) -> None:
        super().__init__(n_var=enc.n_bits, n_obj=inner.n_obj, xl=0, xu=1, vtype=bool)
        self.inner, self.enc = inner, enc

    def _evaluate(self, x: np.ndarray, out: dict, *args: object, **kwargs: object) -> None:
        out["F"] = self.inner.evaluate(self.enc.decode(x.astype(np.uint8)))


def _hv_pair(inner: Problem, seed: int) -> tuple[float, float]:
    enc = BinaryEncoding((0.0,) * inner.n_var, (1.0,) * inner.n_var, 9)
    p_bit = 1 / enc.n_bits
    s = make_settings(
        strategy="A",
        pop_size=POP,
        n_generations=100,
        bits=9,
        normal=ModeSettings(0.9, p_bit),
        crossover="uniform",
        mutation="per_bit",
    )
    hv = HV(ref_point=np.full(inner.n_obj, 1.1))
    state = NSGA2(s, enc.lower, enc.upper, generation_blind(inner.evaluate)).run(seed)
    algorithm = PymooNSGA2(
        pop_size=POP // 2,
        n_offsprings=POP // 2,
        sampling=BinaryRandomSampling(),
        crossover=UX(prob=0.9),
        mutation=BitflipMutation(prob=1.0, prob_var=p_bit),
        eliminate_duplicates=False,
    )
    res = minimize(_Binary(inner, enc), algorithm, ("n_gen", 100), seed=seed)
    return hv(state.F[state.rank == 0]), hv(res.F)


@pytest.mark.parametrize(
    "inner", [get_problem("zdt1"), get_problem("dtlz2", n_var=12, n_obj=3)], ids=["zdt1", "dtlz2"]
)
@pytest.mark.slow
def test_strategy_a_hypervolume_within_5_percent_of_pymoo(inner: Problem) -> None:
    ours, theirs = np.array([_hv_pair(inner, seed) for seed in SEEDS]).T
    print(
        f"{inner.name()}: ours {ours.mean():.3f}±{ours.std():.3f}, "
        f"pymoo {theirs.mean():.3f}±{theirs.std():.3f}"
    )
    assert ours.mean() >= 0.95 * theirs.mean()
