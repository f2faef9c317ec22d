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

Nuisance parameters (a log's release state, harness/calibration/series.py) are estimated with
the factors, as output-error identification estimates the initial state (Klein & Morelli,
*Aircraft System Identification*, 2006, §6.2). They correct an estimate from the log by about
its noise, so their effect on the residuals is small and linear, r + S δ (S the residuals'
sensitivities to them, `Evaluator.nuisance`), and each has a prior sd σ (how far the log's
estimate may be off: a direction the residuals barely see stays near 0 instead of running off
to a state no log shows). The fit eliminates them (variable projection): with A = [S; diag(1/σ)]
the residual minimised is the augmented [r; 0] minus its projection on A's columns, i.e.
[r + S δ*; δ*/σ] with δ* = −(SᵀS + diag(1/σ²))⁻¹ Sᵀ r the best correction at each point. Its
Jacobian is the joint fit's with δ eliminated, so the intervals are those of the joint fit in
factors and corrections (the Schur complement): they count what the release state's
uncertainty costs. S is taken at the start and, for a fit from the factors' own values,
again at the first pass's optimum, where a second pass refits from (`NUISANCE_PASSES`), the
flights then starting from the first pass's corrections (`Evaluator.recentre`: a Gauss-Newton
step of the corrections, so that the linear term only carries what is left of them); a fit
from an earlier optimum (`start`: a later round, the held-out refit) is linearised there
already and makes one pass.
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
NUISANCE_PASSES = 2  # passes of a fit from the spec's start: S renewed at the first's optimum


class Evaluator(Protocol):
    """Weighted residuals of factor points: one vector per point (every residual, in a fixed
    order; `fit` selects with a mask), flown as one batch; `series(mask)` the indices, into the
    masked residuals, of each time series in time order (none for independent residuals),
    `lags` the most autocorrelation lags the covariance counts and `known_sd` whether the weights
    are stated uncertainties (`uncertainty`); `nuisance(point)` the sensitivities (every
    residual × its `nuisance_names`) of the residuals to the nuisance parameters at a point,
    `nuisance_sd` their prior sds (module docstring; none: m × 0); `warm_rounds` whether a
    round after the first starts from the last round's optimum (`calibrate`); `centre` the
    nuisance parameters' values every flight starts from, set by `recentre` (zeros before)."""

    lags: int
    known_sd: bool
    warm_rounds: bool
    nuisance_names: tuple[str, ...]
    nuisance_sd: tuple[float, ...]
    centre: np.ndarray

    def recentre(self, values: np.ndarray) -> None: ...

    def residuals(self, points: Sequence[tuple[tuple[str, float], ...]]) -> list[np.ndarray]: ...

    def series(self, mask: np.ndarray) -> list[np.ndarray]: ...

    def nuisance(self, point: tuple[tuple[str, float], ...]) -> np.ndarray: ...


@dataclass
class FitResult:
    """One least-squares fit: the factors at the optimum, the weighted residuals there and at
    the start (with the nuisance parameters eliminated: the log's residuals, then one row per
    nuisance parameter, its prior's), the Jacobian there, whether scipy converged and its
    message, the evaluations; the nuisance parameters' estimate at the optimum (name ->
    value) and their count (the prior rows at the residuals' end)."""

    spec: FactorSpec
    x: np.ndarray
    residual: np.ndarray
    residual_start: np.ndarray
    jacobian: np.ndarray
    converged: bool
    message: str
    evaluations: int
    nuisance: dict[str, float] = field(default_factory=dict)
    nuisance_rows: int = 0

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


class Nuisance:
    """The nuisance parameters' elimination at one linearisation (module docstring): their
    augmented sensitivities A = [S; diag(s/σ)] ((m + k) × k) and an orthonormal basis of A's
    columns (full rank: the prior rows). s is the residuals' RMS at the linearisation (at
    least 1): the weights are 1/noise sd, and where the model misses the log by more than its
    noise (turbulence it does not fly, a model error) the prior must weigh as much more, or
    the corrections would fit the model error (prior and data both in units of their sd)."""

    def __init__(
        self,
        sensitivity: np.ndarray,
        sd: Sequence[float],
        rms: float = 1.0,
        centre: np.ndarray | None = None,
    ) -> None:
        self.k = sensitivity.shape[1]
        prior = max(rms, 1.0) / np.asarray(sd, float)
        self.augmented = np.vstack([sensitivity, np.diag(prior)])
        self.basis = np.linalg.qr(self.augmented)[0] if self.k else self.augmented
        # the flights start from `centre`: the prior rows weigh the whole correction, centre + δ
        self.prior_rows = prior * (np.zeros(self.k) if centre is None else centre)

    def _augmented(self, r: np.ndarray) -> np.ndarray:
        return np.concatenate([r, self.prior_rows])

    def eliminate(self, r: np.ndarray) -> np.ndarray:
        """[r; c/σ] minus its projection on A: [r + S δ*; (c + δ*)/σ], c the centre the
        flights start from (just r without parameters)."""
        if not self.k:
            return r
        aug = self._augmented(r)
        return aug - self.basis @ (self.basis.T @ aug)

    def estimate(self, r: np.ndarray) -> np.ndarray:
        """δ*, the best correction beyond the centre for residuals r (centre 0:
        −(SᵀS + diag(1/σ²))⁻¹ Sᵀ r)."""
        if not self.k:
            return np.zeros(0)
        return -np.linalg.lstsq(self.augmented, self._augmented(r), rcond=None)[0]


