"""Search default gains that pull up in all three cases (nominal, +20 %, -20 %).

An honest, recorded search standing in until `pullup-jsb tune` (the NSGA-II) replaces it:
1. draw `--samples` gain sets inside the study's gene bounds (Table 1), seeded: Kp
   log-uniformly (its range spans 2.7 decades), the other genes uniformly; genes given with
   `--fix NAME=VALUE` stay fixed (the shipped default fixes the paper's published Kp, Ki, Kd
   and searches only its unpublished K(V) schedule: Ka, Kb, Kc);
2. fly each in the nominal case, and the passing ones in every other case of the study;
3. score each set that passes everywhere, and whose gain schedule K(V) stays positive over
   the speeds flown (the study's IAS clamp range: a controller switched off above some speed
   is no default), by its worst case over the cases, weighted by the study's paper importance
   (a_z, V_I, H_d, alpha; each divided by its success limit), plus the worst-case RMS pitch
   command error of stage 3 per 10 deg, weighted as a_z and alpha (the paper's criteria
   alone reward a controller that does nothing: this airframe pulls out of a dive by itself);
4. refine the best by a shrinking coordinate search inside the bounds;
5. write every evaluation to `--out`/search.csv and the winner to `--out`/default.json.

    python scripts/search_default_gains.py --samples 800 --seed 1 --out data/gains \
        --fix kp=0.254 --fix ki=0.00058 --fix kd=0.0137
"""

from __future__ import annotations

import argparse
import json
import math
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd

from harness.common.files import write_csv_atomic
from harness.config.gains import GainsError, save_gains
from harness.config.study import Study, load_study
from harness.flight.laws import LAWS
from harness.flight.laws.variable_pid import gain_schedule
from harness.flight.simulation import DropSetup, DropSimulator

LAW = LAWS["variable-pid"]  # the paper's law: its six genes
GENE_NAMES = LAW.genes

_SIM: DropSimulator | None = None
TRACKING_WEIGHT = 100.0  # as the paper's importance of a_z and alpha
TRACKING_SCALE_DEG = 10.0


def _init(study_path: str) -> None:
    global _SIM
    _SIM = DropSimulator(load_study(study_path))


def _fly_all(genes: tuple[float, ...]) -> dict[str, object]:
    """Fly one gain set in every case (stopping at the first failing case)."""
    assert _SIM is not None
    gains = LAW.gains(genes)
    row: dict[str, object] = dict(zip(GENE_NAMES, genes))
    passed = True
    for case, factor in _SIM.study.perturbation.cases.items():
        if not passed:
            break
        result = _SIM.run(gains, DropSetup(factor=factor, stop_when_decided=True))
        summary = result.summary()
        for key in (
            "az_max_mps2",
            "vi_max_mps",
            "hd_max_m",
            "alpha_max_deg",
            "theta_track_rms_deg",
        ):
            row[f"{case}_{key}"] = summary[key]
        row[f"{case}_reason"] = result.reason
        passed = result.success
    row["passes_all"] = passed
    return row


def draw(rng: np.random.Generator, lo: np.ndarray, hi: np.ndarray, n: int) -> np.ndarray:
    """n gain sets inside [lo, hi]: Kp (the first gene) log-uniform, the others uniform.
    A fixed gene has lo == hi."""
    x = lo + rng.random((n, len(lo))) * (hi - lo)
    x[:, 0] = np.exp(rng.uniform(np.log(lo[0]), np.log(hi[0]), n))
    return x


def parse_fixed(items: list[str], study: Study) -> dict[str, float]:
    """`NAME=VALUE` pairs of genes held fixed, each checked against its bounds."""
    fixed = {}
    for item in items:
        name, _, value = item.partition("=")
        if name not in GENE_NAMES:
            raise SystemExit(f"--fix {item}: unknown gene {name!r}")
        fixed[name] = float(value)
        bounds = LAW.bounds(study)
        try:
            LAW.gains([fixed.get(g, bounds[g][0]) for g in GENE_NAMES]).check_bounds(bounds)
        except GainsError as exc:
            raise SystemExit(f"--fix {item}: {exc}") from None
    return fixed


