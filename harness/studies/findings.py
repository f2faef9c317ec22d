"""The claims of Zhang et al. (Drones 2025) that the reproduction report checks, each with the
paper's numbers, ours, a verdict computed by harness/common/stats.py and, when the verdict is
not `yes`, a reason computed from the runs that states its numbers.

Verdicts: `yes` (reproduced), `partly` (the direction holds for part of the comparisons, or a
number lies between the close and the far tolerance of the plan), `inconclusive` (a difference
inside the seed scatter), `no`, `n/a` (no data), `n/a (synthetic log)`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import pandas as pd

from harness.common import stats
from harness.common.stats import (
    SYNTHETIC,
    Value,
    close_reason,
    extreme,
    groups_lower,
    lower,
    lower_reason,
    spread_reason,
)
from harness.nsga2 import TIMING_KEYS
from harness.runs.tasks import METRIC_NAMES
from harness.studies.reproduction import (
    Criteria,
    Tables,
)
from harness.tuning.plots import METRIC_PANELS

LABELS = dict(METRIC_PANELS)


@dataclass(frozen=True)
class Finding:
    """One claim of the paper, the paper's numbers, ours, the verdict and the reason when not."""

    section: str
    claim: str
    paper: str
    ours: str
    verdict: str
    reason: str = ""


def close(ours: float, paper: float, crit: Criteria, sd: float | None = None) -> str:
    """Verdict of "ours is the paper's number" with the plan's tolerances (common/stats.py)."""
    return stats.close(ours, paper, crit.close_yes, crit.close_partly, sd, crit.close_sd)


def same_sign(ours: float, paper: float) -> str:
    if not math.isfinite(ours):
        return "n/a"
    return "yes" if ours * paper > 0 else "no"


def value_of(table: pd.DataFrame, group: str, key: str, stat: str, metric: str) -> Value:
    """Mean ± sd over seeds of one statistic from an aggregated Table 6 or 8 frame."""
    row = table[(table[group] == key) & (table["statistic"] == stat) & (table["metric"] == metric)]
    if row.empty:
        return Value(math.nan, math.nan)
    n = int(row["n_seeds"].iloc[0]) if "n_seeds" in row else 1
    return Value(float(row["ours_mean"].iloc[0]), float(row["ours_sd"].iloc[0]), n)


def paper_of(table: pd.DataFrame, group: str, key: str, stat: str, metric: str) -> float:
    row = table[(table[group] == key) & (table["statistic"] == stat) & (table["metric"] == metric)]
    return float(row["paper"].iloc[0]) if not row.empty else math.nan


def _pair(a: Value, b: Value, digits: int = 2) -> str:
    return f"B {b.text(digits)} vs A {a.text(digits)}"


def strategy_findings(t: Tables, crit: Criteria) -> list[Finding]:
    """Table 6 and Fig. 7: B against A, the final Ps, the convergence."""
    out = []
    for metric in METRIC_NAMES:
        a, b = (value_of(t.table6, "strategy", s, "mean", metric) for s in "AB")
        pa, pb = (paper_of(t.table6, "strategy", s, "mean", metric) for s in "AB")
        verdict = lower(b, a, crit.alpha)
        out.append(
            Finding(
                "Table 6",
                f"B ends with a lower {LABELS[metric]} than A (final Ps mean)",
                f"B {pb:g} vs A {pa:g}",
                _pair(a, b),
                verdict,
                lower_reason(verdict, b, a, ("B", "A")),
            )
        )
    out.append(_diversity(t))
    out.append(_convergence(t, crit))
    out.append(_final_share(t, crit))
    for metric in METRIC_NAMES:
        ours = value_of(t.table6, "strategy", "B", "mean", metric)
        paper = paper_of(t.table6, "strategy", "B", "mean", metric)
        verdict = stats.close_seeds(ours, paper, crit.close_yes, crit.close_partly,
                                    crit.close_sd)  # fmt: skip
        out.append(
            Finding(
                "Table 6",
                f"B's final {LABELS[metric]} matches the paper's",
                f"{paper:g}",
                ours.text(),
                verdict,
                "" if verdict in ("yes", "n/a") else close_reason(ours, paper),
            )
        )
    return out


def _seed_mean(t: Tables, strategy: str, column: str) -> Value:
    frame = t.strategy_seeds[t.strategy_seeds["strategy"] == strategy]
    values = pd.to_numeric(frame[column], errors="coerce").dropna()
    if values.empty:
        return Value(math.nan, math.nan)
    sd = float(values.std(ddof=1)) if len(values) > 1 else 0.0
    return Value(float(values.mean()), sd, len(values))


