"""The bounded least-squares fit of calibration factors and its uncertainty.

`fit` minimises the sum of squared weighted residuals of an `Evaluator` (a log's time series,
harness/calibration/series.py, or published metrics, harness/calibration/targets.py) over the
factors of a `FactorSpec` with scipy's trust-region reflective least squares within the bounds.
The Jacobian is forward differences, all its points flown in one batch (in parallel through the
farm, cached: the same answer with any worker count). `uncertainty` gives the 95 % intervals from
the Jacobian at the optimum and the residual variance, cov = s² (JᵀJ)⁻¹ with s² = Σr² / (m − n),
and the correlation matrix; a factor whose interval is wider than the study's `max_ci_fraction`
of its bounds, or whose correlation with another exceeds `max_correlation`, is not identifiable.
`calibrate` drops the least identifiable factor and refits until every one left is identifiable.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from scipy.optimize import least_squares

from harness.calibration.spec import FactorSpec
from harness.config.study import CalibrationConfig

Z95 = 1.959963984540054  # two-sided 95 % quantile of the normal distribution
SINGULAR = 1e-10  # relative singular value of J below which a direction is unconstrained


class Evaluator(Protocol):
    """Weighted residuals of factor points: one vector per point (every residual, in a fixed
    order; `fit` selects with a mask), flown as one batch; `series(mask)` the indices, into the
    masked residuals, of each time series in time order (none for independent residuals),
    `lags` the autocorrelation lags the covariance counts and `known_sd` whether the weights
    are stated uncertainties (`uncertainty`)."""

    lags: int
    known_sd: bool

    def residuals(self, points: Sequence[tuple[tuple[str, float], ...]]) -> list[np.ndarray]: ...

    def series(self, mask: np.ndarray) -> list[np.ndarray]: ...


@dataclass
class FitResult:
    """One least-squares fit: the factors at the optimum, the weighted residuals there and at
    the start, the Jacobian there, whether scipy converged and its message, the evaluations."""

    spec: FactorSpec
    x: np.ndarray
    residual: np.ndarray
    residual_start: np.ndarray
    jacobian: np.ndarray
    converged: bool
    message: str
    evaluations: int

    @property
    def cost(self) -> float:
        """Half the sum of squared weighted residuals at the optimum (scipy's cost)."""
        return 0.5 * float(self.residual @ self.residual)

    @property
    def cost_start(self) -> float:
        return 0.5 * float(self.residual_start @ self.residual_start)


@dataclass
class Uncertainty:
    """Standard deviations, 95 % intervals (clipped to nothing: the interval may leave the
    bounds), correlation matrix, and per factor whether it is identifiable and why not."""

    sd: np.ndarray
    ci95: np.ndarray  # (n, 2)
    correlation: np.ndarray  # (n, n); NaN where a factor is unconstrained
    residual_variance: float
    identifiable: list[bool] = field(default_factory=list)
    why: list[str] = field(default_factory=list)
    bound: list[bool] = field(default_factory=list)  # the factor sits on a bound


class _Batch:
    """fun and jac of scipy's least squares on an evaluator, every point flown once."""

    def __init__(self, evaluator: Evaluator, spec: FactorSpec, mask: np.ndarray, step: float):
        self.evaluator, self.spec, self.mask = evaluator, spec, mask
        self.steps = step * spec.width
        self.evaluations = 0

    def run(self, points: list[np.ndarray]) -> list[np.ndarray]:
        self.evaluations += len(points)
        pairs = [self.spec.pairs(p) for p in points]
        return [r[self.mask] for r in self.evaluator.residuals(pairs)]

    def fun(self, x: np.ndarray) -> np.ndarray:
        return self.run([x])[0]

    def jac(self, x: np.ndarray) -> np.ndarray:
        """Forward differences (backward at the upper bound), the n + 1 points in one batch."""
        hi = np.asarray(self.spec.hi)
        h = np.where(x + self.steps <= hi, self.steps, -self.steps)
        points = [x] + [x + h[i] * np.eye(len(x))[i] for i in range(len(x))]
        r0, *shifted = self.run(points)
        return np.column_stack([(r - r0) / h[i] for i, r in enumerate(shifted)])


def fit(
    evaluator: Evaluator,
    spec: FactorSpec,
    settings: CalibrationConfig,
    mask: np.ndarray | None = None,
    n_residuals: int | None = None,
) -> FitResult:
    """Fit the factors of `spec` to the residuals `mask` selects (all when None)."""
    x0 = np.asarray(spec.start, float)
    if mask is None:
        mask = np.ones(n_residuals or len(evaluator.residuals([spec.pairs(x0)])[0]), bool)
    batch = _Batch(evaluator, spec, mask, settings.fd_step)
    r_start = batch.fun(x0)
    sol = least_squares(
        batch.fun,
        x0,
        jac=batch.jac,
        bounds=(spec.lo, spec.hi),
        x_scale=spec.width,
        method="trf",
        max_nfev=settings.max_evaluations,
    )
    converged = sol.status > 0
    jac = batch.jac(sol.x)
    return FitResult(
        spec, sol.x, batch.fun(sol.x), r_start, jac, converged, str(sol.message), batch.evaluations
    )


def hac_middle(J: np.ndarray, r: np.ndarray, series: Sequence[np.ndarray], lags: int) -> np.ndarray:
    """The middle matrix of the Newey-West covariance, Σ over each time series of
    Σ_τ w_τ (Γ_τ + Γ_τᵀ), Γ_τ = Σ_k r_k r_(k+τ) J_kᵀ J_(k+τ), Bartlett weights w_τ = 1 − τ/(L+1)
    (w_0 counted once): residuals that are correlated in time (a model error that drifts) carry
    less information than as many independent ones."""
    n = J.shape[1]
    middle = np.zeros((n, n))
    for idx in series:
        g = J[idx] * r[idx, None]  # the score of each sample
        middle += g.T @ g
        for tau in range(1, min(lags, len(idx) - 1) + 1):
            gamma = g[:-tau].T @ g[tau:]
            middle += (1.0 - tau / (lags + 1.0)) * (gamma + gamma.T)
    return middle


def at_bound(result: FitResult) -> np.ndarray:
    """Which factors of a fit sit on a bound (within 1e-3 of the bounds' width): the data push
    them past their plausible range, and no interval describes them."""
    x, lo, hi = result.x, np.asarray(result.spec.lo), np.asarray(result.spec.hi)
    tol = 1e-3 * result.spec.width  # trust-region steps stay just inside a bound
    return (x - lo <= tol) | (hi - x <= tol)


def uncertainty(
    result: FitResult,
    settings: CalibrationConfig,
    series: Sequence[np.ndarray] = (),
    lags: int = 0,
    known_sd: bool = False,
) -> Uncertainty:
    """The 95 % intervals and correlations at the optimum (module docstring) and each factor's
    identifiability verdict; a factor on a bound (`at_bound`) has none, the others' are those of
    the fit with it held there. With `series` (the residual indices of each time series, in time
    order) and `lags` > 0, the covariance is Newey-West's (`hac_middle`) instead of s² (JᵀJ)⁻¹:
    (JᵀJ)⁻¹ M (JᵀJ)⁻¹ m / (m − n). With `known_sd` (residuals already divided by their stated
    tolerances: published targets), cov = (JᵀJ)⁻¹: a misfit is reported as such, not spread
    into the intervals."""
    bound = at_bound(result)
    free = np.flatnonzero(~bound)
    J, r = result.jacobian[:, free], result.residual
    m, n = J.shape
    dof = max(m - n, 1)
    s2 = 1.0 if known_sd else float(r @ r) / dof
    cov = np.full((len(bound), len(bound)), np.nan)
    unconstrained = np.zeros(len(bound), bool)
    if n:
        _, sv, vt = np.linalg.svd(J, full_matrices=False)
        ok = sv > SINGULAR * (sv.max() if sv.size and sv.max() > 0 else 1.0)
        inv = (vt[ok].T / sv[ok] ** 2) @ vt[ok]
        sub = inv * s2
        if series and lags > 0:
            sub = inv @ hac_middle(J, r, series, lags) @ inv * (m / dof)
        cov[np.ix_(free, free)] = sub
        for k in np.flatnonzero(~ok):  # a direction the data do not see: its factors are free
            unconstrained[free] |= np.abs(vt[k]) > 0.1
        if m < n:
            unconstrained[free] = True
    sd = np.where(unconstrained, np.inf, np.sqrt(np.clip(np.diag(cov), 0.0, None)))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(sd, sd)
    corr[unconstrained, :] = np.nan
    corr[:, unconstrained] = np.nan
    np.fill_diagonal(corr, 1.0)
    ci = np.column_stack([result.x - Z95 * sd, result.x + Z95 * sd])
    out = Uncertainty(sd, ci, corr, s2, bound=list(bound))
    width = result.spec.width
    for i, name in enumerate(result.spec.names):
        why = _bound_verdict(result, i) if bound[i] else ""
        out.why.append(why or _verdict(i, name, sd, corr, width, result.spec.names, settings))
        out.identifiable.append(not out.why[-1])
    return out


def _bound_verdict(result: FitResult, i: int) -> str:
    lo, hi = result.spec.lo[i], result.spec.hi[i]
    side = "lower" if result.x[i] - lo <= hi - result.x[i] else "upper"
    return (
        f"at its {side} bound {lo if side == 'lower' else hi:g}: the data push it past its "
        f"plausible range [{lo:g}, {hi:g}]"
    )


def _verdict(
    i: int,
    name: str,
    sd: np.ndarray,
    corr: np.ndarray,
    width: np.ndarray,
    names: Sequence[str],
    settings: CalibrationConfig,
) -> str:
    """Why factor i is not identifiable ('' when it is)."""
    if not math.isfinite(sd[i]):
        return "the data do not constrain it (a direction of the Jacobian with no gain)"
    half, limit = Z95 * sd[i], settings.max_ci_fraction * width[i]
    if half > limit:
        return (
            f"its 95 % interval is ±{half:.3g}, wider than ±{limit:.3g} "
            f"({settings.max_ci_fraction:g} of its bounds)"
        )
    others = [(abs(c), names[j]) for j, c in enumerate(corr[i]) if j != i and math.isfinite(c)]
    worst = max(others, default=(0.0, ""))
    if worst[0] > settings.max_correlation:
        limit = settings.max_correlation
        return f"its correlation with {worst[1]} is {worst[0]:.3f} (above {limit:g})"
    return ""


@dataclass
class Calibration:
    """The fit of every round: `rounds[0]` with all requested factors, each later one without
    the factors found not identifiable; `final` the last (its factors all identifiable, or the
    last round that could still fit), with its uncertainty."""

    requested: FactorSpec
    rounds: list[tuple[FitResult, Uncertainty]]
    dropped: dict[str, str]  # factor -> why it was not identifiable

    @property
    def final(self) -> tuple[FitResult, Uncertainty]:
        return self.rounds[-1]

    @property
    def evaluations(self) -> int:
        return sum(fit.evaluations for fit, _ in self.rounds)


def calibrate(
    evaluator: Evaluator,
    spec: FactorSpec,
    settings: CalibrationConfig,
    mask: np.ndarray | None = None,
) -> Calibration:
    """Fit, then drop the least identifiable factor (the widest interval relative to its
    bounds; an unconstrained one first) and refit, until every factor left is identifiable or
    on a bound (kept there: the data want it past its plausible range)."""

    def judged(res: FitResult) -> Uncertainty:
        full = mask if mask is not None else np.ones(len(res.residual), bool)
        return uncertainty(
            res,
            settings,
            evaluator.series(full),
            evaluator.lags,
            getattr(evaluator, "known_sd", False),
        )

    result = fit(evaluator, spec, settings, mask)
    rounds = [(result, judged(result))]
    dropped: dict[str, str] = {}

    def droppable(unc: Uncertainty) -> bool:
        return any(not ok and not b for ok, b in zip(unc.identifiable, unc.bound, strict=True))

    while droppable(rounds[-1][1]) and len(rounds[-1][0].spec.names) > 1:
        fitted, unc = rounds[-1]
        scores = [
            -1.0 if ok or b else (s / w if math.isfinite(s) else np.inf)
            for ok, b, s, w in zip(
                unc.identifiable, unc.bound, unc.sd, fitted.spec.width, strict=True
            )
        ]
        worst = int(np.argmax(scores))
        dropped[fitted.spec.names[worst]] = unc.why[worst]
        keep = [n for k, n in enumerate(fitted.spec.names) if k != worst]
        result = fit(evaluator, spec.subset(keep), settings, mask)
        rounds.append((result, judged(result)))
    last = rounds[-1][1]
    if len(rounds[-1][0].spec.names) == 1 and not last.identifiable[0] and not last.bound[0]:
        dropped[rounds[-1][0].spec.names[0]] = rounds[-1][1].why[0]
    return Calibration(spec, rounds, dropped)
