"""Benchmark of the paper-scale tuning: pop 40 × 90 generations, Strategy B, paper schedule.

Runs the same tune job with 1 and with 2 local workers (this machine has 2 cores) and prints,
side by side: wall time, drops flown, drops per second, cache hit rate, the speed-up from 1 to 2
workers, and the mean seconds per generation of each step of the paper's Table 5 beside the
paper's (MATLAB + Simulink: 1221 s of fitness evaluation in total). Both runs must write the same
history (determinism). The 1-minute load average after each run is printed: the machine may be
shared, and a busy core caps the speed-up. Targets: at most 12 s wall with 2 workers, identical
histories, and a 1 → 2 worker speed-up within 5 % of the machine's own; with `--mc N` also an
N-run Monte Carlo (default noise, 2 workers) in at most 25 s wall for N = 1000.

`--robust [--scenarios K]` benchmarks `tune --robust` instead (the study's [robust] table, K
scenario drops per individual besides the three cases; target: under 240 s wall with 2 workers
at K = 8); `--workers 2` runs one worker count only, and with `--robust` the paper's tune
(same seed, the paper's study) beside it: the ratio of the two is what a loaded machine does
not distort.

A control measures this machine's own 1 → 2 process speed-up on pure Python work before and
after each pair of runs (the median of seven alternations of one and two processes); each
pair's speed-up is set against the mean of its two controls (the machine's speed drifts from
minute to minute, so a pair is compared with its own moment). With
`--repeats N` the pairs repeat: the table shows the fastest run of each worker count, and the
speed-up line every pair's ratio and their median; a second line gives the same for the
evaluation alone (the farm's dispatch) and the seconds spent outside it, which no number of
workers shortens (Amdahl). The workers' busy share (time inside a drop over workers × wall)
separates the farm's idle time from the machine's: what the workers wait for is the farm's
(start-up, the parent's work between generations, a generation's last drops). Its ratio, two
workers' share over one's, is the farm's own scaling: a machine that drifts slows the drops and
the waits alike, so the ratio does not see it, where the controls of a VM whose second core is
shared scatter by a third within a minute. `--no-figures` leaves out the figures the parent
draws alone at the end: what remains is the evolution, the farm's part of the job.

The wall times are also given on the machine the targets were set on (c172p's bare step 5.3 µs
there): scaled by c172p's bare step measured here just before and after the run
(scripts/breakdown.py), one process, so the scale follows the machine's drift, not its second
core's.

    python scripts/bench_tune.py [--seed 1] [--repeats 3] [--out runs/bench_tune] [--mc 1000]
    python scripts/bench_tune.py --repeats 3 --no-figures   # the evolution alone
    python scripts/bench_tune.py --robust --scenarios 8 --workers 2
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path

import pandas as pd

from harness.config.study import Study, load_study
from harness.nsga2 import TIMING_KEYS
from harness.runs.farm import fly, make_farm
from harness.runs.monte_carlo import MonteCarloJob, run_monte_carlo
from harness.runs.tasks import CaseOutcome, SimTask
from harness.tuning.job import RUNTIME, TuneConfig, TuneJob, robust_config

sys.path.insert(0, str(Path(__file__).resolve().parent))
import breakdown

# Paper Table 5: average seconds per generation of each step.
PAPER_STEP_S = {
    "evaluation": 13.57, "non_dominated_sort": 0.0062, "crowding": 0.0036,
    "comprehensive_fitness": 0.00039, "crossover_mutation": 0.0016,
}  # fmt: skip
PAPER_EVALUATION_TOTAL_S = 1221.0
# The folder where each worker logs the wall-clock span of every drop it flies (set before the
# first pool starts, so that the pool's forkserver and its workers inherit it).
BUSY_DIR_ENV = "PULLUP_BENCH_BUSY_DIR"


def timed_fly(study: Study, task: SimTask) -> CaseOutcome:
    """The farm's `fly`, logging the drop's start and end (wall-clock s) to the worker's file."""
    start = time.perf_counter()
    outcome = fly(study, task)
    end = time.perf_counter()
    with open(Path(os.environ[BUSY_DIR_ENV]) / f"{os.getpid()}.txt", "a") as log:
        log.write(f"{start} {end}\n")
    return outcome


def busy_seconds(folder: Path) -> float:
    """Worker-seconds spent inside drops, summed over the logs of `timed_fly`."""
    spans = (line.split() for log in folder.glob("*.txt") for line in log.read_text().splitlines())
    return sum(float(end) - float(start) for start, end in spans)