def _diversity(t: Tables) -> Finding:
    """A's final Ps collapses to one chromosome (mean = min), B's keeps several."""
    seeds = t.strategy_seeds
    a = seeds.loc[seeds["strategy"] == "A", "n_ps_distinct"]
    b = seeds.loc[seeds["strategy"] == "B", "n_ps_distinct"]
    if a.empty or b.empty:
        verdict = "n/a"
    elif (a == 1).all() and (b > 1).all():
        verdict = "yes"
    else:
        verdict = "partly" if (a == 1).any() else "no"
    ours = f"distinct chromosomes in the final Ps: A {_ints(a)}, B {_ints(b)}"
    reason = ""
    if verdict in ("partly", "no"):
        size = seeds.loc[seeds["strategy"] == "A", "n_ps"]
        reason = (
            f"A's final Ps keeps {int(a.min())}–{int(a.max())} distinct chromosomes of "
            f"{int(size.max())} over {len(a)} seeds ({int((a == 1).sum())} collapsed to one)"
        )
    return Finding(
        "Table 6",
        "A's final Ps collapses to one individual (mean = min); B keeps diversity (mean ≠ min)",
        "A: mean = min; B: mean ≠ min",
        ours,
        verdict,
        reason,
    )


def _ints(values: pd.Series) -> str:
    return " ".join(str(int(v)) for v in values)


def _convergence(t: Tables, crit: Criteria) -> Finding:
    """B's rp = 1 share stabilises later than A's (paper: generation ~62 against ~27)."""
    conv = t.convergence.set_index("strategy")
    if not {"A", "B"} <= set(conv.index):
        return Finding("Fig. 7", "B converges later than A", "", "", "n/a")
    a, b = (
        Value(float(conv.loc[s, "ours_mean"]), float(conv.loc[s, "ours_sd"]),
              int(conv.loc[s, "n_seeds"]) - int(conv.loc[s].get("never", 0)))
        for s in "AB"
    )  # fmt: skip
    verdict = lower(a, b, crit.alpha)
    ours = (
        f"stable from generation A {conv.loc['A', 'per_seed']}, B {conv.loc['B', 'per_seed']}"
        f" (mean A {a.text(1)}, B {b.text(1)}; — = never)"
    )
    reason = lower_reason(verdict, a, b, ("A", "B"))
    if reason:
        share = _seed_mean(t, "A", "final_rp1_share"), _seed_mean(t, "B", "final_rp1_share")
        reason += (
            f"; the rp = 1 share ends at A {share[0].text()}, B {share[1].text()} (paper: A ≥ 0.85)"
        )
    return Finding(
        "Fig. 7",
        "B converges later than A (generation where the rp = 1 share becomes stable)",
        f"B ~{conv.loc['B', 'paper']:g} vs A ~{conv.loc['A', 'paper']:g}",
        ours,
        verdict,
        reason,
    )


def _final_share(t: Tables, crit: Criteria) -> Finding:
    """B ends with a lower rp = 1 share than A (paper: A ≥ 85 %, B 75–100 %)."""
    a, b = (_seed_mean(t, s, "final_rp1_share") for s in "AB")
    verdict = lower(b, a, crit.alpha)
    return Finding(
        "Fig. 7",
        "B ends with a lower share of rp = 1 individuals than A",
        "A ≥ 85 %, B 75–100 %",
        _pair(a, b),
        verdict,
        lower_reason(verdict, b, a, ("B", "A")),
    )


VARIANT_CLAIMS = (  # (claim, metric, target, lowest)
    ("D gives the lowest V_I,max", "vi_max_mps", "D", True),
    ("D gives the lowest H_d,max", "hd_max_m", "D", True),
    ("E gives the largest a_z,max", "az_max_mps2", "E", False),
    ("E gives the largest α_max", "alpha_max_deg", "E", False),
)
GROUP_CLAIMS = (  # (claim, metric, low group, high group)
    ("C and F: smaller a_z,max than D and E", "az_max_mps2", "CF", "DE"),
    ("C and F: larger H_d,max than D and E", "hd_max_m", "DE", "CF"),
    ("C and F: larger V_I,max than D and E", "vi_max_mps", "DE", "CF"),
)


