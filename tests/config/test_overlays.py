"""Study files as overlays (`extends`), the resolved study and its digest, the aircraft named by
folder or by shipped name, and a physical range on every numeric study key."""

from __future__ import annotations

import dataclasses
import re
import shutil
import typing
from pathlib import Path

import pytest

from harness.common.paths import aircraft_dir, default_study_path
from harness.config.study import (
    RESOLVED_STUDY,
    Study,
    StudyError,
    load_study,
    record_study,
    resolved_toml,
    study_digest,
)
from harness.flight.laws import LAWS

STUDIES = default_study_path().parent


def _write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path


def test_an_overlay_changes_only_what_it_says(tmp_path):
    """A two-key overlay of the paper's study beside a copy of it: those two keys differ, a
    table merges key by key (the rest of [stages] stays), every other value is the paper's."""
    shutil.copy(default_study_path(), tmp_path / "paper.toml")
    path = _write(tmp_path / "o.toml", 'extends = "paper.toml"\n[stages]\nprep_q_cmd_dps = 12.0\n'
                  "[laws.variable-pid]\nkp = [0.1, 2.0]\n")  # fmt: skip
    paper, over = load_study(None), load_study(path)
    assert over.stages == dataclasses.replace(paper.stages, prep_q_cmd_dps=12.0)
    assert over.laws["variable-pid"] == {**paper.laws["variable-pid"], "kp": [0.1, 2.0]}
    assert over.laws["fixed-pid"] == paper.laws["fixed-pid"]
    assert dataclasses.replace(over, stages=paper.stages, laws=paper.laws, source="") == (
        dataclasses.replace(paper, source="")
    )


def test_an_overlay_anywhere_extends_the_shipped_study_by_its_file_name(tmp_path):
    path = _write(tmp_path / "deep" / "o.toml", 'extends = "paper.toml"\n[pitch_command]\n'
                  "period_s = 5.0\n")  # fmt: skip
    assert load_study(path).pitch_command.period_s == 5.0


@pytest.mark.parametrize("name", ["robust", "wingtail_uav", "wingtail_uav_gated"])
def test_the_shipped_overlays_are_short_and_resolve(name):
    path = STUDIES / f"{name}.toml"
    assert "extends" in path.read_text() and len(path.read_text().splitlines()) < 20
    assert load_study(path).aircraft.folder.is_dir()


def test_the_same_resolved_content_has_the_same_digest(tmp_path):
    """A full copy, an overlay that changes nothing and the recorded resolved study give one
    digest; one changed value gives another."""
    shutil.copy(default_study_path(), tmp_path / "copy.toml")
    empty = _write(tmp_path / "empty.toml", f'extends = "{default_study_path()}"\n')
    paper = load_study(None)
    recorded = record_study(tmp_path / "run", paper)
    assert recorded.name == RESOLVED_STUDY
    digests = {study_digest(load_study(p)) for p in (tmp_path / "copy.toml", empty, recorded)}
    assert digests == {study_digest(paper)}
    assert study_digest(paper) in recorded.read_text().splitlines()[1]
    changed = _write(tmp_path / "c.toml", 'extends = "copy.toml"\n[release]\naltitude_m = 600.0\n')
    assert study_digest(load_study(changed)) != study_digest(paper)


def test_the_resolved_study_round_trips_every_value(tmp_path):
    """resolved_toml then load gives back the same dataclasses (floats in round-trip text)."""
    for name in ("paper", "robust", "wingtail_uav_gated"):
        study = load_study(STUDIES / f"{name}.toml")
        back = load_study(_write(tmp_path / f"{name}.toml", resolved_toml(study)))
        assert dataclasses.replace(back, source="") == dataclasses.replace(study, source="")
        assert "extends" not in resolved_toml(study)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('extends = "nowhere.toml"\n', "nowhere.toml does not exist"),
        ("extends = 3\n", "extends must be the path of a study file"),
        ('extends = "self.toml"\n', "more than 16 files deep"),
    ],
)
def test_a_bad_extends_is_one_sentence(tmp_path, text, message):
    with pytest.raises(StudyError, match=message) as info:
        load_study(_write(tmp_path / "self.toml", text))
    assert "\n" not in str(info.value)


