"""Benchmark of `pullup-jsb sensitivity` (the issue's targets: Morris with r = 20 trajectories
over the Monte Carlo's parameters ≤ 1 min wall on 2 workers; Sobol with N = 1024, N (D + 2)
drops, ≤ 20 min wall on 2 workers), and the Ishigami check of the code path.

Each method runs as a user runs it (the command in a fresh process, outputs written), and the
wall time of the whole command, the drops it flew and the load average of the machine before
and after are printed side by side in one table. Run the long one alone, under `nice`:

    python scripts/bench_sensitivity.py --methods morris            # about a minute
    nice -n 10 python scripts/bench_sensitivity.py --methods sobol   # N = 1024: 12 288 drops
    python scripts/bench_sensitivity.py --ishigami                   # the analytic check
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SIZES = {"morris": 20, "sobol": 1024, "rsa": 1000}
TARGET_S = {"morris": 60.0, "sobol": 1200.0}


def run_method(method: str, n: int, workers: int, out: Path) -> dict[str, object]:
    """One `pullup-jsb sensitivity` command, timed from outside."""
    command = [
        sys.executable, "-c", "from harness.cli import app; app()", "sensitivity",
        "--method", method, "-n", str(n), "--workers", str(workers), "--out", str(out),
    ]  # fmt: skip
    load_before = os.getloadavg()[0]
    started = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - started
    summary = json.loads((out / "summary.json").read_text())
    return {
        "method": method, "n": n, "workers": workers, "rows": summary["rows"],
        "drops": summary["drops_flown"], "wall_s": wall, "flying_s": summary["wall_s"],
        "load_before": load_before, "load_after": os.getloadavg()[0],
        "target_s": TARGET_S.get(method),
    }  # fmt: skip


def ishigami_check(n: int, workers: int) -> list[tuple[str, str, float, float, float]]:
    """Sobol indices of the Ishigami function through the job's code path beside the
    analytic ones: (parameter, index, estimate, 95 % half-width, analytic)."""
    from harness.config.study import load_study
    from harness.runs.farm import executor_factory
    from harness.runs.sensitivity import ishigami
    from harness.runs.sensitivity.job import Model, SensitivityRun

    study = load_study()
    model = Model(ishigami.PROBLEM, (ishigami.OUTPUT,), ishigami.ishigami_task,
                  ishigami.fly_ishigami)  # fmt: skip
    with tempfile.TemporaryDirectory() as folder:
        run = SensitivityRun(model, "sobol", n, 1, study, Path(folder))
        findings = run.run(executor_factory(study, workers), workers)
    truth = ishigami.analytic_indices()
    rows = []
    for k, row in enumerate(findings.analysis.rows):
        for index in ("S1", "ST"):
            rows.append((row["parameter"], index, row[index], row[f"{index}_conf"],
                         truth[index][k]))  # fmt: skip
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--methods", default="morris", help="comma list of morris, sobol, rsa")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--ishigami", action="store_true", help="the analytic check instead")
    parser.add_argument("--keep", type=Path, help="write each method's folder under KEEP")
    args = parser.parse_args()
    if args.ishigami:
        print("parameter index estimate ±95% analytic inside")
        for name, index, value, half, truth in ishigami_check(1024, args.workers):
            inside = "yes" if abs(value - truth) <= half else "NO"
            print(f"{name:9} {index:5} {value:8.4f} {half:6.4f} {truth:8.4f} {inside}")
        return
    print(f"{'method':7} {'n':>5} {'rows':>6} {'drops':>6} {'wall s':>8} {'flying s':>9} "
          f"{'target s':>8} {'load before/after':>18}")  # fmt: skip
    with tempfile.TemporaryDirectory() as scratch:
        root = args.keep or Path(scratch)
        for method in args.methods.split(","):
            r = run_method(method, SIZES[method], args.workers, root / method)
            target = f"{r['target_s']:.0f}" if r["target_s"] else "—"
            print(f"{method:7} {r['n']:>5} {r['rows']:>6} {r['drops']:>6} {r['wall_s']:>8.1f} "
                  f"{r['flying_s']:>9.1f} {target:>8} "
                  f"{r['load_before']:>8.1f}/{r['load_after']:.1f}", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
