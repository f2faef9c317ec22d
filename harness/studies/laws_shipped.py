"""Every control law's shipped gains through one Monte Carlo (`pullup-jsb study laws
--shipped`): which law pulls up in wind, turbulence, noise and a perturbed airframe, and where
each one loses (docs/laws.md).

Each law of the plan (data/studies/laws.toml) ships two gain sets tuned robustly with the same
budget (data/gains/README.md): `data/gains/<law>.json` tuned on the plan's study (the paper's
stage logic) and `data/gains/<law>-robust.json` tuned on `[shipped] robust_study` (its
airspeed gates). Each set flies `[shipped] runs` Monte Carlo drops of the plan's Monte Carlo
seed (never a tuning seed nor robust tuning's scenario seed) on the study it was tuned on: the
same samples for every law of a variant. Sub-runs in `OUT/runs/mc-<law>-<variant>`, each
finished one with its `done.json` (skipped when the study runs again; a changed gains file
runs again).

Statistics: success with its 95 % Wilson interval; every pair of laws of a variant by Fisher's
exact test (two-sided); the Table 2 extremes of the successful runs; the success map over
steady wind × turbulence; where each law loses (the failing criterion, each Monte Carlo factor
split at its median); the samples every law fails, with the drop's measured energy budget
there (harness/studies/laws_shipped_report.py writes REPORT.md).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from harness.common.paths import data_dir
from harness.config.gains import INFO_KEYS
from harness.flight.laws import DEFAULT_LAW
from harness.flight.laws.policy import NAME, policy_file
from harness.runs.monte_carlo import MonteCarloJob, run_monte_carlo, write_outputs
from harness.studies.framework import (
    RUNS_DIR,
    Context,
    Progress,
    Tick,
    aircraft_identity,
    planned_file,
    run_sub_runs,
    shown,
)
from harness.studies.laws_study import LawsPlan

DONE_FORMAT = "pullup-jsb study laws --shipped sub-run"
VARIANTS = ("paper", "robust")  # tuned on the plan's study / on [shipped] robust_study


def shipped_gains_path(law: str, variant: str) -> Path:
    """data/gains/<law>.json (variant paper) or data/gains/<law>-robust.json. The paper's
    law's set tuned robustly is `variable-pid.json`: `default.json` stays the paper's own."""
    suffix = "" if variant == "paper" else f"-{variant}"
    return data_dir() / "gains" / f"{law}{suffix}.json"


def gains_digest(path: Path) -> str:
    """SHA-256 of a gains file's law and gene values (its free-text keys left out: a
    corrected comment does not fly the set again)."""
    raw = json.loads(path.read_text(encoding="utf-8"))
    values = {k: v for k, v in raw.items() if k not in INFO_KEYS}
    return hashlib.sha256(json.dumps(values, sort_keys=True).encode()).hexdigest()


@dataclass(frozen=True)
class ShippedSet:
    """One law's shipped gains of one variant, flown on the study they were tuned on."""

    law: str
    variant: str
    policy: str | None = None  # law policy's callable (`study laws --shipped --policy`)

    @property
    def name(self) -> str:
        return f"mc-{self.law}-{self.variant}"

    @property
    def gains(self) -> Path:
        """The gains file; a policy's own source file (it has no gains: a changed policy
        flies again)."""
        if self.policy is not None:
            return policy_file(self.policy)
        return shipped_gains_path(self.law, self.variant)

    def study(self, plan: LawsPlan) -> Path:
        return plan.study_path if self.variant == "paper" else plan.shipped_robust_study

    def identity(self, ctx: Context) -> dict[str, Any]:
        plan = ctx.plan
        if not self.gains.is_file():
            digest = ""
        elif self.policy is not None:  # a policy's source file: every byte counts
            digest = hashlib.sha256(self.gains.read_bytes()).hexdigest()
        else:
            digest = gains_digest(self.gains)
        return {
            "name": self.name,
            "study": planned_file(self.study(plan), plan.source),
            "gains_sha256": digest,
            "runs": plan.shipped_runs,
            "seed": plan.mc_seed,
            "noise": plan.mc_noise.value,
            **aircraft_identity(plan.aircraft),
        }

    def command(self, ctx: Context) -> str:
        plan, folder = ctx.plan, ctx.folder(self.name)
        flown = (
            f"--law policy --policy {self.policy}"
            if self.policy is not None
            else f"--law {self.law} --gains {shown(self.gains)}"
        )
        return (
            f"pullup-jsb monte-carlo --study {shown(self.study(plan))} {flown} --runs "
            f"{plan.shipped_runs} --seed {plan.mc_seed} --noise {plan.mc_noise.value} --out "
            f"{shown(folder)}"
        )

    def total(self, ctx: Context) -> int:
        return 1

    def blocked(self, ctx: Context, markers: Mapping[str, dict[str, Any]]) -> str:
        return "" if self.gains.is_file() else f"no shipped gains file {shown(self.gains)}"

    def execute(self, ctx: Context, tick: Tick) -> dict[str, Any]:
        """Fly the set's Monte Carlo and write its outputs."""
        plan, folder = ctx.plan, ctx.folder(self.name)
        gains = None if self.policy is not None else self.gains
        job = MonteCarloJob(
            self.study(plan), gains, plan.shipped_runs, plan.mc_seed, plan.mc_noise,
            ctx.workers, law=self.law, policy=self.policy, aircraft=plan.aircraft,
        )  # fmt: skip
        result = run_monte_carlo(job)
        folder.mkdir(parents=True, exist_ok=True)
        write_outputs(result, folder)
        tick(1)
        return {"law": self.law, "variant": self.variant}


def shipped_sets(plan: LawsPlan, policy: str | None = None) -> list[ShippedSet]:
    """Variant by variant, every law (the paper's first); with `policy`, law policy flying it
    beside the laws of the paper variant (the study's stage logic)."""
    laws = (DEFAULT_LAW, *(law for law in plan.laws if law != DEFAULT_LAW))
    sets = [ShippedSet(law, v) for v in VARIANTS for law in laws if law in plan.laws]
    if policy is not None:
        paper = len([s for s in sets if s.variant == "paper"])
        sets.insert(paper, ShippedSet(NAME, "paper", policy))
    return sets


@dataclass
class ShippedRun:
    """A shipped-gains study run: the plan, its folder, the finished sets' markers (by name),
    the names skipped as finished, the unfinished ones, the wall time (s), the policy flown
    beside the laws, and the sets without a gains file."""

    plan: LawsPlan
    out: Path
    markers: dict[str, dict[str, Any]]
    skipped: list[str]
    missing: dict[str, str]
    wall_s: float
    policy: str | None = None  # law policy's callable flown beside the laws
    no_gains: list[str] = field(default_factory=list)
    notes: tuple[str, ...] = ()  # nothing besides the report (`StudyResult`)

    def folder(self, name: str) -> Path:
        return self.out / RUNS_DIR / name


def run_shipped_study(
    plan: LawsPlan,
    out: Path,
    workers: int | None = None,
    progress: Progress | None = None,
    run: bool = True,
    policy: str | None = None,
) -> ShippedRun:
    """Fly every set whose gains file exists and that has not finished (none with `run`
    False: only read the finished ones); `policy` adds law policy flying it."""
    ctx = Context(plan, Path(out), workers)
    book = run_sub_runs(shipped_sets(plan, policy), ctx, DONE_FORMAT, progress, run)
    return ShippedRun(plan, Path(out), book.markers, book.skipped, book.missing, book.wall_s,
                      policy, list(book.blocked))  # fmt: skip
