"""The report of `pullup-jsb study laws --shipped` (harness/studies/laws_shipped.py): REPORT.md,
its tables (CSV) and figures in the study folder.

Per variant (gains tuned on the paper's study, or on the gated robust study, each flown on the
study it was tuned on): each law's Monte Carlo success with its 95 % Wilson interval, every pair
of laws by Fisher's exact test, the Table 2 extremes of the successful runs, the tuning cost of
each set (from its gains file), where each law loses (the failing criterion; each Monte Carlo
factor split at its median, laws_report.where_table), each law's success map (wind ×
turbulence), and the samples no law passes with the drop's measured energy budget there.
"""

from __future__ import annotations

import json
import math
import shutil
from itertools import combinations
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from harness.common.files import write_csv_atomic, write_text_atomic
from harness.common.stats import wilson_interval
from harness.config.study import load_study
from harness.runs.monte_carlo import signed_wind
from harness.studies.framework import finished_utc, shown
from harness.studies.laws_report import (
    LABELS,
    METRICS,
    failure_reasons,
    pooled_fisher_p,
    where_table,
)
from harness.studies.laws_shipped import VARIANTS, ShippedRun, ShippedSet, shipped_sets
from harness.studies.markdown import md_table

VARIANT_TITLES = {
    "paper": "gains tuned on the paper's study, flown with its stage logic",
    "robust": "gains tuned on the gated robust study, flown with its stage logic",
}


def samples(study_run: ShippedRun) -> pd.DataFrame:
    """Every finished set's samples.csv, with law, variant and the signed wind."""
    frames = []
    for sub in shipped_sets(study_run.plan, study_run.policy):
        if sub.name in study_run.markers:
            frame = pd.read_csv(study_run.folder(sub.name) / "samples.csv")
            frames.append(frame.assign(law=sub.law, variant=sub.variant, seed="pooled"))
    if not frames:
        return pd.DataFrame()
    table = pd.concat(frames, ignore_index=True)
    return table.assign(headwind_mps=signed_wind(table))


def _tuning(sub: ShippedSet) -> dict[str, str]:
    if sub.policy is not None:
        return {"source": f"policy {sub.policy}", "comment": "a Python policy: not tuned here"}
    raw = json.loads(sub.gains.read_text(encoding="utf-8"))
    return {"source": str(raw.get("source", "")), "comment": str(raw.get("comment", ""))}


def success_table(study_run: ShippedRun, mc: pd.DataFrame) -> pd.DataFrame:
    """Per set: successes, runs, rate, Wilson interval, the Table 2 extremes of the successful
    runs, whether they lie inside Table 2, and the tuning command."""
    rows = []
    for sub in shipped_sets(study_run.plan, study_run.policy):
        if sub.name not in study_run.markers:
            continue
        summary = json.loads((study_run.folder(sub.name) / "summary.json").read_text("utf-8"))
        frame = mc[(mc["law"] == sub.law) & (mc["variant"] == sub.variant)]
        k, n = int(frame["success"].astype(bool).sum()), len(frame)
        low, high = wilson_interval(k, n)
        row: dict[str, Any] = {"variant": sub.variant, "law": sub.law, "seed": "pooled",
                               "successes": k, "runs": n, "rate": k / n if n else math.nan,
                               "wilson_low": low, "wilson_high": high}  # fmt: skip
        extremes = {e["metric"]: e["value"] for e in summary.get("extremes_successful", [])}
        row |= {m: extremes.get(m, math.nan) for m in METRICS}
        row["mc_wall_s"] = study_run.markers[sub.name].get("wall_s", math.nan)
        rows.append(row | _tuning(sub) | {"gains": shown(sub.gains)})
    return pd.DataFrame(rows)


def fisher_table(success: pd.DataFrame) -> pd.DataFrame:
    """Every pair of laws of a variant: their rates and Fisher's exact p."""
    rows = []
    for variant, table in success.groupby("variant", sort=False):
        for a, b in combinations(table["law"], 2):
            rate = table.set_index("law")["rate"]
            rows.append({"variant": variant, "a": a, "b": b, "rate_a": rate[a],
                         "rate_b": rate[b], "fisher_p": pooled_fisher_p(table, a, b)})  # fmt: skip
    return pd.DataFrame(rows)


