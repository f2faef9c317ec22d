"""Benchmark of `pullup-jsb calibrate` on known-answer logs (docs/calibration.md).

The targets: a calibration of a 10 s log with 7 factors in at most 60 s wall on 2 workers
(drops flown and wall time printed), and the recovery on a noisy known-answer log of lift and
drag within 5 %, elevon_pitch within 10 %, pitch_damping within 20 %. Each log is the model
flown by the controller with known factors (harness/calibration/synthetic.py: 1 s hang, 10 s of
drop, logged at 200 Hz with MEMS-like noise; the study's 3-2-1-1 elevator input in the
pull-up, `calibration.excitation`, unless `--plain`), fitted back in open mode (the log's
commands fly the model) or closed mode (`--closed`, on plain drops: the controller flies it,
its stages entered at the log's times; the model's controller does not fly the log's input).
Per factor: the truth, seed 1's value and 95 % interval (the final round: after the factors
found not identifiable are left out), the worst relative error over `--seeds` noise
seeds where it is identifiable and on how many it is not (n/i); and of the first round, every
factor fitted, the sd of (found − truth)/sd over the seeds (about 1 when the intervals are
right) and the intervals' coverage of the truth with its Wilson 95 % interval:

    python scripts/bench_calibrate.py --seeds 20 --workers 2            # recovery, coverage
    python scripts/bench_calibrate.py --seeds 20 --workers 2 --plain    # without the input
    python scripts/bench_calibrate.py --seeds 3 --workers 2 --seven      # + the 7-factor timing
    python scripts/bench_calibrate.py --seeds 3 --workers 2 --closed     # closed mode
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from harness.calibration.fit import calibrate
from harness.calibration.series import SeriesProblem
from harness.calibration.spec import factor_spec
from harness.calibration.synthetic import known_answer_log
from harness.common.stats import wilson_interval
from harness.config.study import load_study
from harness.flight.laws import load_gains

AERO_TRUTH = {"lift": 1.15, "drag": 0.85, "pitch_static": 1.2, "pitch_damping": 0.8,
              "elevon_pitch": 1.1}  # fmt: skip
SEVEN = {**AERO_TRUTH, "thrust": 1.0, "windmill_drag": 1.0}
TOLERANCE = {"lift": 0.05, "drag": 0.05, "elevon_pitch": 0.10, "pitch_damping": 0.20}


def one(truth: dict[str, float], seed: int, workers: int, rate_hz: float, mode: str, excited: bool):
    """Fit `truth`'s factors to its known-answer log (with the study's 3-2-1-1 elevator input
    when `excited`); (calibration, drops, wall s)."""
    study, gains = load_study(), load_gains()
    excitation = study.calibration.excitation if excited else None
    log = known_answer_log(study, gains, truth, duration_s=10.0, rate_hz=rate_hz, seed=seed,
                           excitation=excitation)  # fmt: skip
    start = time.perf_counter()
    problem = SeriesProblem(log, study, mode, gains, workers=workers)
    try:
        spec = factor_spec(study, list(truth), dict.fromkeys(truth, 1.0))
        cal = calibrate(problem, spec, study.calibration)
    finally:
        problem.close()
    return cal, problem.farm.stats.simulations, time.perf_counter() - start


def found(result, unc, name: str, identifiable: bool = True):
    """(value, ci95, sd) of a factor of a round (only if identifiable, with `identifiable`; never
    on a bound: no interval), else None."""
    if name not in result.spec.names:
        return None
    i = result.spec.names.index(name)
    ok = unc.identifiable[i] if identifiable else not unc.bound[i]
    return (result.x[i], unc.ci95[i], unc.sd[i]) if ok else None


def table(truth: dict[str, float], runs: list) -> None:
    """The final round's value and interval on seed 1 and its worst error over the seeds (a
    seed where the factor is not identifiable counted apart), and the first round's (every
    factor fitted) z sd and coverage of the truth: the intervals' own test."""
    print(f"{'factor':14} {'truth':>6} {'found':>7} {'95 % interval':>19} {'max err':>8} "
          f"{'n/i':>3} {'target':>9} {'z sd':>5} {'all fitted: coverage':>26}")  # fmt: skip
    for name, value in truth.items():
        final = [found(*cal.final, name) if name not in cal.dropped else None
                 for cal, _, _ in runs]  # fmt: skip
        first = [found(*cal.rounds[0], name, identifiable=False) for cal, _, _ in runs]
        errors = [abs(g[0] / value - 1.0) for g in final if g]
        worst = max(errors) if errors else float("inf")
        z = np.array([(g[0] - value) / g[2] for g in first if g])
        inside = sum(1 for g in first if g and g[1][0] <= value <= g[1][1])
        lo, hi = wilson_interval(inside, len(first))
        target = TOLERANCE.get(name)
        tgt = "" if target is None else f"{target:.0%} " + ("ok" if worst <= target else "MISS")
        x, (a, b) = (final[0][0], final[0][1]) if final[0] else (float("nan"), (np.nan, np.nan))
        print(f"{name:14} {value:6.3f} {x:7.4f}   [{a:.4f}, {b:.4f}] {worst:8.2%} "
              f"{final.count(None):>3} {tgt:>9} "
              f"{z.std(ddof=1) if len(z) > 1 else float('nan'):5.2f} "
              f"{inside:>3}/{len(first):<3} ({lo:.0%}-{hi:.0%})")  # fmt: skip


