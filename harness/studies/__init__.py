"""Plans of many runs and their reports, on one framework (`framework`: the plan loader, the
`SubRun` protocol, the one runner and done marker, the study folder's claim; the statistics
and verdict rules are harness/common/stats.py). Each study is a plug-in listed in `STUDIES`:
`pullup-jsb study NAME` is generated from its entry (harness/cli/study.py), so adding a study
is its modules and one entry here (docs/studies.md, "Adding a study").

The plug-ins: `paper` (`reproduction` runs the paper's studies; `findings` states its claims,
`comparison` sets them beside other models', `figures`, `markdown` and `report` write
REPORT.md), `priority` (`priority_study`,
`priority_report`: the readings of §3.5), `laws` (`laws_study`, `laws_report`: the control laws
compared at one budget), `sensitivity` (`sensitivity_study`, `sensitivity_report`: which
parameters decide the pull-up, per gain set).

May import (the map: `LAYERS` in harness/__init__.py): `common`, `config`, `model`, `flight`,
`logs`, `runs`, `nsga2`, `tuning`, `calibration`.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class StudyEntry:
    """A study plug-in: its command's help, default output folder and plan file (for the help
    text), and its three functions as "module:function" (imported when the command runs):
    `load(plan_path, quick, seeds, aircraft)` -> plan, `run(plan, out, workers, progress,
    run)` -> the study run (a `framework.StudyResult`), `report(study_run)` -> the REPORT.md
    it wrote."""

    help: str
    default_out: str
    plan: str
    load: str
    run: str
    report: str
    partial: bool = True  # a report of some sub-runs is meaningful (False: it needs them all)
    alternate: tuple[str, str, StudyEntry] | None = None
    """(flag, help, entry): `study NAME --FLAG` runs that other study instead."""
    extras: tuple[str, ...] = ()  # the pip extras it needs (checked before any work)
    options: tuple[tuple[str, str], ...] = ()
    """(name, help) of text options only this study takes, passed to `run` by name."""

    def function(self, which: str) -> Callable[..., Any]:
        module, name = getattr(self, which).split(":")
        return getattr(importlib.import_module(module), name)


STUDIES = {
    "paper": StudyEntry(
        help="Run Zhang et al. (Drones 2025)'s studies — Strategies A and B over seeds (Table "
        "6), the priority variants C-F (Table 8), the run times (Table 5), the Monte Carlo "
        "(Table 9), the replay of the sample log (Table 10) — and write OUT/REPORT.md beside "
        "the paper's numbers.",
        default_out="docs/reproduction",
        plan="data/studies/reproduction.toml",
        load="harness.studies.reproduction:load_plan",
        run="harness.studies.reproduction:run_study",
        report="harness.studies.report:write_report",
        partial=False,
    ),
    "priority": StudyEntry(
        help="Run the readings of the paper's priority scheme (§3.5: fc choosing parents or "
        "survivors, plain or constrained domination of failed runs) — Strategies A and B "
        "under each reading (rp = 1 share, Fig. 7; hypervolume) and the variants C-F of Table "
        "7 with a control (Table 8) — and write OUT/REPORT.md with Welch's t of every "
        "difference.",
        default_out="docs/reproduction/priority",
        plan="data/studies/priority.toml",
        load="harness.studies.priority_study:load_priority_plan",
        run="harness.studies.priority_study:run_priority_study",
        report="harness.studies.priority_report:write_priority_report",
        extras=("study",),  # pymoo's hypervolume in the report, after hours of runs
    ),
    "laws": StudyEntry(
        help="Tune each control law of the plan with the same budget and seeds, fly each "
        "run's chosen gains through the same Monte Carlo, and write OUT/REPORT.md: which law "
        "pulls up, by how much, where (Welch's t across seeds, Wilson intervals)? With "
        "--shipped: every law's shipped gains through one large Monte Carlo (Wilson, pairwise "
        "Fisher, Table 2 extremes, success maps, where each loses) into docs/reproduction/laws.",
        default_out="docs/reproduction/laws-seeds",
        plan="data/studies/laws.toml",
        load="harness.studies.laws_study:load_laws_plan",
        run="harness.studies.laws_study:run_laws_study",
        report="harness.studies.laws_report:write_laws_report",
        alternate=(
            "shipped",
            "Fly every law's shipped gains (data/gains/) through the plan's \\[shipped] Monte "
            "Carlo instead of tuning (default OUT docs/reproduction/laws).",
            StudyEntry(
                help="",
                default_out="docs/reproduction/laws",
                plan="data/studies/laws.toml",
                load="harness.studies.laws_study:load_laws_plan",
                run="harness.studies.laws_shipped:run_shipped_study",
                report="harness.studies.laws_shipped_report:write_shipped_report",
                options=(
                    (
                        "policy",
                        "Also fly law policy with this callable (module:function or "
                        "file.py:function, docs/gym.md) beside the laws' shipped gains.",
                    ),
                ),
            ),
        ),
    ),
    "sensitivity": StudyEntry(
        help="Share out the variance of success and of each Table 2 metric among the Monte "
        "Carlo's parameters for each gain set of the plan (the paper-mode and robust gains, "
        "the best law, the calibrated aircraft): Sobol S1 and ST with 95 % bootstrap "
        "intervals, one `pullup-jsb sensitivity` run per set; write OUT/REPORT.md.",
        default_out="docs/reproduction/sensitivity",
        plan="data/studies/sensitivity.toml",
        load="harness.studies.sensitivity_study:load_sensitivity_plan",
        run="harness.studies.sensitivity_study:run_sensitivity_study",
        report="harness.studies.sensitivity_report:write_sensitivity_report",
        extras=("sensitivity",),
    ),
}