def where_rows(mc: pd.DataFrame, variant: str, laws: list[str]) -> pd.DataFrame:
    """Each Monte Carlo factor split at its median, each law's success rate on either side."""
    return where_table(mc[mc["variant"] == variant], tuple(laws))


def no_law_passes(mc: pd.DataFrame, variant: str) -> pd.DataFrame:
    """The samples of a variant that every law fails, with each factor and the best (lowest)
    H_d and α over the laws."""
    frame = mc[mc["variant"] == variant]
    passed = frame.groupby("index")["success"].apply(lambda s: bool(s.astype(bool).any()))
    lost = passed[~passed].index
    rows = frame[frame["index"].isin(lost)]
    best = rows.groupby("index")[["hd_max_m", "alpha_max_deg"]].min()
    first = rows.drop_duplicates("index").set_index("index")
    keep = ["headwind_mps", "turbulence_mps", "aero_scale", "release_theta_deg"]
    return first[keep].join(best.add_prefix("best_")).reset_index()


def wind_bins(mc: pd.DataFrame, variant: str) -> pd.DataFrame:
    """Over steady-wind bins of 2 m/s: samples, the share some law passes, each law's rate,
    and the paper's law's median H_d and pull-up entry IAS (the energy the wind costs)."""
    frame = mc[mc["variant"] == variant]
    edges = np.arange(-10.0, 10.01, 2.0)
    frame = frame.assign(bin=pd.cut(frame["headwind_mps"], edges, include_lowest=True))
    rows = []
    for interval, group in frame.groupby("bin", observed=True):
        by_index = group.groupby("index")["success"].apply(lambda s: bool(s.astype(bool).any()))
        row: dict[str, Any] = {"headwind_mps": str(interval), "samples": len(by_index),
                               "any_law_passes": float(by_index.mean())}  # fmt: skip
        for law, g in group.groupby("law", sort=False):
            row[f"{law}_rate"] = float(g["success"].astype(bool).mean())
        paper = group[group["law"] == group["law"].iloc[0]]
        row["first_law_median_hd_m"] = float(pd.to_numeric(paper["hd_max_m"]).median())
        entry = pd.to_numeric(paper["pullup_ias_mps"], errors="coerce")
        row["first_law_median_entry_ias_mps"] = float(entry.median())
        rows.append(row)
    return pd.DataFrame(rows)


def entry_rows(mc: pd.DataFrame, variant: str, alpha_limit_deg: float) -> dict[str, Any]:
    """The samples whose stage-3 entry state (the same for every law: stages 1-2 are the
    laws' common frame) already has |α| at or past the Table 2 limit: no pitch law can pass
    them, since α_max counts from that entry. Their count, how many some law passes (0 if the
    reading holds), their entry IAS and time against the others', the bound that leaves on any
    pitch law's success (with its Wilson interval), and their share by steady-wind bin."""
    frame = mc[mc["variant"] == variant]
    first = frame.drop_duplicates("index").set_index("index")
    passed = frame.groupby("index")["success"].apply(lambda x: bool(x.astype(bool).any()))
    alpha = pd.to_numeric(first["pullup_alpha_deg"], errors="coerce").abs()
    lost = alpha >= alpha_limit_deg
    n, k = len(first), int(lost.sum())
    ias, t3 = (pd.to_numeric(first[c], errors="coerce") for c in ("pullup_ias_mps", "t_pullup_s"))
    wind = pd.cut(first["headwind_mps"], [-10.0, -5.0, 0.0, 5.0, 10.0], include_lowest=True)
    by_wind = lost.groupby(wind, observed=True).agg(["sum", "count"])
    return {
        "samples": n, "lost": k, "lost_passed": int(passed[lost].sum()),
        "bound": (n - k) / n if n else math.nan, "bound_ci": wilson_interval(n - k, n),
        "ias_lost": float(ias[lost].median()), "ias_other": float(ias[~lost].median()),
        "t_lost": float(t3[lost].median()), "t_other": float(t3[~lost].median()),
        "by_wind": [(str(i), int(r["sum"]), int(r["count"])) for i, r in by_wind.iterrows()],
        "feasible": {law: _feasible_rate(g, lost) for law, g in frame.groupby("law", sort=False)},
    }  # fmt: skip


