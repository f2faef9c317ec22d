"""The generation loop: initialise, then step (breed → evaluate → rank) one generation at a time.

A state always holds an evaluated and ranked population, its breeding half Ps, the mode chosen
for breeding the next generation, fc of Ps (NaN when not computed), the random generator's
state and the seconds spent per step. States serialise to JSON-able dicts for checkpoints.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from harness.nsga2.crowding import crowding_per_front
from harness.nsga2.encoding import BinaryEncoding
from harness.nsga2.settings import NSGA2Settings
from harness.nsga2.sorting import ranks_from_fronts
from harness.nsga2.strategies import Strategy, make_strategy

Evaluate = Callable[[np.ndarray, int], np.ndarray]
"""Batch evaluation: decoded genes (n, n_var) and the generation index → objectives (n, n_obj)."""

Callback = Callable[["NSGA2State"], None]
"""Sees each evaluated, ranked generation (e.g. records history, writes a checkpoint)."""

TIMING_KEYS = (
    "evaluation",
    "non_dominated_sort",
    "crowding",
    "comprehensive_fitness",
    "crossover_mutation",
)


def generation_blind(evaluate: Callable[[np.ndarray], np.ndarray]) -> Evaluate:
    """Adapt a plain ``evaluate(X)`` to the generation-aware signature."""
    return lambda X, generation: evaluate(X)


@dataclass
class NSGA2State:
    """One evaluated, ranked generation. `epoch[i]` is the evaluation epoch of F[i]."""

    generation: int
    bits: np.ndarray
    F: np.ndarray
    epoch: np.ndarray
    rank: np.ndarray
    crowding: np.ndarray
    fc: np.ndarray
    ps: np.ndarray
    mode: str
    n_evaluated: int
    rng_state: dict[str, Any]
    timings: dict[str, float] = field(default_factory=dict)


class _Timer:
    def __init__(self, timings: dict[str, float], key: str) -> None:
        self.timings, self.key = timings, key

    def __enter__(self) -> None:
        self.start = time.perf_counter()

    def __exit__(self, *exc: object) -> None:
        self.timings[self.key] = self.timings.get(self.key, 0.0) + time.perf_counter() - self.start


class NSGA2:
    """Binary-encoded NSGA-II with swappable strategy parts.

    `epoch(generation)` tells when objectives computed earlier become stale (e.g. the drop
    problem evaluates only the nominal case in the first fifth): every individual whose stored
    epoch differs from the current one is re-evaluated. Epochs are integers ≥ 0. Default: one
    epoch, elites never re-evaluated.
    """

    def __init__(
        self,
        settings: NSGA2Settings,
        lower: tuple[float, ...],
        upper: tuple[float, ...],
        evaluate: Evaluate,
        epoch: Callable[[int], int] | None = None,
        strategy: Strategy | None = None,
    ) -> None:
        self.settings = settings
        self.encoding = BinaryEncoding(tuple(lower), tuple(upper), settings.bits)
        self.evaluate = evaluate
        self.epoch = epoch or (lambda generation: 0)
        self.strategy = strategy or make_strategy(settings)

    def initialize(self, seed: int) -> NSGA2State:
        """Generation 0: uniformly random bits, evaluated and ranked."""
        rng = np.random.default_rng(seed)
        bits = rng.integers(0, 2, size=(self.settings.pop_size, self.encoding.n_bits))
        n = self.settings.pop_size
        return self._rank(0, bits.astype(np.uint8), None, np.full(n, -1), rng, {})

    def step(self, state: NSGA2State) -> NSGA2State:
        """Breed from `state` (Ps survives, children fill the rest), evaluate, rank."""
        rng = _restore_rng(state.rng_state)
        timings: dict[str, float] = {}
        with _Timer(timings, "crossover_mutation"):
            children = self._breed(rng, state)
        n_children = len(children)
        bits = np.vstack([state.bits[state.ps], children])
        F = np.vstack([state.F[state.ps], np.full((n_children, state.F.shape[1]), np.nan)])
        epoch = np.concatenate([state.epoch[state.ps], np.full(n_children, -1)])
        return self._rank(state.generation + 1, bits, F, epoch, rng, timings)

    def done(self, state: NSGA2State) -> bool:
        """True once `state` is the last generation (n_generations − 1)."""
        return state.generation >= self.settings.n_generations - 1

    def run(self, seed: int, callback: Callback | None = None) -> NSGA2State:
        """All generations from a seed; `callback` sees every state, generation 0 included."""
        state = self.initialize(seed)
        if callback:
            callback(state)
        return self.resume(state, callback)

    def resume(self, state: NSGA2State, callback: Callback | None = None) -> NSGA2State:
        """The driver loop: step from `state` until `done`; `callback` sees each new state
        (a checkpointing callback makes the run resumable from any state it saw)."""
        while not self.done(state):
            state = self.step(state)
            if callback:
                callback(state)
        return state

    def _breed(self, rng: np.random.Generator, state: NSGA2State) -> np.ndarray:
        ops = self.strategy.operators[state.mode]
        ps = state.ps
        n_children = self.settings.pop_size - len(ps)
        n_pairs = -(-n_children // 2)
        pairs = ops.selection.select(rng, state.rank[ps], state.crowding[ps], state.fc[ps], n_pairs)
        a, b = ops.crossover(rng, state.bits[ps[pairs[:, 0]]], state.bits[ps[pairs[:, 1]]])
        children = np.stack([a, b], axis=1).reshape(-1, a.shape[1])[:n_children]
        return ops.mutation(rng, children)

    def _rank(
        self,
        generation: int,
        bits: np.ndarray,
        F: np.ndarray | None,
        epoch: np.ndarray,
        rng: np.random.Generator,
        timings: dict[str, float],
    ) -> NSGA2State:
        current = self.epoch(generation)
        if current < 0:
            raise ValueError("epochs must be >= 0 (−1 marks unevaluated individuals)")
        stale = np.flatnonzero(epoch != current)
        with _Timer(timings, "evaluation"):
            F_new = self._evaluate(bits[stale], generation)
        if F is None:
            F = np.full((len(bits), F_new.shape[1]), np.nan)
        if len(stale):
            F[stale], epoch = F_new, np.where(epoch != current, current, epoch)
        with _Timer(timings, "non_dominated_sort"):
            fronts = self.strategy.ranking.fronts(F)
            rank = ranks_from_fronts(fronts, len(F))
        with _Timer(timings, "crowding"):
            crowding = crowding_per_front(F, fronts)
        mode = self.strategy.policy.choose(F)
        ops = self.strategy.operators[mode]
        fc = np.full(len(F), np.nan)
        ps = ops.survival.select(F, fronts, rank, crowding, len(F) // 2)
        with _Timer(timings, "comprehensive_fitness"):
            if ops.needs_fitness:
                fc[ps] = self.strategy.fitness(F[ps])
        timings.setdefault("crossover_mutation", 0.0)
        return NSGA2State(
            generation,
            bits,
            F,
            epoch,
            rank,
            crowding,
            fc,
            ps,
            mode,
            len(stale),
            rng.bit_generator.state,
            {k: timings[k] for k in TIMING_KEYS},
        )

    def _evaluate(self, bits: np.ndarray, generation: int) -> np.ndarray:
        if not len(bits):
            return np.empty((0, 0))
        F = np.asarray(self.evaluate(self.encoding.decode(bits), generation), dtype=float)
        if F.ndim != 2 or len(F) != len(bits):
            raise ValueError(f"evaluate returned shape {F.shape} for {len(bits)} individuals")
        return F

    def records(self, state: NSGA2State) -> list[dict[str, Any]]:
        """History rows of one generation: one per individual (bits, genes, objectives, rank,
        crowding, fc, mode, Ps position or −1)."""
        X = self.encoding.decode(state.bits)
        ps_position = np.full(len(X), -1)
        ps_position[state.ps] = np.arange(len(state.ps))
        rows = []
        for i in range(len(X)):
            row: dict[str, Any] = {
                "generation": state.generation,
                "individual": i,
                "mode": state.mode,
                "bits": _bit_string(state.bits[i]),
                "ps_position": int(ps_position[i]),
                "rank": int(state.rank[i]),
                "crowding": float(state.crowding[i]),
                "fc": float(state.fc[i]),
            }
            row.update({f"x{j}": float(v) for j, v in enumerate(X[i])})
            row.update({f"f{j}": float(v) for j, v in enumerate(state.F[i])})
            rows.append(row)
        return rows


@dataclass
class HistoryRecorder:
    """Callback collecting per-individual records and per-generation summaries (timings)."""

    algorithm: NSGA2
    records: list[dict[str, Any]] = field(default_factory=list)
    generations: list[dict[str, Any]] = field(default_factory=list)

    def __call__(self, state: NSGA2State) -> None:
        self.records.extend(self.algorithm.records(state))
        self.generations.append(generation_summary(state))


def generation_summary(state: NSGA2State) -> dict[str, Any]:
    """One generation's summary: generation, mode, individuals evaluated, and the seconds of
    each step as `t_<step>` (TIMING_KEYS, the paper's Table 5)."""
    summary: dict[str, Any] = {
        "generation": state.generation,
        "mode": state.mode,
        "n_evaluated": state.n_evaluated,
    }
    summary.update({f"t_{k}": state.timings[k] for k in TIMING_KEYS})
    return summary


def _bit_string(bits: np.ndarray) -> str:
    return "".join("1" if b else "0" for b in bits)


def _parse_bits(rows: list[str]) -> np.ndarray:
    return np.array([[c == "1" for c in row] for row in rows], dtype=np.uint8)


def _restore_rng(state: dict[str, Any]) -> np.random.Generator:
    bit_generator = getattr(np.random, state["bit_generator"])()
    bit_generator.state = state
    return np.random.Generator(bit_generator)


def _floats_out(a: np.ndarray) -> list[Any]:
    """Float array → nested lists; non-finite values as the strings "inf", "-inf", "nan"."""
    if a.ndim > 1:
        return [_floats_out(row) for row in a]
    return [float(v) if np.isfinite(v) else str(float(v)) for v in a]


def _floats_in(data: list[Any]) -> np.ndarray:
    return np.array(data, dtype=object).astype(float)


def state_to_dict(state: NSGA2State) -> dict[str, Any]:
    """JSON-able dict of a state (no pickle); exact round trip with state_from_dict."""
    return {
        "generation": state.generation,
        "mode": state.mode,
        "n_evaluated": state.n_evaluated,
        "bits": [_bit_string(row) for row in state.bits],
        "F": _floats_out(state.F),
        "epoch": state.epoch.tolist(),
        "rank": state.rank.tolist(),
        "crowding": _floats_out(state.crowding),
        "fc": _floats_out(state.fc),
        "ps": state.ps.tolist(),
        "rng_state": state.rng_state,
        "timings": dict(state.timings),
    }


def state_from_dict(d: dict[str, Any]) -> NSGA2State:
    """Inverse of state_to_dict."""
    return NSGA2State(
        generation=int(d["generation"]),
        bits=_parse_bits(d["bits"]),
        F=_floats_in(d["F"]),
        epoch=np.array(d["epoch"], dtype=np.int64),
        rank=np.array(d["rank"], dtype=np.int64),
        crowding=_floats_in(d["crowding"]),
        fc=_floats_in(d["fc"]),
        ps=np.array(d["ps"], dtype=np.int64),
        mode=d["mode"],
        n_evaluated=int(d["n_evaluated"]),
        rng_state=d["rng_state"],
        timings=dict(d["timings"]),
    )