def run(
    config: TuneConfig, workers: int, out: Path, study_path: Path | None, figures: bool = True
) -> dict[str, float]:
    """One tune job; wall time includes starting the workers (and the figures, unless off)."""
    shutil.rmtree(out, ignore_errors=True)
    busy_dir = Path(os.environ[BUSY_DIR_ENV])
    shutil.rmtree(busy_dir, ignore_errors=True)
    busy_dir.mkdir(parents=True)
    study = load_study(study_path)
    before = c172p_us()
    start = time.perf_counter()
    with make_farm(study, workers, fly=timed_fly) as farm:
        result = TuneJob(study, config, farm, out, figures).run()
    wall = time.perf_counter() - start
    c172p = (before + c172p_us()) / 2
    c = result.counters
    runtime = pd.read_csv(out / RUNTIME)
    row = {
        "load_avg_1min": os.getloadavg()[0],
        "wall_s": wall,
        "simulations": c["simulations"],
        "sims_per_s": c["simulations"] / wall,
        "cache_hit_rate": c["cache_hits"] / (c["cache_hits"] + c["simulations"]),
        "evaluation_total_s": runtime["t_evaluation_s"].sum(),
        "workers_busy": busy_seconds(busy_dir) / (workers * wall),
        "c172p_us": c172p,
    }
    row.update({k: runtime[f"t_{k}_s"].mean() for k in TIMING_KEYS})
    return row


def _spin(n: int) -> int:
    total = 0
    for i in range(n):
        total += i * i
    return total


def machine_speedup(rounds: int = 7, size: int = 1_000_000) -> float:
    """The machine's own 1 → 2 process speed-up on pure Python work, measured now (a core busy
    with someone else's job shows here as well): `rounds` alternations of the same work on one
    process and on two, short enough that the machine's drift barely moves within a round; the
    median of the rounds' ratios (one round caught in a slow moment does not decide)."""
    with ProcessPoolExecutor(1) as one, ProcessPoolExecutor(2) as two:
        list(one.map(_spin, [1]))  # the processes start before the timing
        list(two.map(_spin, [1, 1]))
        ratios = []
        for _ in range(rounds):
            walls = []
            for pool in (one, two):
                start = time.perf_counter()
                list(pool.map(_spin, [size] * 4))
                walls.append(time.perf_counter() - start)
            ratios.append(walls[0] / walls[1])
    return statistics.median(ratios)


def c172p_us() -> float:
    """c172p's bare step here now, µs (`breakdown.c172p_us`)."""
    return breakdown.c172p_us(repeats=5)


def on_targets_machine(wall_s: float, c172p: float) -> str:
    """A wall time here, and on the machine the targets were set on."""
    there = wall_s * breakdown.TARGETS_C172P_US / c172p
    return f"{wall_s:.1f} s ({there:.1f} s on the targets' machine)"


def best(rows: list[dict[str, float]]) -> dict[str, float]:
    """The repeat with the shortest wall time (the least disturbed by other jobs)."""
    return min(rows, key=lambda row: row["wall_s"])


def time_monte_carlo(runs: int, seed: int) -> None:
    """Time a `runs`-run Monte Carlo (default noise) on 2 workers; print it beside its target."""
    before = c172p_us()
    start = time.perf_counter()
    run_monte_carlo(MonteCarloJob(runs=runs, seed=seed, workers=2))
    wall = time.perf_counter() - start
    c172p = (before + c172p_us()) / 2
    print(
        f"{runs}-run Monte Carlo on 2 workers: {on_targets_machine(wall, c172p)} wall (target "
        f"<= {25 * runs / 1000:g} s; c172p {c172p:.2f} µs here); 1-min load average "
        f"{os.getloadavg()[0]:.2f}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--pop", type=int, default=40)
    parser.add_argument("--gens", type=int, default=90)
    parser.add_argument("--repeats", type=int, default=1, help="interleaved 1/2-worker pairs")
    parser.add_argument("--out", type=Path, default=Path("runs/bench_tune"))
    parser.add_argument("--study", type=Path, default=None)
    parser.add_argument("--robust", action="store_true", help="benchmark tune --robust")
    parser.add_argument("--scenarios", type=int, default=None, help="--robust: K")
    parser.add_argument("--workers", type=int, choices=(1, 2), default=None, help="only this")
    parser.add_argument("--mc", type=int, default=0, help="also time an N-run Monte Carlo")
    parser.add_argument(
        "--no-figures", action="store_true", help="the evolution alone: no figures at the end"
    )
    args = parser.parse_args()
    os.environ[BUSY_DIR_ENV] = str((args.out / "busy").resolve())
    robust = robust_config(load_study(args.study), args.robust, args.scenarios)
    config = TuneConfig("B", "paper", args.pop, args.gens, args.seed, robust)
    counts = (args.workers,) if args.workers else (1, 2)
    runs: dict[int, list[dict[str, float]]] = {n: [] for n in counts}
    paper_runs: list[dict[str, float]] = []  # --robust --workers N: the paper's tune beside it
    controls = []
    for _ in range(args.repeats):
        before = machine_speedup()
        for workers in counts:
            folder = args.out / f"workers{workers}"
            runs[workers].append(run(config, workers, folder, args.study, not args.no_figures))
        controls.append((before + machine_speedup()) / 2)
        if robust and len(counts) == 1:
            paper = replace(config, robust=None)
            paper_runs.append(run(paper, counts[0], args.out / "paper", None))
    what = (
        f"robust (K = {robust.scenarios}, scenario seed {robust.scenario_seed}) " if robust else ""
    )
    print(
        f"paper-scale {what}tune: pop {args.pop} × {args.gens} generations, Strategy B, seed "
        f"{args.seed} (best of {args.repeats})"
    )
    if len(counts) == 1:
        one = best(runs[counts[0]])
        keys = ("load_avg_1min", "wall_s", "simulations", "sims_per_s", "cache_hit_rate")
        if paper_runs:
            two = best(paper_runs)
            print(f"{'':28}{'robust':>12}{'paper tune':>12}{'ratio':>12}")
            for key in keys:
                print(f"{key:28}{one[key]:>12.4g}{two[key]:>12.4g}{one[key] / two[key]:>12.3g}")
        else:
            for key in keys:
                print(f"{key:28}{one[key]:>12.4g}")
        target = 240 if robust else 12
        wall = on_targets_machine(one["wall_s"], one["c172p_us"])
        print(f"{counts[0]}-worker wall {wall} (target <= {target} s at 2 workers)")
    else:
        report_pair(args, runs, controls)
    if args.mc:
        time_monte_carlo(args.mc, args.seed)