def _feasible_rate(law_frame: pd.DataFrame, lost: pd.Series) -> tuple[int, int]:
    """(passed, flown) of one law over the samples that enter stage 3 inside the α limit."""
    ok = law_frame.set_index("index")["success"].astype(bool)
    inside = lost[~lost].index
    return int(ok.reindex(inside).fillna(False).sum()), len(inside)


def _entry_lines(e: dict[str, Any], limit: float) -> list[str]:
    if not e["samples"]:
        return []
    low, high = e["bound_ci"]
    lines = [
        f"**Lost before the pull-up starts.** {e['lost']} of {e['samples']} samples enter "
        f"stage 3 with |α| ≥ {limit:g}° already (the entry state is the same for every law: "
        "stages 1–2 fly the laws' common frame), and α_max counts from that entry: no pitch "
        f"law can pass them (some law passes {e['lost_passed']} of them). They enter at a "
        f"median true IAS of {e['ias_lost']:.1f} m/s, {e['t_lost']:.2f} s after release "
        f"(the others: {e['ias_other']:.1f} m/s, {e['t_other']:.2f} s)"
        + (
            ": θ > −70° is reached before the air-relative speed has built up, so the steady "
            "wind still sets the direction of the relative airflow"
            if e["ias_lost"] < 0.6 * e["ias_other"]
            else ""
        )
        + ". That bounds any pitch law's success under this stage logic at "
        f"{e['bound']:.1%} (95 % Wilson {low:.1%}–{high:.1%}).",
        "",
    ]
    lines += _table(["headwind (m/s)", f"entering at α ≥ {limit:g}° (either sign)", "samples"],
                    [[w, k, n] for w, k, n in e["by_wind"]])  # fmt: skip
    rates = []
    for law, (k, n) in e["feasible"].items():
        low, high = wilson_interval(k, n)
        rates.append(f"{law} {k}/{n} = {k / n:.1%} ({low:.1%}–{high:.1%})" if n else law)
    lines += ["", "Success over the samples that enter stage 3 inside the α limit (the ones a "
              "pitch law can still win; 95 % Wilson): " + "; ".join(rates) + "."]  # fmt: skip
    return [*lines, ""]


def _table(header: list[str], rows: list[list[Any]]) -> list[str]:
    return md_table(header, rows).splitlines()


def _pct(x: float) -> str:
    return "" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.1%}"


def _num(x: Any, digits: int = 2) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return ""
    return f"{x:.{digits}f}" if isinstance(x, float) else str(x)


