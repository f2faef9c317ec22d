"""The report of `pullup-jsb study priority` (`docs/reproduction/priority/REPORT.md`).

Per finished sub-run: the final Ps (members that passed their nominal drop), its hypervolume
(pymoo's HV of the members with rp = 1 on a_z, V_I, H_d, α each divided by its success limit of
Table 2, reference point 1 = the limits), the rp = 1 share per generation and the generation
from which it is stable (Fig. 7). Each claim of the paper is a difference between two groups of
seeds, judged by Welch's t: `yes` when it has the paper's direction with p < alpha, `no` when it
has the opposite direction with p < alpha, else `inconclusive` (inside the seed scatter).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from harness.common.figures import save_figure
from harness.common.files import write_csv_atomic, write_text_atomic
from harness.common.stats import (
    Difference,
    combine,
    mean_sd,
    pm,
    welch,
)
from harness.common.stats import difference_verdict as verdict
from harness.runs.tasks import METRIC_NAMES
from harness.studies.framework import RUNS_DIR, finished_utc, shown
from harness.studies.markdown import md_table
from harness.studies.priority_study import PriorityPlan, PriorityRun, ReadingRun, sub_runs
from harness.studies.reproduction import final_ps, rp1_share, stable_generation
from harness.tuning.job import HISTORY, read_history
from harness.tuning.plots import METRIC_PANELS

REPORT = "REPORT.md"
LABELS = dict(METRIC_PANELS)


# -- per run ------------------------------------------------------------------------------------
def hypervolume(ps: pd.DataFrame, limits: Sequence[float]) -> float:
    """HV of the rp = 1 members' (a_z, V_I, H_d, α) / limits, reference point 1 (0: none)."""
    from pymoo.indicators.hv import HV

    robust = ps[ps["rp"] == 1.0]
    if robust.empty:
        return 0.0
    F = robust[list(METRIC_NAMES)].to_numpy(dtype=float) / np.asarray(limits, dtype=float)
    return float(HV(ref_point=np.ones(len(METRIC_NAMES)))(F))


def limits_of(plan: PriorityPlan) -> tuple[float, ...]:
    s = plan.study.success
    return (s.az_max_mps2, s.vi_max_mps, s.hd_max_m, s.alpha_max_deg)


def run_row(run: ReadingRun, history: pd.DataFrame, plan: PriorityPlan) -> dict[str, object]:
    """Final-Ps means, rp = 1 share, stable generation (the generation count when never) and
    hypervolume of one run."""
    ps = final_ps(history, plan.study.objectives.failed_value)
    last = history[history["generation"] == history["generation"].max()]
    crit, n_gens = plan.criteria, plan.sizes.generations
    start = round(plan.study.ga.nominal_only_fraction * n_gens)
    stable = stable_generation(rp1_share(history), start, crit.stable_band, crit.final_window)
    row: dict[str, object] = {
        "reading": run.reading.name,
        "priority": run.priority,
        "seed": run.seed,
        "n_ps_passed": len(ps),
        "final_rp1_share": float((last["rp"] == 1.0).mean()),
        "stable_generation": n_gens if stable is None else stable,
        "never_stable": stable is None,
        "hv": hypervolume(ps, limits_of(plan)),
    }
    for metric in METRIC_NAMES:
        row[metric] = float(ps[metric].mean()) if len(ps) else math.nan
    return row


@dataclass
class PriorityTables:
    """One row per finished run, and the rp = 1 share per generation of each."""

    runs: pd.DataFrame
    shares: pd.DataFrame


def collect(study_run: PriorityRun) -> PriorityTables:
    rows, shares = [], []
    for run in sub_runs(study_run.plan):
        if run.name not in study_run.markers:
            continue
        history = read_history(study_run.folder(run) / HISTORY)
        rows.append(run_row(run, history, study_run.plan))
        share = rp1_share(history).rename("share").reset_index()
        shares.append(share.assign(reading=run.reading.name, priority=run.priority, seed=run.seed))
    columns = ["reading", "priority", "seed", "generation", "share"]
    return PriorityTables(
        pd.DataFrame(rows),
        pd.concat(shares, ignore_index=True)[columns] if shares else pd.DataFrame(columns=columns),
    )


@dataclass(frozen=True)
class Finding:
    section: str
    reading: str
    claim: str
    paper: str
    ours: str
    verdict: str


