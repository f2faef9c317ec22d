"""The six genes of the variable-parameter pitch PID (paper Eq. 11, Table 1), and their files."""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path

from harness.common.errors import UserError
from harness.common.files import parse_json, read_user_file, write_text_atomic
from harness.config.study import GENE_NAMES


class GainsError(UserError):
    """A gains file or gain set that cannot be used; the message names the problem."""


@dataclass(frozen=True)
class PitchGains:
    """Kp (deg elevator per deg), Ki (per deg·s), Kd (per deg/s); K(V) = Ka (V - Kb)^2 + Kc
    with V in m/s (Ka in 1/(m/s)^2, Kb in m/s, Kc dimensionless)."""

    kp: float
    ki: float
    kd: float
    ka: float
    kb: float
    kc: float

    def as_tuple(self) -> tuple[float, ...]:
        return tuple(getattr(self, name) for name in GENE_NAMES)

    def check_bounds(self, bounds: dict[str, tuple[float, ...]]) -> None:
        """Raise GainsError naming the first gene outside its [min, max] of the study."""
        for name in GENE_NAMES:
            lo, hi = bounds[name]
            value = getattr(self, name)
            if not lo <= value <= hi:
                raise GainsError(f"gain {name} = {value:g} is outside its bounds [{lo:g}, {hi:g}]")


def gains_from_mapping(data: object, source: str) -> PitchGains:
    """Validate a mapping {kp, ki, kd, ka, kb, kc} of finite numbers (extra keys are errors)."""
    if not isinstance(data, dict):
        raise GainsError(f"{source} must hold a JSON object with keys {', '.join(GENE_NAMES)}")
    missing = [k for k in GENE_NAMES if k not in data]
    if missing:
        raise GainsError(f"{source} is missing gain {missing[0]}")
    extra = sorted(set(data) - set(GENE_NAMES) - {"comment", "source"})
    if extra:
        raise GainsError(f"{source} has an unknown key {extra[0]!r}")
    values = {}
    for name in GENE_NAMES:
        value = data[name]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise GainsError(f"{source}: gain {name} must be a number, not {value!r}")
        if not math.isfinite(value):
            raise GainsError(f"{source}: gain {name} must be finite")
        values[name] = float(value)
    return PitchGains(**values)


def load_gains(path: str | Path) -> PitchGains:
    """Read a gains JSON file: {"kp": .., "ki": .., "kd": .., "ka": .., "kb": .., "kc": ..}."""
    path = Path(path)
    text = read_user_file(path, "gains file", GainsError)
    data = parse_json(text, f"gains file {path}", GainsError)
    return gains_from_mapping(data, f"gains file {path}")


def gains_text(gains: PitchGains) -> str:
    """The six genes for people: "kp 0.254, ki 0.00058, ..." (4 significant digits)."""
    return ", ".join(f"{name} {getattr(gains, name):.4g}" for name in GENE_NAMES)


def save_gains(gains: PitchGains, path: str | Path, **extra: str) -> None:
    """Write gains as JSON (atomically), with optional string fields such as `comment`."""
    payload = {**asdict(gains), **extra}
    write_text_atomic(Path(path), json.dumps(payload, indent=2) + "\n")
