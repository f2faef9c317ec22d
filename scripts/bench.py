"""Benchmark of the drop simulation: JSBSim bare against the closed loop, side by side.

Prints µs per JSBSim step bare (`fdm.run()` alone) and inside the closed loop (sensors, stage
machine, PID, commands, metrics), their ratio, the CPU time of one 30 s drop and simulations per
CPU-second. The two are measured interleaved in one run (this machine is shared and noisy), and
the median of the repeats is reported.

    python scripts/bench.py [--repeats 7]
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import replace

from harness.gains import load_gains
from harness.paths import default_gains_path
from harness.simulation import DropSetup, DropSimulator
from harness.study import load_study

DROP_S = 30.0


def bare_step_us(sim: DropSimulator, steps: int) -> float:
    """µs per `fdm.run()` with fixed commands, from the release state."""
    ac = sim.aircraft
    ac.reset(sim.initial_state(DropSetup()))
    start = time.process_time()
    for _ in range(steps):
        ac.step()
    return (time.process_time() - start) / steps * 1e6


def loop_drop(sim: DropSimulator, gains) -> tuple[float, int]:
    """CPU seconds and steps of one closed-loop drop flown for the whole time limit."""
    start = time.process_time()
    result = sim.run(gains, DropSetup(stop_when_decided=False))
    return time.process_time() - start, result.steps


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    study = load_study()
    # Fly the full 30 s: cruise_hold_s long enough that the run never ends early.
    study = replace(
        study,
        simulation=replace(study.simulation, time_limit_s=DROP_S, cruise_hold_s=DROP_S),
    )
    sim = DropSimulator(study)
    gains = load_gains(default_gains_path())
    loop_drop(sim, gains)  # warm-up
    bare, loop, drop_cpu = [], [], []
    for _ in range(args.repeats):
        cpu, steps = loop_drop(sim, gains)
        drop_cpu.append(cpu)
        loop.append(cpu / steps * 1e6)
        bare.append(bare_step_us(sim, steps))
    b, lp, d = (statistics.median(x) for x in (bare, loop, drop_cpu))
    print(f"JSBSim step, bare:           {b:7.2f} µs")
    print(f"JSBSim step, closed loop:    {lp:7.2f} µs")
    print(f"loop / bare:                 {lp / b:7.2f} x   (target < 1.5)")
    print(f"one {DROP_S:g} s drop:              {d * 1e3:7.1f} ms CPU (target < 100 ms)")
    print(f"drops per CPU-second:        {1.0 / d:7.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
