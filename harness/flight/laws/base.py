"""The `ControlLaw` seam: what a pitch control law owns and provides.

A law owns the extra sensed signals it reads (`signals`: names of the signal table,
harness/model/signals.py; their values come in `Sensed.extra`), its gene schema (names and
units: the fields of its `Section` marked with `gene_bounds`; the bounds and its own parameters:
its `[laws.NAME]` table of the study, validated like every study table), makes the pitch loop
of stages 3-4 from named genes, and writes that loop as a JSBSim `<channel>` for `export-fcs`.
The stage machine, the rate loops of stage 2, the half-cosine command (Eq. 12), roll hold and
cruise are the laws' common frame (harness/flight/controller.py).
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import Any, ClassVar

from harness.config.gains import PitchGains
from harness.config.study import Study, StudyError, table_of
from harness.flight.controller import PitchLoop, PullUpController
from harness.model.fcs_xml import channel
from harness.model.signals import check_declared


class ControlLaw(ABC):
    """A pitch control law: its name (`--law NAME`), its study table `Section` (a frozen
    dataclass; gene fields `gene_bounds(unit, lo, hi)`, other fields the law's own parameters)."""

    name: ClassVar[str]
    title: ClassVar[str]  # for people: "the paper's variable-parameter PID"
    Section: ClassVar[type]
    #: The extra sensed signals the pitch loop reads (harness/model/signals.py), in the order
    #: of `Sensed.extra`; the frame's (θ, φ, q, p, IAS, a_x, t, dt) come to every law.
    signals: ClassVar[tuple[str, ...]] = ()

    def __init__(self) -> None:
        check_declared(self.signals, f"law {self.name}")

    @property
    def genes(self) -> tuple[str, ...]:
        """The gene names, in the order of the chromosome and of history.csv."""
        return tuple(f.name for f in dataclasses.fields(self.Section) if "gene" in f.metadata)

    @property
    def units(self) -> dict[str, str]:
        return {
            f.name: f.metadata["gene"]
            for f in dataclasses.fields(self.Section)
            if "gene" in f.metadata
        }

    def section(self, study: Study) -> Any:
        """The law's `[laws.NAME]` table of the study, validated (StudyError naming the key)."""
        where = f"laws.{self.name}"
        raw = study.laws.get(self.name)
        if raw is None:
            raise StudyError(f"study file {study.source}: no [{where}] table for law {self.name}")
        try:
            section = table_of(self.Section, raw, where)
            self.check(section)
        except StudyError as exc:
            raise StudyError(f"study file {study.source}: {exc}") from None
        return section

    def check(self, section: Any) -> None:  # noqa: B027 - a hook, empty by default
        """Rules across keys of the section (none by default); raise StudyError."""

    def bounds(self, study: Study) -> dict[str, tuple[float, float]]:
        """Each gene's [min, max] in the study."""
        section = self.section(study)
        return {name: tuple(getattr(section, name)) for name in self.genes}  # type: ignore[misc]

    def gains(self, values: Sequence[float]) -> PitchGains:
        """Named gains of decoded genes in `genes` order."""
        return PitchGains(self.name, tuple(zip(self.genes, (float(v) for v in values))))

    def source(
        self, gains: PitchGains, study: Study, period_s: float | None = None
    ) -> PullUpController:
        """The command source that flies this law: the four stages around its pitch loop."""
        loop = self.pitch_loop(gains, study)
        return PullUpController(loop, study, period_s, self.signals, f"law {self.name}")

    def airspeed_gains(self, gains: PitchGains, study: Study, ias_mps: float) -> dict[str, float]:
        """The gains the pitch loop applies at a sensed IAS of `ias_mps` (m/s), each named with
        its unit (the PIDs: Kp·K(V), Ki·K(V), Kd·K(V) of Eq. 11), for the reports' figure of
        gains over airspeed; empty (the default) for a law whose gains no airspeed sets."""
        return {}

    def fcs_parameters(self, gains: PitchGains, study: Study) -> list[tuple[str, float, str]]:
        """(property, value, comment) of the numbers the law's channel reads: its genes
        (`pullup/gains/NAME`) and its section's own parameters (`pullup/param/laws/KEY`)."""
        section = self.section(study)
        rows = [(gene_property(k), v, f"gene {k}") for k, v in gains.items]
        return rows + [
            (law_property(f.name), getattr(section, f.name), f"laws.{self.name}.{f.name}")
            for f in dataclasses.fields(section)
            if "gene" not in f.metadata
        ]

    def fcs_channel(self, gains: PitchGains, study: Study) -> str:
        """The law as a JSBSim `<channel>` that sets `pullup/pid/elevator-deg` (stages 3-4)
        from the pitch command and the sensed signals, step for step as `pitch_loop`."""
        return channel(self.title, self.fcs_body(study))

    @abstractmethod
    def pitch_loop(self, gains: PitchGains, study: Study) -> PitchLoop:
        """The pitch loop of stages 3-4 flown with `gains`."""

    @abstractmethod
    def fcs_body(self, study: Study) -> str:
        """The components of `fcs_channel` (reading the properties of `fcs_parameters`)."""


def gene_property(name: str) -> str:
    """The controller property holding a gene's value."""
    return f"pullup/gains/{name}"


def law_property(key: str) -> str:
    """The controller property holding a law's own parameter of its study table."""
    return f"pullup/param/laws/{key.replace('_', '-')}"
