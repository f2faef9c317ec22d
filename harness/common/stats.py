"""The statistics of several seeds and runs, and the verdict rules of the studies' findings:
the one place for mean ± sd (`mean_sd`, `pm`), Welch's t (`welch_p` from summary statistics,
`welch` from two samples), Wilson's interval of a success rate, Fisher's exact test of two
success counts, and the verdicts built on them.

Verdicts: `yes` (reproduced beyond the seed scatter), `partly` (close to the paper's number, or
a claim that holds for part of its comparisons), `inconclusive` (a difference inside the seed
scatter: smaller than the larger seed sd, or Welch's p ≥ alpha; and any comparison of seeds
with fewer than two seeds), `no` (the opposite beyond the scatter, or far from the paper's
number), `n/a` (no data), `n/a (synthetic log)` (a direction read off a log this model made
itself). scipy is imported only by the functions that need it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

WILSON_Z = 1.959963984540054  # two-sided 95 % normal quantile


def mean_sd(values: Sequence[float]) -> tuple[float, float]:
    """Mean and sample sd (ddof 1) of the finite values; sd 0 for one value, NaN for none."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if not len(v):
        return math.nan, math.nan
    return float(v.mean()), float(v.std(ddof=1)) if len(v) > 1 else 0.0


def pm(mean: float, sd: float | None, digits: int = 2) -> str:
    """ "mean ± sd" (the mean alone when `sd` is None or not finite; "—" without a mean)."""
    if not math.isfinite(mean):
        return "—"
    if sd is None or not math.isfinite(sd):
        return f"{mean:.{digits}f}"
    return f"{mean:.{digits}f} ± {sd:.{digits}f}"


def wilson_interval(successes: int, runs: int, z: float = WILSON_Z) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (95 % for the default z)."""
    if runs < 1:
        return (0.0, 1.0)
    p, n = successes / runs, runs
    denominator = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denominator
    half = z / denominator * math.sqrt(p * (1.0 - p) / n + z * z / (4 * n * n))
    return (max(0.0, centre - half), min(1.0, centre + half))


def fisher_p(successes_a: int, runs_a: int, successes_b: int, runs_b: int) -> float:
    """Two-sided p of Fisher's exact test of two success counts."""
    from scipy import stats

    cells = [[successes_a, runs_a - successes_a], [successes_b, runs_b - successes_b]]
    return float(stats.fisher_exact(cells).pvalue)


SYNTHETIC = "n/a (synthetic log)"


@dataclass(frozen=True)
class Value:
    """A mean over `n` seeds with its standard deviation (NaN mean = no data)."""

    mean: float
    sd: float = 0.0
    n: int = 1

    def text(self, digits: int = 2) -> str:
        return pm(self.mean, self.sd or None, digits)


def welch_p(a: Value, b: Value) -> float:
    """Two-sided p of Welch's t test from the summary statistics; NaN below two seeds a side;
    0 (1) when neither side scatters and the means differ (agree)."""
    if a.n < 2 or b.n < 2:
        return math.nan
    if not (a.sd > 0 or b.sd > 0):
        return 0.0 if a.mean != b.mean else 1.0
    from scipy import stats

    result = stats.ttest_ind_from_stats(a.mean, a.sd, a.n, b.mean, b.sd, b.n, equal_var=False)
    return float(result.pvalue)


def lower(a: Value, b: Value, alpha: float) -> str:
    """Verdict of "a is lower than b": by the sign of b − a when it exceeds the larger seed sd
    and Welch's p < alpha; else inconclusive (always with fewer than two seeds a side)."""
    if not (math.isfinite(a.mean) and math.isfinite(b.mean)):
        return "n/a"
    gap = b.mean - a.mean
    if abs(gap) <= max(a.sd, b.sd) or not welch_p(a, b) < alpha:
        return "inconclusive"
    return "yes" if gap > 0 else "no"


