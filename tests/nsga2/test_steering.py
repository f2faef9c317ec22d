"""The importance vector steers — in the `survival` reading of §3.5, not in `parents`.

DTLZ2 (pymoo's implementation, 3 objectives, 12 variables) with Strategy B held in the priority
mode (rp_best is never reached, so n = 0) and the paper's priority operators (single-point 0.8,
one-bit 0.3). Raising f1's importance from 10 to 100 (others 10) must lower the mean f1 of the
final Ps by more than the seed-to-seed sd over 20 seeds when fc also chooses the survivors. When
fc only ranks the tournament's parents, Ps is chosen by (rank, crowding) and the effect stays
inside the scatter. Measured (pop 20, 12 generations, seeds 0-19, range thirds): survival
0.377 ± 0.222 → 0.064 ± 0.090; parents 0.607 ± 0.160 → 0.560 ± 0.129. With rank thirds:
survival 0.315 ± 0.336 → 0.077 ± 0.084 (the control scatters more than the drop: not asserted),
parents 0.623 ± 0.140 → 0.572 ± 0.110.
"""

from __future__ import annotations

import numpy as np
import pytest
from pymoo.problems import get_problem

from harness.nsga2 import NSGA2, ModeSettings, generation_blind
from tests.nsga2.helpers import make_settings

N_VAR, N_OBJ, SEEDS = 12, 3, range(20)
DTLZ2 = get_problem("dtlz2", n_var=N_VAR, n_obj=N_OBJ)


def final_ps_mean(importance: tuple[float, ...], fc_role: str, seed: int) -> np.ndarray:
    settings = make_settings(
        pop_size=20, n_generations=12, bits=9, rp_best=-1.0, importance=importance,
        tournament_fraction=1 / 3, fc_role=fc_role, segments="range",
        normal=ModeSettings(0.5, 0.03), priority=ModeSettings(0.8, 0.3),
    )  # fmt: skip
    algo = NSGA2(settings, (0.0,) * N_VAR, (1.0,) * N_VAR, generation_blind(DTLZ2.evaluate))
    state = algo.run(seed)
    return state.F[state.ps].mean(axis=0)


def f1_drop(fc_role: str) -> tuple[float, float]:
    """Mean f1 of the final Ps, equal importance minus f1 first; and the larger seed sd."""
    equal = np.array([final_ps_mean((10.0, 10.0, 10.0), fc_role, s)[0] for s in SEEDS])
    raised = np.array([final_ps_mean((100.0, 10.0, 10.0), fc_role, s)[0] for s in SEEDS])
    return equal.mean() - raised.mean(), max(equal.std(ddof=1), raised.std(ddof=1))


@pytest.mark.parametrize(("fc_role", "steers"), [("survival", True), ("parents", False)])
def test_raising_an_importance_lowers_that_objective_only_when_fc_chooses_survivors(
    fc_role: str, steers: bool
) -> None:
    drop, sd = f1_drop(fc_role)
    assert bool(drop > sd) is steers, f"{fc_role}: drop {drop:.3f}, seed sd {sd:.3f}"
