"""Benchmark of the drop simulation: JSBSim bare against the closed loop, side by side.

Prints, each beside its target, the model's bare step against JSBSim's own c172p (same initial
condition, lockstep in this process, scripts/breakdown.py), µs per JSBSim step bare and inside
the closed loop (sensors, stage machine, PID, commands, metrics), their ratio, the CPU time of
one 30 s drop and simulations per CPU-second, and the machine's load.
"Bare" is measured two ways, interleaved with the closed loop in one run (this machine is shared
and noisy), the best of the repeats:
- in flight: the CPU time spent inside `fdm.run()` during a closed-loop drop itself (the same
  flight, so the same JSBSim work), less the timer's own cost; the closed loop is timed on an
  untimed drop;
- from rest: `fdm.run()` alone from the release state with fixed zero commands (another flight:
  no thrust, no surface motion); and the same flight with the loop's property reads and writes
  (`observe`, `set_commands`) added to each step, the floor of any closed loop in Python.

With `--breakdown`: where a bare step goes (scripts/breakdown.py), the model with each system
and each group of aerodynamic terms removed in turn, against JSBSim's own c172p.

    python scripts/bench.py [--repeats 7] [--breakdown]

The command line's answer time (`pullup-jsb --help`, `run-drop --json --no-plot`) is measured
by scripts/bench_cli.py.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from dataclasses import replace
from pathlib import Path

from harness.config.study import load_study
from harness.flight.laws import load_gains
from harness.flight.simulation import DropSetup, DropSimulator

sys.path.insert(0, str(Path(__file__).resolve().parent))
import breakdown

DROP_S = 30.0


def bare_step_us(sim: DropSimulator, steps: int, exchange: bool = False) -> float:
    """µs per `fdm.run()` with fixed (zero) commands, from the release state; with `exchange`,
    each step also reads the loop's properties and writes the same commands again (`observe`,
    `set_commands`): the same flight, and the floor of any closed loop on the jsbsim binding."""
    ac = sim.aircraft
    ac.reset(sim.initial_state(DropSetup()))
    step, observe, command = ac.step, ac.observe, ac.set_commands
    start = time.process_time()
    if exchange:
        for _ in range(steps):
            step()
            observe()
            command(0.0, 0.0, 0.0)
    else:
        for _ in range(steps):
            step()
    return (time.process_time() - start) / steps * 1e6


def loop_drop(sim: DropSimulator, gains, timed: bool = False) -> tuple[float, int, float]:
    """CPU seconds and steps of one closed-loop drop flown for the whole time limit, and, when
    `timed`, the CPU seconds spent inside `fdm.run()` during it (else 0)."""
    ac, inside, untimed = sim.aircraft, [0], sim.aircraft.step
    if timed:
        run, clock = ac.fdm.run, time.process_time_ns

        def timed_step() -> bool:
            t0 = clock()
            ok = run()
            inside[0] += clock() - t0
            return ok

        ac.step = timed_step  # type: ignore[method-assign]
    start = time.process_time()
    result = sim.run(gains, DropSetup(stop_when_decided=False))
    cpu = time.process_time() - start
    ac.step = untimed  # type: ignore[method-assign]
    return cpu, result.steps, inside[0] * 1e-9


def clock_pair_us(n: int = 200_000) -> float:
    """CPU µs of two back-to-back `process_time_ns` calls (the timer's own cost)."""
    clock = time.process_time_ns
    start = time.process_time()
    for _ in range(n):
        clock()
        clock()
    return (time.process_time() - start) / n * 1e6


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--breakdown", action="store_true", help="cost of each model part")
    args = parser.parse_args()
    if args.breakdown:
        rows = breakdown.breakdown(repeats=args.repeats)
        print(breakdown.table(rows))
        flown = next(us for label, us in rows if label.endswith(breakdown.AS_FLOWN))
        print(
            f"model as a drop flies it / c172p bare step: {flown / rows[-1][1]:.2f} x"
            "   (target <= 1)"
        )
        print(f"1-min load average: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
        return 0
    study = load_study()
    # Fly the full 30 s: cruise_hold_s long enough that the run never ends early.
    study = replace(
        study,
        simulation=replace(study.simulation, time_limit_s=DROP_S, cruise_hold_s=DROP_S),
    )
    sim = DropSimulator(study)
    gains = load_gains()
    loop_drop(sim, gains)  # warm-up
    inside, rest, exchange, loop, drop_cpu = [], [], [], [], []
    for _ in range(args.repeats):
        cpu, steps, _ = loop_drop(sim, gains)
        drop_cpu.append(cpu)
        loop.append(cpu / steps * 1e6)
        _, steps, in_run = loop_drop(sim, gains, timed=True)
        # about one timer call falls inside each timed interval
        inside.append(in_run / steps * 1e6 - clock_pair_us(20_000) / 2)
        rest.append(bare_step_us(sim, steps))
        exchange.append(bare_step_us(sim, steps, exchange=True))
    b, r, x, lp, d = (min(v) for v in (inside, rest, exchange, loop, drop_cpu))
    ours, c172p = breakdown.versus_c172p(repeats=args.repeats)
    print(f"model bare step (2000 ft, 60 kt): {ours:7.2f} µs, c172p {c172p:.2f} µs")
    print(f"model / c172p bare step:     {ours / c172p:7.2f} x   (target <= 1)")
    print(f"JSBSim step, bare in flight: {b:7.2f} µs")
    print(f"JSBSim step, bare from rest: {r:7.2f} µs")
    print(f"JSBSim step, closed loop:    {lp:7.2f} µs")
    print(f"loop / bare in flight:       {lp / b:7.2f} x   (target <= 1.2)")
    print(f"loop / bare from rest:       {lp / r:7.2f} x")
    print(f"bare from rest + properties: {x:7.2f} µs (observe, set_commands: a loop's floor)")
    print(f"  the same / bare from rest: {x / r:7.2f} x")
    print(f"one {DROP_S:g} s drop:              {d * 1e3:7.1f} ms CPU (target <= 30 ms)")
    print(f"drops per CPU-second:        {1.0 / d:7.1f}")
    print(
        f"1-min load average: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores (best of "
        f"{args.repeats} interleaved repeats)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