def _variant_values(t: Tables, metric: str, source: str) -> dict[str, Value]:
    keys = list(dict.fromkeys(t.table8["priority"]))
    if source == "paper":
        return {k: Value(paper_of(t.table8, "priority", k, "mean", metric)) for k in keys}
    return {k: value_of(t.table8, "priority", k, "mean", metric) for k in keys}


def _values_text(values: dict[str, Value], digits: int = 2) -> str:
    return ", ".join(f"{k} {v.text(digits)}" for k, v in values.items())


def variant_findings(t: Tables, crit: Criteria) -> list[Finding]:
    """Table 8 and Fig. 11: the expected directions of the priority variants C–F."""
    if t.table8.empty or not set("CDEF") <= set(t.table8["priority"]):
        return [Finding("Table 8", "priority variants C–F", "", "", "n/a")]
    alpha = crit.alpha
    checks = [
        (claim, metric, lambda v, target=target, lowest=lowest: extreme(v, target, lowest, alpha))
        for claim, metric, target, lowest in VARIANT_CLAIMS
    ] + [
        (claim, metric, lambda v, lo=low, hi=high: groups_lower(v, list(lo), list(hi), alpha))
        for claim, metric, low, high in GROUP_CLAIMS
    ]
    out = []
    for claim, metric, check in checks:
        ours, paper = _variant_values(t, metric, "ours"), _variant_values(t, metric, "paper")
        verdict = check(ours)
        text = (_values_text(paper), _values_text(ours))
        reason = "" if verdict in ("yes", "n/a") else spread_reason(ours, alpha)
        out.append(Finding("Table 8", claim, *text, verdict, reason))
    return out


def runtime_findings(t: Tables, crit: Criteria) -> list[Finding]:
    """Table 5: evaluation dominates; it rises once the ±20 % cases fly; fc costs little."""
    steps = t.table5.set_index("step")
    ours = steps["ours_mean_s"]
    paper = steps["paper_s"]
    parts = list(TIMING_KEYS)
    share = ours["evaluation"] / ours[parts].sum()
    paper_share = paper["evaluation"] / paper[parts].sum()
    fc_cheap = ours["comprehensive_fitness"] <= ours[parts[1:]].min()
    share_verdict = "yes" if share >= crit.evaluation_share else "no"
    fc_verdict = (
        "yes"
        if fc_cheap
        else ("partly" if ours["comprehensive_fitness"] < 0.01 * ours[parts].sum() else "no")
    )
    cheapest = min(parts[1:], key=lambda k: ours[k])
    return [
        Finding(
            "Table 5",
            "fitness evaluation dominates a generation's run time",
            f"{paper_share:.2%} of the steps' time",
            f"{share:.2%}",
            share_verdict,
            ""
            if share_verdict == "yes"
            else f"evaluation {ours['evaluation']:.3g} s of {ours[parts].sum():.3g} s per "
            f"generation, below the plan's {crit.evaluation_share:.0%}",
        ),
        _rise_finding(ours, paper, crit),
        Finding(
            "Table 5",
            "the comprehensive fitness (Strategy B's addition) is the cheapest step",
            f"{paper['comprehensive_fitness']:.2g} s",
            f"{ours['comprehensive_fitness']:.2g} s",
            fc_verdict,
            ""
            if fc_verdict == "yes"
            else f"{cheapest} is cheaper ({ours[cheapest]:.2g} s per generation)",
        ),
    ]


def _rise_finding(ours: pd.Series, paper: pd.Series, crit: Criteria) -> Finding:
    """Evaluation per generation before and after the ±20 % cases start."""
    before, after = ours["evaluation_nominal_only"], ours["evaluation_all_cases"]
    paper_rise = paper["evaluation_all_cases"] / paper["evaluation_nominal_only"]
    claim = "evaluation per generation rises once the ±20 % cases are flown"
    expected = (
        f"~{paper['evaluation_nominal_only']:g} s → ~{paper['evaluation_all_cases']:g} s"
        f" (×{paper_rise:.1f})"
    )
    if not (math.isfinite(before) and math.isfinite(after)):
        missing = "nominal-only" if not math.isfinite(before) else "all-case"
        return Finding(
            "Table 5", claim, expected, f"no {missing} generation after generation 0", "n/a",
            "the plan's runs are too short to have generations of both phases",
        )  # fmt: skip
    rise = after / before
    verdict = "yes" if rise >= crit.evaluation_rise else "partly" if rise > 1 else "no"
    reason = (
        ""
        if verdict == "yes"
        else f"×{rise:.2f} per generation, below the plan's ×{crit.evaluation_rise:g}"
    )
    ours_text = f"{before:.3f} s → {after:.3f} s (×{rise:.1f})"
    return Finding("Table 5", claim, expected, ours_text, verdict, reason)


