"""The report of `pullup-jsb study laws` (harness/studies/laws_study.py): REPORT.md, its tables
(CSV) and figures in the study folder.

Statistics: the final Ps (the breeding parents of the last generation that passed their
nominal drop, paper §3) is summarised per seed by its mean a_z, V_I, H_d, α; two laws are
compared across seeds by Welch's t (harness/common/stats.py). A Monte Carlo success rate
carries its 95 % Wilson interval (pooled over the seeds: every seed's gains fly the same
samples); two laws' pooled rates are compared by Fisher's exact test. Where a law pays off:
each Monte Carlo factor split at its median, the success rate of each law on either side, and
the gains each tuned set applies over airspeed (`ControlLaw.airspeed_gains`: the PIDs'
Kp·K(V) of Eq. 11) across the speeds the pull-ups fly.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from harness.common.figures import pyplot, save_figure
from harness.common.files import write_csv_atomic, write_text_atomic
from harness.common.stats import Value, fisher_p, pm, welch_p, wilson_interval
from harness.config.study import OBJECTIVE_NAMES, Study
from harness.flight.laws import LAWS, load_gains
from harness.studies.framework import finished_utc
from harness.studies.laws_study import LawMonteCarlo, LawsRun, tune_runs
from harness.studies.reproduction import failure_kind, final_ps
from harness.tuning.job import BEST, HISTORY, read_history

METRICS = OBJECTIVE_NAMES[1:]
LABELS = {
    "az_max_mps2": "a_z,max (m/s²)",
    "vi_max_mps": "V_I,max (m/s)",
    "hd_max_m": "H_d,max (m)",
    "alpha_max_deg": "α_max (°)",
}
FACTORS = {
    "aero_scale": "aerodynamic coefficients ×",
    "mass_inertia_scale": "mass and inertia ×",
    "thrust_scale": "thrust ×",
    "deadzone_scale": "servo dead zone ×",
    "release_theta_deg": "release pitch (°)",
    "headwind_mps": "headwind (m/s; tailwind < 0)",
    "turbulence_mps": "turbulence reference wind (m/s)",
}
GAINS_FIGURE = "fig_gains_over_airspeed.png"
HIGHER_BETTER = ("rp = 1 share", "Monte Carlo success rate")  # quantities where more is better


def seed_rows(study_run: LawsRun) -> pd.DataFrame:
    """One row per finished tuning run: the final Ps' size and mean metrics, the chosen gains
    and their objectives (NaN when nothing passed)."""
    plan, rows = study_run.plan, []
    failed = plan.study.objectives.failed_value
    for run in tune_runs(plan):
        if run.name not in study_run.markers:
            continue
        folder = study_run.folder(run.name)
        history = read_history(folder / HISTORY)
        ps = final_ps(history, failed)
        row: dict[str, Any] = {"law": run.law, "seed": run.seed, "n_ps_passed": len(ps)}
        row["ps_rp1_share"] = float((ps["rp"] == 1.0).mean()) if len(ps) else math.nan
        for metric in METRICS:
            row[f"ps_{metric}"] = float(ps[metric].mean()) if len(ps) else math.nan
        row.update(_best(folder, history))
        rows.append(row)
    return pd.DataFrame(rows)


def _best(folder: Path, history: pd.DataFrame) -> dict[str, Any]:
    """The chosen gains (best_gains.json) and their objectives, read from their history row
    (the file's source names its generation and individual)."""
    path = folder / BEST
    if not path.is_file():
        return {}
    gains = load_gains(path)
    source = json.loads(path.read_text(encoding="utf-8"))["source"]
    g, i = (int(x) for x in re.search(r"generation (\d+), individual (\d+)", source).groups())
    row = history[(history["generation"] == g) & (history["individual"] == i)].iloc[0]
    out = {f"gain_{k}": v for k, v in gains.items}
    return out | {f"best_{k}": float(row[k]) for k in OBJECTIVE_NAMES}


def mc_rows(study_run: LawsRun) -> pd.DataFrame:
    """One row per Monte Carlo sample flown, with its law and tuning seed."""
    frames = []
    for run in tune_runs(study_run.plan):
        name = LawMonteCarlo(run).name
        if name in study_run.markers:
            frame = pd.read_csv(study_run.folder(name) / "samples.csv")
            frames.append(frame.assign(law=run.law, seed=run.seed))
    if not frames:
        return pd.DataFrame()
    table = pd.concat(frames, ignore_index=True)
    sign = np.where(table["wind_from"] == "head", 1.0, -1.0)
    return table.assign(headwind_mps=sign * table["wind_mps"])


def _value(values: pd.Series) -> Value:
    v = pd.to_numeric(values, errors="coerce").dropna()
    sd = float(v.std(ddof=1)) if len(v) > 1 else 0.0
    return Value(float(v.mean()) if len(v) else math.nan, sd, len(v))


def compare_table(seeds: pd.DataFrame, columns: dict[str, str], laws: tuple[str, ...]):
    """Per column: each law's mean ± sd over seeds, and each other law against the first by
    Welch's t (Δ = other − first; negative = lower)."""
    rows = []
    first, *others = laws
    for column, label in columns.items():
        by_law = {law: _value(seeds.loc[seeds["law"] == law, column]) for law in laws}
        row: dict[str, Any] = {"quantity": label}
        for law in laws:
            v = by_law[law]
            row[f"{law}_mean"], row[f"{law}_sd"], row[f"{law}_n"] = v.mean, v.sd, v.n
        for law in others:
            row[f"delta_{law}"] = by_law[law].mean - by_law[first].mean
            row[f"p_{law}"] = welch_p(by_law[law], by_law[first])
        rows.append(row)
    return pd.DataFrame(rows)


def success_table(mc: pd.DataFrame, laws: tuple[str, ...]) -> pd.DataFrame:
    """Per law and seed, and pooled per law: successes, runs, rate and its Wilson interval."""
    rows = []
    for law in laws:
        mine = mc[mc["law"] == law]
        if mine.empty:  # no run of this law passed: no gains to fly
            continue
        groups = [(str(seed), frame) for seed, frame in mine.groupby("seed")]
        for seed, frame in [*groups, ("pooled", mine)]:
            k, n = int(frame["success"].astype(bool).sum()), len(frame)
            low, high = wilson_interval(k, n)
            rows.append(
                {"law": law, "seed": seed, "successes": k, "runs": n,
                 "rate": k / n if n else math.nan, "wilson_low": low, "wilson_high": high}
            )  # fmt: skip
    return pd.DataFrame(rows)


def pooled_fisher_p(table: pd.DataFrame, a: str, b: str) -> float:
    """Fisher's exact test (two-sided) of two laws' pooled success counts."""
    pooled = table[table["seed"] == "pooled"].set_index("law")
    if a not in pooled.index or b not in pooled.index:
        return math.nan
    k_a, n_a, k_b, n_b = (int(pooled.at[x, c]) for x in (a, b) for c in ("successes", "runs"))
    return fisher_p(k_a, n_a, k_b, n_b)


def where_table(mc: pd.DataFrame, laws: tuple[str, ...]) -> pd.DataFrame:
    """Each Monte Carlo factor split at its median (the samples are the same for every law):
    each law's success rate below and above it, with Wilson intervals."""
    rows = []
    for factor, label in FACTORS.items():
        median = float(mc[factor].median())
        for side, pick in (("≤ median", mc[factor] <= median), ("> median", mc[factor] > median)):
            row: dict[str, Any] = {"factor": label, "side": side, "median": median}
            for law in laws:
                frame = mc[pick & (mc["law"] == law)]
                k, n = int(frame["success"].astype(bool).sum()), len(frame)
                row[f"{law}_rate"] = k / n if n else math.nan
                row[f"{law}_low"], row[f"{law}_high"] = wilson_interval(k, n)
            rows.append(row)
    return pd.DataFrame(rows)


def failure_reasons(mc: pd.DataFrame) -> pd.DataFrame:
    """Failed Monte Carlo runs per law by the criterion or event that failed them."""
    failed = mc[~mc["success"].astype(bool)]
    kinds = failed["reason"].astype(str).map(failure_kind)
    return failed.assign(kind=kinds).groupby(["law", "kind"]).size().rename("runs").reset_index()


def common_failures(mc: pd.DataFrame) -> tuple[int, int]:
    """(samples that fail with every tuned gain set of every law, samples flown): failures
    no law's tuning avoids (the samples are the same for every gain set)."""
    ok = mc.groupby("index")["success"].apply(lambda s: bool(s.astype(bool).any()))
    return int((~ok).sum()), len(ok)


def mc_seed_columns(mc: pd.DataFrame) -> pd.DataFrame:
    """Per law and tuning seed: the Monte Carlo success rate and each metric's mean over the
    successful runs."""
    rows = []
    for (law, seed), frame in mc.groupby(["law", "seed"], sort=False):
        ok = frame[frame["success"].astype(bool)]
        row = {"law": law, "seed": seed, "mc_rate": float(frame["success"].astype(bool).mean())}
        rows.append(row | {f"mc_{m}": float(ok[m].mean()) for m in METRICS})
    return pd.DataFrame(rows)


def flown_speeds(mc: pd.DataFrame, seeds: pd.DataFrame) -> tuple[float, float]:
    """The airspeeds (m/s) the pitch loop flies: from the median IAS at the pull-up's entry to
    the highest V_I,max of the successful Monte Carlo runs (without them: 0 to the chosen
    gains' highest nominal V_I,max)."""
    ok = mc[mc["success"].astype(bool)] if len(mc) else mc
    if len(ok) and "pullup_ias_mps" in ok:
        return float(ok["pullup_ias_mps"].median()), float(ok["vi_max_mps"].max())
    best = seeds.get("best_vi_max_mps", pd.Series(dtype=float)).dropna()
    return 0.0, float(best.max()) if len(best) else 0.0


CURVE_POINTS = 181  # airspeeds of each grid


@dataclass(frozen=True)
class GainCurves:
    """Every tuned gain set's gains over airspeed (`ControlLaw.airspeed_gains`), evaluated once
    for the figure and the schedule table: `speeds` (lo, hi) the pull-ups fly (m/s,
    `flown_speeds`), `around` the figure's airspeeds (m/s) from below to above them, `flown`
    the table's across them, and per gain set (law, seed, its curves over `around`, over
    `flown`), each curve by its gain's name (none for a law whose gains no airspeed sets)."""

    speeds: tuple[float, float]
    around: np.ndarray
    flown: np.ndarray
    sets: list[tuple[str, int, dict[str, np.ndarray], dict[str, np.ndarray]]]


def gain_curves(seeds: pd.DataFrame, study: Study, speeds: tuple[float, float]) -> GainCurves:
    """The gains of every tuned set of `seeds` over both grids of `GainCurves`, one pass."""
    lo, hi = speeds
    around = np.linspace(max(0.0, 0.6 * lo), 1.15 * hi, CURVE_POINTS)
    flown = np.linspace(lo, hi, CURVE_POINTS)
    sets = []
    for _, r in seeds.iterrows():
        both = airspeed_curves(r, study, np.concatenate([around, flown]))
        sets.append((r["law"], r["seed"], {k: c[:CURVE_POINTS] for k, c in both.items()},
                     {k: c[CURVE_POINTS:] for k, c in both.items()}))  # fmt: skip
    return GainCurves(speeds, around, flown, sets)


def airspeed_curves(row: pd.Series, study: Study, v: np.ndarray) -> dict[str, np.ndarray]:
    """One tuned gain set's gains over the airspeeds `v` (m/s), by name, as its law applies
    them (`ControlLaw.airspeed_gains`; empty for a law whose gains no airspeed sets)."""
    law = LAWS[row["law"]]
    if any(pd.isna(row.get(f"gain_{g}")) for g in law.genes):
        return {}
    gains = law.gains([row[f"gain_{g}"] for g in law.genes])
    points = [law.airspeed_gains(gains, study, float(x)) for x in v]
    return {name: np.array([p[name] for p in points]) for name in points[0]} if points else {}


def schedule_rows(curves: GainCurves) -> list[dict]:
    """Per tuned gain set whose gains vary with airspeed: its first gain's lowest value over
    the flown speeds, where, and how much larger it is at either end of them."""
    v, rows = curves.flown, []
    for law, seed, _, flown in curves.sets:
        if not flown:
            continue
        name, k = next(iter(flown.items()))
        low = float(k.min())
        if np.ptp(k) == 0.0:
            continue
        ratio = lambda x, low=low: x / low if low else math.inf  # noqa: E731
        rows.append({"law": law, "seed": seed, "gain": name,
                     "v_min": float(v[k.argmin()]), "k_min": low,
                     "at_lo": ratio(float(k[0])), "at_hi": ratio(float(k[-1]))})  # fmt: skip
    return rows


# -- figures ------------------------------------------------------------------------------------
def gain_figure(curves: GainCurves, laws: tuple[str, ...]):
    """The gains each tuned set applies over airspeed (`ControlLaw.airspeed_gains`; the PIDs'
    Kp·K(V) of Eq. 11): a curve for a scheduled law, a flat line for a fixed one. Grey: the
    speeds the pull-up flies. None when no law's gains depend on airspeed."""
    (lo, hi), v = curves.speeds, curves.around
    names = list(dict.fromkeys(name for _, _, c, _ in curves.sets for name in c))
    if not names:
        return None
    plt = pyplot()
    fig, axes = plt.subplots(1, len(names), figsize=(4.2 * len(names), 4.2), squeeze=False)
    colors = dict(zip(laws, ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")))
    for law, seed, c, _ in curves.sets:
        for ax, name in zip(axes[0], names):
            if name in c:
                ax.plot(v, c[name], color=colors.get(law), label=f"{law} seed {seed}", alpha=0.8)
    for ax, name in zip(axes[0], names):
        ax.set_title(name.split(" (")[0], fontsize=10)
        ax.set_xlabel("indicated airspeed V (m/s)")
        ax.set_ylabel(name)
        ax.axvspan(lo, hi, color="0.9", zorder=0)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.suptitle(
        f"Tuned gains over airspeed (grey: {lo:.0f}-{hi:.0f} m/s, from the median pull-up "
        "entry IAS to the highest V_I,max of the successful Monte Carlo runs)"
    )
    fig.tight_layout()
    return fig


def final_ps_figure(seeds: pd.DataFrame, mc_success: pd.DataFrame, laws: tuple[str, ...]):
    """Per metric: each seed's final-Ps mean by law; and each seed's Monte Carlo success rate
    with its Wilson interval."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 5, figsize=(15, 3.6))
    x = np.arange(len(laws))
    for ax, metric in zip(axes, METRICS):
        for i, law in enumerate(laws):
            values = seeds.loc[seeds["law"] == law, f"ps_{metric}"].dropna()
            ax.scatter(np.full(len(values), i), values, color="tab:blue", zorder=3)
            if len(values):
                ax.hlines(values.mean(), i - 0.25, i + 0.25, color="k")
        ax.set_title(f"final Ps: {LABELS[metric]}", fontsize=9)
    per_seed = mc_success[mc_success["seed"] != "pooled"]
    for i, law in enumerate(laws):
        mine = per_seed[per_seed["law"] == law]
        err = [mine["rate"] - mine["wilson_low"], mine["wilson_high"] - mine["rate"]]
        offsets = np.linspace(-0.2, 0.2, max(1, len(mine)))
        axes[4].errorbar(i + offsets[: len(mine)], mine["rate"], yerr=err, fmt="o", capsize=3)
    axes[4].set_title("Monte Carlo success (95 % Wilson)", fontsize=9)
    axes[4].set_ylim(-0.02, 1.02)
    for ax in axes:
        ax.set_xticks(x, laws, fontsize=8)
        ax.set_xlim(-0.6, len(laws) - 0.4)
        ax.grid(alpha=0.3)
    fig.suptitle("Each law tuned with the same budget and seeds (one point per seed)")
    fig.tight_layout()
    return fig


# -- the report ---------------------------------------------------------------------------------
def _verdict(delta: float, p: float, alpha: float, lower_better: bool = True) -> str:
    if not (math.isfinite(delta) and math.isfinite(p)) or p >= alpha:
        return "inconclusive"
    better = delta > 0 if lower_better else delta < 0  # delta = other law − the paper's
    return "the paper's law is better" if better else "the other law is better"


def _compare_markdown(table: pd.DataFrame, laws: tuple[str, ...], alpha: float, digits=2) -> list:
    first, *others = laws
    head = ["quantity", *(f"{law} (mean ± sd, n)" for law in laws)]
    for law in others:
        head += [f"Δ {law} − {first}", "Welch p", "verdict"]
    lines = [_row(head), _row(["---"] * len(head))]
    for _, r in table.iterrows():
        cells = [r["quantity"]]
        cells += [
            f"{pm(r[f'{x}_mean'], r[f'{x}_sd'] or None, digits)} ({int(r[f'{x}_n'])})" for x in laws
        ]
        for law in others:
            lower_better = not r["quantity"].startswith(HIGHER_BETTER)
            cells += [
                f"{r[f'delta_{law}']:+.{digits}f}",
                f"{r[f'p_{law}']:.3g}",
                _verdict(r[f"delta_{law}"], r[f"p_{law}"], alpha, lower_better),
            ]
        lines.append(_row(cells))
    return lines


def _row(cells: list[Any]) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def write_laws_report(study_run: LawsRun) -> Path:
    """Write REPORT.md, the CSV tables and the figures into the study folder."""
    plan, out = study_run.plan, study_run.out
    laws = plan.laws
    seeds = seed_rows(study_run)
    mc = mc_rows(study_run)
    ps_columns = {f"ps_{m}": f"final Ps mean {LABELS[m]}" for m in METRICS}
    ps_columns["ps_rp1_share"] = "rp = 1 share of the final Ps"
    best_columns = {f"best_{m}": f"chosen gains, nominal {LABELS[m]}" for m in METRICS}
    ps_table = compare_table(seeds, ps_columns, laws) if len(seeds) else pd.DataFrame()
    best_table = compare_table(seeds, best_columns, laws) if "best_rp" in seeds else pd.DataFrame()
    success = success_table(mc, laws) if len(mc) else pd.DataFrame()
    mc_columns = {"mc_rate": "Monte Carlo success rate"}
    mc_columns |= {f"mc_{m}": f"Monte Carlo mean {LABELS[m]} (successful runs)" for m in METRICS}
    mc_table = compare_table(mc_seed_columns(mc), mc_columns, laws) if len(mc) else pd.DataFrame()
    where = where_table(mc, laws) if len(mc) else pd.DataFrame()
    out.mkdir(parents=True, exist_ok=True)
    for name, table in (("seeds.csv", seeds), ("final_ps.csv", ps_table),
                        ("mc_success.csv", success), ("mc_seeds.csv", mc_table),
                        ("mc_where.csv", where)):  # fmt: skip
        write_csv_atomic(out / name, table, float_format=None)
    curves = gain_curves(seeds, plan.study, flown_speeds(mc, seeds))
    figure = gain_figure(curves, laws)
    if figure is not None:
        save_figure(figure, out / GAINS_FIGURE)
    if len(seeds) and len(success):
        save_figure(final_ps_figure(seeds, success, laws), out / "fig_final_ps_and_mc.png")
    tables = {"ps": ps_table, "best": best_table, "mc": mc_table}
    text = _markdown(study_run, seeds, tables, success, where, mc, curves, figure is not None)
    path = out / "REPORT.md"
    write_text_atomic(path, text)
    return path


def _wall_s(marker: dict[str, Any]) -> float:
    """A sub-run's compute time: a tuning run's own elapsed time (across resumes), else the
    marker's wall time."""
    return float(marker.get("tune_elapsed_s", marker.get("wall_s", 0.0)))


def _markdown(study_run, seeds, tables, success, where, mc, curves, gains_figure: bool) -> str:
    plan = study_run.plan
    laws, alpha, s = plan.laws, plan.alpha, plan.sizes
    first, *others = laws
    ps_table, best_table, mc_table = tables["ps"], tables["best"], tables["mc"]
    wall = sum(_wall_s(m) for m in study_run.markers.values()) / 60.0
    when = finished_utc([study_run.folder(name) for name in study_run.markers])
    scale = "quick" if plan.quick else "full"
    lines = [
        f"# Which pitch law pulls up best? {first} (the paper's) against "
        f"{', '.join(others) or 'no other law'}, each tuned with the same budget",
        "",
        f"Written by `pullup-jsb study laws --out {study_run.out}` on {when} from plan "
        f"`{plan.source.name}` ({scale}): study `{plan.study_path.name}`, laws "
        f"{', '.join(laws)}, strategy {plan.strategy}, priority {plan.priority}, population "
        f"{s.population} × {s.generations} generations, seeds {list(s.seeds)}; Monte Carlo of "
        f"each run's chosen gains: {s.mc_runs} runs, seed {plan.mc_seed} (no tuning run uses "
        f"it), noise {plan.mc_noise.value}; sub-runs' compute time {wall:.1f} min. Every number "
        "comes from the sub-runs listed at the end.",
        "",
        "The laws (harness/flight/laws/): "
        + "; ".join(
            f"**{law}**, {LAWS[law].title}, genes {', '.join(LAWS[law].genes)}" for law in laws
        )
        + ". The same stages, rate loops, command, roll hold and cruise fly every law "
        "(paper §2.2); only the pitch loop of stages 3-4 differs. The paper (§1, §2.3) argues "
        "that fixed-parameter controllers cannot pull up well, but tunes no other law with the "
        "same budget: this is that comparison.",
        "",
        f"Statistics: per seed, the mean of the final Ps (Ps of the last generation that "
        f"passed its nominal drop); laws compared across seeds by Welch's t, a difference with "
        f"p ≥ {alpha:g} is inconclusive. Monte Carlo success rates with 95 % Wilson intervals, "
        "pooled rates compared by Fisher's exact test.",
        "",
        "## Answer",
        "",
        *_answer(ps_table, mc_table, success, where, laws, alpha),
        *_infeasible_lines(seeds),
        "",
        "## Final Ps (the tuning result)",
        "",
    ]
    if len(ps_table):
        lines += _compare_markdown(ps_table, laws, alpha)
    if len(best_table):
        lines += ["", "The chosen gains of each run (best_gains.json, nominal case):", ""]
        lines += _compare_markdown(best_table, laws, alpha)
    lines += ["", "![final Ps and Monte Carlo](fig_final_ps_and_mc.png)", ""]
    lines += ["## Tuned gains", "", *_gains_lines(seeds, laws), ""]
    if gains_figure:
        lines += [f"![gains over airspeed]({GAINS_FIGURE})", ""]
    lines += _schedule_lines(schedule_rows(curves))
    lines += ["## Monte Carlo of the chosen gains", "", *_success_lines(success, laws), ""]
    if len(mc_table):
        lines += ["Per tuning seed (mean ± sd over the seeds):", ""]
        lines += [*_compare_markdown(mc_table, laws, alpha), ""]
    if len(success) and others:
        for law in others:
            p = pooled_fisher_p(success, first, law)
            lines.append(f"Pooled success, {law} against {first}: Fisher's exact p = {p:.3g}.")
        lines.append("")
    if len(mc):
        lines += ["Failed runs by the criterion or event that failed them:", ""]
        lines += ["| law | failed on | runs |", "|---|---|---|"]
        lines += [_row([r.law, r.kind, r.runs]) for r in failure_reasons(mc).itertuples()]
        common, flown = common_failures(mc)
        lines += ["", f"{common} of the {flown} samples fail with every tuned gain set of "
                  "every law: failures no tuning of either law avoids."]  # fmt: skip
        lines += ["", "## Where: success by Monte Carlo factor (split at the median)", ""]
        lines += _where_lines(where, laws)
    lines += ["", "## Sub-runs", "", "| sub-run | command | compute (s) |", "|---|---|---|"]
    for name, marker in study_run.markers.items():
        lines.append(_row([name, f"`{marker.get('command', '')}`", f"{_wall_s(marker):.0f}"]))
    return "\n".join(lines) + "\n"


def _answer(ps_table, mc_table, success, where, laws, alpha) -> list[str]:
    """The verdicts in a few sentences, every one with its statistic."""
    first, *others = laws
    out = []
    compared = pd.concat([ps_table, mc_table.iloc[:1]]) if len(mc_table) else ps_table
    if len(compared):
        for law in others:
            for _, r in compared.iterrows():
                lower_better = not r["quantity"].startswith(HIGHER_BETTER)
                verdict = _verdict(r[f"delta_{law}"], r[f"p_{law}"], alpha, lower_better)
                out.append(
                    f"- {r['quantity']}: {first} "
                    f"{pm(r[f'{first}_mean'], r[f'{first}_sd'] or None)}, {law} "
                    f"{pm(r[f'{law}_mean'], r[f'{law}_sd'] or None)} (Δ {r[f'delta_{law}']:+.2f}, "
                    f"Welch p {r[f'p_{law}']:.3g}): **{verdict}**."
                )
    if len(success):
        pooled = success[success["seed"] == "pooled"].set_index("law")
        for law in pooled.index:
            r = pooled.loc[law]
            out.append(
                f"- Monte Carlo success of {law}: {int(r.successes)}/{int(r.runs)} = "
                f"{r.rate:.1%} (95 % Wilson {r.wilson_low:.1%}–{r.wilson_high:.1%})."
            )
        for law in others:
            out.append(f"- Pooled success {law} vs {first}: Fisher p = "
                       f"{pooled_fisher_p(success, first, law):.3g}.")  # fmt: skip
    if len(where):
        out += _where_summary(where, laws)
    return out or ["- No sub-run has finished yet."]


def _infeasible_lines(seeds: pd.DataFrame) -> list[str]:
    """The tuning runs whose final Ps is empty: no individual passed its nominal drop, so the
    run has no gains to fly and adds nothing to its law's statistics."""
    if not len(seeds):
        return []
    empty = seeds[seeds["n_ps_passed"] == 0]
    return [
        f"- {r.law} seed {r.seed}: no individual of the tuning run passed its nominal drop (an "
        "empty final Ps, no gains to fly); its law's statistics are over the other seeds."
        for r in empty.itertuples()
    ]


def _where_summary(where: pd.DataFrame, laws: tuple[str, ...]) -> list[str]:
    """The factor sides where the laws' success rates differ beyond both Wilson intervals."""
    first, *others = laws
    out = []
    for law in others:
        apart = where[(where[f"{first}_low"] > where[f"{law}_high"])
                      | (where[f"{law}_low"] > where[f"{first}_high"])]  # fmt: skip
        if apart.empty:
            out.append(
                f"- Where: on no side of any Monte Carlo factor do {first} and {law} differ "
                "beyond their 95 % Wilson intervals."
            )
        for _, r in apart.iterrows():
            out.append(
                f"- Where: {r['factor']} {r['side']} ({r['median']:.3g}): {first} "
                f"{r[f'{first}_rate']:.0%}, {law} {r[f'{law}_rate']:.0%} (Wilson intervals apart)."
            )
    return out


def _gains_lines(seeds: pd.DataFrame, laws: tuple[str, ...]) -> list[str]:
    genes = [g for law in laws for g in LAWS[law].genes]
    genes = list(dict.fromkeys(genes))
    head = ["law", "seed", *genes, "rp", *(LABELS[m] for m in METRICS)]
    lines = [_row(head), _row(["---"] * len(head))]
    for _, r in seeds.iterrows():
        cells = [r["law"], r["seed"]]
        cells += [f"{r[f'gain_{g}']:.4g}" if pd.notna(r.get(f"gain_{g}")) else "" for g in genes]
        cells += [f"{r.get(f'best_{m}', math.nan):.4g}" for m in OBJECTIVE_NAMES]
        lines.append(_row(cells))
    return lines


def _schedule_lines(rows: list[dict]) -> list[str]:
    if not rows:
        return []
    lines = [
        "The tuned schedules (the first of each law's airspeed gains, e.g. Kp·K(V) of Eq. 11): "
        "where it is lowest over the flown speeds, and how much larger it is at their ends:",
        "",
        "| law | seed | gain | V of the lowest (m/s) | lowest | at the slowest / lowest | "
        "at the fastest / lowest |",
        "|---|---|---|---|---|---|---|",
    ]
    lines += [_row([r["law"], r["seed"], r["gain"], f"{r['v_min']:.1f}", f"{r['k_min']:.3g}",
                    f"{r['at_lo']:.3g}", f"{r['at_hi']:.3g}"]) for r in rows]  # fmt: skip
    return [*lines, ""]


def _success_lines(success: pd.DataFrame, laws: tuple[str, ...]) -> list[str]:
    lines = [_row(["law", "tuning seed", "success", "rate (95 % Wilson)"]), "|---|---|---|---|"]
    for r in success.itertuples():
        lines.append(_row([r.law, r.seed, f"{r.successes}/{r.runs}",
                           f"{r.rate:.1%} ({r.wilson_low:.1%}–{r.wilson_high:.1%})"]))  # fmt: skip
    return lines


def _where_lines(where: pd.DataFrame, laws: tuple[str, ...]) -> list[str]:
    head = ["factor", "side (median)", *(f"{law} success (95 % Wilson)" for law in laws)]
    lines = [_row(head), _row(["---"] * len(head))]
    for _, r in where.iterrows():
        cells = [r["factor"], f"{r['side']} ({r['median']:.3g})"]
        cells += [f"{r[f'{x}_rate']:.0%} ({r[f'{x}_low']:.0%}–{r[f'{x}_high']:.0%})" for x in laws]
        lines.append(_row(cells))
    return lines