def lower_reason(verdict: str, a: Value, b: Value, names: tuple[str, str]) -> str:
    """The numbers behind a `lower` verdict that is not yes."""
    if verdict in ("yes", "n/a"):
        return ""
    seeds = f"{a.n} and {b.n} seeds" if a.n > 1 or b.n > 1 else "one seed each"
    numbers = (
        f"{names[0]} − {names[1]} = {a.mean - b.mean:+.3g} against a seed sd up to "
        f"{max(a.sd, b.sd):.3g}, Welch p {welch_p(a, b):.2g} ({seeds})"
    )
    if verdict == "no":
        return f"the opposite order beyond the seed scatter: {numbers}"
    return f"inside the seed scatter: {numbers}"


def close(ours: float, paper: float, rel_yes: float, rel_partly: float, sd: float | None = None,
          n_sd: float = 2.0) -> str:  # fmt: skip
    """Verdict of "ours is the paper's number". Without `sd` (a single number) by the relative
    difference: yes ≤ rel_yes, partly ≤ rel_partly. With the seeds' sd the paper's single run
    must also lie within `n_sd` sd of our mean for yes; partly when one of the two holds and
    the relative difference is ≤ rel_partly; else no."""
    if not math.isfinite(ours):
        return "n/a"
    rel = abs(ours - paper) / abs(paper) if paper else abs(ours)
    if sd is None:
        return "yes" if rel <= rel_yes else "partly" if rel <= rel_partly else "no"
    inside = abs(ours - paper) <= n_sd * sd
    if rel <= rel_yes and inside:
        return "yes"
    return "partly" if rel <= rel_partly and (inside or rel <= rel_yes) else "no"


MIN_SEEDS = 2  # a verdict on seeds needs their scatter


def close_seeds(ours: Value, paper: float, rel_yes: float, rel_partly: float,
                n_sd: float = 2.0) -> str:  # fmt: skip
    """Verdict of "our mean over seeds is the paper's number" (`close` with the seeds' sd):
    inconclusive below MIN_SEEDS seeds, whose scatter is unknown."""
    if math.isfinite(ours.mean) and ours.n < MIN_SEEDS:
        return "inconclusive"
    return close(ours.mean, paper, rel_yes, rel_partly, ours.sd, n_sd)


def close_reason(ours: Value, paper: float) -> str:
    """How far our mean lies from the paper's number, relative and in seed sds."""
    gap = ours.mean - paper
    rel = abs(gap) / abs(paper) if paper else math.inf
    if ours.n < MIN_SEEDS:
        return (f"ours {ours.text()} is {gap:+.3g} ({rel:.0%}) from {paper:g}, from one seed: "
                f"a verdict needs at least {MIN_SEEDS} seeds")  # fmt: skip
    in_sd = f", {abs(gap) / ours.sd:.1f} seed sd" if ours.sd > 0 else ""
    return f"ours {ours.text()} over {ours.n} seeds is {gap:+.3g} ({rel:.0%}) from {paper:g}{in_sd}"


def extreme(values: dict[str, Value], target: str, lowest: bool, alpha: float) -> str:
    """Verdict of "target has the lowest (highest) mean": yes when it beats every other beyond
    the scatter; no when one beats it so; partly when it is the extreme by mean and beats some
    beyond the scatter; else inconclusive."""
    if target not in values or any(not math.isfinite(v.mean) for v in values.values()):
        return "n/a"
    others = [k for k in values if k != target]
    verdicts = [_beats(values[target], values[k], lowest, alpha) for k in others]
    if all(v == "yes" for v in verdicts):
        return "yes"
    if "no" in verdicts:
        return "no"
    sign = 1.0 if lowest else -1.0
    best = min(values, key=lambda k: sign * values[k].mean)
    return "partly" if best == target and "yes" in verdicts else "inconclusive"


def _beats(a: Value, b: Value, lowest: bool, alpha: float) -> str:
    return lower(a, b, alpha) if lowest else lower(b, a, alpha)


def groups_lower(
    values: dict[str, Value], low: Sequence[str], high: Sequence[str], alpha: float
) -> str:
    """Verdict of "every `low` member lies below every `high` member", pair by pair: yes when
    all pairs are, no when one pair is the other way, partly when some are, else
    inconclusive."""
    if any(not math.isfinite(values[k].mean) for k in (*low, *high)):
        return "n/a"
    verdicts = [lower(values[lo], values[hi], alpha) for lo in low for hi in high]
    if all(v == "yes" for v in verdicts):
        return "yes"
    if "no" in verdicts:
        return "no"
    return "partly" if "yes" in verdicts else "inconclusive"


