"""Helpers for the NSGA-II tests: test-only settings (not the study's) and toy problems."""

from __future__ import annotations

import numpy as np

from harness.nsga2 import ModeSettings, NSGA2Settings


def zdt1(X: np.ndarray) -> np.ndarray:
    f1 = X[:, 0]
    g = 1 + 9 * X[:, 1:].mean(axis=1)
    return np.column_stack([f1, g * (1 - np.sqrt(f1 / g))])


def make_settings(**overrides: object) -> NSGA2Settings:
    base: dict[str, object] = {
        "pop_size": 12,
        "n_generations": 8,
        "bits": 6,
        "strategy": "B",
        "normal": ModeSettings(0.6, 0.2),
        "priority": ModeSettings(0.9, 0.4),
        "importance": (1000.0, 100.0, 10.0),
        "segment_scores": (3.0, 2.0, 1.0),
        "tournament_fraction": 0.34,
        "rp_best": 1.0,
        "crossover": "single_point",
        "mutation": "one_bit",
    }
    base.update(overrides)
    return NSGA2Settings(**base)  # type: ignore[arg-type]


def drop_like(X: np.ndarray, generation: int) -> np.ndarray:
    """Three objectives, the first rp-like in {1, 1.5, 3, 100}; nominal only before gen 3."""
    rp_levels = np.array([1.0, 1.5, 3.0, 100.0])
    level = (X[:, 0] * 3.999).astype(int) if generation >= 3 else np.where(X[:, 0] < 0.5, 0, 3)
    return np.column_stack([rp_levels[level], X[:, 1] ** 2, (1 - X[:, 1]) ** 2 + X[:, 2]])
