"""The control laws as plug-ins: found by their module, gene schemas from their own study
tables (validated by key), and the fixed-gain law is the paper's PID with K ≡ 1 (Eq. 11 with
Ka = 0, Kc = 1), flown step for step."""

from __future__ import annotations

import dataclasses
import sys

import pytest

from harness.common.paths import data_dir, default_study_path
from harness.config.gains import PitchGains
from harness.config.study import StudyError, load_study
from harness.flight.laws import LAWS, LawError, check_study_laws, law_for, law_named
from harness.flight.simulation import DropSetup
from tests.config.test_study import _edited

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


def test_the_laws_and_their_genes():
    laws = ["variable-pid", "fixed-pid", "indi", "policy", "protected-pid"]
    assert list(LAWS) == laws  # the paper's first
    assert LAWS["variable-pid"].genes == ("kp", "ki", "kd", "ka", "kb", "kc")
    assert LAWS["fixed-pid"].genes == ("kp", "ki", "kd")
    assert LAWS["fixed-pid"].units["kp"] == "deg elevator per deg"
    with pytest.raises(LawError, match="unknown law 'lqr'; the laws are variable-pid, fixed-pid, "):
        law_named("lqr")


def test_bounds_come_from_each_laws_table(study):
    raw = tomllib.loads(default_study_path().read_text(encoding="utf-8"))["laws"]
    for name, law in LAWS.items():
        if not law.genes:  # a policy: nothing to tune, no table needed
            continue
        bounds = law.bounds(study)
        assert bounds == {g: tuple(raw[name][g]) for g in law.genes}
    assert LAWS["variable-pid"].bounds(study)["ka"] == (-0.03, 0.1)  # Table 1
    assert LAWS["fixed-pid"].bounds(study)["kd"] == (0.0001, 0.02)  # Table 1's Kd


def _is_study(path):
    """A study file has an [aircraft] table, or extends a study file (the others are plans,
    which may extend a plan)."""
    raw = tomllib.loads(path.read_text(encoding="utf-8"))
    return "aircraft" in raw or ("extends" in raw and _is_study(path.parent / raw["extends"]))


SHIPPED_STUDIES = sorted(p.name for p in (data_dir() / "studies").glob("*.toml") if _is_study(p))


def test_the_shipped_studies_are_found():
    assert {"paper.toml", "robust.toml", "wingtail_uav.toml"} <= set(SHIPPED_STUDIES)


@pytest.mark.parametrize("name", SHIPPED_STUDIES)
def test_every_shipped_study_keeps_loading(name):
    study = load_study(data_dir() / "studies" / name)
    check_study_laws(study)
    assert law_for(study).name == "variable-pid"


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("kp = [0.01, 5.0]", "kp = [5.0, 0.01]", r"laws\.variable-pid\.kp must be \[min, max\]"),
        ("kc = [0.0, 5.0]", "kc = [0.0, 5.0]\nkq = [0, 1]", r"unknown key laws\.variable-pid\.kq"),
        ("ias_max_mps = 60.0", 'ias_max_mps = "fast"', r"laws\.variable-pid\.ias_max_mps must"),
        ("ias_max_mps = 60.0", "ias_max_mps = 20.0", r"ias_max_mps must exceed .*ias_min_mps"),
        ("kd = [0.0001, 0.02]\n\n", "\n\n", r"missing key laws\.fixed-pid\.kd"),
        ("[laws.fixed-pid]", "[laws.bang-bang]", r"unknown law \[laws\.bang-bang\]"),
    ],
)
def test_bad_law_tables_name_their_key(tmp_path, old, new, message):
    study = load_study(_edited(tmp_path, old, new))  # the laws validate their own tables
    with pytest.raises(StudyError, match=message) as info:
        law_for(study)
    assert "\n" not in str(info.value) and "study file" in str(info.value)


def test_a_study_without_the_laws_table(tmp_path, study):
    laws = {k: v for k, v in study.laws.items() if k != "fixed-pid"}
    with pytest.raises(StudyError, match=r"no \[laws\.fixed-pid\] table"):
        law_for(dataclasses.replace(study, laws=laws), "fixed-pid")