def spread_reason(values: dict[str, Value], alpha: float) -> str:
    """The variants' means against their seed scatter, and their closest pair's Welch p."""
    finite = {k: v for k, v in values.items() if math.isfinite(v.mean)}
    if len(finite) < 2:
        return "fewer than two variants with data"
    means = [v.mean for v in finite.values()]
    span, sd = max(means) - min(means), max(v.sd for v in finite.values())
    if span == 0:
        return "the variants' final Ps means are identical"
    pairs = [(a, b) for a in finite for b in finite if a < b]
    a, b = min(pairs, key=lambda p: abs(finite[p[0]].mean - finite[p[1]].mean))
    p = welch_p(finite[a], finite[b])
    where = "inside" if span <= sd else "beyond"
    return (
        f"the variants' means span {span:.3g}, {where} the seed sd (up to {sd:.3g}); closest "
        f"pair {a}–{b}: Δ {finite[a].mean - finite[b].mean:+.3g}, Welch p {p:.2g}"
    )


@dataclass(frozen=True)
class Difference:
    """mean(a) − mean(b) over seeds with Welch's t and its two-sided p (NaN: too few seeds)."""

    a: str
    b: str
    mean_a: float
    sd_a: float
    n_a: int
    mean_b: float
    sd_b: float
    n_b: int
    t: float
    p: float

    @property
    def diff(self) -> float:
        return self.mean_a - self.mean_b

    def text(self, digits: int = 2) -> str:
        def side(name: str, mean: float, sd: float, n: int) -> str:
            if n == 0:
                return f"{name} no run with a passing member"
            scatter = f" ± {sd:.{digits}f}" if np.isfinite(sd) else ""
            return f"{name} {mean:.{digits}f}{scatter} (n {n})"

        test = f", Welch t {self.t:.2f}, p {self.p:.3f}" if np.isfinite(self.p) else ""
        if not (self.n_a and self.n_b):
            return f"{side(self.a, self.mean_a, self.sd_a, self.n_a)}; " + side(
                self.b, self.mean_b, self.sd_b, self.n_b
            )
        return (
            f"{side(self.a, self.mean_a, self.sd_a, self.n_a)} vs "
            f"{side(self.b, self.mean_b, self.sd_b, self.n_b)}: Δ {self.diff:+.{digits}f}{test}"
        )


def welch(a: Sequence[float], b: Sequence[float], names: tuple[str, str]) -> Difference:
    """Welch's unequal-variance t test of two samples of seeds."""
    from scipy import stats

    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    x, y = x[np.isfinite(x)], y[np.isfinite(y)]
    t = p = math.nan
    if len(x) >= 2 and len(y) >= 2 and (x.std() > 0 or y.std() > 0):
        t, p = (float(v) for v in stats.ttest_ind(x, y, equal_var=False))
    elif len(x) >= 2 and len(y) >= 2 and x.mean() != y.mean():
        t, p = math.copysign(math.inf, x.mean() - y.mean()), 0.0  # no scatter at all
    sd = lambda v: float(v.std(ddof=1)) if len(v) > 1 else math.nan  # noqa: E731
    return Difference(
        names[0],
        names[1],
        float(x.mean()) if len(x) else math.nan,
        sd(x),
        len(x),
        float(y.mean()) if len(y) else math.nan,
        sd(y),
        len(y),
        t,
        p,
    )


def difference_verdict(d: Difference, lower: bool, alpha: float) -> str:
    """`yes` when a < b (lower) or a > b (not lower) with p < alpha; `no` when the opposite
    with p < alpha; `n/a` with fewer than two seeds on a side; else `inconclusive`."""
    if min(d.n_a, d.n_b) < 2:
        return "n/a"
    if not d.p < alpha:
        return "inconclusive"
    return "yes" if (d.diff < 0) == lower else "no"


def combine(verdicts: Sequence[str]) -> str:
    """Several comparisons behind one claim: yes if all are, no if any is, else inconclusive."""
    if verdicts and all(v == "yes" for v in verdicts):
        return "yes"
    if "n/a" in verdicts or not verdicts:
        return "n/a"
    return "no" if "no" in verdicts else "inconclusive"