def active_everywhere(row: dict[str, object], study: Study) -> bool:
    """K(V) > 0 over the whole IAS clamp range of the gain schedule."""
    ka, kb, kc = (float(row[g]) for g in ("ka", "kb", "kc"))
    section = LAW.section(study)
    lo, hi = section.ias_min_mps, section.ias_max_mps
    return all(gain_schedule(v, ka, kb, kc, lo, hi) > 0.0 for v in np.linspace(lo, hi, 77))


def score(row: dict[str, object], study: Study) -> float:
    """Worst-case importance-weighted objectives, each divided by its limit (lower is better)."""
    if not (row["passes_all"] and active_everywhere(row, study)):
        return float("inf")
    s, importance = study.success, study.objectives.priorities["paper"][1:]
    limits = {
        "az_max_mps2": s.az_max_mps2,
        "vi_max_mps": s.vi_max_mps,
        "hd_max_m": s.hd_max_m,
        "alpha_max_deg": s.alpha_max_deg,
    }
    worst = {
        key: max(float(row[f"{case}_{key}"]) for case in study.perturbation.cases)
        for key in (*limits, "theta_track_rms_deg")
    }
    total = sum(w * worst[key] / limit for w, (key, limit) in zip(importance, limits.items()))
    return total + TRACKING_WEIGHT * worst["theta_track_rms_deg"] / TRACKING_SCALE_DEG


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", default=None)
    parser.add_argument("--samples", type=int, default=800)
    parser.add_argument("--refine-rounds", type=int, default=6)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("data/gains"))
    parser.add_argument("--fix", action="append", default=[], metavar="NAME=VALUE")
    args = parser.parse_args()
    study = load_study(args.study)
    fixed = parse_fixed(args.fix, study)
    bounds = LAW.bounds(study)
    lo = np.array([fixed.get(g, bounds[g][0]) for g in GENE_NAMES])
    hi = np.array([fixed.get(g, bounds[g][1]) for g in GENE_NAMES])
    rng = np.random.default_rng(args.seed)
    start = time.perf_counter()
    with ProcessPoolExecutor(args.workers, initializer=_init, initargs=(study.source,)) as pool:
        samples = [tuple(x) for x in draw(rng, lo, hi, args.samples)]
        rows = [dict(r, phase="random") for r in pool.map(_fly_all, samples, chunksize=8)]
        best = min(rows, key=lambda r: score(r, study))
        step = 0.1 * (hi - lo)
        for round_ in range(args.refine_rounds if math.isfinite(score(best, study)) else 0):
            centre = np.array([best[g] for g in GENE_NAMES])
            trials = []
            for i in np.flatnonzero(hi > lo):
                for sign in (-1.0, 1.0):
                    x = centre.copy()
                    x[i] = np.clip(x[i] + sign * step[i], lo[i], hi[i])
                    trials.append(tuple(x))
            new = [dict(r, phase=f"refine{round_}") for r in pool.map(_fly_all, trials)]
            rows += new
            best = min([best, *new], key=lambda r: score(r, study))
            step *= 0.5
    elapsed = time.perf_counter() - start
    table = pd.DataFrame(rows)
    table["k_positive"] = [active_everywhere(r, study) for r in rows]
    table["score"] = [score(r, study) for r in rows]
    args.out.mkdir(parents=True, exist_ok=True)
    write_csv_atomic(args.out / "search.csv", table)
    n_pass = int(table.loc[table.phase == "random", "passes_all"].sum())
    if not math.isfinite(score(best, study)):
        raise SystemExit(f"no sampled gain set qualified (see {args.out}/search.csv)")
    gains = LAW.gains([float(best[g]) for g in GENE_NAMES])
    fixes = "".join(f" --fix {item}" for item in args.fix)
    save_gains(
        gains,
        args.out / "default.json",
        source=f"scripts/search_default_gains.py "
        f"--samples {args.samples} --seed {args.seed}{fixes} "
        f"(score {score(best, study):.4f})",
    )
    print(
        json.dumps(
            {
                "evaluated": len(rows),
                "random_pass_all": n_pass,
                "random_samples": args.samples,
                "wall_s": round(elapsed, 1),
                "best": best,
            },
            indent=2,
            default=str,
        )
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