def test_fixed_law_is_the_variable_law_with_a_unit_schedule(simulator):
    """K(V) = Ka (V - Kb)^2 + Kc is 1 at every airspeed with Ka = 0, Kc = 1: the two laws must
    then fly the same drop, bit for bit (the Python loops), in every case."""
    pid = {"kp": 0.044, "ki": 0.009, "kd": 0.02}
    fixed = PitchGains.of("fixed-pid", pid)
    variable = PitchGains.of("variable-pid", pid | {"ka": 0.0, "kb": 31.0, "kc": 1.0})
    for factor in (0.0, 0.2, -0.2):
        a = simulator.run(fixed, DropSetup(factor=factor), record=True)
        b = simulator.run(variable, DropSetup(factor=factor), record=True)
        assert a.summary() == b.summary()
        assert a.timeseries.equals(b.timeseries)
    assert a.success


def test_the_schedule_changes_the_drop(simulator, default_gains):
    """The shipped variable-PID gains flown without their schedule (K ≡ 1) fly another drop."""
    g = default_gains
    fixed = PitchGains.of("fixed-pid", {k: g[k] for k in ("kp", "ki", "kd")})
    a, b = simulator.run(fixed, DropSetup()), simulator.run(default_gains, DropSetup())
    assert a.metrics.az_max_mps2 != b.metrics.az_max_mps2


@pytest.mark.parametrize("variant", ["paper", "robust"])
@pytest.mark.parametrize("law", ["variable-pid", "fixed-pid", "protected-pid", "indi"])
def test_the_laws_shipped_gains_hold_their_law_within_their_study_and_one_budget(law, variant):
    """data/gains/<law>.json and <law>-robust.json: the law's genes, inside the bounds of the
    study they were tuned on, made by `tune --robust` on that study with one budget: the
    paper's scale, the study's own [ga] population and generations (§3.1: 40 x 90)."""
    import json

    from harness.flight.laws import check_gains, load_gains

    path = data_dir() / "gains" / (f"{law}.json" if variant == "paper" else f"{law}-robust.json")
    study = load_study(data_dir() / "studies" / f"{variant}.toml")
    gains = load_gains(path, law)
    check_gains(study, gains)
    source = json.loads(path.read_text(encoding="utf-8"))["source"]
    assert source.startswith(f"pullup-jsb tune --study data/studies/{variant}.toml ")
    budget = f"--pop {study.ga.population} --gens {study.ga.generations} "
    assert "--robust" in source and budget in source and budget == "--pop 40 --gens 90 "


def test_airspeed_gains_follow_each_laws_own_schedule(study):
    """Eq. 11 by hand: K = Ka (V - Kb)^2 + Kc with V clamped to [22, 60] m/s (the study's
    [laws.variable-pid]); the fixed PID applies K = 1 at every speed; INDI's gains depend on
    no airspeed (its effectiveness does), so it offers none."""
    pid = {"kp": 0.05, "ki": 0.002, "kd": 0.01}
    variable = PitchGains.of("variable-pid", pid | {"ka": 0.01, "kb": 35.0, "kc": 1.5})
    for ias, v in ((15.0, 22.0), (30.0, 30.0), (80.0, 60.0)):
        k = 0.01 * (v - 35.0) ** 2 + 1.5
        got = LAWS["variable-pid"].airspeed_gains(variable, study, ias)
        assert got["Kp·k (deg elevator per deg)"] == pytest.approx(0.05 * k)
        assert got["Kd·k (deg elevator per deg/s)"] == pytest.approx(0.01 * k)
    fixed = PitchGains.of("fixed-pid", pid)
    assert (
        LAWS["fixed-pid"].airspeed_gains(fixed, study, 40.0)["Ki·k (deg elevator per deg s)"]
        == 0.002
    )
    indi = PitchGains.of("indi", {"k_theta": 4.0, "k_q": 20.0, "q_max": 20.0})
    assert LAWS["indi"].airspeed_gains(indi, study, 40.0) == {}
