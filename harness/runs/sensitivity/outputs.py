"""What a sensitivity run writes (docs/sensitivity.md): indices.csv (one row per output and
parameter: S1, ST, μ*, σ, δ, the filtering's KS distance, with their 95 % intervals and the
method), second_order.csv (Sobol S2, on request), convergence.csv and convergence.png (the
indices against the sample size), bars_<output>.png (the indices of one output),
summary.json (the request, the problem, the noise, the cost), study.resolved.toml (the study
flown); samples.csv is written as the
rows are flown (harness/runs/sensitivity/job.py)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pandas as pd

from harness.common.figures import pyplot, save_figure
from harness.common.files import write_csv_atomic, write_json_atomic
from harness.config.study import record_study
from harness.runs.sensitivity.job import SAMPLES, SensitivityResult
from harness.runs.sensitivity.methods import (
    CONVERGENCE_COLUMNS,
    INDEX_COLUMNS,
    S2_COLUMNS,
    TRACKED,
)

LABELS = {
    "success": "success (1 pulled up, 0 failed)",
    "az_max_mps2": "a_z,max (m/s²)",
    "vi_max_mps": "V_I,max (m/s)",
    "hd_max_m": "H_d,max (m)",
    "alpha_max_deg": "α_max (°)",
}
SHOWN = {
    "sobol": (("S1", "S1_conf", "first order S1"), ("ST", "ST_conf", "total ST")),
    "morris": (("mu_star", "mu_star_conf", "μ* (output per range)"), ("sigma", None, "σ")),
    "rsa": (("delta", "delta_conf", "δ"), ("S1", "S1_conf", "first order S1")),
}
"""The two indices a bar chart shows per method: (column, interval column, label)."""
FILTER_SHOWN = ("ks", None, "KS distance, passing vs failing rows")


def label(output: str) -> str:
    return LABELS.get(output, output)


def write_outputs(result: SensitivityResult, out: Path) -> list[Path]:
    """Write every output of a finished run into `out`; return their paths."""
    f = result.findings
    indices = pd.DataFrame(f.analysis.rows, columns=list(INDEX_COLUMNS))
    paths = [out / "indices.csv", out / "convergence.csv", out / "summary.json"]
    write_csv_atomic(paths[0], indices, float_format="%.6g")
    steps = pd.DataFrame(f.convergence, columns=list(CONVERGENCE_COLUMNS))
    write_csv_atomic(paths[1], steps, float_format="%.6g")
    write_json_atomic(paths[2], summary(result))
    if f.analysis.s2_rows:
        paths.append(out / "second_order.csv")
        write_csv_atomic(paths[-1], pd.DataFrame(f.analysis.s2_rows, columns=list(S2_COLUMNS)))
    if not (out / SAMPLES).exists():  # given samples (--from-mc): the rows analysed
        write_csv_atomic(out / SAMPLES, f.table, float_format=None)
    paths += [out / SAMPLES, record_study(out, result.study)]
    title = run_title(result)
    paths.append(out / "convergence.png")
    save_figure(convergence_figure(steps, f.method, result.binary, title), paths[-1])
    for output in result.outputs:
        paths.append(out / f"bars_{output}.png")
        rows = indices[indices["output"] == output]
        save_figure(bars_figure(rows, f.method, output in result.binary, title), paths[-1])
    return paths


def summary(result: SensitivityResult) -> dict[str, object]:
    """summary.json: the settled request, the problem and held values, the noise σ, the gains,
    the rows, drops flown in the last session and the wall time over all sessions."""
    f = result.findings
    return {
        "kind": "sensitivity",
        "request": asdict(result.job),
        "method": f.method,
        "study": result.study.source,
        "law": result.gains.get("law"),
        "gains": result.gains,
        "noise_sd": result.noise_sd,
        "parameters": [asdict(p) for p in f.problem.parameters],
        "held": result.held,
        "outputs": list(result.outputs),
        "rows": len(f.table),
        "drops_flown": f.flown,
        "resumed_at_row": f.resumed_at,
        "wall_s": f.wall_s,
    }


def run_title(result: SensitivityResult) -> str:
    f, job = result.findings, result.job
    source = f"samples of {job.from_mc}" if job.from_mc else f"n = {job.n}, seed {job.seed}"
    return f"{f.method}: {len(f.problem.names)} parameters, {len(f.table)} rows ({source})"


def bars_figure(rows: pd.DataFrame, method: str, binary: bool, title: str):
    """The indices of one output, one group of bars per parameter (95 % intervals as error
    bars); a pass/fail output also gets the filtering's KS distance."""
    plt = pyplot()
    shown = [s for s in SHOWN[method] if rows[s[0]].notna().any()]
    if binary:
        shown.append(FILTER_SHOWN)
    names = rows["parameter"].tolist()
    fig, ax = plt.subplots(figsize=(max(6.0, 0.8 * len(names) + 3), 4.6), constrained_layout=True)
    width = 0.8 / max(1, len(shown))
    x = np.arange(len(names))
    for k, (column, conf, text) in enumerate(shown):
        values = rows[column].to_numpy(float)
        errors = rows[conf].to_numpy(float) if conf else None
        ax.bar(
            x + (k - (len(shown) - 1) / 2) * width,
            np.nan_to_num(values),
            width,
            yerr=None if errors is None else np.nan_to_num(errors),
            capsize=3,
            label=text,
        )
    ax.set_xticks(x, names, rotation=30, ha="right")
    ax.axhline(0.0, color="black", linewidth=0.6)
    ax.legend(fontsize=8)
    note = next((n for n in rows["note"].fillna("") if n), "")
    ax.set_title(f"{label(rows['output'].iloc[0])}\n{title}" + (f"\n({note})" if note else ""),
                 fontsize=9)  # fmt: skip
    return fig


def convergence_figure(steps: pd.DataFrame, method: str, binary: Sequence[str], title: str):
    """One panel per output: the method's main index of every parameter against the sample
    size, with its 95 % interval as a band (the KS distance for a pass/fail output)."""
    plt = pyplot()
    outputs = list(dict.fromkeys(steps["output"]))
    cols = 2 if len(outputs) > 1 else 1
    rows_n = math.ceil(len(outputs) / cols)
    fig, axes = plt.subplots(rows_n, cols, figsize=(6.2 * cols, 3.4 * rows_n), squeeze=False,
                             constrained_layout=True)  # fmt: skip
    main = TRACKED[method][-1][0] if method == "sobol" else TRACKED[method][0][0]
    for ax, output in zip(axes.flat, outputs):
        index = "ks" if output in binary and method == "rsa" else main
        part = steps[(steps["output"] == output) & (steps["index"] == index)]
        for name, line in part.groupby("parameter", sort=False):
            n, v, c = (line[k].to_numpy(float) for k in ("n", "value", "conf"))
            (drawn,) = ax.plot(n, v, marker="o", markersize=3, label=name)
            if np.isfinite(c).any():
                ax.fill_between(n, v - c, v + c, color=drawn.get_color(), alpha=0.15)
        ax.set_xscale("log", base=2)
        ax.set_title(f"{label(output)}: {index}", fontsize=9)
        ax.set_xlabel({"sobol": "base samples N", "morris": "trajectories r"}.get(method, "rows"))
    for ax in list(axes.flat)[len(outputs) :]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=7, ncol=2)
    fig.suptitle(f"convergence of the indices — {title}", fontsize=10)
    return fig
