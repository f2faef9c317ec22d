"""Benchmark of the command line's answer time: wall time of fresh `pullup-jsb` processes.

Prints, each beside its target, the best (and the median) wall time of N runs of
`pullup-jsb --help`, `pullup-jsb run-drop --help` and `pullup-jsb run-drop --json --no-plot`,
and the floors they stand on: the bare Python start-up, `import typer` (with rich's console,
which typer's help page and every command's output use) beside `import harness.cli`, a
one-command typer app's help page and run, `import jsbsim` (it loads numpy) and the same drop
through the library alone. The
commands are run in turn, one of each per round (interleaved, so that a load change on this
shared machine hits them all alike), with the checkout given first on PYTHONPATH; the 1-minute
load average is printed before and after. Several `--checkout`s (e.g. the main branch's and
this one) are timed side by side in the same rounds.

    python scripts/bench_cli.py [--repeats 10] [--checkout PATH ...] [--only TEXT]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# A one-command typer app: its --help is the floor of any typer help page (typer with rich),
# running it the floor of any typer command (typer's option coercion loads pydantic).
TYPER_HELLO = "import typer\napp = typer.Typer()\napp.command()(lambda: None)\napp()"
# The drop of `run-drop --json --no-plot` through the library alone, without the command line.
LIBRARY_DROP = (
    "import json, sys\nfrom pathlib import Path\n"
    "from harness.runs.drop import DropJob, run_drop_job, write_drop_outputs\n"
    "o = run_drop_job(DropJob())\nwrite_drop_outputs(o, Path(sys.argv[1]), 'drop', plot=False)\n"
    "print(json.dumps(o.result.summary()))"
)

# (label, arguments after the interpreter, target wall s or None for a floor)
COMMANDS = (
    ("python start-up", ["-c", "pass"], None),
    ('python -c "import typer"', ["-c", "import typer"], None),
    ('python -c "import typer, rich.console"', ["-c", "import typer, rich.console"], None),
    ('python -c "import harness.cli"', ["-c", "import harness.cli"], None),
    ("one-command typer app --help", ["-c", TYPER_HELLO, "--help"], None),
    ("one-command typer app, run", ["-c", TYPER_HELLO], None),
    ('python -c "import jsbsim"', ["-c", "import jsbsim"], None),
    ("the same drop, library only (no CLI)", ["-c", LIBRARY_DROP, "{out}"], None),
    ("pullup-jsb --help", ["-m", "harness.cli", "--help"], 0.3),
    ("pullup-jsb run-drop --help", ["-m", "harness.cli", "run-drop", "--help"], 0.3),
    (
        "pullup-jsb run-drop --json --no-plot",
        ["-m", "harness.cli", "run-drop", "--json", "--no-plot", "--out", "{out}"],
        0.5,
    ),
)


def wall_s(args: list[str], env: dict[str, str], cwd: Path) -> float:
    """Wall seconds of one fresh interpreter running `args` (its output discarded)."""
    start = time.perf_counter()
    subprocess.run(
        [sys.executable, *args], env=env, cwd=cwd, check=True,
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    return time.perf_counter() - start


def measure(
    repeats: int, checkouts: list[Path], commands: tuple = COMMANDS
) -> dict[tuple[Path, str], list[float]]:
    """Wall times of every command of every checkout, `repeats` interleaved rounds (after one
    warm-up round that fills the file cache and the bytecode caches: as an installed command
    runs, whatever PYTHONDONTWRITEBYTECODE says, the caches kept in a scratch folder so that no
    checkout is written to)."""
    times: dict[tuple[Path, str], list[float]] = {}
    with tempfile.TemporaryDirectory(prefix="bench-cli.") as scratch:
        cache = str(Path(scratch) / "pycache")
        for round_ in range(repeats + 1):
            for n, checkout in enumerate(checkouts):
                env = os.environ | {"PYTHONPATH": str(checkout), "PYTHONPYCACHEPREFIX": cache}
                env.pop("PYTHONDONTWRITEBYTECODE", None)
                for k, (label, args, _) in enumerate(commands):
                    out = Path(scratch) / f"drop-{n}-{round_}-{k}"
                    took = wall_s([a.format(out=out) for a in args], env, Path(scratch))
                    if round_:
                        times.setdefault((checkout, label), []).append(took)
    return times


def report(
    times: dict[tuple[Path, str], list[float]], checkout: Path, commands: tuple = COMMANDS
) -> str:
    """One line a command of `checkout`: best and median wall time, the target and verdict."""
    lines = [f"{'command':40s} {'best':>8s} {'median':>8s}  target"]
    for label, _, target in commands:
        runs = times[checkout, label]
        best, median = min(runs), statistics.median(runs)
        goal = (
            "(floor)"
            if target is None
            else f"< {target:g} s " + ("met" if best < target else "NOT met")
        )
        lines.append(f"{label:40s} {best:7.3f}s {median:7.3f}s  {goal}")
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=10)
    parser.add_argument(
        "--checkout", type=Path, action="append",
        help="pullup-jsb checkout to time; repeat to compare (default: this one)",
    )  # fmt: skip
    parser.add_argument("--only", default="", help="time only the commands whose label has this")
    args = parser.parse_args()
    commands = tuple(c for c in COMMANDS if args.only in c[0])
    checkouts = [c.resolve() for c in args.checkout or [Path(__file__).resolve().parents[1]]]
    for checkout in checkouts:  # else PYTHONPATH would silently fall back to the installed copy
        if not (checkout / "harness" / "cli" / "__init__.py").is_file():
            parser.error(f"--checkout {checkout} is not a pullup-jsb checkout (no harness/cli)")
    before = os.getloadavg()[0]
    times = measure(args.repeats, checkouts, commands)
    for checkout in checkouts:
        print(f"checkout {checkout}, best of {args.repeats} interleaved runs")
        print(report(times, checkout, commands))
    print(
        f"1-min load average: {before:.2f} before, {os.getloadavg()[0]:.2f} after, on "
        f"{os.cpu_count()} cores"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