# -- findings -----------------------------------------------------------------------------------
TABLE8_EXTREMES = (  # (claim, metric, variant, lowest)
    ("D gives the lowest V_I,max", "vi_max_mps", "D", True),
    ("D gives the lowest H_d,max", "hd_max_m", "D", True),
    ("E gives the largest a_z,max", "az_max_mps2", "E", False),
    ("E gives the largest α_max", "alpha_max_deg", "E", False),
)
TABLE8_GROUPS = (  # (claim, metric); C and F against D and E, larger when not "smaller"
    ("C and F: smaller a_z,max than D and E", "az_max_mps2", True),
    ("C and F: larger H_d,max than D and E", "hd_max_m", False),
    ("C and F: larger V_I,max than D and E", "vi_max_mps", False),
)
STEERED = {"C": "az_max_mps2", "D": "vi_max_mps", "E": "hd_max_m", "F": "alpha_max_deg"}


def _values(runs: pd.DataFrame, reading: str, priorities: Sequence[str], column: str):
    mask = (runs["reading"] == reading) & runs["priority"].isin(list(priorities))
    return runs.loc[mask, column].to_numpy(dtype=float)


def _paper_mean(plan: PriorityPlan, variant: str, metric: str) -> float:
    return plan.paper["table8"][f"{variant}_mean"][METRIC_NAMES.index(metric)]


def _reasons(diffs: Sequence[Difference]) -> str:
    return "; ".join(d.text() for d in diffs)


def variant_findings(t: PriorityTables, plan: PriorityPlan, reading: str) -> list[Finding]:
    """Table 8's orderings and the steering of each variant against the control."""
    runs, alpha, out = t.runs, plan.criteria.alpha, []
    for v, metric in STEERED.items():
        d = welch(
            _values(runs, reading, [v], metric),
            _values(runs, reading, [plan.control], metric),
            (v, plan.control),
        )
        paper = "higher importance of the objective lowers it"
        claim = f"{v} (importance on {LABELS[metric]}) lowers it against the control"
        out.append(Finding("Table 8", reading, claim, paper, d.text(), verdict(d, True, alpha)))
    for claim, metric, target, lowest in TABLE8_EXTREMES:
        others = [v for v in plan.variants if v != target]
        diffs = [
            welch(
                _values(runs, reading, [target], metric),
                _values(runs, reading, [o], metric),
                (target, o),
            )
            for o in others
        ]
        paper = ", ".join(f"{v} {_paper_mean(plan, v, metric):.2f}" for v in plan.variants)
        v = combine([verdict(d, lowest, alpha) for d in diffs])
        out.append(Finding("Table 8", reading, claim, paper, _reasons(diffs), v))
    for claim, metric, smaller in TABLE8_GROUPS:
        d = welch(
            _values(runs, reading, ["C", "F"], metric),
            _values(runs, reading, ["D", "E"], metric),
            ("C+F", "D+E"),
        )
        paper = ", ".join(f"{v} {_paper_mean(plan, v, metric):.2f}" for v in plan.variants)
        out.append(Finding("Table 8", reading, claim, paper, d.text(), verdict(d, smaller, alpha)))
    return out


def _dominance_pairs(plan: PriorityPlan) -> list[tuple[str, str]]:
    """(A reading, B reading) pairs of the convergence runs with the same failed_dominance."""
    readings = [plan.readings[r] for r in plan.convergence]
    return [
        (a.name, b.name)
        for a in readings
        if a.strategy == "A"
        for b in readings
        if b.strategy == "B" and b.failed_dominance == a.failed_dominance
    ]


def convergence_findings(t: PriorityTables, plan: PriorityPlan) -> list[Finding]:
    """Fig. 7: A's share ≥ 85 %, B converges later than A and ends lower; constrained
    domination against plain (share and hypervolume)."""
    runs, crit, prio = t.runs, plan.criteria, plan.convergence_priority
    paper6 = plan.paper["table6"]
    out = []
    for a in dict.fromkeys(a for a, _ in _dominance_pairs(plan)):
        share = _values(runs, a, [prio], "final_rp1_share")
        out.append(_share_floor(a, share, crit.share_high, crit.alpha))
    for a, b in _dominance_pairs(plan):
        stable = welch(
            _values(runs, b, [prio], "stable_generation"),
            _values(runs, a, [prio], "stable_generation"),
            (b, a),
        )
        paper = f"B ~{paper6['B_stable_generation']} vs A ~{paper6['A_stable_generation']}"
        claim = "B's rp = 1 share becomes stable later than A's"
        out.append(
            Finding("Fig. 7", b, claim, paper, stable.text(1), verdict(stable, False, crit.alpha))
        )
        final = welch(
            _values(runs, b, [prio], "final_rp1_share"),
            _values(runs, a, [prio], "final_rp1_share"),
            (b, a),
        )
        claim = "B ends with a lower rp = 1 share than A"
        out.append(
            Finding(
                "Fig. 7",
                b,
                claim,
                "A ≥ 85 %, B 75–100 %",
                final.text(),
                verdict(final, True, crit.alpha),
            )
        )
    return out + constrained_findings(t, plan)


