"""The least-squares fit and its uncertainty on a linear model with a closed-form answer."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from harness.calibration.fit import bandwidth, calibrate, fit, uncertainty
from harness.calibration.spec import FactorSpec
from harness.config.study import load_study

SETTINGS = dataclasses.replace(load_study().calibration, fd_step=0.001, max_evaluations=50)


class Linear:
    """Residuals (a·u(t) + b·v(t) − y) / σ of a model linear in two factors a, b (a factor a
    point leaves out keeps its own value 1, as the aircraft's do)."""

    lags = 0
    known_sd = False
    nuisance_names: tuple[str, ...] = ()
    nuisance_sd: tuple[float, ...] = ()
    warm_rounds = True

    def __init__(self, u: np.ndarray, v: np.ndarray, y: np.ndarray, sd: float) -> None:
        self.u, self.v, self.y, self.sd = u, v, y, sd

    def residuals(self, points):
        values = [{"lift": 1.0, "drag": 1.0, **dict(p)} for p in points]
        return [(f["lift"] * self.u + f["drag"] * self.v - self.y) / self.sd for f in values]

    def series(self, mask):
        return []

    def nuisance(self, point):
        return np.zeros((len(self.y), 0))

    centre = np.zeros(0)

    def recentre(self, values):
        raise AssertionError("no nuisance parameters to recentre")


class WithOffset(Linear):
    """The linear model whose data also carry an unknown offset c (a nuisance parameter, as a
    log's initial state): the residual's sensitivity to it is 1/σ everywhere."""

    nuisance_names = ("offset",)
    nuisance_sd = (1e6,)  # no prior to speak of: the ordinary least squares in (a, b, c)
    centre = np.zeros(1)  # the offset the residuals are taken at (`recentre`)

    def residuals(self, points):
        return [r + self.centre[0] / self.sd for r in super().residuals(points)]

    def nuisance(self, point):
        return np.full((len(self.y), 1), 1.0 / self.sd)

    def recentre(self, values):
        self.centre = np.asarray(values, float)


SPEC = FactorSpec(("lift", "drag"), (0.5, 0.5), (2.0, 2.0), (1.0, 1.0))


def _problem(v: np.ndarray, seed: int = 0, sd: float = 0.05) -> Linear:
    t = np.linspace(0.0, 10.0, 400)
    u = np.sin(t)
    y = 1.3 * u + 0.8 * v + np.random.default_rng(seed).normal(0.0, sd, len(t))
    return Linear(u, v, y, sd)


def test_the_fit_is_ordinary_least_squares_and_its_interval_the_textbook_one() -> None:
    """A linear model: the optimum and the standard deviations are those of the normal
    equations, x = (AᵀA)⁻¹Aᵀy and sd² = s² diag((AᵀA)⁻¹)."""
    p = _problem(np.cos(np.linspace(0.0, 10.0, 400)))
    result = fit(p, SPEC, SETTINGS)
    unc = uncertainty(result, SETTINGS)
    A = np.column_stack([p.u, p.v]) / p.sd
    x, *_ = np.linalg.lstsq(A, p.y / p.sd, rcond=None)
    r = A @ x - p.y / p.sd
    s2 = r @ r / (len(r) - 2)
    sd = np.sqrt(s2 * np.diag(np.linalg.inv(A.T @ A)))
    assert result.converged
    assert result.x == pytest.approx(x, abs=1e-6)
    assert unc.sd == pytest.approx(sd, rel=1e-3)
    assert all(unc.identifiable)


def test_the_95_percent_intervals_cover_the_truth_about_95_times_in_100() -> None:
    """Coverage over 100 noise seeds: between 88 and 100 of the lift intervals hold 1.3 (a
    binomial(100, 0.95) lies there with probability > 0.99)."""
    v = np.cos(np.linspace(0.0, 10.0, 400))
    covered = 0
    for seed in range(100):
        result = fit(_problem(v, seed), SPEC, SETTINGS)
        lo, hi = uncertainty(result, SETTINGS).ci95[0]
        covered += lo <= 1.3 <= hi
    assert 88 <= covered <= 100


def test_a_factor_without_effect_is_not_identifiable_and_is_dropped() -> None:
    p = _problem(np.zeros(400))
    cal = calibrate(p, SPEC, SETTINGS)
    first = cal.rounds[0][1]
    assert first.identifiable == [True, False]
    assert "do not constrain" in first.why[1]
    assert list(cal.dropped) == ["drag"] and cal.final[0].spec.names == ("lift",)
    assert cal.final[0].x[0] == pytest.approx(1.3, abs=0.02)


def test_two_factors_with_the_same_effect_are_reported_by_their_correlation() -> None:
    """v nearly proportional to u: the correlation of the estimates is close to -1."""
    t = np.linspace(0.0, 10.0, 400)
    p = _problem(np.sin(t) + 0.01 * np.cos(t))
    unc = uncertainty(fit(p, SPEC, SETTINGS), SETTINGS)
    assert unc.correlation[0, 1] < -0.95
    assert unc.identifiable == [False, False]


def test_a_factor_the_data_push_past_its_bound_is_kept_there_and_said_so() -> None:
    """The truth of lift is 2.6, beyond its upper bound 2: the fit stops on the bound, gives
    no interval for it, keeps it (not dropped) and still fits drag."""
    t = np.linspace(0.0, 10.0, 400)
    u, v = np.sin(t), np.cos(t)
    y = 2.6 * u + 0.8 * v + np.random.default_rng(1).normal(0.0, 0.05, len(t))
    cal = calibrate(Linear(u, v, y, 0.05), SPEC, SETTINGS)
    fitted, unc = cal.final
    assert fitted.x[0] == pytest.approx(2.0) and unc.bound == [True, False]
    assert "upper bound 2" in unc.why[0] and not cal.dropped
    assert unc.identifiable[1] and fitted.x[1] == pytest.approx(0.8, abs=0.02)


def test_a_nuisance_parameter_is_fitted_with_the_factors_and_costs_its_information() -> None:
    """Data with an unknown offset c = 0.4: the fit with c as a nuisance parameter finds the
    factors and c of the ordinary least squares in (a, b, c), and the factors' sd are those of
    that joint fit (its inverse normal matrix's a, b block), wider than with c known; the fit
    that ignores c is biased by many sd."""
    t = np.linspace(0.0, 10.0, 400)
    u, v = np.sin(t), 1.0 + 0.5 * np.cos(0.5 * t)  # v has a mean: partly confounded with c
    y = 1.3 * u + 0.8 * v + 0.4 + np.random.default_rng(4).normal(0.0, 0.05, len(t))
    result = fit(WithOffset(u, v, y, 0.05), SPEC, SETTINGS)
    unc = uncertainty(result, SETTINGS)
    A = np.column_stack([u, v, np.ones_like(t)]) / 0.05
    x, *_ = np.linalg.lstsq(A, y / 0.05, rcond=None)
    r = A @ x - y / 0.05
    cov = (r @ r / (len(r) - 3)) * np.linalg.inv(A.T @ A)
    assert result.x == pytest.approx(x[:2], abs=1e-6)
    assert result.nuisance["offset"] == pytest.approx(x[2], abs=1e-6)
    assert result.nuisance_rows == 1
    assert unc.sd == pytest.approx(np.sqrt(np.diag(cov)[:2]), rel=1e-3)
    known = uncertainty(fit(Linear(u, v, y - 0.4, 0.05), SPEC, SETTINGS), SETTINGS)
    assert known.sd[1] < 0.5 * unc.sd[1]
    ignored = fit(Linear(u, v, y, 0.05), SPEC, SETTINGS)
    assert abs(ignored.x[1] - 0.8) > 5 * unc.sd[1]


def test_the_newey_west_window_follows_the_residuals_autocorrelation() -> None:
    """Andrews' rule under an AR(1): white residuals get almost no lags, an AR(1) with ρ 0.9
    over 2000 samples 1.1447 (α T)^(1/3) with α = 4ρ²/((1 − ρ)²(1 + ρ)²), about 65 (its
    estimated ρ moves it a little), never more than the study's most."""
    rng = np.random.default_rng(0)
    white = rng.normal(size=2000)
    drift = np.zeros(2000)
    for k in range(1, 2000):
        drift[k] = 0.9 * drift[k - 1] + white[k]
    assert bandwidth(white, 200) <= 3
    assert 55 <= bandwidth(drift, 200) <= 75
    assert bandwidth(drift, 10) == 10
    assert bandwidth(drift, 0) == 0
