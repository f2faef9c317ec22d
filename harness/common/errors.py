"""The one base class of user mistakes: each carries one sentence naming the problem; and the
checks of a seed and of a number against their ranges (harness/common/limits.py)."""

import math

from harness.common.limits import SEED_MAX, short_int


class UserError(ValueError):
    """A request that cannot be carried out as given (bad file, bad value, unknown name)."""


def check_seed(seed: int, what: str = "--seed") -> int:
    """`seed` if it lies in [0, SEED_MAX] (every command's seeds: tune, monte-carlo, run-drop),
    else UserError naming it."""
    if not 0 <= seed <= SEED_MAX:
        raise UserError(f"{what} {short_int(seed)} must lie in [0, {SEED_MAX}]")
    return seed


def check_number(
    value: float, what: str, bounds: tuple[float, float], unit: str = "", other: str = ""
) -> float:
    """`value` if it is finite and within `bounds` ([min, max]), else UserError naming it and
    the range (`other`, e.g. "0 or ", names an allowed value outside the range)."""
    lo, hi = bounds
    if not (math.isfinite(value) and lo <= value <= hi):
        raise UserError(f"{what} {value:g}{unit} must be {other}within [{lo:g}, {hi:g}]{unit}")
    return value
