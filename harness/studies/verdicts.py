"""Verdict rules of the reproduction report's findings (`harness.studies.findings`): each
compares our seeds with each other or with the paper's single run, and says why in numbers.

Verdicts: `yes` (reproduced beyond the seed scatter), `partly` (close to the paper's number, or
a claim that holds for part of its comparisons), `inconclusive` (a difference inside the seed
scatter: smaller than the larger seed sd, or Welch's p ≥ alpha), `no` (the opposite beyond the
scatter, or far from the paper's number), `n/a` (no data), `n/a (synthetic log)` (a direction
read off a log this model made itself).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

SYNTHETIC = "n/a (synthetic log)"


@dataclass(frozen=True)
class Value:
    """A mean over `n` seeds with its standard deviation (NaN mean = no data)."""

    mean: float
    sd: float = 0.0
    n: int = 1

    def text(self, digits: int = 2) -> str:
        if not math.isfinite(self.mean):
            return "—"
        if self.sd and math.isfinite(self.sd):
            return f"{self.mean:.{digits}f} ± {self.sd:.{digits}f}"
        return f"{self.mean:.{digits}f}"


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


def close_reason(ours: Value, paper: float) -> str:
    """How far our mean lies from the paper's number, relative and in seed sds."""
    gap = ours.mean - paper
    rel = abs(gap) / abs(paper) if paper else math.inf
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
