"""The methods of a sensitivity analysis, on SALib (Herman & Usher 2017; Iwanaga et al. 2022):

- `sobol`: Saltelli's extension of the scrambled Sobol' sequence, N (D + 2) rows (N (2D + 2)
  with second order); first-order S1 and total ST indices (Saltelli 2010, Jansen) with 95 %
  bootstrap intervals, S2 on request. N is a power of two.
- `morris`: r trajectories of D + 1 rows on a 4-level grid; μ* (mean |elementary effect|,
  with its 95 % bootstrap interval), μ and σ. An elementary effect is the output's change per
  whole range of the parameter (SALib's Δ = levels / (2 (levels − 1)) of the range).
- `rsa`: given samples (a Latin hypercube of N rows, or a Monte Carlo's samples.csv):
  Plischke's moment-independent δ and a first-order S1 estimate, each with its 95 %
  bootstrap interval.

A pass/fail output (success) is also filtered (Monte Carlo filtering, regional sensitivity:
Spear & Hornberger 1980; Saltelli et al. 2008, §5.2): for every parameter the two-sample
Kolmogorov–Smirnov distance between its values in the passing and in the failing rows, and its
p-value; δ is not computed for it (its kernel density needs a continuous output).

Every bootstrap is seeded from the run's seed (seed + 1: SALib leaves a seed of 0 unseeded),
so the same sample gives the same indices. The analysis runs with one BLAS thread (NumPy's and
SciPy's own OpenBLAS, both loaded before the limit is set): its small matrix operations gain
nothing from more, and OpenBLAS's waiting threads made SALib's δ 13 times slower on a busy
2-core machine (measured; SciPy's alone, loaded inside the limit, 3 times slower).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from harness.runs.sensitivity.problem import Problem, SensitivityError

METHODS = ("morris", "sobol", "rsa")
MORRIS_LEVELS = 4
CONF_LEVEL = 0.95
BOOTSTRAP = 1000  # resamples of the Sobol and Morris intervals
DELTA_BOOTSTRAP = 50  # resamples of δ's intervals (kernel densities: ~0.3 s a parameter)
MIN_SIZE = {"sobol": 16, "morris": 2, "rsa": 100}
"""The smallest N of each method: Sobol base samples, Morris trajectories (σ needs two),
given rows (SALib's δ bins each parameter in classes of at least 10 rows)."""
FORMAT_WARNING = warnings.formatwarning

INDEX_COLUMNS = (
    "method", "output", "parameter", "S1", "S1_conf", "ST", "ST_conf", "mu_star",
    "mu_star_conf", "mu", "sigma", "delta", "delta_conf", "ks", "ks_pvalue", "note",
)  # fmt: skip
S2_COLUMNS = ("output", "parameter", "other", "S2", "S2_conf")


def check_size(method: str, n: int) -> None:
    """N must be large enough for the method (and a power of two for Sobol)."""
    if method not in METHODS:
        raise SensitivityError(f"unknown method {method!r}; choose {', '.join(METHODS)}")
    least = MIN_SIZE[method]
    what = {"sobol": "base samples", "morris": "trajectories", "rsa": "rows"}[method]
    if n < least:
        raise SensitivityError(f"{method} needs -n of at least {least} {what}, not {n}")
    if method == "sobol" and n & (n - 1):
        raise SensitivityError(f"sobol's -n must be a power of two (e.g. 1024), not {n}")


def rows_per_unit(method: str, d: int, second_order: bool = False) -> int:
    """Rows of one base sample (Sobol), trajectory (Morris) or given row (rsa)."""
    if method == "sobol":
        return 2 * d + 2 if second_order else d + 2
    return d + 1 if method == "morris" else 1


def draw(method: str, problem: Problem, n: int, seed: int, second_order: bool) -> np.ndarray:
    """The rows of the method's sample, in the parameters' units (a pure function of the
    problem, n, seed and second_order)."""
    check_size(method, n)
    spec = problem.salib()
    if method == "sobol":
        from SALib.sample import sobol

        return sobol.sample(spec, n, calc_second_order=second_order, seed=seed)
    if method == "morris":
        from SALib.sample import morris

        return morris.sample(spec, n, num_levels=MORRIS_LEVELS, seed=seed)
    from SALib.sample import latin

    return latin.sample(spec, n, seed=seed)


@dataclass(frozen=True)
class Analysis:
    """The indices of every output: rows of indices.csv and of second_order.csv."""

    rows: list[dict[str, object]]
    s2_rows: list[dict[str, object]]


def analyse(
    method: str,
    problem: Problem,
    X: np.ndarray,
    Y: dict[str, np.ndarray],
    binary: Sequence[str],
    seed: int,
    second_order: bool = False,
) -> Analysis:
    """The method's indices of each output of `Y` (one value per row of `X`; NaN where a
    drop gave none), and Monte Carlo filtering of the `binary` outputs."""
    # SciPy's own OpenBLAS loaded first: a library first loaded inside the limit keeps its threads
    import scipy.stats  # noqa: F401
    from threadpoolctl import threadpool_limits

    rows, s2 = [], []
    with threadpool_limits(1):
        for output, y in Y.items():
            found = _indices(method, problem, X, np.asarray(y, float), output in binary,
                             seed + 1, second_order)  # fmt: skip
            s2 += [{"output": output, **r} for r in found.pop("S2", [])]
            rows += _rows(method, problem, output, found)
    return Analysis(rows, s2)


def _rows(method: str, problem: Problem, output: str, found: dict) -> list[dict[str, object]]:
    """indices.csv's rows of one output."""
    note = found.pop("note", "")
    rows = []
    for i, name in enumerate(problem.names):
        row = dict.fromkeys(INDEX_COLUMNS, math.nan)
        row |= {"method": method, "output": output, "parameter": name, "note": note}
        row |= {k: float(v[i]) for k, v in found.items()}
        rows.append(row)
    return rows


def _indices(method, problem, X, y, binary, seed, second_order) -> dict:
    """{index name: one value per parameter} and a `note` on what could not be computed."""
    found: dict = {}
    notes = []
    if binary:
        found |= filtering(X, y)
        if np.isnan(found["ks"]).all():
            notes.append("no filtering: every row passed or every row failed")
    usable = ~np.isnan(y)
    if method in ("sobol", "morris") and not usable.all():
        notes.append(f"{int((~usable).sum())} rows have no value: no {method} indices")
    elif not (method == "rsa" and binary):  # δ needs a continuous output
        if not usable.any() or np.ptp(y[usable]) == 0.0:
            notes.append(f"the output is constant: no {method} indices")
        else:
            found |= _method_indices(method, problem, X[usable], y[usable], seed, second_order)
            failed = [n for n, v in zip(problem.names, found.get("delta", ())) if np.isnan(v)]
            if failed:
                notes.append(f"no δ for {', '.join(failed)} (too few rows for SALib's classes)")
            if not usable.all():
                notes.append(f"{int((~usable).sum())} rows without a value left out")
    found["note"] = "; ".join(notes)
    return found


def _method_indices(method, problem, X, y, seed, second_order) -> dict:
    spec = problem.salib()
    if method == "sobol":
        from SALib.analyze import sobol

        si = sobol.analyze(spec, y, calc_second_order=second_order, num_resamples=BOOTSTRAP,
                           conf_level=CONF_LEVEL, seed=seed)  # fmt: skip
        found = {k: si[k] for k in ("S1", "S1_conf", "ST", "ST_conf")}
        if second_order:
            found["S2"] = _s2_rows(problem.names, si["S2"], si["S2_conf"])
        return found
    if method == "morris":
        from SALib.analyze import morris

        si = morris.analyze(spec, X, y, num_resamples=BOOTSTRAP, conf_level=CONF_LEVEL,
                            num_levels=MORRIS_LEVELS, seed=seed)  # fmt: skip
        return {k: np.asarray(si[k], float) for k in ("mu_star", "mu_star_conf", "mu", "sigma")}
    from SALib.analyze import delta

    with warnings.catch_warnings():  # SALib's notes on its bins: the note column says it
        warnings.simplefilter("ignore")
        si = delta.analyze(spec, X, y, num_resamples=DELTA_BOOTSTRAP, conf_level=CONF_LEVEL,
                           seed=seed)  # fmt: skip
    warnings.formatwarning = FORMAT_WARNING  # delta.analyze replaces Python's own
    return {"delta": si["delta_raw"], "delta_conf": si["delta_raw_conf"], "S1": si["S1"],
            "S1_conf": si["S1_conf"]}  # fmt: skip


def _s2_rows(names: Sequence[str], s2: np.ndarray, conf: np.ndarray) -> list[dict[str, object]]:
    d = len(names)
    return [
        {"parameter": names[i], "other": names[j], "S2": float(s2[i, j]),
         "S2_conf": float(conf[i, j])}
        for i in range(d) for j in range(i + 1, d)
    ]  # fmt: skip


def filtering(X: np.ndarray, y: np.ndarray) -> dict[str, np.ndarray]:
    """Monte Carlo filtering of a pass/fail output (1 pass, 0 fail, NaN left out): per
    parameter, the Kolmogorov–Smirnov distance between its passing and failing values and its
    p-value (NaN when one group is empty)."""
    from scipy.stats import ks_2samp

    ok, bad = y == 1.0, y == 0.0
    d = X.shape[1]
    if not ok.any() or not bad.any():
        return {"ks": np.full(d, math.nan), "ks_pvalue": np.full(d, math.nan)}
    tests = [ks_2samp(X[ok, i], X[bad, i]) for i in range(d)]
    return {
        "ks": np.array([t.statistic for t in tests]),
        "ks_pvalue": np.array([t.pvalue for t in tests]),
    }


# -- convergence ------------------------------------------------------------------------------

CONVERGENCE_COLUMNS = ("method", "n", "rows", "output", "parameter", "index", "value", "conf")
TRACKED = {
    "sobol": (("S1", "S1_conf"), ("ST", "ST_conf")),
    "morris": (("mu_star", "mu_star_conf"), ("sigma", None)),
    "rsa": (("delta", "delta_conf"), ("S1", "S1_conf")),
}
FILTER_TRACKED = (("ks", None),)


def sizes(method: str, n: int) -> list[int]:
    """The sizes the convergence is shown at: doubling up to n from the method's least (rsa:
    from n / 8, its δ costs the same at any size)."""
    size, out = (MIN_SIZE[method] if method != "rsa" else max(MIN_SIZE["rsa"], n // 8)), []
    while size < n:
        out.append(size)
        size *= 2
    return [*out, n]


def convergence(
    method: str,
    problem: Problem,
    X: np.ndarray,
    Y: dict[str, np.ndarray],
    n: int,
    binary: Sequence[str],
    seed: int,
    second_order: bool = False,
) -> list[dict[str, object]]:
    """The tracked indices of the first k units (base samples, trajectories, rows) of the
    sample for each size k of `sizes`: rows of convergence.csv."""
    unit = rows_per_unit(method, len(problem.names), second_order)
    out: list[dict[str, object]] = []
    for k in sizes(method, n):
        rows = slice(0, k * unit)
        part = {name: y[rows] for name, y in Y.items()}
        found = analyse(method, problem, X[rows], part, binary, seed, second_order)
        for row in found.rows:
            tracked = TRACKED[method] + (FILTER_TRACKED if row["output"] in binary else ())
            for index, conf in tracked:
                out.append({
                    "method": method, "n": k, "rows": k * unit, "output": row["output"],
                    "parameter": row["parameter"], "index": index, "value": row[index],
                    "conf": row[conf] if conf else math.nan,
                })  # fmt: skip
    return out