def monte_carlo_findings(t: Tables, crit: Criteria) -> list[Finding]:
    """Table 9 for each noise mode: every run succeeds; the extremes beside the paper's."""
    return [f for noise in t.table9 for f in _mc_findings(t, crit, noise)]


def _mc_findings(t: Tables, crit: Criteria, noise: str) -> list[Finding]:
    rows = t.table9[noise].set_index("metric")
    rate = rows.loc["success_rate"]
    verdict = (
        "yes"
        if rate["max_all"] >= 1.0
        else ("partly" if rate["max_all"] >= crit.mc_partly_rate else "no")
    )
    where = f"Table 9 ({noise} noise)"
    out = [
        Finding(
            where,
            "every Monte Carlo run pulls up successfully",
            f"{rate['paper']:.0%} of 100",
            f"{int(rate['run_all'])}/{int(rate['runs'])} = {rate['max_all']:.0%} (95 % Wilson "
            f"{rate['rate_low']:.0%}–{rate['rate_high']:.0%})",
            verdict,
            "" if verdict == "yes" else _mc_reason(t, noise),
        )
    ]
    column, runs = ("max_successful", "successful runs") if rate["run_all"] else ("max_all", "runs")
    info = t.mc_failures.get(noise, {})
    for metric in METRIC_NAMES:
        ours, paper = float(rows.loc[metric, column]), float(rows.loc[metric, "paper"])
        v = close(ours, paper, crit) if column == "max_successful" else "n/a"
        out.append(
            Finding(
                where,
                f"the worst {LABELS[metric]} over the {runs} matches the paper's",
                f"{paper:g}",
                f"{ours:.2f}",
                v,
                "" if v == "yes" else _extreme_reason(metric, ours, paper, info, column),
            )
        )
    return out


def _extreme_reason(
    metric: str, ours: float, paper: float, info: dict[str, Any], column: str
) -> str:
    """Our Monte Carlo extreme against the paper's, and the stage-3 entry state (samples.csv)
    of the run that set it beside the successful runs' median entry."""
    gap = ours - paper
    text = f"ours {ours:.2f} vs {paper:g}: {gap:+.3g} ({gap / paper:+.0%})"
    if column == "max_all":
        return (
            f"no run succeeded, {text} is the extreme of failed drops (their median stage-3 "
            f"entry at V_I {_num(info.get('entry_ias_failed_mps'))} m/s, α "
            f"{_num(info.get('entry_alpha_failed_deg'))}°)"
        )
    worst = info.get("worst", {}).get(metric)
    if worst is None:
        return text
    text += (
        f"; the run that set it (sample {worst['sample']}) entered stage 3 at V_I "
        f"{_num(worst['ias_mps'])} m/s, α {_num(worst['alpha_deg'])}°, the successful runs at a "
        f"median {_num(info['entry_ias_ok_mps'])} m/s, {_num(info['entry_alpha_ok_deg'])}°"
    )
    if metric == "alpha_max_deg":
        text += f"; its α_max − α at entry = {worst['value'] - worst['alpha_deg']:+.1f}°"
    return text


def _mc_reason(t: Tables, noise: str) -> str:
    """Why Monte Carlo runs failed (samples.csv): by what; the noise σ; the stage-3 entry
    (time, V_I, α) of the failed runs against the successful ones; early entries; success in
    calm and windy draws; the same draws with the robust gains and study, if flown."""
    info = t.mc_failures.get(noise, {})
    kinds = info.get("kinds", {})
    text = "failed runs (samples.csv): " + ", ".join(f"{n} by {k}" for k, n in kinds.items())
    if "entry_ias_failed_mps" not in info:
        return text
    ok = (
        f"{_num(info['t_pullup_ok_s'])} s at {_num(info['entry_ias_ok_mps'])} m/s, "
        f"{_num(info['entry_alpha_ok_deg'])}° by the successful ones"
        if math.isfinite(info["entry_ias_ok_mps"])
        else "no successful run"
    )
    text += (
        f"; noise σ_θ {info['theta_sd_deg']:.3g}°, σ_V {info['ias_sd_mps']:.3g} m/s; stage 3 "
        f"entered after a median {_num(info['t_pullup_failed_s'])} s at V_I "
        f"{_num(info['entry_ias_failed_mps'])} m/s, α {_num(info['entry_alpha_failed_deg'])}° "
        f"by the failed runs, {ok}; {info['early_runs']} runs entered within "
        f"{info['early_entry_s']:g} s of release, {info['early_ok']} of them succeeded; success "
        f"{_share(info['ok_calm'])} with wind ≤ {info['wind_mid_mps']:g} m/s, "
        f"{_share(info['ok_windy'])} above"
    )
    robust = t.table9.get(f"robust-{noise}")
    if robust is not None:
        rate = robust.set_index("metric").loc["success_rate"]
        text += (
            f"; the robust gains and study (stage-3 airspeed gate, data/studies/robust.toml) "
            f"pass {int(rate['run_all'])}/{int(rate['runs'])} of the same draws"
        )
    return text


