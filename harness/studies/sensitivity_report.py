"""REPORT.md of `pullup-jsb study sensitivity` (harness/studies/sensitivity_study.py), read back
from its sub-run folders: per gain set, the success rate over the sample's independent rows
(Sobol's A and B matrices: 2N draws of the Monte Carlo's distribution) with its 95 % Wilson
interval, and for success and each Table 2 metric the parameters in decreasing order of their
total index ST with S1, ST (95 % bootstrap half-widths) and the interaction share ST − S1;
1 − ΣS1 is the share of the output's variance that no parameter causes alone. The sets'
indices side by side go to `indices.csv`. The same sub-runs write the same report."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from harness.common.files import write_csv_atomic, write_text_atomic
from harness.common.stats import wilson_interval
from harness.runs.sensitivity.outputs import label
from harness.studies.framework import REPORT, Context, finished_utc, shown
from harness.studies.sensitivity_study import SensitivityStudyRun, sub_runs

SHOWN_PARAMETERS = 5  # rows per output table: the largest ST first


def write_sensitivity_report(study_run: SensitivityStudyRun) -> Path:
    """Write REPORT.md and indices.csv (every finished set's) into the study folder."""
    out, plan = study_run.out, study_run.plan
    out.mkdir(parents=True, exist_ok=True)
    subs = [s for s in sub_runs(plan) if s.name in study_run.markers]
    indices = [_indices(study_run.folder(s.name), s.gain_set.name) for s in subs]
    if indices:
        write_csv_atomic(out / "indices.csv", pd.concat(indices), float_format="%.6g")
    when = finished_utc([study_run.folder(s.name) for s in subs])
    lines = [
        "# Which parameters decide the pull-up: Sobol indices per gain set", "",
        f"Written by `pullup-jsb study sensitivity --out {shown(out)}` on {when} from plan "
        f"`{plan.source.name}`: method {plan.method}, N = {plan.n}, seed {plan.seed}, noise "
        f"{plan.noise}; every set flies the Monte Carlo's parameters with the study's ranges "
        "(docs/sensitivity.md). S1: the share of an output's variance a parameter causes "
        "alone; ST: with its interactions; ± the 95 % bootstrap half-width. Regenerate with "
        "`--report-only`.", "",
        "| set | study | gains | rows | success (independent rows) | 95 % Wilson |",
        "|---|---|---|---|---|---|",
    ]  # fmt: skip
    for sub in subs:
        folder = study_run.folder(sub.name)
        ok, runs = _success(folder)
        low, high = wilson_interval(ok, runs)
        gains = shown(sub.gain_set.gains) if sub.gain_set.gains else "shipped"
        rows = json.loads((folder / "summary.json").read_text(encoding="utf-8"))["rows"]
        lines.append(f"| {sub.gain_set.name} | {sub.gain_set.study.name} | {gains} | {rows} | "
                     f"{ok}/{runs} = {ok / runs:.1%} | {low:.1%}–{high:.1%} |")  # fmt: skip
    for name, why in study_run.missing.items():
        lines.append(f"| {name} | — | — | — | {why} | — |")
    for sub, table in zip(subs, indices):
        lines += ["", f"## {sub.gain_set.name}", "", f"`{sub.command(_ctx(study_run))}`"]
        for output in dict.fromkeys(table["output"]):
            lines += ["", *_output_table(table[table["output"] == output], output)]
    write_text_atomic(out / REPORT, "\n".join(lines) + "\n")
    return out / REPORT


def _ctx(study_run: SensitivityStudyRun) -> Context:
    return Context(study_run.plan, study_run.out)


def _indices(folder: Path, name: str) -> pd.DataFrame:
    table = pd.read_csv(folder / "indices.csv", keep_default_na=False, na_values=[""])
    return table.assign(set=name)[["set", *table.columns]]


def _success(folder: Path) -> tuple[int, int]:
    """Successes and rows among the sample's independent rows (Sobol: each base sample's A
    and B rows; another method: every row)."""
    samples = pd.read_csv(folder / "samples.csv", usecols=["index", "success"])
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    if summary.get("method") == "sobol":
        step = len(summary["parameters"]) + 2
        samples = samples[(samples["index"] % step).isin([0, step - 1])]
    ok = samples["success"].astype(str).str.lower().eq("true")
    return int(ok.sum()), len(samples)


def _output_table(rows: pd.DataFrame, output: str) -> list[str]:
    """One output's leading parameters by ST (S1, ST, ST − S1; KS for success)."""
    rows = rows.sort_values("ST", ascending=False, na_position="last")
    alone = rows["S1"].sum()
    note = rows["note"].iloc[0] if isinstance(rows["note"].iloc[0], str) else ""
    scatter = " (below 0 by the estimator's scatter)" if alone < 0 else ""
    head = [
        f"**{label(output)}**: ΣS1 = {alone:.2f}{scatter}, so {min(1.0, max(0.0, 1 - alone)):.0%} "
        "of the variance is interaction" + (f" ({note})" if note else ""),
        "",
        "| parameter | S1 | ST | ST − S1 | KS (pass vs fail) |",
        "|---|---|---|---|---|",
    ]
    for r in rows.head(SHOWN_PARAMETERS).to_dict("records"):
        ks = f"{r['ks']:.2f}" if r["ks"] == r["ks"] else "—"
        s1, st = f"{r['S1']:.2f} ± {r['S1_conf']:.2f}", f"{r['ST']:.2f} ± {r['ST_conf']:.2f}"
        head.append(f"| {r['parameter']} | {s1} | {st} | {r['ST'] - r['S1']:.2f} | {ks} |")
    return head
