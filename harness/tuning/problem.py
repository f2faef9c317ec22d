"""The drop problem: a control law's genes (the paper's six, Table 1, by default) → five
objectives over the perturbation cases (§3.2).

An individual's objectives are f = (rp, a_z,max, V_I,max, H_d,max, α_max): rp = N_max / N_pass
over the cases of its epoch, and the four metrics of the NOMINAL case. The nominal case runs
first; the other cases only when it passes. A failed nominal case sets all five objectives to
the study's `failed_value` (100). In the nominal-only epoch (the first fifth of the generations)
N_max = 1, so rp ∈ {1, 100}; afterwards rp ∈ {1, 1.5, 3, 100}.

Robust tuning (`tune --robust`, [robust] of the study) appends K scenario cases, fixed drops
drawn from the Monte Carlo distribution (the same for every individual): N_max = 3 + K after
the nominal-only epoch, and with `metrics = "worst"` each metric is the largest over the cases
that passed instead of the nominal one.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from harness.common.errors import UserError
from harness.config.gains import DEFAULT_LAW
from harness.config.study import (
    OBJECTIVE_NAMES,
    GaConfig,
    Study,
    check_value,
)
from harness.flight.laws import law_for
from harness.flight.simulation import DropSetup
from harness.nsga2 import ModeSettings, NSGA2Settings
from harness.nsga2.selection import round_half_up
from harness.runs.tasks import CaseOutcome, Runner, SimTask

NOMINAL = "nominal"


class ProblemError(UserError):
    """A tuning request the study cannot serve (unknown priority, bad sizes)."""


@dataclass(frozen=True)
class Schedule:
    """Which cases run in which generation: nominal only before `n_nominal`, then all."""

    n_nominal: int
    cases: tuple[str, ...]

    def epoch(self, generation: int) -> int:
        """0 in the nominal-only phase, 1 afterwards (NSGA2 re-evaluates elites on a change)."""
        return int(generation >= self.n_nominal)

    def cases_of(self, generation: int) -> tuple[str, ...]:
        return self.cases if self.epoch(generation) else self.cases[:1]


class DropProblem:
    """Genes → objectives of the pull-up drop for one study and one priority vector."""

    def __init__(
        self,
        study: Study,
        priority: str = "paper",
        scenarios: Sequence[DropSetup] = (),
        worst_metrics: bool = False,
        law: str = DEFAULT_LAW,
    ) -> None:
        """`scenarios`: the drops of the robust scenario cases (none: the paper's problem);
        `worst_metrics`: objectives 2-5 are the worst over the passed cases; `law`: the
        control law whose genes are tuned (harness/flight/laws/)."""
        if priority not in study.objectives.priorities:
            names = ", ".join(study.objectives.priorities)
            raise ProblemError(f"unknown priority {priority!r}; the study defines {names}")
        self.study, self.priority, self.worst_metrics = study, priority, worst_metrics
        self.law = law_for(study, law)
        bounds = self.law.bounds(study)
        self.lower = tuple(bounds[name][0] for name in self.law.genes)
        self.upper = tuple(bounds[name][1] for name in self.law.genes)
        cases = study.perturbation.cases
        self.scenarios = {f"scenario-{k}": setup for k, setup in enumerate(scenarios)}
        self.cases = (NOMINAL, *(name for name in cases if name != NOMINAL), *self.scenarios)

    @property
    def importance(self) -> tuple[float, ...]:
        """Table 3 / 7 importance for (rp, a_z, V_I, H_d, α)."""
        return self.study.objectives.priorities[self.priority]

    def schedule(self, n_generations: int) -> Schedule:
        """The paper's schedule: the first `nominal_only_fraction` of the generations (rounded;
        18 of 90) fly the nominal case only."""
        n_nominal = round_half_up(self.study.ga.nominal_only_fraction * n_generations)
        return Schedule(n_nominal, self.cases)

    def settings(self, strategy: str, pop_size: int, n_generations: int) -> NSGA2Settings:
        """NSGA-II settings from the study's [ga] table (docs/nsga2.md), paper operators."""
        check_value(GaConfig, "population", pop_size, "the population", ProblemError)
        check_value(GaConfig, "generations", n_generations, "the generations", ProblemError)
        ga = self.study.ga
        return NSGA2Settings(
            pop_size=pop_size,
            n_generations=n_generations,
            bits=ga.bits_per_gene,
            strategy=strategy,  # type: ignore[arg-type]
            normal=ModeSettings(ga.normal_crossover, ga.normal_mutation),
            priority=ModeSettings(ga.priority_crossover, ga.priority_mutation),
            importance=self.importance,
            segment_scores=tuple(ga.segment_scores),  # type: ignore[arg-type]
            tournament_fraction=ga.tournament_fraction,
            rp_index=0,
            rp_best=1.0,
            crossover="single_point",
            mutation="one_bit",
            fc_role=ga.fc_role,  # type: ignore[arg-type]
            segments=ga.segments,  # type: ignore[arg-type]
            failed_dominance=ga.failed_dominance,  # type: ignore[arg-type]
            failed_value=self.study.objectives.failed_value,
        )

    def task(self, genes: Sequence[float], case: str) -> SimTask:
        genes = tuple(float(g) for g in genes)
        law = self.law.name
        if case in self.scenarios:
            return SimTask(genes, case, 0.0, self.scenarios[case], law)
        return SimTask(genes, case, self.study.perturbation.cases[case], law=law)

    def objectives(self, outcomes: Sequence[CaseOutcome], n_cases: int) -> np.ndarray:
        """f = (rp, metrics) from the outcomes flown (nominal first) of `n_cases`: the nominal
        metrics, or with `worst_metrics` each metric's largest value over the passed cases."""
        nominal = outcomes[0]
        if not nominal.success:
            return np.full(len(OBJECTIVE_NAMES), self.study.objectives.failed_value)
        passed = [o for o in outcomes if o.success]
        metrics = nominal.metrics()
        if self.worst_metrics:
            metrics = tuple(np.array([o.metrics() for o in passed]).max(axis=0))
        return np.array([n_cases / len(passed), *metrics])

    def evaluate(self, X: np.ndarray, cases: Sequence[str], run: Runner) -> np.ndarray:
        """Objectives (n, 5) of decoded genes X (n, genes): every nominal drop, and the other cases
        of each individual as soon as its nominal drop has passed."""

        def follow(task: SimTask, outcome: CaseOutcome) -> list[SimTask]:
            return [self.task(task.genes, c) for c in cases[1:]] if outcome.success else []

        flown = run([self.task(x, cases[0]) for x in X], follow)
        return np.array([self.objectives(f, len(cases)) for f in flown]).reshape(len(X), -1)
