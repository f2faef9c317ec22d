"""Crossover and mutation on bit strings (uint8 0/1 arrays of shape (n, n_bits)).

Every operator draws the same random numbers whether or not it fires, so the random stream
does not depend on the outcome.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def _check_prob(p: float) -> None:
    if not 0 <= p <= 1:
        raise ValueError(f"probability {p} outside [0, 1]")


@dataclass(frozen=True)
class _Crossover:
    """A pairwise crossover: with probability `prob` per pair the bits its `_swapped` mask marks
    change parent; otherwise the children copy the parents. The firing draws come first, then
    the mask's (the same stream whether or not a pair fires)."""

    prob: float

    def __post_init__(self) -> None:
        _check_prob(self.prob)

    def __call__(
        self, rng: np.random.Generator, a: np.ndarray, b: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        n, n_bits = a.shape
        fires = rng.random(n) < self.prob
        swap = fires[:, None] & self._swapped(rng, n, n_bits)
        return np.where(swap, b, a), np.where(swap, a, b)

    def _swapped(self, rng: np.random.Generator, n: int, n_bits: int) -> np.ndarray:
        raise NotImplementedError


@dataclass(frozen=True)
class SinglePointCrossover(_Crossover):
    """With probability `prob` per pair, cut both strings at one point c drawn uniformly from
    1..n_bits−1 and swap the tails (bits c..end); otherwise the children copy the parents."""

    def _swapped(self, rng: np.random.Generator, n: int, n_bits: int) -> np.ndarray:
        cut = rng.integers(1, n_bits, size=n)
        return np.arange(n_bits)[None, :] >= cut[:, None]


@dataclass(frozen=True)
class UniformCrossover(_Crossover):
    """With probability `prob` per pair, swap each bit between the parents with probability ½."""

    def _swapped(self, rng: np.random.Generator, n: int, n_bits: int) -> np.ndarray:
        return rng.random((n, n_bits)) < 0.5


@dataclass(frozen=True)
class OneBitMutation:
    """Per-chromosome mutation (paper-faithful): with probability `prob` a chromosome mutates,
    and then exactly one bit, drawn uniformly, is flipped."""

    prob: float

    def __post_init__(self) -> None:
        _check_prob(self.prob)

    def __call__(self, rng: np.random.Generator, x: np.ndarray) -> np.ndarray:
        n, n_bits = x.shape
        fires = rng.random(n) < self.prob
        where = rng.integers(0, n_bits, size=n)
        out = x.copy()
        rows = np.flatnonzero(fires)
        out[rows, where[rows]] ^= 1
        return out


@dataclass(frozen=True)
class PerBitMutation:
    """Alternative: flip every bit independently with probability `prob`."""

    prob: float

    def __post_init__(self) -> None:
        _check_prob(self.prob)

    def __call__(self, rng: np.random.Generator, x: np.ndarray) -> np.ndarray:
        flip = rng.random(x.shape) < self.prob
        return np.where(flip, 1 - x, x).astype(x.dtype)