def _share_floor(reading: str, share: np.ndarray, floor: float, alpha: float) -> Finding:
    """A's final share against the paper's floor: the (1 − alpha) t-interval of the mean wholly
    above (yes), wholly below (no), or across it (inconclusive)."""
    from scipy import stats

    n = len(share)
    mean = float(share.mean()) if n else math.nan
    half = (
        float(stats.t.ppf(1 - alpha / 2, n - 1) * share.std(ddof=1) / math.sqrt(n))
        if n > 1
        else math.nan
    )
    lo, hi = mean - half, mean + half
    v = "yes" if lo >= floor else ("no" if hi < floor else "inconclusive")
    v = v if n > 1 else "n/a"
    ours = f"{mean:.2f} (n {n}, {100 * (1 - alpha):.0f} % t-interval {lo:.2f}–{hi:.2f})"
    claim = f"A's final rp = 1 share is at least {floor:.0%}"
    return Finding("Fig. 7", reading, claim, f"≥ {floor:.0%}", ours, v)


def constrained_findings(t: PriorityTables, plan: PriorityPlan) -> list[Finding]:
    """Each constrained reading against the same reading with plain domination: final share
    and hypervolume (the improvement is expected to raise both)."""
    runs, alpha, prio, out = t.runs, plan.criteria.alpha, plan.convergence_priority, []
    by_keys = {
        (r.strategy, r.fc_role, r.segments, r.failed_dominance): r.name
        for r in (plan.readings[n] for n in plan.convergence)
    }
    for (strategy, role, seg, dom), name in by_keys.items():
        plain = by_keys.get((strategy, role, seg, "paper"))
        if dom != "constrained" or plain is None:
            continue
        for column, what in (("final_rp1_share", "rp = 1 share"), ("hv", "hypervolume")):
            d = welch(
                _values(runs, name, [prio], column),
                _values(runs, plain, [prio], column),
                (name, plain),
            )
            claim = f"constrained domination raises the final {what}"
            out.append(
                Finding("improvement", name, claim, "—", d.text(3), verdict(d, False, alpha))
            )
    return out


def findings(t: PriorityTables, plan: PriorityPlan) -> list[Finding]:
    items = convergence_findings(t, plan)
    for reading in plan.variant_readings:
        items += variant_findings(t, plan, reading)
    return items


