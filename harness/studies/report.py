"""The reproduction report (`docs/reproduction/REPORT.md`): every table beside the paper's, the
figures, the commands and seeds, the wall time, and the findings with their verdicts.

A finding is one claim of the paper (e.g. "B ends with a lower a_z,max than A") checked on our
tables: `yes` (reproduced), `partly` (the direction holds but within the seed-to-seed scatter,
or a number lies between the close and the far tolerance of the plan), `no`, or `n/a` (no data).
"""

from __future__ import annotations

import math
import os
import shutil
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd
from PIL import Image

from harness.common.figures import save_figure
from harness.common.files import write_atomic, write_csv_atomic, write_text_atomic
from harness.nsga2 import TIMING_KEYS
from harness.runs.tasks import METRIC_NAMES
from harness.studies import verdicts
from harness.studies.reproduction import (
    INVOCATIONS,
    RUNS_DIR,
    Criteria,
    InvocationLog,
    ReplayRun,
    StudyRun,
    Tables,
    TuneRun,
    collect_tables,
    default_plan_path,
    marker_wall,
    mc_runs,
    shares,
    shown,
    strategy_runs,
    wall_total,
)
from harness.studies.verdicts import (
    SYNTHETIC,
    Value,
    close_reason,
    extreme,
    groups_lower,
    lower,
    lower_reason,
    spread_reason,
)
from harness.tuning.plots import METRIC_PANELS

REPORT = "REPORT.md"
LABELS = dict(METRIC_PANELS)
UNITS = {"az_max_mps2": "m/s²", "vi_max_mps": "m/s", "hd_max_m": "m", "alpha_max_deg": "°"}
STRATEGY_COLORS = {"A": "tab:blue", "B": "tab:red"}

# Reasons kept for the Monte Carlo findings (their own section; every other reason is computed
# from the runs by harness.studies.verdicts).
MODEL_REASON = (
    "our aircraft is generated from the published geometry (the paper's CFD tables are not "
    "published), so the optimum of the a_z / V_I / H_d / α trade sits elsewhere"
)
ALPHA_REASON = (
    "with the stated 22 m/s stall speed a 2.5–3 g pull-up near 40 m/s needs C_L ≈ 0.85–1.1, "
    "i.e. α ≈ 7–9°, not 3.5–4° (aircraft/tandem_uav/README.md): "
    "α_max is the binding criterion of this model"
)


# -- findings -----------------------------------------------------------------------------------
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
    """Verdict of "ours is the paper's number" with the plan's tolerances (studies/verdicts.py)."""
    return verdicts.close(ours, paper, crit.close_yes, crit.close_partly, sd, crit.close_sd)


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
        verdict = close(ours.mean, paper, crit, ours.sd if ours.n > 1 else None)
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
            f"; the rp = 1 share ends at A {share[0].text()}, B {share[1].text()} "
            "(paper: A ≥ 0.85)"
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
            "" if verdict == "yes" else _mc_reason(t.mc_failures.get(noise, {}), noise),
        )
    ]
    column, runs = ("max_successful", "successful runs") if rate["run_all"] else ("max_all", "runs")
    for metric in METRIC_NAMES:
        ours, paper = float(rows.loc[metric, column]), float(rows.loc[metric, "paper"])
        v = close(ours, paper, crit) if column == "max_successful" else "n/a"
        why = ALPHA_REASON if metric == "alpha_max_deg" else MODEL_REASON
        if column == "max_all":
            why = "no run succeeded: these are the extremes of failed drops"
        out.append(
            Finding(
                where,
                f"the worst {LABELS[metric]} over the {runs} matches the paper's",
                f"{paper:g}",
                f"{ours:.2f}",
                v,
                "" if v == "yes" else why,
            )
        )
    return out