class _Batch:
    """fun and jac of scipy's least squares on an evaluator, every point flown once; the
    nuisance parameters eliminated from every residual (`Nuisance`)."""

    def __init__(
        self,
        evaluator: Evaluator,
        spec: FactorSpec,
        mask: np.ndarray,
        step: float,
        nuisance: Nuisance,
    ):
        self.evaluator, self.spec, self.mask, self.nuisance = evaluator, spec, mask, nuisance
        self.steps = step * spec.width
        self.evaluations = 0

    def raw(self, points: list[np.ndarray]) -> list[np.ndarray]:
        """The masked residuals of the points, the nuisance parameters at the log's values."""
        self.evaluations += len(points)
        pairs = [self.spec.pairs(p) for p in points]
        return [r[self.mask] for r in self.evaluator.residuals(pairs)]

    def run(self, points: list[np.ndarray]) -> list[np.ndarray]:
        return [self.nuisance.eliminate(r) for r in self.raw(points)]

    def fun(self, x: np.ndarray) -> np.ndarray:
        return self.run([x])[0]

    def jac(self, x: np.ndarray) -> np.ndarray:
        """Forward differences (backward at the upper bound), the n + 1 points in one batch. A
        column below SINGULAR of the largest (in the factors' scale) is round-off, a factor
        the data do not see: set to 0, or the trust region would run it to a bound on it."""
        hi = np.asarray(self.spec.hi)
        h = np.where(x + self.steps <= hi, self.steps, -self.steps)
        points = [x] + [x + h[i] * np.eye(len(x))[i] for i in range(len(x))]
        r0, *shifted = self.run(points)
        jac = np.column_stack([(r - r0) / h[i] for i, r in enumerate(shifted)])
        scaled = np.linalg.norm(jac, axis=0) * self.spec.width
        jac[:, scaled <= SINGULAR * max(scaled.max(initial=0.0), 1e-300)] = 0.0
        return jac


def fit(
    evaluator: Evaluator,
    spec: FactorSpec,
    settings: CalibrationConfig,
    mask: np.ndarray | None = None,
    n_residuals: int | None = None,
    start: Sequence[float] | np.ndarray | None = None,
) -> FitResult:
    """Fit the factors of `spec` to the residuals `mask` selects (all when None), from `start`
    (the spec's start values when None), the nuisance parameters projected out (module
    docstring): NUISANCE_PASSES passes from the spec's start, their sensitivities renewed at
    the last optimum and the flights recentred on its corrections, one from a given `start`
    (an earlier optimum) or without them."""
    x = np.asarray(spec.start if start is None else start, float)
    if mask is None:
        mask = np.ones(n_residuals or len(evaluator.residuals([spec.pairs(x)])[0]), bool)
    r_start: np.ndarray | None = None
    earlier = 0  # the evaluations of the earlier passes
    batch: _Batch | None = None
    passes = NUISANCE_PASSES if start is None else 1
    for done in range(1, passes + 1):
        earlier += batch.evaluations if batch is not None else 0
        sensitivity = evaluator.nuisance(spec.pairs(x))[mask]
        rms = 1.0
        if sensitivity.shape[1]:  # the residuals here: a flight the farm has cached
            rms = float(np.sqrt(np.mean(evaluator.residuals([spec.pairs(x)])[0][mask] ** 2)))
        nuisance = Nuisance(sensitivity, evaluator.nuisance_sd, rms, evaluator.centre)
        batch = _Batch(evaluator, spec, mask, settings.fd_step, nuisance)
        r_start = batch.fun(x) if r_start is None else r_start
        sol = least_squares(
            batch.fun,
            x,
            jac=batch.jac,
            bounds=(spec.lo, spec.hi),
            x_scale=spec.width,
            method="trf",
            max_nfev=settings.max_evaluations,
        )
        x = sol.x
        if not sensitivity.shape[1]:
            break
        if done < passes:  # the next pass flies from these corrections
            evaluator.recentre(evaluator.centre + batch.nuisance.estimate(batch.raw([x])[0]))
    assert batch is not None and r_start is not None  # NUISANCE_PASSES >= 1
    raw = batch.raw([x])[0]
    residual, jac = batch.nuisance.eliminate(raw), batch.jac(x)
    delta = evaluator.centre + batch.nuisance.estimate(raw)
    return FitResult(
        spec, x, residual, r_start, jac, sol.status > 0, str(sol.message),
        earlier + batch.evaluations,
        dict(zip(evaluator.nuisance_names, map(float, delta), strict=True)),
        batch.nuisance.k,
    )  # fmt: skip


