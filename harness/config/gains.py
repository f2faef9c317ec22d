"""Gains files: the named genes of a pitch control law (harness/flight/laws/), as JSON.

A gains file is `{"law": NAME, gene: value, ...}` with the law's genes; a file without "law"
holds the paper's variable-parameter PID (Eq. 11, Table 1: kp, ki, kd, ka, kb, kc), as every
file written before the laws were plug-ins does. The laws' gene names come from the caller
(`harness.flight.laws.load_gains`): this layer knows no law but the default's name.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from harness.common.errors import UserError
from harness.common.files import parse_json, read_user_file, write_text_atomic

DEFAULT_LAW = "variable-pid"
"""The paper's law: a gains file without a "law" key holds its six genes."""

INFO_KEYS = ("comment", "source")  # free-text keys a gains file may carry


class GainsError(UserError):
    """A gains file or gain set that cannot be used; the message names the problem."""


@dataclass(frozen=True)
class PitchGains:
    """The genes of one pitch control law, by name and in the law's gene order (units: the
    law's schema, e.g. Kp deg elevator per deg, Ki per deg·s, Kd per deg/s)."""

    law: str
    items: tuple[tuple[str, float], ...]

    @classmethod
    def of(cls, law: str, values: Mapping[str, float]) -> PitchGains:
        return cls(law, tuple((name, float(v)) for name, v in values.items()))

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(name for name, _ in self.items)

    def __getitem__(self, name: str) -> float:
        for key, value in self.items:
            if key == name:
                return value
        raise KeyError(name)

    def as_dict(self) -> dict[str, float]:
        return dict(self.items)

    def as_tuple(self) -> tuple[float, ...]:
        return tuple(value for _, value in self.items)

    def check_bounds(self, bounds: Mapping[str, tuple[float, ...]]) -> None:
        """Raise GainsError naming the first gene outside its [min, max] of the study."""
        for name, value in self.items:
            lo, hi = bounds[name]
            if not lo <= value <= hi:
                raise GainsError(f"gain {name} = {value:g} is outside its bounds [{lo:g}, {hi:g}]")


def gains_from_mapping(data: object, source: str, genes: Mapping[str, Sequence[str]]) -> PitchGains:
    """Validate a mapping {law?, gene: number, ...} against `genes` (law name -> its gene
    names): every gene of the law, finite numbers, no unknown key."""
    if not isinstance(data, dict):
        raise GainsError(f"{source} must hold a JSON object of gains")
    law = data.get("law", DEFAULT_LAW)
    if law not in genes:
        raise GainsError(f"{source}: unknown law {law!r}; the laws are {', '.join(genes)}")
    names = tuple(genes[law])
    missing = [k for k in names if k not in data]
    if missing:
        raise GainsError(f"{source} is missing gain {missing[0]}")
    extra = sorted(set(data) - set(names) - {"law", *INFO_KEYS})
    if extra:
        raise GainsError(f"{source} has an unknown key {extra[0]!r}")
    values = {}
    for name in names:
        value = data[name]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise GainsError(f"{source}: gain {name} must be a number, not {value!r}")
        if not math.isfinite(value):
            raise GainsError(f"{source}: gain {name} must be finite")
        values[name] = float(value)
    return PitchGains.of(law, values)


def load_gains(path: str | Path, genes: Mapping[str, Sequence[str]]) -> PitchGains:
    """Read a gains JSON file (`gains_from_mapping`)."""
    path = Path(path)
    text = read_user_file(path, "gains file", GainsError)
    data = parse_json(text, f"gains file {path}", GainsError)
    return gains_from_mapping(data, f"gains file {path}", genes)


def gains_text(gains: PitchGains) -> str:
    """The genes for people: "kp 0.254, ki 0.00058, ..." (4 significant digits)."""
    return ", ".join(f"{name} {value:.4g}" for name, value in gains.items)


def save_gains(gains: PitchGains, path: str | Path, **extra: str) -> None:
    """Write gains as JSON (atomically): the law, its genes and optional string fields such
    as `comment`."""
    payload = {"law": gains.law, **gains.as_dict(), **extra}
    write_text_atomic(Path(path), json.dumps(payload, indent=2) + "\n")
