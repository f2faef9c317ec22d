"""The reproduction report's model column: every finding of one plan under several models (the
plan's own study and the `compare` entries of data/studies/reproduction.toml, e.g. the aircraft
calibrated to the paper's simulation, docs/calibration.md) side by side, the verdict counts per
model and the findings whose verdict changes.

The findings of each model come from its own sub-runs by the same rules
(harness/studies/findings.py); they are matched by where and what they claim, so a finding that
only one model states (a Monte Carlo with no successful run words its extremes differently) has
"—" under the others.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from harness.studies.findings import Finding

Key = tuple[str, str, int]  # (section, claim, occurrence)


@dataclass(frozen=True)
class ModelFindings:
    """One model's findings: its name in the model column, the study file it flew (name), its
    study folder and plan file, and its findings (None: not compared, `note` says why)."""

    model: str
    study: str
    folder: Path
    plan: Path
    items: tuple[Finding, ...] | None
    note: str = ""


@dataclass(frozen=True)
class Row:
    """One finding across the models: its number in this report, where, the claim, the
    paper's numbers and each compared model's finding (None: that model does not state it)."""

    number: int
    section: str
    claim: str
    paper: str
    per_model: tuple[Finding | None, ...]

    @property
    def changes(self) -> bool:
        """The verdict differs between two models that both state the finding."""
        return len({f.verdict for f in self.per_model if f is not None}) > 1


def compared(models: Sequence[ModelFindings]) -> list[ModelFindings]:
    """The models with findings (the first, this report's own, always has them)."""
    return [m for m in models if m.items is not None]


def rows(models: Sequence[ModelFindings]) -> list[Row]:
    """Every finding of any model, in the first model's order, then those only later models
    state, each with its finding per model."""
    keyed = [_keyed(m.items or ()) for m in compared(models)]
    order = list(dict.fromkeys(key for items in keyed for key in items))
    out = []
    for number, key in enumerate(order, start=1):
        per_model = tuple(items.get(key) for items in keyed)
        first = next(f for f in per_model if f is not None)
        out.append(Row(number, first.section, first.claim, first.paper, per_model))
    return out


def _keyed(items: Sequence[Finding]) -> dict[Key, Finding]:
    seen: dict[tuple[str, str], int] = {}
    out = {}
    for f in items:
        n = seen.get((f.section, f.claim), 0)
        seen[(f.section, f.claim)] = n + 1
        out[(f.section, f.claim, n)] = f
    return out


def verdict_counts(
    models: Sequence[ModelFindings], verdicts: Sequence[str]
) -> dict[str, list[int]]:
    """How many findings of each model have each verdict (`verdicts` in their order; a verdict
    no model has is left out), plus "all"."""
    shown = compared(models)
    counts = {v: [sum(f.verdict == v for f in m.items or ()) for m in shown] for v in verdicts}
    counts = {v: n for v, n in counts.items() if any(n)}
    return counts | {"all": [len(m.items or ()) for m in shown]}