def correlation_range(runs: list, a: str, b: str) -> str:
    """The range over the seeds of the first round's (every factor fitted) correlation of the
    estimates of factors a and b."""
    values = []
    for cal, _, _ in runs:
        fitted, unc = cal.rounds[0]
        i, j = fitted.spec.names.index(a), fitted.spec.names.index(b)
        values.append(unc.correlation[i, j])
    return f"{min(values):+.3f} to {max(values):+.3f}"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--rate", type=float, default=200.0, help="log rate, Hz")
    p.add_argument("--seven", action="store_true", help="also the 7 factors (the timing)")
    p.add_argument("--closed", action="store_true",
                   help="closed mode instead of open (on plain drops)")  # fmt: skip
    p.add_argument("--plain", action="store_true",
                   help="plain drops, without the study's 3-2-1-1 elevator input")  # fmt: skip
    args = p.parse_args()
    # closed mode flies the controller alone: an input in the log would be model error to it
    excited = not (args.plain or args.closed)
    flight = "drop with the study's 3-2-1-1 elevator input" if excited else "plain drop"
    threshold = load_study().calibration.max_correlation
    mode = "closed" if args.closed else "open"
    cases = [("5 aerodynamic factors", AERO_TRUTH)]
    if args.seven:
        cases.insert(0, ("7 factors (thrust, windmill_drag true at 1)", SEVEN))
    print(f"load average at the start: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    for label, truth in cases:
        runs = [one(truth, s, args.workers, args.rate, mode, excited)
                for s in range(1, args.seeds + 1)]  # fmt: skip
        walls = [w for _, _, w in runs]
        drops = [d for _, d, _ in runs]
        print(
            f"\n{label}, {mode} mode: 10 s log ({flight}) at {args.rate:g} Hz, "
            f"{args.workers} workers, max_correlation {threshold:g}, "
            f"{args.seeds} seeds: wall {min(walls):.1f}-{max(walls):.1f} s, "
            f"drops flown {min(drops)}-{max(drops)} (target: 7 factors <= 60 s); "
            f"load average now {os.getloadavg()[0]:.2f}"
        )
        for k, (cal, _, _) in enumerate(runs, 1):
            if cal.dropped:
                print(
                    f"  seed {k}: not identifiable: "
                    + "; ".join(f"{n} ({w})" for n, w in cal.dropped.items())
                )
        short = sum(1 for cal, _, _ in runs if cal.dropped)
        print(f"  seeds with a factor not identifiable: {short} of {len(runs)}; correlation "
              f"pitch_static/elevon_pitch (all fitted): "
              f"{correlation_range(runs, 'pitch_static', 'elevon_pitch')}")  # fmt: skip
        table(truth, runs)


if __name__ == "__main__":
    main()
