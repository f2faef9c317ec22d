"""Benchmark of the drop simulation: JSBSim bare against the closed loop, side by side.

Prints, each beside its target, the model's bare step (as a drop loads it) against JSBSim's own
c172p (same initial condition, lockstep in this process, scripts/breakdown.py), µs per JSBSim
step bare and inside the closed loop (sensors, stage machine, PID, commands, metrics), their
ratio, the CPU time of one 30 s drop and simulations per CPU-second, and the machine's load.
"Bare" is the same flight without the controller: the closed-loop drop's commands, recorded
once, are written before each `fdm.run()` of a replay from the same reset (the replay ends in
the drop's final state bit for bit, or the benchmark stops); with the loop's property reads
after each step (`observe`) it is the floor of any closed loop on the jsbsim binding; played
back through the drop's own loop (`DropSimulator.run` with a log replay's `CommandPlayback`),
it is the loop's cost without the controller's. Each repeat flies the four back to back (in
alternating order): this machine is shared and its speed drifts from minute to minute, so a
ratio is taken within each repeat and the median printed with the range; times are the best of
the repeats.

The absolute figures are also given on the machine the targets were set on, where c172p's bare
step took 5.3 µs: scaled by the c172p step measured here in the same run.

With `--breakdown`: where a bare step goes (scripts/breakdown.py), the model with each system
and each group of aerodynamic terms removed in turn, against JSBSim's own c172p.

    python scripts/bench.py [--repeats 7] [--breakdown]

The command line's answer time (`pullup-jsb --help`, `run-drop --json --no-plot`) is measured
by scripts/bench_cli.py.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

from harness.config.study import load_study
from harness.flight.laws import load_gains
from harness.flight.simulation import DropSetup, DropSimulator, case_scales
from harness.runs.replay import CommandPlayback

sys.path.insert(0, str(Path(__file__).resolve().parent))
import breakdown

DROP_S = 30.0


Command = tuple[float, float, float, float]  # t (s), elevator (deg), aileron (deg), throttle


def recorded_drop(sim: DropSimulator, gains) -> tuple[list[Command], list[float]]:
    """The commands of each step of one closed-loop drop flown for the whole time limit, and
    the true state it ends in."""
    result = sim.run(gains, DropSetup(stop_when_decided=False), record=True)
    columns = ("t_s", "elevator_cmd_deg", "aileron_cmd_deg", "throttle_cmd")
    return result.series.select(columns), sim.aircraft.truth()


def replay(sim: DropSimulator, commands: list[Command], observe: bool = False) -> float:
    """CPU seconds of the recorded drop flown bare: reset as the drop was, then each step's
    commands and `fdm.run()`, the tether let go at release (with `observe`, also the loop's
    property reads after each step)."""
    ac = sim.aircraft
    ac.reset(sim.initial_state(DropSetup()), case_scales(sim.study, 0.0), tethered=True)
    step, command, look, tethered = ac.step, ac.set_commands, ac.observe, True
    start = time.process_time()
    for t, elevator, aileron, throttle in commands:
        if tethered and t >= 0.0:
            ac.set_tether(False)
            tethered = False
        command(elevator, aileron, throttle)
        step()
        if observe:
            look()
    return time.process_time() - start


def loop_drop(sim: DropSimulator, gains, commands: list[Command] | None = None) -> float:
    """CPU seconds of one closed-loop drop flown for the whole time limit (with `commands`,
    the drop's loop flying them back instead of the controller's)."""
    source = None
    if commands is not None:  # a log replay's playback, stage machine and all
        times, played = zip(*((t, command) for t, *command in commands))
        source = CommandPlayback(sim.study, times, played)
    start = time.process_time()
    sim.run(gains, DropSetup(stop_when_decided=False), source=source)
    return time.process_time() - start


def spread(values: list[float]) -> str:
    """The median of `values` and their range."""
    return f"{statistics.median(values):.2f} x ({min(values):.2f}–{max(values):.2f})"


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
    commands, final = recorded_drop(sim, gains)
    for fly_back in (lambda: replay(sim, commands), lambda: loop_drop(sim, gains, commands)):
        fly_back()
        if sim.aircraft.truth() != final:
            raise SystemExit("a replay did not fly the recorded drop: it is not the same flight")
    flights = {
        "loop": lambda: loop_drop(sim, gains),
        "bare": lambda: replay(sim, commands),
        "floor": lambda: replay(sim, commands, observe=True),
        "played": lambda: loop_drop(sim, gains, commands),
    }
    runs: dict[str, list[float]] = {name: [] for name in flights}
    for i in range(args.repeats):
        for name in flights if i % 2 == 0 else reversed(flights):
            runs[name].append(flights[name]())
    us = {name: min(cpu) / len(commands) * 1e6 for name, cpu in runs.items()}
    ratio = {name: [x / b for x, b in zip(cpu, runs["bare"])] for name, cpu in runs.items()}
    drop_ms = min(runs["loop"]) * 1e3
    ours, c172p = breakdown.versus_c172p(repeats=args.repeats)
    there = breakdown.TARGETS_C172P_US / c172p
    print(f"model bare step (2000 ft, 60 kt): {ours:7.2f} µs, c172p {c172p:.2f} µs")
    print(f"model / c172p bare step:     {ours / c172p:7.2f} x   (target <= 1)")
    print(f"JSBSim step, bare in flight: {us['bare']:7.2f} µs (the drop's commands replayed)")
    print(f"  with the loop's reads:     {us['floor']:7.2f} µs (observe: a Python loop's floor)")
    print(f"  in the drop's loop:        {us['played']:7.2f} µs (the commands played back)")
    print(f"JSBSim step, closed loop:    {us['loop']:7.2f} µs")
    print(f"loop / bare in flight:       {spread(ratio['loop'])}   (target <= 1.2)")
    print(f"floor / bare in flight:      {spread(ratio['floor'])}")
    print(f"played back / bare:          {spread(ratio['played'])} (the loop without controller)")
    print(
        f"one {DROP_S:g} s drop:              {drop_ms:7.1f} ms CPU, {drop_ms * there:.1f} ms on "
        f"the targets' machine (c172p {breakdown.TARGETS_C172P_US} µs there)   (target <= 30 ms)"
    )
    print(f"drops per CPU-second:        {1e3 / drop_ms:7.1f}")
    print(
        f"1-min load average: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores (best and "
        f"median of {args.repeats} repeats)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
