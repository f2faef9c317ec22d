"""Pitch control laws as plug-ins (harness/flight/laws/base.py: the `ControlLaw` seam).

Every module of this package that defines `LAW` (a `ControlLaw`) is a law, found by its module
alone, and so is every module an installed package names in the entry-point group
`pullup_jsb.laws`: adding a law is one module and its `[laws.NAME]` table in the study. The
paper's variable-parameter PID (`variable_pid`) is the default; `fixed_pid` is the fixed-gain
baseline, `protected_pid` the paper's law under an α / a_z envelope protection, `indi`
incremental nonlinear dynamic inversion of the pitch rate.
"""

from __future__ import annotations

import importlib
import pkgutil
from importlib.metadata import entry_points
from pathlib import Path

from harness.common.errors import UserError
from harness.common.paths import data_dir, default_gains_path
from harness.config import gains as gains_files
from harness.config.gains import DEFAULT_LAW, GainsError, PitchGains
from harness.config.study import Study, StudyError
from harness.flight.controller import PullUpController
from harness.flight.laws.base import ControlLaw


class LawError(UserError):
    """An unknown control law name."""


ENTRY_POINTS = "pullup_jsb.laws"
"""The entry-point group of laws outside this package: each entry names a module defining LAW
(a package's `[project.entry-points."pullup_jsb.laws"]`, docs/laws.md)."""


def _module_names() -> list[str]:
    """The modules that may define a law: this package's, then the entry points'."""
    ours = [f"{__name__}.{info.name}" for info in pkgutil.iter_modules(__path__)]
    return ours + [ep.value for ep in entry_points(group=ENTRY_POINTS)]


def _discover() -> dict[str, ControlLaw]:
    found: dict[str, ControlLaw] = {}
    for module in _module_names():
        try:
            law = getattr(importlib.import_module(module), "LAW", None)
        except ImportError as exc:
            raise LawError(f"the law module {module} cannot be imported: {exc}") from None
        if isinstance(law, ControlLaw):
            if law.name in found:
                raise LawError(f"two modules define law {law.name!r} (the second: {module})")
            found[law.name] = law
    return {DEFAULT_LAW: found.pop(DEFAULT_LAW), **dict(sorted(found.items()))}


LAWS: dict[str, ControlLaw] = {}
LAW_GENES: dict[str, tuple[str, ...]] = {}


def discover() -> dict[str, ControlLaw]:
    """Find every law again (this package's modules and the entry points', e.g. after
    installing a package of laws) into LAWS and LAW_GENES, in place."""
    laws = _discover()
    LAWS.clear()
    LAWS.update(laws)
    LAW_GENES.clear()
    LAW_GENES.update({name: law.genes for name, law in laws.items()})
    return LAWS


discover()


def law_named(name: str) -> ControlLaw:
    """The law called `name`, or LawError listing the laws."""
    try:
        return LAWS[name]
    except KeyError:
        raise LawError(f"unknown law {name!r}; the laws are {', '.join(LAWS)}") from None


def check_study_laws(study: Study) -> None:
    """Validate every `[laws.NAME]` table of a study (an unknown law is StudyError)."""
    for name in study.laws:
        if name not in LAWS:
            raise StudyError(
                f"study file {study.source}: unknown law [laws.{name}]; the laws are "
                f"{', '.join(LAWS)}"
            )
        LAWS[name].section(study)


def law_for(study: Study, name: str = DEFAULT_LAW) -> ControlLaw:
    """The law `name` after checking the study's law tables (the law's own must exist)."""
    law = law_named(name)
    check_study_laws(study)
    law.section(study)
    return law


def law_gains_path(law: str) -> Path:
    """The shipped gains of a law: data/gains/default.json for the paper's, else
    data/gains/<law>.json."""
    return default_gains_path() if law == DEFAULT_LAW else data_dir() / "gains" / f"{law}.json"


def load_gains(path: str | Path | None = None, law: str | None = None) -> PitchGains:
    """A gains file (None: the shipped gains of `law`, the default law's when None); with
    `law`, the file must hold that law's genes."""
    if law is not None:
        law_named(law)
    if path is None and law is not None and not LAW_GENES[law]:
        return PitchGains(law, ())  # a law without genes (a policy) needs no gains file
    if path is None:
        path = law_gains_path(law or DEFAULT_LAW)
        if not Path(path).is_file():
            raise GainsError(f"law {law} has no shipped gains ({path}); give a gains file")
    gains = gains_files.load_gains(path, LAW_GENES)
    if law is not None and gains.law != law:
        raise GainsError(f"gains file {path} holds law {gains.law}, not {law}")
    return gains


def check_gains(study: Study, gains: PitchGains) -> None:
    """The gains' genes within their law's bounds in the study (GainsError naming the gene)."""
    gains.check_bounds(law_for(study, gains.law).bounds(study))


def command_source(gains: PitchGains, study: Study, period_s: float | None) -> PullUpController:
    """The pull-up controller flying `gains` with their law."""
    return LAWS[gains.law].source(gains, study, period_s)


def gains_from_mapping(data: object, source: str) -> PitchGains:
    """Gains from plain data ({law?, gene: value}), checked against the laws' genes."""
    return gains_files.gains_from_mapping(data, source, LAW_GENES)