# -- figures ------------------------------------------------------------------------------------
def share_figure(t: PriorityTables, plan: PriorityPlan) -> plt.Figure:
    """Fig. 7 across readings: mean rp = 1 share per generation over the seeds, ± 1 sd."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    shares = t.shares[t.shares["priority"] == plan.convergence_priority]
    for reading in plan.convergence:
        frame = shares[shares["reading"] == reading]
        if frame.empty:
            continue
        stats = frame.groupby("generation")["share"].agg(["mean", "std"])
        style = "--" if plan.readings[reading].failed_dominance == "constrained" else "-"
        (line,) = ax.plot(
            stats.index, stats["mean"], style, label=f"{reading} (n {frame.seed.nunique()})"
        )
        ax.fill_between(
            stats.index,
            stats["mean"] - stats["std"].fillna(0),
            stats["mean"] + stats["std"].fillna(0),
            color=line.get_color(),
            alpha=0.12,
        )
    ax.axhline(plan.criteria.share_high, color="grey", lw=0.8, ls=":")
    ax.set(
        xlabel="generation",
        ylabel="share of rp = 1",
        ylim=(0, 1.02),
        title="Fig. 7 by reading: share of the population with rp = 1 (mean ± sd over seeds)",
    )
    ax.legend(fontsize=8)
    return fig


def variants_figure(t: PriorityTables, plan: PriorityPlan) -> plt.Figure:
    """Table 8 by reading: final-Ps mean ± sd over the seeds of each variant and the control."""
    names = (*plan.variants, plan.control)
    rows = len(plan.variant_readings)
    fig, axes = plt.subplots(rows, 4, figsize=(12, 2.8 * rows), squeeze=False)
    for i, reading in enumerate(plan.variant_readings):
        for j, metric in enumerate(METRIC_NAMES):
            ax = axes[i][j]
            values = [_values(t.runs, reading, [v], metric) for v in names]
            means = [v.mean() if len(v) else math.nan for v in values]
            sds = [v.std(ddof=1) if len(v) > 1 else 0.0 for v in values]
            ax.bar(names, means, yerr=sds, color="tab:red", alpha=0.7, capsize=3)
            finite = [m for m in means if np.isfinite(m)]
            if finite:
                spread = max(max(sds), 1e-9)
                ax.set_ylim(min(finite) - 2.5 * spread, max(finite) + 2.5 * spread)
            ax.set_title(f"{reading}: {LABELS[metric]}", fontsize=9)
    fig.tight_layout()
    return fig


# -- markdown -----------------------------------------------------------------------------------
MARK = {"yes": "**yes**", "no": "**no**", "inconclusive": "inconclusive", "n/a": "n/a"}


def summary_section(items: Sequence[Finding], plan: PriorityPlan) -> str:
    """Per reading: which of the paper's Table 8 orderings and Fig. 7 claims it reproduces."""
    lines = []
    for reading in dict.fromkeys(f.reading for f in items):
        mine = [f for f in items if f.reading == reading]
        for section in ("Table 8", "Fig. 7", "improvement"):
            part = [f for f in mine if f.section == section]
            if not part:
                continue
            counts = {v: sum(f.verdict == v for f in part) for v in MARK}
            got = ", ".join(f"{n} {v}" for v, n in counts.items() if n)
            whole = " — **reproduces all of them**" if counts["yes"] == len(part) else ""
            lines.append(f"- **{reading}**, {section}: {len(part)} claims: {got}{whole}")
    return "\n".join(lines)


def findings_section(items: Sequence[Finding]) -> str:
    rows = [
        (i + 1, f.section, f.reading, f.claim, f.paper, f.ours, MARK[f.verdict])
        for i, f in enumerate(items)
    ]
    return md_table(
        ("#", "where", "reading", "claim", "paper", "ours (Welch's t)", "verdict"), rows
    )


def _mean_sd(values: np.ndarray, digits: int = 2) -> str:
    """Mean ± sd over the seeds with data (n shown when some seeds have none)."""
    finite = values[np.isfinite(values)]
    if not len(finite):
        return "—"
    if len(finite) < len(values):
        return f"{_mean_sd(finite, digits)} (n {len(finite)})"
    mean, sd = mean_sd(finite)
    return pm(mean, sd if len(finite) > 1 else None, digits)


def table8_section(t: PriorityTables, plan: PriorityPlan) -> str:
    out = []
    for reading in plan.variant_readings:
        rows = []
        for v in (*plan.variants, plan.control):
            cells = [_mean_sd(_values(t.runs, reading, [v], m)) for m in METRIC_NAMES]
            n = len(_values(t.runs, reading, [v], "hv"))
            paper = plan.paper["table8"].get(f"{v}_mean")
            ref = " / ".join(f"{x:.2f}" for x in paper) if paper else "—"
            rows.append((v, n, *cells, ref))
        header = ("variant", "seeds", *(LABELS[m] for m in METRIC_NAMES), "paper (same order)")
        out.append(f"**{reading}**\n\n" + md_table(header, rows))
    return "\n\n".join(out)


def convergence_section(t: PriorityTables, plan: PriorityPlan) -> str:
    rows = []
    for reading in plan.convergence:
        values = lambda c, r=reading: _values(t.runs, r, [plan.convergence_priority], c)  # noqa: E731
        never = int(values("never_stable").sum())
        rows.append(
            (
                reading,
                len(values("hv")),
                _mean_sd(values("final_rp1_share")),
                _mean_sd(values("stable_generation"), 1),
                never,
                _mean_sd(values("hv"), 3),
                _mean_sd(values("hd_max_m"), 1),
            )
        )
    header = (
        "reading",
        "seeds",
        "final rp = 1 share",
        "stable from generation",
        "never stable",
        "hypervolume",
        "H_d,max (m)",
    )
    return md_table(header, rows)


