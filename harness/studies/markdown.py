"""The reproduction report's Markdown: the findings table, one section per paper table beside the
paper's numbers, the commands, seeds and wall times, and the header."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from harness.common.stats import (
    SYNTHETIC,
    Value,
)
from harness.runs.tasks import METRIC_NAMES
from harness.studies.comparison import ModelFindings, compared, rows, verdict_counts
from harness.studies.findings import LABELS, Finding, paper_of, value_of
from harness.studies.framework import REPORT as REPORT_NAME
from harness.studies.framework import RUNS_DIR, finished_utc, shown
from harness.studies.reproduction import (
    StudyRun,
    Tables,
    default_plan_path,
    marker_wall,
    wall_total,
)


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


def findings_section(models: Sequence[ModelFindings], out: Path) -> str:
    """The findings of this report's model (the first), beside the compared models' when the
    plan compares any (`model_table`); a model not compared says why."""
    shown = compared(models)
    notes = "".join(f"\n\n*{m.note}.*" for m in models if m.items is None)
    if len(shown) > 1:
        return f"## Findings\n\n{model_table(shown, out)}{notes}"
    items = shown[0].items or ()
    counts = {v: sum(f.verdict == v for f in items) for v in VERDICT_MARK}
    summary = ", ".join(f"{n} {v}" for v, n in counts.items() if n)
    rows = [
        (i + 1, f.section, f.claim, f.paper, f.ours, VERDICT_MARK[f.verdict], f.reason)
        for i, f in enumerate(items)
    ]
    header = ("#", "where", "finding", "paper", "ours", "reproduced", "why not (from the runs)")
    return f"## Findings\n\n{len(items)} findings: {summary}.{notes}\n\n{md_table(header, rows)}"


def model_table(models: Sequence[ModelFindings], out: Path) -> str:
    """Every finding under each model (the model column): the models and where their runs
    are, the verdict counts per model, the findings that change, then the whole table with
    this model's reasons (the others' are in their own reports)."""
    own, others = models[0], models[1:]
    every = rows(models)
    names = [m.model for m in models]
    where = "; ".join(
        f"**{m.model}** (study `{m.study}`, plan `{m.plan.name}`, "
        f"[{_link(m.folder / REPORT_NAME, out)}]({_link(m.folder / REPORT_NAME, out)}))"
        for m in others
    )
    intro = (
        f"{len(every)} findings, each under {len(models)} models of the aircraft, flown by the "
        f"same plan (the same sub-runs, seeds and criteria; only the study differs): "
        f"**{own.model}** (study `{own.study}`, this report) and {where}."
    )
    counts = verdict_counts(models, list(VERDICT_MARK))
    count_rows = [(VERDICT_MARK.get(v, v), *n) for v, n in counts.items()]
    changing = [r for r in every if r.changes]
    change_rows = [
        (r.number, r.section, r.claim, *(_cell(f, reason=True) for f in r.per_model))
        for r in changing
    ]
    table = [
        (r.number, r.section, r.claim, r.paper,
         *(c for f in r.per_model for c in (_ours(f), _verdict(f))),
         r.per_model[0].reason if r.per_model[0] else "")
        for r in every
    ]  # fmt: skip
    header = ("#", "where", "finding", "paper",
              *(c for n in names for c in (f"ours: {n}", f"reproduced: {n}")),
              f"why not ({own.model})")  # fmt: skip
    return "\n\n".join(
        [
            intro,
            md_table(("reproduced", *names), count_rows),
            f"{len(changing)} of {len(every)} findings change their verdict between the models:",
            md_table(("#", "where", "finding", *names), change_rows),
            md_table(header, table),
        ]
    )


def _link(path: Path, out: Path) -> str:
    return Path(os.path.relpath(os.path.abspath(path), os.path.abspath(out))).as_posix()


def _ours(f: Finding | None) -> str:
    return f.ours if f is not None else "—"


def _verdict(f: Finding | None) -> str:
    return VERDICT_MARK[f.verdict] if f is not None else "—"


def _cell(f: Finding | None, reason: bool = False) -> str:
    """A finding in one cell: its verdict, our numbers and (`reason`) why not."""
    if f is None:
        return "—"
    why = f"; why not: {f.reason}" if reason and f.reason else ""
    return f"{VERDICT_MARK[f.verdict]}: {f.ours}{why}"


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
            finished_utc([ctx.folder(m["name"])]),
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
            md_table(("sub-run", "wall (s)", "finished", "equivalent command"), rows),
            "Invocations of the study command (a killed run resumes where it stopped):",
            md_table(
                ("#", "started (UTC)", "wall (s)", "sub-runs run", "skipped", "reached the report"),
                calls,
            ),
        ]
    )


def header(study_run: StudyRun, invocations: Sequence[dict[str, Any]]) -> str:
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
            f"{finished_utc([ctx.folder(m['name']) for m in study_run.markers])}. Every number "
            "below comes from the "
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
    parts = ["pullup-jsb study paper", f"--out {ctx.out}"]  # (workers change no result)
    if ctx.plan.quick:
        parts.append("--quick")
    if ctx.plan.source != default_plan_path():
        parts.append(f"--plan {shown(ctx.plan.source)}")
    return " ".join(parts)


def _gains_text(values: dict[str, float]) -> str:
    return ", ".join(f"{k} {v:.4g}" for k, v in values.items()) or "—"


def _cores() -> int:
    return os.cpu_count() or 1
