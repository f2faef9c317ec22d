"""The reproduction report's figures: Fig. 7 across seeds and Fig. 11 drawn from the tables,
the sub-runs' own figures (Figs. 7, 8, 10, 15, 16) copied beside REPORT.md, every PNG compacted."""

from __future__ import annotations

import shutil
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from PIL import Image

from harness.common.figures import save_figure
from harness.common.files import write_atomic
from harness.runs.tasks import METRIC_NAMES
from harness.studies.findings import LABELS, paper_of, value_of
from harness.studies.reproduction import (
    ReplayRun,
    StudyRun,
    Tables,
    TuneRun,
    mc_runs,
    shares,
    strategy_runs,
)

STRATEGY_COLORS = {"A": "tab:blue", "B": "tab:red"}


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