def _variant_lines(study_run: ShippedRun, variant: str, success, fisher, mc) -> list[str]:
    rows = success[success["variant"] == variant]
    if rows.empty:
        return []
    limits = study_run.plan.study.success
    lines = [f"## {VARIANT_TITLES[variant]}", ""]
    head = ["law", "success", "95 % Wilson", *(LABELS[m] for m in METRICS), "inside Table 2",
            "Monte Carlo wall (s)"]  # fmt: skip
    body = []
    for r in rows.itertuples():
        inside = all(getattr(r, m) < getattr(limits, m) for m in METRICS if not
                     math.isnan(getattr(r, m)))  # fmt: skip
        body.append([f"**{r.law}**", f"{r.successes}/{r.runs} = {r.rate:.1%}",
                     f"{r.wilson_low:.1%}–{r.wilson_high:.1%}",
                     *(_num(getattr(r, m), 3 if m == "alpha_max_deg" else 2) for m in METRICS),
                     "yes" if inside else "no",
                     f"{r.mc_wall_s:.0f}"])  # fmt: skip
    lines += [*_table(head, body), ""]
    lines += ["Table 2 limits: " + ", ".join(f"{LABELS[m]} < {getattr(limits, m):g}"
                                             for m in METRICS) + "; extremes over the "
              "successful runs.", ""]  # fmt: skip
    pairs = fisher[fisher["variant"] == variant]
    if len(pairs):
        lines += ["Pairwise Fisher's exact test (two-sided) of the success counts:", ""]
        lines += _table(["law a", "law b", "rate a", "rate b", "Fisher p"],
                             [[p.a, p.b, _pct(p.rate_a), _pct(p.rate_b), f"{p.fisher_p:.3g}"]
                              for p in pairs.itertuples()])  # fmt: skip
        lines.append("")
    lines += ["How each set was tuned (its gains file's `source` and `comment`):", ""]
    lines += [f"- **{r.law}** (`{r.gains}`): `{r.source}`; {r.comment}" for r in rows.itertuples()]
    lines.append("")
    kinds = failure_reasons(mc[mc["variant"] == variant])
    if len(kinds):
        lines += ["Where each law loses — the criterion or event of its failed runs:", ""]
        pivot = kinds.pivot_table(index="kind", columns="law", values="runs", fill_value=0)
        laws = [law for law in rows["law"] if law in pivot.columns]
        lines += _table(
            ["failed on", *laws],
            [[k, *(int(pivot.at[k, law]) for law in laws)] for k in pivot.index],
        )
        lines.append("")
    where = where_rows(mc, variant, list(rows["law"]))
    lines += ["Where each law loses — success on either side of each factor's median:", ""]
    lines += _table(
        ["factor", "side (median)", *rows["law"]],
        [[w["factor"], f"{w['side']} ({w['median']:.3g})",
          *(f"{w[f'{law}_rate']:.0%}" for law in rows["law"])] for _, w in where.iterrows()],
    )  # fmt: skip
    lines.append("")
    bins = wind_bins(mc, variant)
    lines += ["Steady wind (2 m/s bins, tailwind < 0): the share of samples some law passes, each "
              f"law's rate, and {rows['law'].iloc[0]}'s median H_d,max and true IAS at pull-up "
              "entry (stage 3):", ""]  # fmt: skip
    lines += _table(
        ["headwind (m/s)", "samples", "some law passes", *rows["law"], "median H_d (m)",
         "median IAS at pull-up entry (m/s)"],
        [[b["headwind_mps"], b["samples"], _pct(b["any_law_passes"]),
          *(_pct(b.get(f"{law}_rate", math.nan)) for law in rows["law"]),
          _num(b["first_law_median_hd_m"], 1), _num(b["first_law_median_entry_ias_mps"], 1)]
         for _, b in bins.iterrows()],
    )  # fmt: skip
    lines.append("")
    lines += _entry_lines(entry_rows(mc, variant, limits.alpha_max_deg), limits.alpha_max_deg)
    lost = no_law_passes(mc, variant)
    flown = mc[mc["variant"] == variant]["index"].nunique()
    where_lost = f" (table `no_law_passes_{variant}.csv`)." if len(lost) else "."
    lines += ["", f"Samples no law passes: {len(lost)} of {flown}{where_lost}", ""]
    for sub in shipped_sets(study_run.plan, study_run.policy):
        if sub.variant == variant and sub.name in study_run.markers:
            lines += [f"![success map {sub.law}](success_map_{sub.law}-{variant}.png)", ""]
    return lines


TARGET_RATE, TARGET_LOW = 0.99, 0.98  # the goal: ≥ 99 % of the runs, Wilson lower bound ≥ 98 %


def _answer_lines(study_run: ShippedRun, success: pd.DataFrame, mc: pd.DataFrame) -> list[str]:
    """Per variant: the best law, whether it meets the target, and the bound on any law."""
    if success.empty:
        return []
    limit = study_run.plan.study.success.alpha_max_deg
    lines = ["## Answer", ""]
    for variant, rows in success.groupby("variant", sort=False):
        best = rows.loc[rows["rate"].idxmax()]
        met = best["rate"] >= TARGET_RATE and best["wilson_low"] >= TARGET_LOW
        e = entry_rows(mc, variant, limit)
        lines.append(
            f"- {VARIANT_TITLES[variant]}: best **{best['law']}**, {best['successes']}/"
            f"{best['runs']} = {best['rate']:.1%} (95 % Wilson {best['wilson_low']:.1%}–"
            f"{best['wilson_high']:.1%}); the target (≥ {TARGET_RATE:.0%}, Wilson lower bound "
            f"≥ {TARGET_LOW:.0%}) is {'met' if met else 'not met'}. {e['lost']} of "
            f"{e['samples']} samples enter the pull-up with α already past {limit:g}°, which "
            f"bounds every pitch law at {e['bound']:.1%} under this stage logic."
        )
    return [*lines, ""]