def _num(value: float | None, digits: int = 1) -> str:
    return "—" if value is None or not math.isfinite(value) else f"{value:.{digits}f}"


def _share(value: float) -> str:
    return "—" if not math.isfinite(value) else f"{value:.0%}"


REPLAY_CLAIMS = (  # (claim, metric, kind): kind bias>0, bias<0, wider, earlier
    ("the log's V_I,max is higher than the simulation's", "vi_max_mps", "higher"),
    ("the log's H_d,max is lower than the simulation's", "hd_max_m", "lower"),
    ("the log's pitch-rate range R_q is wider", "rq_dps", "higher"),
    ("the log's |a_z|max is lower", "az_max_mps2", "lower"),
    ("the log's elevator-command range R_δe is wider", "rde_deg", "higher"),
    ("the log enters the pull-up earlier (t_pullup)", "t_pullup_s", "lower"),
)


def replay_findings(
    t: Tables, crit: Criteria, mode: str = "closed", synthetic: bool = False
) -> list[Finding]:
    """Table 10: the directions of the flight test against the simulation, on our log. On a
    synthetic log (made by this model) a direction says nothing about the paper's claim: its
    verdict is `n/a (synthetic log)`, with the numbers kept."""
    if mode not in t.table10:
        return []
    frame = t.table10[mode].set_index("metric")
    out = []
    for claim, metric, kind in REPLAY_CLAIMS:
        row = frame.loc[metric]
        diff = float(row["log"] - row["sim"])
        wanted = 1.0 if kind == "higher" else -1.0
        verdict = SYNTHETIC if synthetic else same_sign(diff, wanted)
        out.append(
            Finding(
                f"Table 10 ({mode})",
                claim,
                _paper_pair(row, metric),
                f"log {row['log']:.2f} vs sim {row['sim']:.2f}",
                verdict,
                _replay_reason(verdict, diff, row),
            )
        )
    row = frame.loc["d_pullup_s"]
    verdict = SYNTHETIC if synthetic else close(float(row["log"]), float(row["sim"]), crit)
    out.append(
        Finding(
            f"Table 10 ({mode})",
            "the pull-up lasts about as long in the log as in the simulation",
            f"test {row['paper_log']:g} s vs sim {row['paper_sim']:g} s",
            f"log {row['log']:.2f} s vs sim {row['sim']:.2f} s",
            verdict,
            _replay_reason(verdict, float(row["log"] - row["sim"]), row),
        )
    )
    return out


def _replay_reason(verdict: str, diff: float, row: pd.Series) -> str:
    if verdict == "yes":
        return ""
    bias = f"log − sim = {diff:+.3g} ({row['bias_pct']:+.1f} % of the simulation)"
    if verdict == SYNTHETIC:
        return f"{bias}; the log was made by this model (its notes say so), not flown"
    return f"{bias}, the paper's bias {row['paper_bias_pct']:+.1f} %"


def _paper_pair(row: pd.Series, metric: str) -> str:
    if metric == "t_pullup_s":
        return "test 1.7 s earlier"
    if math.isfinite(row["paper_sim"]):
        return f"test {row['paper_log']:g} vs sim {row['paper_sim']:g}"
    return f"test {row['paper_bias_pct']:+g} %"


def findings(t: Tables, crit: Criteria, synthetic_log: bool = False) -> list[Finding]:
    """Every finding, section by section (`synthetic_log`: the replayed log's notes say it was
    simulated, not flown)."""
    return [
        *strategy_findings(t, crit),
        *variant_findings(t, crit),
        *runtime_findings(t, crit),
        *monte_carlo_findings(t, crit),
        *replay_findings(t, crit, synthetic=synthetic_log),
    ]
