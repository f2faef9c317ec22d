"""Which factors a calibration fits and within which bounds (the study's [calibration]
section, the command's --factors and --bounds), checked against what the aircraft offers."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from harness.common.errors import UserError
from harness.config.study import Study, repeated
from harness.model.factors import FACTOR_NAMES, factor_named


class CalibrationError(UserError):
    """A calibration that cannot be set up as asked; the message names the input."""


@dataclass(frozen=True)
class FactorSpec:
    """The fitted factors in order, each one's [lo, hi] bounds and start value (the aircraft's
    own, harness/model/jsbsim_adapter.py `JSBSimAircraft.factors`)."""

    names: tuple[str, ...]
    lo: tuple[float, ...]
    hi: tuple[float, ...]
    start: tuple[float, ...]

    @property
    def width(self) -> np.ndarray:
        """Each factor's bounds width (its natural scale)."""
        return np.asarray(self.hi) - np.asarray(self.lo)

    def subset(self, keep: Sequence[str]) -> FactorSpec:
        """The spec of the factors `keep`, in this spec's order."""
        idx = [i for i, n in enumerate(self.names) if n in keep]
        return FactorSpec(*(tuple(getattr(self, f)[i] for i in idx)
                            for f in ("names", "lo", "hi", "start")))  # fmt: skip

    def pairs(self, x: Sequence[float] | np.ndarray) -> tuple[tuple[str, float], ...]:
        """(name, value) pairs of a point, the form `Scales.factors` takes."""
        return tuple((n, float(v)) for n, v in zip(self.names, x, strict=True))


def parse_names(text: str | None, study: Study) -> tuple[str, ...]:
    """The factors of a comma-separated list (None: the study's `calibration.factors`), each a
    known factor name, none twice."""
    names = tuple(study.calibration.factors) if text is None else tuple(
        n.strip() for n in text.split(",") if n.strip())  # fmt: skip
    if not names:
        raise CalibrationError(
            "--factors names no factor: give a comma-separated list such as lift,drag"
        )
    for name in names:
        if name not in FACTOR_NAMES:
            raise CalibrationError(
                f"unknown calibration factor {name!r}; the factors are {', '.join(FACTOR_NAMES)}"
            )
    twice = repeated(names)
    if twice is not None:
        raise CalibrationError(f"--factors lists {twice!r} twice")
    return names


def parse_bounds(items: Sequence[str]) -> dict[str, tuple[float, float]]:
    """--bounds NAME=LO,HI items as {name: (lo, hi)}."""
    out = {}
    for item in items:
        name, _, rest = item.partition("=")
        parts = rest.split(",")
        try:
            lo, hi = (float(p) for p in parts)
        except ValueError:
            raise CalibrationError(
                f"--bounds {item!r} must read NAME=LO,HI, e.g. lift=0.8,1.3"
            ) from None
        out[name.strip()] = (lo, hi)
    return out


def factor_spec(
    study: Study,
    names: Sequence[str],
    offered: Mapping[str, float],
    bounds: Mapping[str, tuple[float, float]] | None = None,
    aircraft: str = "",
) -> FactorSpec:
    """The spec of `names`: the study's bounds by kind (`bounds` overriding per factor), the
    start at the aircraft's own value (`offered`: the factors the aircraft offers, by name),
    moved into the bounds when they exclude it. A factor the aircraft lacks, bounds for a
    factor not fitted, or inverted or non-finite bounds are a CalibrationError."""
    bounds = dict(bounds or {})
    for name in bounds:
        if name not in names:
            raise CalibrationError(
                f"bounds are given for {name!r}, which is not fitted (the "
                f"fitted factors: {', '.join(names)})"
            )
    lo, hi, start = [], [], []
    for name in names:
        if name not in offered:
            raise CalibrationError(
                f"aircraft {aircraft or study.aircraft.name} does not offer "
                f"the calibration factor {name!r} (no {factor_named(name).prop}"
                " in its Systems/calibration.xml)"
            )
        kind = "offset" if factor_named(name).additive else "scale"
        a, b = bounds.get(name, getattr(study.calibration, f"{kind}_bounds"))
        if not (math.isfinite(a) and math.isfinite(b) and a < b):
            raise CalibrationError(
                f"the bounds of {name} must be [min, max] with min < max, not [{a:g}, {b:g}]"
            )
        lo.append(a)
        hi.append(b)
        start.append(min(max(offered[name], a), b))
    return FactorSpec(tuple(names), tuple(lo), tuple(hi), tuple(start))