def _mc_reason(info: dict[str, Any], noise: str) -> str:
    """Why Monte Carlo runs failed: by what, and what the noise did to the pull-up entry."""
    kinds = info.get("kinds", {})
    text = "failed runs (samples.csv): " + ", ".join(f"{n} by {k}" for k, n in kinds.items())
    t_bad, t_ok = info.get("t_pullup_failed_s", math.nan), info.get("t_pullup_ok_s", math.nan)
    if noise == "snr-measured":
        return (
            f"{text}. Relative to the signal's RMS, 1 dB white noise has σ_θ = "
            f"{info['theta_sd_deg']:.0f}° and "
            f"σ_V = {info['ias_sd_mps']:.0f} m/s: the sensed θ trips the stage-3 threshold "
            f"right after release (median {t_bad:.2f} s), the pull-up starts at almost zero "
            "airspeed and α runs away; the paper's noise was presumably band-limited"
        )
    early = (
        f"; {info['early_runs']} runs entered the pull-up within {info['early_entry_s']:g} s of "
        f"release and {info['early_ok']} of them succeeded (median entry {t_bad:.2f} s failed, "
        f"{t_ok:.2f} s successful): stage 3 at low airspeed lets α run away; success "
        f"{info['ok_calm']:.0%} with wind ≤ {info['wind_mid_mps']:g} m/s, {info['ok_windy']:.0%} "
        "above: the steady wind at release turns the falling UAV past θ = −70° before it has "
        "airspeed, so the paper's θ-only stage-3 entry starts the pull-up at ~10 m/s (the "
        "tether is not the cause: released without a hang as many runs fail); a minimum "
        "sensed airspeed for stage 3 (`stages.pullup_min_ias_mps`, data/studies/robust.toml) "
        "removes most of these failures (docs/monte-carlo.md)"
    )
    return f"{text}{early}"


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


# -- figures ------------------------------------------------------------------------------------
def share_figure(study_run: StudyRun) -> plt.Figure:
    """Fig. 7 across seeds: the rp = 1 share per generation of every A and B run, with the
    paper's stable generations."""
    ctx = study_run.ctx
    runs = strategy_runs(ctx.plan)
    fig, ax = plt.subplots(figsize=(9, 4))
    for run, share in shares(runs, ctx).items():
        color = STRATEGY_COLORS.get(run.strategy, "k")
        ax.plot(
            share.index,
            share.to_numpy(),
            color=color,
            lw=1.0,
            alpha=0.8,
            label=f"{run.strategy} seed {run.seed}",
        )
    for strategy, color in STRATEGY_COLORS.items():
        gen = ctx.plan.paper["table6"].get(f"{strategy}_stable_generation")
        if gen is not None and gen < ctx.plan.sizes.generations:
            ax.axvline(gen, color=color, ls="--", lw=1.0, label=f"paper {strategy}: stable {gen}")
    ax.set_xlabel("generation")
    ax.set_ylabel("share of rp = 1 individuals")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.15))
    ax.set_title("Fig. 7 across seeds: robust individuals per generation (A blue, B red)")
    fig.tight_layout()
    return fig


def variants_figure(t: Tables) -> plt.Figure:
    """Fig. 11: final-generation Ps per priority variant — ours (blue: mean over seeds of the
    Ps mean, ± sd; grey: from the mean Ps min to min + mean Ps range) beside the paper's (black
    diamond: mean; bar: its range, centred, as the paper gives no minimum)."""
    fig, axes = plt.subplots(1, 4, figsize=(13, 3.8))
    keys = list(dict.fromkeys(t.table8["priority"]))
    x = list(range(len(keys)))
    for ax, metric in zip(axes, METRIC_NAMES):
        stat = {s: [value_of(t.table8, "priority", k, s, metric) for k in keys]
                for s in ("mean", "min", "range")}  # fmt: skip
        low = [m.mean for m in stat["min"]]
        high = [lo + r.mean for lo, r in zip(low, stat["range"])]
        paper = [paper_of(t.table8, "priority", k, "mean", metric) for k in keys]
        paper_range = [paper_of(t.table8, "priority", k, "range", metric) for k in keys]
        ax.vlines(x, low, high, color="0.6", lw=6, alpha=0.6, label="ours: Ps min–max")
        ax.errorbar(
            x,
            [m.mean for m in stat["mean"]],
            yerr=[m.sd for m in stat["mean"]],
            fmt="o",
            color="tab:blue",
            capsize=3,
            label="ours: Ps mean ± sd (seeds)",
        )
        ax.errorbar([i + 0.3 for i in x], paper, yerr=[r / 2 for r in paper_range], fmt="kD",
                    ms=4, capsize=2, label="paper: mean, range (centred)")  # fmt: skip
        ax.set_xticks(x, keys)
        ax.set_xlim(-0.5, len(keys) - 0.2)
        ax.set_title(LABELS[metric], fontsize=9)
        ax.grid(True, axis="y", alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=8, ncol=3, loc="lower center")
    fig.suptitle("Fig. 11: final-generation Ps per priority variant (Table 7)")
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    return fig


