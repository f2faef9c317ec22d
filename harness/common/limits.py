"""The limits of the numbers a user gives on the command line, in one place (each command
checks its options against these before any work; a study file's values are bounded by its
validator, harness/config/study.py):

- `SEED_MAX`: the largest seed of every command (`--seed`, `--mc-seed`, `--scenario-seed`,
  a plan's seeds): JSBSim keeps its seeds in a C int and the harness gives it `seed + 1` too.
- `MAX_WORKERS`: local worker processes (`--workers` of tune, monte-carlo and the studies):
  each is a process with its own JSBSim instance, and more processes than cores only share
  them; a Dask cluster (`--scheduler`) grows past it.
- `MAX_MONTE_CARLO_RUNS`: runs of one Monte Carlo (`monte-carlo -n`): every run's 50 Hz
  trajectory is kept for `trajectories.csv` and the envelope (about 32 MB a thousand runs).
"""

from __future__ import annotations

SEED_MAX = 2**31 - 2
MAX_WORKERS = 256
MAX_MONTE_CARLO_RUNS = 100_000


def limit_text(what: str, value: int, low: int, high: int) -> str | None:
    """The one sentence saying that the integer `value` of `what` lies outside [low, high],
    or None when it is inside."""
    if low <= value <= high:
        return None
    return f"{what} must lie in [{low}, {high}], not {short_int(value)}"


def short_int(value: int) -> str:
    """An integer as a user reads it in an error: at most 20 digits, longer ones cut."""
    text = str(value)
    return text if len(text) <= 20 else f"{text[:8]}…({len(text)} digits)"
