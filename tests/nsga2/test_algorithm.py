"""The loop: elitism, modes, determinism, checkpoint/resume, history, epochs."""

from __future__ import annotations

import json

import numpy as np
import pytest

from harness.nsga2 import (
    NSGA2,
    TIMING_KEYS,
    HistoryRecorder,
    NSGA2State,
    generation_blind,
    state_from_dict,
    state_to_dict,
)
from harness.nsga2.settings import NSGA2Settings

from .helpers import drop_like, make_settings, zdt1

BOUNDS = ((0.0,) * 3, (1.0,) * 3)


def _algo(settings: NSGA2Settings) -> NSGA2:
    return NSGA2(settings, *BOUNDS, drop_like, epoch=lambda g: int(g >= 3))


def _assert_same(a: NSGA2State, b: NSGA2State) -> None:
    da, db = state_to_dict(a), state_to_dict(b)
    da.pop("timings"), db.pop("timings")
    assert da == db


def test_elitism_keeps_ps_and_children_fill_the_rest(settings: NSGA2Settings) -> None:
    algo = _algo(settings)
    state = algo.initialize(seed=1)
    nxt = algo.step(state)
    half = settings.pop_size // 2
    np.testing.assert_array_equal(nxt.bits[:half], state.bits[state.ps])
    np.testing.assert_array_equal(nxt.F[:half], state.F[state.ps])
    assert nxt.n_evaluated == settings.pop_size - half and len(nxt.bits) == settings.pop_size


def test_stale_epoch_re_evaluates_elites(settings: NSGA2Settings) -> None:
    calls: list[tuple[int, int]] = []

    def evaluate(X: np.ndarray, generation: int) -> np.ndarray:
        calls.append((generation, len(X)))
        return drop_like(X, generation)

    NSGA2(settings, *BOUNDS, evaluate, epoch=lambda g: int(g >= 3)).run(seed=2)
    assert calls == [(0, 12), (1, 6), (2, 6), (3, 12), (4, 6), (5, 6), (6, 6), (7, 6)]


def test_mode_recorded_and_fc_only_in_priority_mode(settings: NSGA2Settings) -> None:
    algo = _algo(settings)
    history = HistoryRecorder(algo)
    algo.run(seed=3, callback=history)
    modes = {g["mode"] for g in history.generations}
    assert modes <= {"normal", "priority"} and len(history.generations) == 8
    for row in history.records:
        computed = np.isfinite(row["fc"])
        assert computed == (row["mode"] == "priority" and row["ps_position"] >= 0)


def test_strategy_b_uses_both_modes_over_seeds() -> None:
    s = make_settings(n_generations=12)
    modes = set()
    for seed in range(6):
        h = HistoryRecorder(_algo(s))
        _algo(s).run(seed, callback=h)
        modes |= {g["mode"] for g in h.generations}
    assert modes == {"normal", "priority"}


def test_strategy_a_is_always_normal() -> None:
    s = make_settings(strategy="A")
    h = HistoryRecorder(_algo(s))
    _algo(s).run(seed=0, callback=h)
    assert {g["mode"] for g in h.generations} == {"normal"}
    assert all(np.isnan(r["fc"]) for r in h.records)


def test_same_seed_same_history(settings: NSGA2Settings) -> None:
    runs = []
    for _ in range(2):
        states: list[NSGA2State] = []
        _algo(settings).run(seed=5, callback=states.append)
        runs.append(states)
    for a, b in zip(*runs, strict=True):
        _assert_same(a, b)


@pytest.mark.parametrize("k", [0, 3, 6])
def test_resume_from_json_equals_uninterrupted(settings: NSGA2Settings, k: int) -> None:
    states: list[NSGA2State] = []
    final = _algo(settings).run(seed=11, callback=states.append)
    checkpoint = json.loads(json.dumps(state_to_dict(states[k]), allow_nan=False))
    resumed_states: list[NSGA2State] = []
    resumed = _algo(settings).resume(state_from_dict(checkpoint), resumed_states.append)
    _assert_same(resumed, final)
    for a, b in zip(resumed_states, states[k + 1 :], strict=True):
        _assert_same(a, b)


def test_history_records_and_timings(settings: NSGA2Settings) -> None:
    algo = _algo(settings)
    h = HistoryRecorder(algo)
    algo.run(seed=4, callback=h)
    assert len(h.records) == settings.pop_size * settings.n_generations
    row = h.records[0]
    assert {
        "generation",
        "individual",
        "mode",
        "bits",
        "rank",
        "crowding",
        "fc",
        "ps_position",
        "x0",
        "x2",
        "f0",
        "f2",
    } <= row.keys()
    assert len(row["bits"]) == 3 * settings.bits
    for g in h.generations:
        assert all(g[f"t_{k}"] >= 0 for k in TIMING_KEYS)


def test_generation_blind_problem_runs() -> None:
    s = make_settings(strategy="A", pop_size=20, n_generations=5, bits=9)
    state = NSGA2(s, (0.0,) * 30, (1.0,) * 30, generation_blind(zdt1)).run(seed=0)
    assert state.generation == 4 and state.F.shape == (20, 2)


def test_settings_validation() -> None:
    with pytest.raises(ValueError):
        make_settings(pop_size=13)
    with pytest.raises(ValueError):
        make_settings(importance=None)
    s = NSGA2Settings.from_mapping(
        {
            "pop_size": 40,
            "n_generations": 90,
            "bits": 9,
            "strategy": "B",
            "normal": {"crossover_prob": 0.5, "mutation_prob": 0.03},
            "priority": {"crossover_prob": 0.8, "mutation_prob": 0.3},
            "importance": [1000, 100, 10, 1, 100],
            "segment_scores": [3, 2, 1],
            "tournament_fraction": 1 / 3,
            "rp_best": 1.0,
            "crossover": "single_point",
            "mutation": "one_bit",
        }
    )
    assert s.priority is not None and s.priority.mutation_prob == 0.3
    assert s.importance == (1000.0, 100.0, 10.0, 1.0, 100.0)