def copy_file(source: Path, target: Path) -> Path | None:
    """Copy a sub-run's figure next to the report (atomically); None when it is missing."""
    if not source.exists():
        return None
    write_atomic(target, lambda tmp: shutil.copyfile(source, tmp))
    return target


def compact_png(path: Path, colors: int = 128) -> None:
    """Rewrite a figure with an adaptive palette (a few times smaller, looks the same)."""
    with Image.open(path) as image:
        small = image.convert("RGB").quantize(colors=colors, method=Image.Quantize.MEDIANCUT)
    write_atomic(path, lambda tmp: small.save(tmp, format="PNG", optimize=True))


def write_figures(study_run: StudyRun, t: Tables) -> dict[str, Path]:
    """Every figure of the report, next to it; keys are figure ids."""
    ctx, out = study_run.ctx, study_run.ctx.out
    figures: dict[str, Path] = {}
    first = ctx.plan.sizes.seeds[0]
    for strategy in ctx.plan.runs.strategies:
        folder = ctx.folder(TuneRun(strategy, "paper", first).name)
        for stem in ("fig7_rp_counts", "fig8_final_ps", "fig10_objectives"):
            path = copy_file(folder / f"{stem}.png", out / f"{stem}_{strategy}.png")
            if path:
                figures[f"{stem}_{strategy}"] = path
    for key, make in (
        ("fig7_rp1_share", lambda: share_figure(study_run)),
        ("fig11_variants", lambda: variants_figure(t)),
    ):
        save_figure(make(), out / f"{key}.png")
        figures[key] = out / f"{key}.png"
    sources = {
        f"fig15_{kind}_{run.key}": ctx.folder(run.name) / f"{kind}.png"
        for run in mc_runs(ctx.plan)
        for kind in ("envelope", "success_map")
    }
    sources |= {
        f"fig16_replay_{m}": ctx.folder(ReplayRun(m).name) / "overlay.png"
        for m in ctx.plan.runs.replay_modes
    }
    for key, source in sources.items():
        path = copy_file(source, out / f"{key}.png")
        if path:
            figures[key] = path
    for path in figures.values():
        compact_png(path)
    return figures