#: Andrews' (1991) constant of the Bartlett kernel's optimal bandwidth, 1.1447 (α(1) T)^(1/3).
BARTLETT_BANDWIDTH = 1.1447
#: The largest |lag-1 autocorrelation| the bandwidth rule takes (1 would ask for infinite lags).
MAX_AUTOCORRELATION = 0.99


def bandwidth(r: np.ndarray, most: int) -> int:
    """Newey-West lags for one time series of residuals: Andrews' automatic bandwidth of the
    Bartlett kernel under an AR(1) of the residuals (D. W. K. Andrews, *Econometrica* 59, 1991,
    §6: α(1) = 4ρ²/((1 − ρ)²(1 + ρ)²)), at most `most`. White residuals get about none, a
    model error that drifts (turbulence) up to `most`; a window longer than needed biases the
    covariance low, as the scores sum to zero at the optimum."""
    if len(r) < 3 or most <= 0:
        return 0
    x = r - r.mean()
    denominator = float(x @ x)
    rho = float(x[1:] @ x[:-1]) / denominator if denominator > 0 else 0.0
    rho = min(max(rho, -MAX_AUTOCORRELATION), MAX_AUTOCORRELATION)
    alpha = 4.0 * rho**2 / ((1.0 - rho) ** 2 * (1.0 + rho) ** 2)
    return min(most, math.ceil(BARTLETT_BANDWIDTH * (alpha * len(r)) ** (1.0 / 3.0)))


def hac_middle(J: np.ndarray, r: np.ndarray, series: Sequence[np.ndarray], lags: int) -> np.ndarray:
    """The middle matrix of the Newey-West covariance, Σ over each time series of
    Σ_τ w_τ (Γ_τ + Γ_τᵀ), Γ_τ = Σ_k r_k r_(k+τ) J_kᵀ J_(k+τ), Bartlett weights w_τ = 1 − τ/(L+1)
    (w_0 counted once), L each series' `bandwidth` of at most `lags`: residuals that are
    correlated in time (a model error that drifts) carry less information than as many
    independent ones."""
    n = J.shape[1]
    middle = np.zeros((n, n))
    for idx in series:
        g = J[idx] * r[idx, None]  # the score of each sample
        middle += g.T @ g
        window = bandwidth(r[idx], min(lags, len(idx) - 1))
        for tau in range(1, window + 1):
            gamma = g[:-tau].T @ g[tau:]
            middle += (1.0 - tau / (window + 1.0)) * (gamma + gamma.T)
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
    prior = result.nuisance_rows  # the prior rows; each also a parameter the log's rows pay
    dof = max(m - prior - n - prior, 1)
    s2 = 1.0 if known_sd else float(r @ r) / dof
    cov = np.full((len(bound), len(bound)), np.nan)
    unconstrained = np.zeros(len(bound), bool)
    if n:
        _, sv, vt = np.linalg.svd(J, full_matrices=False)
        ok = sv > SINGULAR * (sv.max() if sv.size and sv.max() > 0 else 1.0)
        inv = (vt[ok].T / sv[ok] ** 2) @ vt[ok]
        sub = inv * s2
        if series and lags > 0:  # the prior rows are independent of the log's series
            rows = [*series, *(np.array([i]) for i in range(m - prior, m))]
            sub = inv @ hac_middle(J, r, rows, lags) @ inv * (m / dof)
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
    bounds; an unconstrained one first) and refit (from the last optimum when the evaluator's
    `warm_rounds`, else from the start), until every factor left is identifiable or on a
    bound (kept there: the data want it past its plausible range)."""

    def judged(res: FitResult) -> Uncertainty:
        full = mask if mask is not None else np.ones(len(res.residual) - res.nuisance_rows, bool)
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
        # from the last round's optimum, the dropped factor back at its start: few iterations
        start = [x for k, x in enumerate(fitted.x) if k != worst] if evaluator.warm_rounds else None
        result = fit(evaluator, spec.subset(keep), settings, mask, start=start)
        rounds.append((result, judged(result)))
    last = rounds[-1][1]
    if len(rounds[-1][0].spec.names) == 1 and not last.identifiable[0] and not last.bound[0]:
        dropped[rounds[-1][0].spec.names[0]] = rounds[-1][1].why[0]
    return Calibration(spec, rounds, dropped)