def report_pair(args: argparse.Namespace, runs: dict, controls: list[float]) -> None:
    """The 1- and 2-worker runs side by side, the speed-up and the histories' identity."""
    same = (args.out / "workers1" / "history.csv").read_bytes() == (
        args.out / "workers2" / "history.csv"
    ).read_bytes()
    one, two = best(runs[1]), best(runs[2])
    print(f"{'':28}{'1 worker':>12}{'2 workers':>12}{'paper':>12}")
    for key, fmt in (
        ("load_avg_1min", ".2f"),
        ("wall_s", ".1f"),
        ("simulations", ".0f"),
        ("sims_per_s", ".1f"),
        ("cache_hit_rate", ".1%"),
        ("evaluation_total_s", ".1f"),
        ("workers_busy", ".1%"),
        ("c172p_us", ".2f"),
    ):
        paper = f"{PAPER_EVALUATION_TOTAL_S:.0f}" if key == "evaluation_total_s" else ""
        print(f"{key:28}{one[key]:>12{fmt}}{two[key]:>12{fmt}}{paper:>12}")
    for key in TIMING_KEYS:
        print(f"{'s/gen ' + key:28}{one[key]:>12.5f}{two[key]:>12.5f}{PAPER_STEP_S[key]:>12.5f}")
    print(
        f"speed-up 1 → 2 workers, each pair against this machine's own pure-Python speed-up "
        f"meanwhile: {_against(runs, controls, 'wall_s')} (target >= 95 %); "
        f"2-worker wall {on_targets_machine(two['wall_s'], two['c172p_us'])} (target <= 12 s); "
        f"{PAPER_EVALUATION_TOTAL_S / two['evaluation_total_s']:.0f}× faster evaluation than "
        f"the paper; identical histories: {same} (target True)"
    )
    outside = [row["wall_s"] - row["evaluation_total_s"] for row in (one, two)]
    figures = "" if args.no_figures else ", the figures"
    print(
        f"the evaluation alone (the farm's dispatch; runtime.csv's t_evaluation_s summed): "
        f"{_against(runs, controls, 'evaluation_total_s')}; outside it (the workers' start, "
        f"the parent's work between generations{figures}): {outside[0]:.1f} s on 1 worker, "
        f"{outside[1]:.1f} s on 2"
    )
    busy = [r2["workers_busy"] / r1["workers_busy"] for r1, r2 in zip(runs[1], runs[2])]
    print(
        f"the farm's own scaling, each pair's busy share on 2 workers over that on 1 (what the "
        f"farm loses to its serial parts and the generations' ends, whatever the machine's "
        f"speed): {', '.join(f'{b:.1%}' for b in busy)}; median {statistics.median(busy):.1%} "
        "(target >= 95 %)"
    )


def _against(runs: dict, controls: list[float], key: str) -> str:
    """Each pair's 1 → 2 worker speed-up of `key` against its control, and their median."""
    pairs = [(r1[key] / r2[key], own) for r1, r2, own in zip(runs[1], runs[2], controls)]
    shares = [speedup / own for speedup, own in pairs]
    each = ", ".join(f"{s:.2f}× of {own:.2f}× ({s / own:.0%})" for s, own in pairs)
    return f"{each}; median {statistics.median(shares):.0%}"


if __name__ == "__main__":
    main()
