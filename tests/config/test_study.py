"""The study file loads into typed, frozen dataclasses and rejects bad input by key."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest

from harness.common.paths import default_study_path
from harness.config.study import StudyError, load_study


def _edited(tmp_path: Path, old: str, new: str) -> Path:
    text = default_study_path().read_text(encoding="utf-8")
    assert old in text, old
    path = tmp_path / "study.toml"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


def test_paper_defaults_match_the_spec(study):
    assert study.release.altitude_m == 620.0
    assert study.release.theta_deg == -90.0
    assert study.stages.release_ax_mps2 == -5.0
    assert study.stages.prep_q_cmd_dps == 15.0
    assert study.stages.pullup_theta_deg == -70.0
    assert study.stages.pullup_throttle == 0.8
    assert (study.success.az_max_mps2, study.success.vi_max_mps) == (40.0, 60.0)
    assert (study.success.hd_max_m, study.success.alpha_max_deg) == (200.0, 10.0)
    assert study.laws["variable-pid"]["ka"] == [-0.03, 0.1]
    assert study.objectives.priorities["paper"] == (1000.0, 100.0, 10.0, 1.0, 100.0)
    assert study.perturbation.cases == {"nominal": 0.0, "plus": 0.2, "minus": -0.2}
    assert (study.ga.population, study.ga.generations, study.ga.bits_per_gene) == (40, 90, 9)


def test_monte_carlo_defaults_match_spec_section_6(study):
    mc = study.monte_carlo
    assert mc.runs == 100
    assert mc.factor == (-0.2, 0.2)
    assert mc.wind_mps == (0.0, 10.0)
    assert mc.turbulence_mps == (0.0, 10.0)
    assert mc.turbulence_start_s == (0.0, 15.0)
    assert mc.snr_db == 1.0
    paper = mc.paper
    assert (paper.az_max_mps2, paper.vi_max_mps, paper.hd_max_m) == (37.3, 49.8, 151.3)
    assert (paper.alpha_max_deg, paper.success_rate, paper.runs) == (5.77, 1.0, 100)


def test_study_is_frozen(study):
    with pytest.raises(dataclasses.FrozenInstanceError):
        study.release.altitude_m = 1.0  # type: ignore[misc]


@pytest.mark.parametrize(
    ("old", "new", "names"),
    [
        ("dt_s = 0.005", "dt_s = 0.005\nbogus = 1", "simulation.bogus"),
        ("altitude_m = 620.0", 'altitude_m = "high"', "release.altitude_m"),
        ("population = 40", "population = 40.5", "ga.population"),
        ("pullup_throttle = 0.8", "pullup_throttle = 1.8", "stages.pullup_throttle"),
        ("hang_time_s = 0.5", "hang_time_s = 0.1", "release.hang_time_s"),
        ("stop_when_decided = false", "stop_when_decided = 0", "simulation.stop_when_decided"),
        ("time_limit_s = 40.0", "# removed", "simulation.time_limit_s"),
        ('name = "tandem_uav"', 'name = "../../etc"', "aircraft.name"),
        ('name = "tandem_uav"', 'name = "no_such_uav"', "aircraft.name"),
        ("wind_mps = [0.0, 10.0]", "wind_mps = [10.0, 0.0]", "monte_carlo.wind_mps"),
        ("factor = [-0.2, 0.2]", "factor = [-1.5, 0.2]", "monte_carlo.factor"),
        ("q_dps = 0.3", "q_dps = -0.3", "monte_carlo.mems.q_dps"),
        ("scenarios = 8", "scenarios = 0", "robust.scenarios"),
        ("scenarios = 8", "scenarios = 8\nsamples = 3", "robust.samples"),
        ('noise = "awgn"', 'noise = "snr-measured"', "robust.noise"),
        ('metrics = "nominal"', 'metrics = "mean"', "robust.metrics"),
        ("scenario_seed = 1", "scenario_seed = -1", "robust.scenario_seed"),
        ("pitch_deg = 0.3", "pitch_deg = 0.3\nheave_m = 1.0", "calibration.release_state"),
        ("pullup_s = 0.01", "pullup_s = 0.01\nprep_s = 0.01", "calibration.stage_entry"),
        ("cruise_s = 0.01", "cruise_s = 0.0", "calibration.stage_entry.cruise_s"),
    ],
)
def test_bad_values_name_their_key(tmp_path, old, new, names):
    with pytest.raises(StudyError, match=names.replace(".", r"\.")) as info:
        load_study(_edited(tmp_path, old, new))
    assert "\n" not in str(info.value)


def test_robust_study_is_the_paper_study_with_three_options(study):
    robust = load_study(default_study_path().parent / "robust.toml")
    stages = dataclasses.replace(
        study.stages, pullup_min_ias_mps=22.0, pullup_any_theta_ias_mps=30.0
    )
    ias_min = study.laws["variable-pid"]["ias_min_mps"]
    assert robust.stages.pullup_min_ias_mps == ias_min == 22.0  # stall
    assert (study.stages.pullup_min_ias_mps, study.stages.pullup_any_theta_ias_mps) == (0, 0)
    expected = dataclasses.replace(
        study, stages=stages, robust=dataclasses.replace(study.robust, metrics="worst")
    )
    assert dataclasses.replace(robust, source="") == dataclasses.replace(expected, source="")


def test_robust_defaults(study):
    r = study.robust
    assert (r.scenarios, r.scenario_seed, r.noise, r.metrics) == (8, 1, "awgn", "nominal")


def test_a_bad_robust_table_is_exit_2_with_one_sentence(tmp_path):
    from typer.testing import CliRunner

    from harness.cli import app

    path = _edited(tmp_path, "scenarios = 8", "scenarios = 8\nK = 3")
    r = CliRunner().invoke(app, ["tune", "--robust", "--study", str(path), "--out", str(tmp_path)])
    assert r.exit_code == 2 and "unknown key robust.K" in r.output
    assert "Traceback" not in r.output and len(r.output.strip().splitlines()) <= 2


def test_malformed_and_missing_files_are_one_sentence(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[simulation\n", encoding="utf-8")
    with pytest.raises(StudyError, match="not valid TOML"):
        load_study(bad)
    with pytest.raises(StudyError, match="does not exist"):
        load_study(tmp_path / "missing.toml")


def test_ga_readings_default_to_the_original_behaviour(study):
    ga = study.ga
    assert (ga.fc_role, ga.segments, ga.failed_dominance) == ("parents", "range", "paper")


@pytest.mark.parametrize(
    ("old", "new", "key"),
    [
        ('fc_role = "parents"', 'fc_role = "elites"', "ga.fc_role"),
        ('segments = "range"', 'segments = "quartiles"', "ga.segments"),
        ('failed_dominance = "paper"', "failed_dominance = 1", "ga.failed_dominance"),
    ],
)
def test_ga_readings_are_validated(tmp_path, old, new, key):
    with pytest.raises(StudyError, match=key.replace(".", r"\.")) as info:
        load_study(_edited(tmp_path, old, new))
    assert "\n" not in str(info.value)


def test_table_of_checks_any_dataclass_with_the_callers_error():
    """The one TOML-table validator the study file and the study plans share: keys, types,
    ranges, choices, array length and distinct items, an even integer, raised as the caller's
    error class with the key named."""
    from dataclasses import dataclass

    from harness.common.errors import UserError
    from harness.config.study import table_field, table_of

    class MyError(UserError):
        pass

    @dataclass(frozen=True)
    class Table:
        size: int = table_field(4, 10, even=True)
        pair: tuple[float, ...] = table_field(0.0, 1.0, length=2)
        names: tuple[str, ...] = table_field(choices=("a", "b"), distinct=True)
        name: str = table_field(internal=True)

    good = {"size": 6, "pair": [0.5, 1], "names": ["a", "b"]}
    assert table_of(Table, good, "t", MyError) == Table(6, (0.5, 1.0), ("a", "b"))
    for change, message in (
        ({"size": 7}, "t.size = 7 must be even"),
        ({"size": 12}, "t.size = 12 must be <= 10"),
        ({"size": 6.0}, "t.size must be an integer, not 6.0"),
        ({"pair": [0.5]}, "t.pair needs 2 values, not 1"),
        ({"pair": [0.5, 2.0]}, "t.pair[1] = 2.0 must be <= 1.0"),
        ({"names": ["a", "a"]}, "t.names lists a value twice"),
        ({"names": ["c"]}, "t.names[0] = 'c' must be one of a, b"),
        ({"name": "x"}, "unknown key t.name"),
        ({"extra": 1}, "unknown key t.extra"),
    ):
        with pytest.raises(MyError, match=re.escape(message)):
            table_of(Table, good | change, "t", MyError)
    with pytest.raises(MyError, match=r"missing key t\.pair"):
        table_of(Table, {"size": 6, "names": ["a"]}, "t", MyError)