def runs_section(study_run: PriorityRun) -> str:
    plan = study_run.plan
    rows, missing = [], []
    for run in sub_runs(plan):
        marker = study_run.markers.get(run.name)
        if marker is None:
            missing.append(run.name)
            continue
        rows.append((run.name, f"{marker['wall_s']:.0f}", f"`{marker['command']}`"))
    text = md_table(("sub-run", "wall (s)", "equivalent command"), rows)
    if missing:
        text = (
            f"**{len(missing)} of {len(rows) + len(missing)} sub-runs have not finished** "
            f"(the findings use the finished ones; run the command again to finish them): "
            f"{', '.join(missing)}\n\n{text}"
        )
    return text


def _header(study_run: PriorityRun) -> str:
    plan = study_run.plan
    when = finished_utc([study_run.out / RUNS_DIR / name for name in study_run.markers])
    size = "quick" if plan.quick else "full"
    wall = sum(float(m["wall_s"]) for m in study_run.markers.values())
    readings = "; ".join(
        f"{r.name}: strategy {r.strategy}, fc_role {r.fc_role}, segments {r.segments}, "
        f"failed_dominance {r.failed_dominance}"
        for r in plan.readings.values()
    )
    return "\n".join(
        [
            "# The paper's priority scheme under each reading (Zhang et al., Drones 2025, §3.5)",
            "",
            f"Written by `pullup-jsb study priority --out {shown(study_run.out)}` on {when} from "
            f"plan `{plan.source.name}` ({size}): population {plan.sizes.population} × "
            f"{plan.sizes.generations} generations, seeds {list(plan.sizes.seeds)}; sub-runs' "
            f"wall time {wall / 60:.1f} min. Every number comes from the sub-runs listed at the "
            "end.",
            "",
            f"Readings (docs/nsga2.md): {readings}.",
            "",
            "A claim is a difference between two groups of seeds, judged by Welch's t at "
            f"p < {plan.criteria.alpha}: **yes** (the paper's direction), **no** (the opposite), "
            "inconclusive (inside the seed scatter). Hypervolume: pymoo's HV of the final Ps "
            "members with rp = 1, on a_z, V_I, H_d, α divided by their success limits "
            "(Table 2), reference point 1 — 0 when no member passed all three cases.",
        ]
    )


def write_priority_report(study_run: PriorityRun) -> Path:
    """Tables, figures and REPORT.md of the finished sub-runs; return the report's path."""
    plan, out = study_run.plan, study_run.out
    t = collect(study_run)
    out.mkdir(parents=True, exist_ok=True)
    if t.runs.empty:
        text = _header(study_run) + "\n\nNo sub-run has finished yet.\n\n" + runs_section(study_run)
        write_text_atomic(out / REPORT, text + "\n")
        return out / REPORT
    items = findings(t, plan)
    write_csv_atomic(out / "runs.csv", t.runs)
    write_csv_atomic(out / "rp1_share.csv", t.shares)
    write_csv_atomic(out / "findings.csv", pd.DataFrame([asdict(f) for f in items]))
    save_figure(share_figure(t, plan), out / "fig7_rp1_share_readings.png")
    save_figure(variants_figure(t, plan), out / "fig11_variants_readings.png")
    sections = [
        _header(study_run),
        "## Which reading reproduces the paper\n\n" + summary_section(items, plan),
        "## Findings\n\n" + findings_section(items),
        "## Fig. 7 and the hypervolume by reading\n\nWith the paper's importance vector; mean ± "
        "sd over the seeds (a run whose share never settles counts as stable at the last "
        "generation).\n\n"
        + convergence_section(t, plan)
        + "\n\n![Fig. 7 by reading](fig7_rp1_share_readings.png)",
        "## Table 8 by reading\n\nFinal-Ps mean (members that passed the nominal drop), mean ± "
        f"sd over the seeds; `{plan.control}` is the control.\n\n"
        + table8_section(t, plan)
        + "\n\n![Table 8 by reading](fig11_variants_readings.png)",
        "## Sub-runs\n\n" + runs_section(study_run),
    ]
    write_text_atomic(out / REPORT, "\n\n".join(sections) + "\n")
    return out / REPORT