# -- markdown -----------------------------------------------------------------------------------
def md_table(header: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _num(value: float, digits: int = 2) -> str:
    return "—" if not math.isfinite(value) else f"{value:.{digits}f}"


def _image(figures: dict[str, Path], key: str, caption: str) -> str:
    path = figures.get(key)
    return f"![{caption}]({path.name})\n\n*{caption}*" if path else f"*{caption}: not produced*"


VERDICT_MARK = {
    "yes": "**yes**",
    "partly": "partly",
    "inconclusive": "inconclusive",
    "no": "**no**",
    "n/a": "n/a",
    SYNTHETIC: SYNTHETIC,
}


def findings_section(items: Sequence[Finding]) -> str:
    counts = {v: sum(f.verdict == v for f in items) for v in VERDICT_MARK}
    summary = ", ".join(f"{n} {v}" for v, n in counts.items() if n)
    rows = [
        (i + 1, f.section, f.claim, f.paper, f.ours, VERDICT_MARK[f.verdict], f.reason)
        for i, f in enumerate(items)
    ]
    header = ("#", "where", "finding", "paper", "ours", "reproduced", "why not (from the runs)")
    return f"## Findings\n\n{len(items)} findings: {summary}.\n\n{md_table(header, rows)}"


def table6_section(t: Tables, figures: dict[str, Path]) -> str:
    rows = []
    for metric in METRIC_NAMES:
        cells: list[object] = [f"{LABELS[metric]}"]
        for strategy in ("A", "B"):
            for stat in ("mean", "min"):
                cells += [
                    value_of(t.table6, "strategy", strategy, stat, metric).text(3),
                    _num(paper_of(t.table6, "strategy", strategy, stat, metric), 3),
                ]
        rows.append(cells)
    header = ["metric", "A mean", "paper", "A min", "paper", "B mean", "paper", "B min", "paper"]
    seeds = t.strategy_seeds
    seed_rows = [
        (
            r.strategy,
            r.seed,
            r.n_ps,
            r.n_ps_passed,
            r.n_ps_rp1,
            r.n_ps_distinct,
            f"{r.final_rp1_share:.0%}",
            "—" if pd.isna(r.stable_generation) else int(r.stable_generation),
            *(_num(getattr(r, f"{m}_mean")) for m in METRIC_NAMES),
        )
        for r in seeds.itertuples()
    ]
    seed_header = (
        "strategy",
        "seed",
        "Ps",
        "passed",
        "rp = 1",
        "distinct",
        "final rp = 1 share",
        "stable from",
        *(f"mean {LABELS[m]}" for m in METRIC_NAMES),
    )
    conv = md_table(
        ("strategy", "stable from (per seed)", "mean ± sd", "paper"),
        [
            (r.strategy, r.per_seed, Value(r.ours_mean, r.ours_sd).text(1), f"~{r.paper:g}")
            for r in t.convergence.itertuples()
        ],
    )
    figs = "\n\n".join(
        _image(figures, f"{stem}_{s}", f"{caption}, Strategy {s} (first seed)")
        for stem, caption in (
            ("fig7_rp_counts", "Fig. 7: individuals per rp value"),
            ("fig8_final_ps", "Fig. 8: the final Ps"),
            ("fig10_objectives", "Fig. 10: Ps mean (blue) and min (red)"),
        )
        for s in ("A", "B")
    )
    return "\n\n".join(
        [
            "## Table 6: Strategy A against Strategy B (final Ps)",
            "Mean ± sd over the seeds of each run's final-generation Ps statistic (members that "
            "passed their nominal drop), beside the paper's single run.",
            md_table(header, rows),
            "Per run:",
            md_table(seed_header, seed_rows),
            "Convergence (Fig. 7): the first generation after the nominal-only phase from which "
            "the rp = 1 share of the population stays within the plan's band of its final level.",
            conv,
            _image(figures, "fig7_rp1_share", "Fig. 7 across seeds: the rp = 1 share"),
            figs,
        ]
    )


def table8_section(t: Tables, figures: dict[str, Path]) -> str:
    rows = []
    for k in dict.fromkeys(t.table8["priority"]):
        for metric in METRIC_NAMES:
            rows.append(
                (
                    k,
                    LABELS[metric],
                    value_of(t.table8, "priority", k, "mean", metric).text(2),
                    _num(paper_of(t.table8, "priority", k, "mean", metric), 2),
                    value_of(t.table8, "priority", k, "range", metric).text(2),
                    _num(paper_of(t.table8, "priority", k, "range", metric), 3),
                )
            )
    header = ("variant", "metric", "mean", "paper mean", "range", "paper range")
    return "\n\n".join(
        [
            "## Table 8: priority variants C–F (final Ps)",
            "Strategy B with the importance vectors of Table 7; mean ± sd over the seeds of the "
            "final Ps mean and range (max − min).",
            md_table(header, rows),
            _image(figures, "fig11_variants", "Fig. 11: the variants"),
        ]
    )


def table5_section(t: Tables) -> str:
    rows = [
        (r.step, Value(r.ours_mean_s, r.ours_sd_s).text(5), f"{r.paper_s:g}", r.n_runs)
        for r in t.table5.itertuples()
    ]
    return "\n\n".join(
        [
            "## Table 5: run time per generation",
            "Seconds per generation of each step, mean over the generations of each A/B run, then "
            "mean ± sd over the runs (the farm flies the drops on the study's workers; the paper: "
            "MATLAB with a Simulink executable). The nominal-only evaluation leaves out generation "
            "0, which evaluates the whole population and starts the worker processes.",
            md_table(("step", "ours (s)", "paper (s)", "runs"), rows),
        ]
    )


def _mc_label(key: str) -> str:
    """A Table 9 run key as a row label: whose gains, which noise."""
    gains, noise = (
        ("robust gains", key.removeprefix("robust-"))
        if key.startswith("robust-")
        else ("paper-mode gains", key)
    )
    return f"{gains}, `{noise}` noise"


def table9_overview(t: Tables, paper_runs: int) -> str:
    """The paper, the paper-mode gains and the robust gains side by side: success with its
    95 % Wilson interval and the extremes of the successful runs; `awgn` first."""
    keys = sorted(t.table9, key=lambda k: (k.removeprefix("robust-") != "awgn", k))
    rows = []
    for key in keys:
        frame = t.table9[key].set_index("metric")
        rate = frame.loc["success_rate"]
        success = (
            f"{int(rate['run_all'])}/{int(rate['runs'])} = {rate['max_all']:.1%} "
            f"({rate['rate_low']:.1%}–{rate['rate_high']:.1%})"
        )
        rows.append(
            (_mc_label(key), success, *(_num(frame.loc[m, "max_successful"]) for m in METRIC_NAMES))
        )
    paper = t.table9[keys[0]].set_index("metric")  # every frame holds the paper's column
    rate = paper.loc["success_rate"]
    rows.insert(
        0,
        (
            "paper (Table 9)",
            f"{rate['paper']:.0%} of {paper_runs}",
            *(f"{paper.loc[m, 'paper']:g}" for m in METRIC_NAMES),
        ),
    )
    header = ("run", "success (95 % Wilson)", *(LABELS[m] for m in METRIC_NAMES))
    return md_table(header, rows)


def table9_section(t: Tables, figures: dict[str, Path], paper_runs: int = 100) -> str:
    parts = [
        "## Table 9: Monte Carlo",
        "The same draws (seed and sample index fix every draw) flown with the paper's 1 dB SNR "
        "white noise read as MATLAB's `awgn` reads it (`awgn`: signal power 0 dBW, σ = 0.891 in "
        "deg, deg/s, m/s), with realistic MEMS sensor noise (`mems`) and with the SNR relative "
        "to each signal's RMS (`snr-measured`, σ_θ ≈ 42°). The robust gains (`tune --robust`, "
        "data/gains/README.md) fly the same draws with their own study. Extremes: the largest "
        "value over the successful runs.",
        table9_overview(t, paper_runs),
    ]
    for noise, frame in t.table9.items():
        rows = frame.set_index("metric")
        body = [
            (
                LABELS[m],
                _num(rows.loc[m, "max_all"]),
                int(rows.loc[m, "run_all"]),
                _num(rows.loc[m, "max_successful"]),
                f"{rows.loc[m, 'paper']:g}",
            )
            for m in METRIC_NAMES
        ]
        rate = rows.loc["success_rate"]
        body.append(
            (
                "success",
                f"{int(rate['run_all'])}/{int(rate['runs'])} = {rate['max_all']:.0%}"
                f" (95 % Wilson {rate['rate_low']:.1%}–{rate['rate_high']:.1%})",
                "",
                "",
                f"{rate['paper']:.0%}",
            )
        )
        kinds = t.mc_failures.get(noise, {}).get("kinds", {})
        failed = ", ".join(f"{n} by {k}" for k, n in kinds.items()) or "none"
        parts += [
            f"### {_mc_label(noise)}",
            md_table(("metric", "max, all runs", "run", "max, successful", "paper"), body),
            f"Failed runs: {failed}.",
            _image(figures, f"fig15_envelope_{noise}", f"Fig. 15: every run, {noise} noise"),
            _image(figures, f"fig15_success_map_{noise}", f"success map, {noise} noise"),
        ]
    return "\n\n".join(parts)


def table10_section(t: Tables, figures: dict[str, Path], notes: Sequence[str]) -> str:
    parts = ["## Table 10: replay of the sample log", "The log's notes: " + "; ".join(notes)]
    for mode, frame in t.table10.items():
        rows = [
            (
                r.metric,
                _num(r.sim),
                _num(r.log),
                _num(r.bias_pct, 1),
                _num(r.t_max_sim_s),
                _num(r.t_max_log_s),
                _num(r.paper_sim),
                _num(r.paper_log),
                _num(r.paper_bias_pct, 1),
            )
            for r in frame.itertuples()
        ]
        header = (
            "metric",
            "sim",
            "log",
            "bias %",
            "t sim (s)",
            "t log (s)",
            "paper sim",
            "paper test",
            "paper bias %",
        )
        parts += [
            f"### {mode} loop",
            md_table(header, rows),
            _image(figures, f"fig16_replay_{mode}", f"Fig. 16: replay, {mode} loop"),
        ]
    return "\n\n".join(parts)


def commands_section(study_run: StudyRun, invocations: Sequence[dict[str, Any]]) -> str:
    ctx = study_run.ctx
    rows = [
        (
            m["name"],
            f"{marker_wall(m):.1f}",
            "earlier" if m["name"] in study_run.skipped else "this one",
            f"`{m['command']}`",
        )
        for m in study_run.markers
    ]
    calls = [
        (
            i + 1,
            inv["started_utc"],
            f"{inv['wall_s']:.1f}",
            inv["ran"],
            inv["skipped"],
            "yes" if inv.get("finished") else "no (stopped)",
        )
        for i, inv in enumerate(invocations)
    ]
    s = ctx.plan.sizes
    return "\n\n".join(
        [
            "## Commands, seeds and wall time",
            f"Plan `{ctx.plan.source.name}` ({'quick' if ctx.plan.quick else 'full'}), study "
            f"`{Path(str(ctx.plan.study.source)).name}`: Strategies "
            f"{', '.join(ctx.plan.runs.strategies)} with seeds {list(s.seeds)}, variants "
            f"{', '.join(ctx.plan.runs.variants)} (Strategy {ctx.plan.runs.variant_strategy}) with "
            f"seeds {list(s.variant_seeds)}, population {s.population} × {s.generations} "
            f"generations; Monte Carlo {s.mc_runs} runs, seed {ctx.plan.runs.mc_seed}, noise "
            f"{', '.join(ctx.plan.runs.mc_noise)}; replay modes "
            f"{', '.join(ctx.plan.runs.replay_modes)}.",
            "Each sub-run is equivalent to the command beside it (its folder under "
            f"`{RUNS_DIR}/`, not committed: histories and checkpoints).",
            md_table(("sub-run", "wall (s)", "run in invocation", "equivalent command"), rows),
            "Invocations of the study command (a killed run resumes where it stopped):",
            md_table(
                ("#", "started (UTC)", "wall (s)", "sub-runs run", "skipped", "reached the report"),
                calls,
            ),
        ]
    )


def write_tables(t: Tables, items: Sequence[Finding], out: Path) -> None:
    frames = {
        "table6.csv": t.table6,
        "table6_seeds.csv": t.strategy_seeds,
        "convergence.csv": t.convergence,
        "table8.csv": t.table8,
        "table8_seeds.csv": t.variant_seeds,
        "table5.csv": t.table5,
        "findings.csv": pd.DataFrame([asdict(f) for f in items]),
    }
    frames |= {f"table10_{mode}.csv": frame for mode, frame in t.table10.items()}
    frames |= {f"table9_{noise}.csv": frame for noise, frame in t.table9.items()}
    for name, frame in frames.items():
        write_csv_atomic(out / name, frame)


def write_report(study_run: StudyRun) -> Path:
    """Collect the tables, draw the figures, write the CSV tables and REPORT.md; return it."""
    ctx = study_run.ctx
    tables = collect_tables(study_run)
    notes = _log_notes(study_run)
    synthetic = any("synthetic" in note.lower() for note in notes)
    items = findings(tables, ctx.plan.criteria, synthetic)
    figures = write_figures(study_run, tables)
    write_tables(tables, items, ctx.out)
    log = study_run.log or InvocationLog(ctx.out / RUNS_DIR / INVOCATIONS)
    invocations = log.update(study_run, finished=True)
    text = (
        "\n\n".join(
            [
                _header(study_run, invocations),
                findings_section(items),
                table6_section(tables, figures),
                table8_section(tables, figures),
                table5_section(tables),
                table9_section(tables, figures, ctx.plan.study.monte_carlo.paper.runs),
                table10_section(tables, figures, notes),
                commands_section(study_run, invocations),
            ]
        )
        + "\n"
    )
    path = ctx.out / REPORT
    write_text_atomic(path, text)
    return path


def _log_notes(study_run: StudyRun) -> list[str]:
    for marker in study_run.markers:
        if marker["name"].startswith("replay-"):
            return list(marker["summary"].get("log_notes", []))
    return []


def _header(study_run: StudyRun, invocations: Sequence[dict[str, Any]]) -> str:
    ctx = study_run.ctx
    working = [inv for inv in invocations if inv["ran"] > 0]
    total = sum(inv["wall_s"] for inv in working) or wall_total(study_run)
    killed = sum(not inv.get("finished", True) for inv in working)
    mc = next((m for m in study_run.markers if m["name"].startswith("monte-carlo-")), None)
    gains = mc["summary"]["gains"] if mc else "—"
    values = mc["summary"].get("gains_values", {}) if mc else {}
    rp = next((m for m in study_run.markers if m["name"].startswith("replay-")), None)
    replay_gains = rp["summary"]["gains"] if rp else "—"
    quick = (
        "\n\n**QUICK PLAN**: a smoke test of the pipeline, far too small to compare with the paper."
        if ctx.plan.quick
        else ""
    )
    return "\n\n".join(
        [
            "# Reproduction of Zhang et al., Drones 2025, 9, 679" + quick,
            f"Written by `{study_command(study_run)}` on "
            f"{datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC. Every number below comes from the "
            "sub-runs listed at the end; nothing is edited by hand.",
            f"**Wall time of the whole study: {total / 60:.1f} min** ({total:.0f} s on "
            f"{_cores()} cores, from the start of the study command to its report, over the "
            f"{len(working)} invocation(s) that ran sub-runs, {killed} of them stopped and "
            "resumed). Invocations that found every sub-run finished and only rewrote the report "
            "are listed at the end, not counted.",
            f"Gains of the Monte Carlo: {gains} ({_gains_text(values)}). Gains of the replay: "
            f"{replay_gains}, the controller that flew the sample log.",
        ]
    )


def study_command(study_run: StudyRun) -> str:
    """The command line that ran this study."""
    ctx = study_run.ctx
    parts = ["pullup-jsb study paper", f"--out {ctx.out}"]
    if ctx.workers is not None:
        parts.append(f"--workers {ctx.workers}")
    if ctx.plan.quick:
        parts.append("--quick")
    if ctx.plan.source != default_plan_path():
        parts.append(f"--plan {shown(ctx.plan.source)}")
    return " ".join(parts)


def _gains_text(values: dict[str, float]) -> str:
    return ", ".join(f"{k} {v:.4g}" for k, v in values.items()) or "—"


def _cores() -> int:
    return os.cpu_count() or 1
