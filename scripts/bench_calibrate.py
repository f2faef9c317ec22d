"""Benchmark of `pullup-jsb calibrate` on known-answer logs (docs/calibration.md).

The targets: a calibration of a 10 s log with 7 factors in at most 60 s wall on 2 workers
(drops flown and wall time printed), and the recovery on a noisy known-answer log of lift and
drag within 5 %, elevon_pitch within 10 %, pitch_damping within 20 %. Each log is the model
flown with known factors (harness/calibration/synthetic.py: 1 s hang, 10 s of drop, logged at
200 Hz with MEMS-like noise), fitted back in open mode (the log's commands fly the model). The
recovery table gives, per factor, the truth, the worst relative error over `--seeds` noise
seeds, and on the first seed the value found with its 95 % interval:

    python scripts/bench_calibrate.py --seeds 3 --workers 2
"""

from __future__ import annotations

import argparse
import time

from harness.calibration.fit import calibrate
from harness.calibration.series import SeriesProblem
from harness.calibration.spec import factor_spec
from harness.calibration.synthetic import known_answer_log
from harness.config.study import load_study
from harness.flight.laws import load_gains

AERO_TRUTH = {"lift": 1.15, "drag": 0.85, "pitch_static": 1.2, "pitch_damping": 0.8,
              "elevon_pitch": 1.1}  # fmt: skip
SEVEN = {**AERO_TRUTH, "thrust": 1.0, "windmill_drag": 1.0}
TOLERANCE = {"lift": 0.05, "drag": 0.05, "elevon_pitch": 0.10, "pitch_damping": 0.20}


def one(truth: dict[str, float], seed: int, workers: int, rate_hz: float):
    """Fit `truth`'s factors to its known-answer log; (calibration, drops, wall s)."""
    study, gains = load_study(), load_gains()
    log = known_answer_log(study, gains, truth, duration_s=10.0, rate_hz=rate_hz, seed=seed)
    start = time.perf_counter()
    problem = SeriesProblem(log, study, "open", gains, workers=workers)
    try:
        spec = factor_spec(study, list(truth), dict.fromkeys(truth, 1.0))
        cal = calibrate(problem, spec, study.calibration)
    finally:
        problem.close()
    return cal, problem.farm.stats.simulations, time.perf_counter() - start


def table(truth: dict[str, float], runs: list) -> None:
    print(f"{'factor':14} {'truth':>6} {'found':>7} {'95 % interval':>19} {'in CI':>5} "
          f"{'max err':>8} {'target':>7}")  # fmt: skip
    for name, value in truth.items():
        errors, first = [], None
        for cal, _, _ in runs:
            fitted, unc = cal.final
            if name in fitted.spec.names and unc.identifiable[fitted.spec.names.index(name)]:
                i = fitted.spec.names.index(name)
                errors.append(abs(fitted.x[i] / value - 1.0))
                first = first or (fitted.x[i], unc.ci95[i])
            else:
                errors.append(float("inf"))
        worst = max(errors)
        target = TOLERANCE.get(name)
        verdict = "" if target is None else ("ok" if worst <= target else "MISS")
        if first is None:
            print(f"{name:14} {value:6.3f} {'—':>7} {'not identifiable':>19}")
            continue
        x, (lo, hi) = first
        inside = "yes" if lo <= value <= hi else "no"
        tgt = f"{target:.0%}" if target else ""
        print(f"{name:14} {value:6.3f} {x:7.4f}   [{lo:.4f}, {hi:.4f}] {inside:>5} "
              f"{worst:8.2%} {tgt:>5} {verdict}")  # fmt: skip


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--rate", type=float, default=200.0, help="log rate, Hz")
    args = p.parse_args()
    for label, truth in (("7 factors (thrust, windmill_drag true at 1)", SEVEN),
                         ("5 aerodynamic factors", AERO_TRUTH)):  # fmt: skip
        runs = [one(truth, seed, args.workers, args.rate) for seed in range(1, args.seeds + 1)]
        walls = [w for _, _, w in runs]
        drops = [d for _, d, _ in runs]
        print(
            f"\n{label}: 10 s log at {args.rate:g} Hz, {args.workers} workers, "
            f"{args.seeds} seeds: wall {min(walls):.1f}-{max(walls):.1f} s, "
            f"drops flown {min(drops)}-{max(drops)} (target: 7 factors <= 60 s)"
        )
        for k, (cal, _, _) in enumerate(runs, 1):
            if cal.dropped:
                print(
                    f"  seed {k}: not identifiable: "
                    + "; ".join(f"{n} ({w})" for n, w in cal.dropped.items())
                )
        table(truth, runs)


if __name__ == "__main__":
    main()