def write_shipped_report(study_run: ShippedRun) -> Path:
    """Write REPORT.md, the tables and the success maps into the study folder."""
    out, plan = study_run.out, study_run.plan
    out.mkdir(parents=True, exist_ok=True)
    mc = samples(study_run)
    success = success_table(study_run, mc) if len(mc) else pd.DataFrame()
    fisher = fisher_table(success) if len(success) else pd.DataFrame()
    keep = ["variant", "law", "index", "success", "reason", *METRICS, "pullup_alpha_deg",
            "pullup_ias_mps", "t_pullup_s", "headwind_mps", "turbulence_mps", "aero_scale",
            "mass_inertia_scale", "thrust_scale", "deadzone_scale",
            "release_theta_deg"]  # fmt: skip
    runs = mc[[c for c in keep if c in mc]] if len(mc) else mc
    for name, table in (("mc_success.csv", success), ("mc_fisher.csv", fisher),
                        ("mc_samples.csv", runs)):  # fmt: skip
        write_csv_atomic(out / name, table)
    for variant in VARIANTS:
        if len(mc) and (mc["variant"] == variant).any():
            write_csv_atomic(out / f"no_law_passes_{variant}.csv", no_law_passes(mc, variant))
            write_csv_atomic(out / f"mc_wind_{variant}.csv", wind_bins(mc, variant))
    for sub in shipped_sets(plan, study_run.policy):
        if sub.name in study_run.markers:
            shutil.copyfile(study_run.folder(sub.name) / "success_map.png",
                            out / f"success_map_{sub.law}-{sub.variant}.png")  # fmt: skip
    when = finished_utc([study_run.folder(name) for name in study_run.markers])
    robust = load_study(plan.shipped_robust_study)
    lines = [
        "# Four pitch laws through one Monte Carlo: the paper's PID, a fixed-gain PID, an "
        "envelope-protected PID and incremental NDI", "",
        f"Written by `pullup-jsb study laws --shipped --out {shown(out)}` on {when} from plan "
        f"`{plan.source.name}`: laws {', '.join(plan.laws)}; each law's shipped gains "
        f"(data/gains/README.md) through {plan.shipped_runs} Monte Carlo drops of seed "
        f"{plan.mc_seed} (no tuning run uses it; robust tuning's scenarios are seed "
        f"{plan.study.robust.scenario_seed}), noise {plan.mc_noise.value}, on the study each "
        f"set was tuned on: `{shown(plan.study_path)}` (the paper's stage logic) or "
        f"`{shown(plan.shipped_robust_study)}` (stage 3 gated on airspeed: "
        f"{robust.stages.pullup_min_ias_mps:g} / {robust.stages.pullup_any_theta_ias_mps:g} "
        "m/s). Every number comes from the sub-runs under `runs/` (not committed: their "
        "samples, one row per drop and set, are `mc_samples.csv`).", "",
        "The laws (docs/laws.md): **variable-pid** the paper's variable-parameter PID (Eq. 11); "
        "**fixed-pid** the same PID with K ≡ 1; **protected-pid** the paper's PID under an "
        "α / a_z envelope protection; **indi** incremental nonlinear dynamic inversion of the "
        "pitch rate under an outer θ loop. Sensor noise acts on θ, q and V_I as in the paper "
        "(the q̇ estimate of indi carries q's); the α, a_z and q̄ that protected-pid and indi "
        "read carry none.", "",
    ]  # fmt: skip
    lines += _answer_lines(study_run, success, mc)
    if study_run.no_gains:
        lines += [f"Not flown (no shipped gains file): {', '.join(study_run.no_gains)}.", ""]
    for variant in VARIANTS:
        if len(success):
            lines += _variant_lines(study_run, variant, success, fisher, mc)
    lines += ["## Sub-runs", ""]
    lines += [f"- `{m.get('command', '')}` ({m.get('wall_s', math.nan):.0f} s)"
              for m in study_run.markers.values()]  # fmt: skip
    report = out / "REPORT.md"
    write_text_atomic(report, "\n".join(lines) + "\n")
    return report