def _aircraft_copy(tmp_path: Path) -> Path:
    folder = tmp_path / "fleet" / "my_uav"
    shutil.copytree(aircraft_dir("tandem_uav"), folder)
    (folder / "tandem_uav.xml").rename(folder / "my_uav.xml")
    return folder


def test_an_aircraft_folder_is_relative_to_the_study_file_that_names_it(tmp_path):
    folder = _aircraft_copy(tmp_path)
    base = _write(tmp_path / "base" / "b.toml",
                  'extends = "paper.toml"\n[aircraft]\nname = "../fleet/my_uav"\n')  # fmt: skip
    over = _write(tmp_path / "elsewhere" / "o.toml", f'extends = "{base}"\n')
    for path in (base, over):
        study = load_study(path)
        assert study.aircraft.folder == folder
        assert study.aircraft.name == str(folder)  # resolved: absolute
    assert load_study(None, aircraft=folder).aircraft.folder == folder
    assert load_study(None, aircraft="wingtail_uav").aircraft.folder == aircraft_dir("wingtail_uav")


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("./nothing", "is not an aircraft folder"),
        ("my_uav", "neither a shipped aircraft (tandem_uav, wingtail_uav) nor a folder path"),
    ],
)
def test_an_unknown_aircraft_is_one_sentence(tmp_path, name, message):
    _aircraft_copy(tmp_path)
    path = _write(
        tmp_path / "fleet" / "s.toml", f'extends = "paper.toml"\n[aircraft]\nname = "{name}"\n'
    )
    with pytest.raises(StudyError, match=re.escape(message)):
        load_study(path)


def _numeric_fields(cls: type, where: str = ""):
    """(key, field, hint) of every numeric field of a study dataclass and its tables."""
    hints = typing.get_type_hints(cls)
    for fld in dataclasses.fields(cls):
        hint, key = hints[fld.name], f"{where}{fld.name}"
        if dataclasses.is_dataclass(hint):
            yield from _numeric_fields(hint, f"{key}.")
            continue
        args = typing.get_args(hint)
        leaf = args[-1] if typing.get_origin(hint) is dict else hint
        leaf = typing.get_args(leaf)[0] if typing.get_origin(leaf) is tuple else leaf
        if leaf in (int, float):
            yield key, fld


def test_every_numeric_study_key_has_a_finite_range():
    """The study's and every law's numeric keys: a [lo, hi] of finite numbers (a time step,
    a duration, a limit, a count can neither hang nor run away a command)."""
    sections = [(Study, "")] + [(law.Section, f"laws.{law.name}.") for law in LAWS.values()]
    keys = [item for cls, where in sections for item in _numeric_fields(cls, where)]
    assert len(keys) > 75  # every number of paper.toml
    for key, fld in keys:
        lo, hi, _ = fld.metadata.get("range", (None, None, False))
        assert lo is not None and hi is not None and lo < hi, key


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("dt_s = 0.005", "dt_s = 1e-9", "simulation.dt_s = 1e-09 must be >= 0.0005 (its range: "
         "[0.0005, 0.05])"),
        ("time_limit_s = 40.0", "time_limit_s = 1e9", "simulation.time_limit_s = 1000000000.0 "
         "must be <= 600.0"),
        ("plus = 0.2", "plus = 1.5", "perturbation.cases.plus = 1.5 must be <= 0.999"),
        ("C = [1000.0, 100.0, 10.0, 10.0, 10.0]", "C = [1000.0, -1.0, 10.0, 10.0, 10.0]",
         "objectives.priorities.C[1] = -1.0 must be >= 0.0"),
        ("hd_max_m = 200.0", "hd_max_m = 1e12", "success.hd_max_m = 1000000000000.0 must be <= "
         "20000.0"),
        ("wind_mps = [0.0, 10.0]", "wind_mps = [0.0, 1000.0]", "monte_carlo.wind_mps[1] = "
         "1000.0 must be <= 100.0"),
    ],
)  # fmt: skip
def test_a_value_out_of_its_range_names_the_key_and_range(tmp_path, old, new, message):
    text = default_study_path().read_text()
    assert old in text
    path = _write(tmp_path / "s.toml", text.replace(old, new, 1))
    with pytest.raises(StudyError, match=re.escape(message)) as info:
        load_study(path)
    assert "\n" not in str(info.value)
