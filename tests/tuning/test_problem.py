"""The drop problem: schedule, objectives (rp and nominal metrics), batches, settings."""

from __future__ import annotations

import json
import math
import sys

import numpy as np
import pytest

from harness.common.errors import UserError
from harness.common.paths import default_study_path
from harness.config.study import load_study
from harness.flight.simulation import DropSetup
from harness.runs.tasks import CaseOutcome, SimTask
from harness.tuning.problem import DropProblem

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


@pytest.fixture(scope="module")
def problem() -> DropProblem:
    return DropProblem(load_study())


def passed(az: float, vi: float, hd: float, alpha: float) -> CaseOutcome:
    return CaseOutcome(True, "", az, vi, hd, alpha)


FAILED = CaseOutcome(False, "α_max 12.0 ° reached the limit 10 °", 20.0, 40.0, 100.0, 12.0)


def test_paper_schedule_is_18_nominal_only_generations_of_90(problem):
    schedule = problem.schedule(90)
    assert schedule.n_nominal == 18
    assert [schedule.epoch(g) for g in (0, 17, 18, 89)] == [0, 0, 1, 1]
    assert schedule.cases_of(17) == ("nominal",)
    assert schedule.cases_of(18) == ("nominal", "plus", "minus")


def test_failed_nominal_sets_every_objective_to_the_failed_value(problem):
    assert problem.objectives([FAILED], 3).tolist() == [100.0] * 5


@pytest.mark.parametrize(
    ("others", "rp"),
    [((True, True), 1.0), ((True, False), 1.5), ((False, False), 3.0)],
)
def test_rp_is_cases_over_passes_and_metrics_are_the_nominal_ones(problem, others, rp):
    nominal = passed(25.0, 41.0, 116.0, 4.0)
    flown = [nominal, *(passed(30, 50, 150, 6) if ok else FAILED for ok in others)]
    assert problem.objectives(flown, 3).tolist() == [rp, 25.0, 41.0, 116.0, 4.0]


def test_robust_cases_follow_the_paper_cases_and_carry_their_drops():
    study = load_study()
    setups = [DropSetup(wind_speed_mps=3.0, seed=7), DropSetup(turbulence_mps=5.0, seed=8)]
    robust = DropProblem(study, scenarios=setups)
    assert robust.cases == ("nominal", "plus", "minus", "scenario-0", "scenario-1")
    assert robust.schedule(90).cases_of(18) == robust.cases
    task = robust.task((0.1,) * 6, "scenario-1")
    assert task.setup is setups[1] and task.factor == 0.0
    assert robust.task((0.1,) * 6, "plus").setup is None


def test_worst_metrics_are_each_metrics_largest_over_the_passed_cases():
    """Hand calculation: 5 cases, 4 flown passes and one failure (its metrics ignored)."""
    worst = DropProblem(load_study(), scenarios=[DropSetup(), DropSetup()], worst_metrics=True)
    flown = [
        passed(25.0, 41.0, 116.0, 4.0),
        passed(30.0, 39.0, 150.0, 3.0),
        FAILED,  # α 12° and its other metrics do not count
        passed(22.0, 45.0, 120.0, 6.5),
        passed(24.0, 40.0, 118.0, 5.0),
    ]
    assert worst.objectives(flown, 5).tolist() == [5 / 4, 30.0, 45.0, 150.0, 6.5]
    assert worst.objectives([FAILED], 5).tolist() == [100.0] * 5


def test_nominal_only_epoch_gives_rp_1(problem):
    assert problem.objectives([passed(25.0, 41.0, 116.0, 4.0)], 1)[0] == 1.0


def test_evaluate_flies_other_cases_only_after_a_passing_nominal(problem):
    asked: list[SimTask] = []

    def fake_fly(t: SimTask) -> CaseOutcome:  # kp < 1 passes nominal; 'minus' fails if kc > 2.5
        asked.append(t)
        ok = t.genes[0] < 1 and not (t.case == "minus" and t.genes[5] > 2.5)
        return passed(10 + t.genes[0], 40, 100, 5) if ok else FAILED

    def runner(first, follow):
        chains = []
        for task in first:
            outcome = fake_fly(task)
            chains.append([outcome, *(fake_fly(t) for t in follow(task, outcome))])
        return chains

    X = np.array([[0.5, 0.01, 0.01, 0, 30, 1], [2.0, 0.01, 0.01, 0, 30, 1],
                  [0.2, 0.01, 0.01, 0, 30, 4]])  # fmt: skip
    F = problem.evaluate(X, ("nominal", "plus", "minus"), runner)
    assert [(t.genes[0], t.case, t.factor) for t in asked] == [
        (0.5, "nominal", 0.0), (0.5, "plus", 0.2), (0.5, "minus", -0.2), (2.0, "nominal", 0.0),
        (0.2, "nominal", 0.0), (0.2, "plus", 0.2), (0.2, "minus", -0.2),
    ]  # fmt: skip
    np.testing.assert_array_equal(
        F, [[1.0, 10.5, 40, 100, 5], [100.0] * 5, [1.5, 10.2, 40, 100, 5]]
    )
    assert problem.evaluate(X[:1], ("nominal",), runner)[0, 0] == 1.0  # nominal-only phase


def test_settings_come_from_the_study_file(problem):
    raw = tomllib.loads(default_study_path().read_text(encoding="utf-8"))
    s = problem.settings("B", 40, 90)
    assert (s.pop_size, s.n_generations, s.bits) == (40, 90, raw["ga"]["bits_per_gene"])
    assert s.normal.crossover_prob == raw["ga"]["normal_crossover"]
    assert s.normal.mutation_prob == raw["ga"]["normal_mutation"]
    assert s.priority.crossover_prob == raw["ga"]["priority_crossover"]
    assert s.priority.mutation_prob == raw["ga"]["priority_mutation"]
    assert s.importance == tuple(raw["objectives"]["priorities"]["paper"])
    genes = [v for v in raw["laws"]["variable-pid"].values() if isinstance(v, list)]
    assert problem.lower == tuple(v[0] for v in genes) and len(genes) == 6
    assert problem.upper == tuple(v[1] for v in genes)


def test_priority_variant_changes_importance():
    d = DropProblem(load_study(), "D")
    assert d.importance == (1000.0, 10.0, 100.0, 10.0, 10.0)


def test_unknown_priority_is_a_user_error():
    with pytest.raises(UserError, match="unknown priority 'Z'"):
        DropProblem(load_study(), "Z")


@pytest.mark.parametrize(
    ("pop", "message"), [(3, "population = 3 must be >= 4"), (7, "population = 7 must be even")]
)
def test_bad_population_is_a_user_error(problem, pop, message):
    with pytest.raises(UserError, match=message):
        problem.settings("A", pop, 10)


def test_case_outcome_round_trips_through_strict_json():
    failed = CaseOutcome.failed("evaluation failed twice: worker died")
    text = json.dumps(
        {
            k: None if isinstance(v, float) and math.isnan(v) else v
            for k, v in failed.to_dict().items()
        },
        allow_nan=False,
    )
    back = CaseOutcome.from_dict(json.loads(text))
    assert back.reason == failed.reason and not back.success
    assert all(math.isnan(v) for v in back.metrics())
    ok = passed(1.5, 2.5, 3.5, 4.5)
    assert CaseOutcome.from_dict(json.loads(json.dumps(ok.to_dict()))) == ok
