"""One test per class of bad input a new user met (besides the cases of test_bad_inputs.py):
each is exit 2 with one short sentence and no traceback, leaves nothing behind (no output
folder, no empty parent, no hidden partial folder), or — a replay whose simulation diverged —
exit 1 with its reason; never a success. The kills and SIGTERM are in test_signals.py."""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from harness.cli import app
from harness.common.paths import data_dir
from tests.cli.test_bad_inputs import assert_one_sentence

runner = CliRunner()
SAMPLE_LOG = data_dir() / "logs" / "sample_drop.csv"
FLYING_WING = (data_dir() / "geometry" / "flying_wing.toml").read_text(encoding="utf-8")
HAS_AEROGEN = all(importlib.util.find_spec(m) for m in ("aerosandbox", "optvl", "pythrust"))


def refused(args: list[str], tmp_path: Path) -> str:
    """Run `args` in `tmp_path` (paths relative to it); assert exit 2, one sentence, and that
    the command left no new file or folder there; return the sentence."""
    before = set(tmp_path.rglob("*"))
    message = assert_one_sentence(runner.invoke(app, args))
    assert set(tmp_path.rglob("*")) == before, sorted(set(tmp_path.rglob("*")) - before)
    assert len(message) < 400, message
    return message


def log_copy(tmp_path: Path, name: str, edit) -> Path:
    """The sample log with its rows changed by `edit(header, rows) -> rows`, and its sidecar."""
    lines = SAMPLE_LOG.read_text(encoding="utf-8").splitlines()
    header = lines[0].split(",")
    path = tmp_path / name
    path.write_text("\n".join([lines[0], *edit(header, lines[1:])]) + "\n", encoding="utf-8")
    shutil.copy(SAMPLE_LOG.with_suffix(".meta.json"), path.with_suffix(".meta.json"))
    return path


def _cell(header: list[str], rows: list[str], row: int, column: str, value: str) -> list[str]:
    cells = rows[row].split(",")
    cells[header.index(column)] = value
    return [*rows[:row], ",".join(cells), *rows[row + 1 :]]


def test_replay_of_a_csv_with_text_in_a_number_column(tmp_path: Path) -> None:
    log = log_copy(tmp_path, "text.csv", lambda h, r: _cell(h, r, 50, "alt_m", "abc"))
    message = refused(["replay", str(log), "--out", str(tmp_path / "r")], tmp_path)
    assert "column 'alt_m' holds 'abc' at row 51, which is not a number" in message


def test_replay_of_a_csv_with_a_ragged_row(tmp_path: Path) -> None:
    log = log_copy(tmp_path, "ragged.csv", lambda h, r: [*r[:50], r[50] + ",1,2", *r[51:]])
    message = refused(["replay", str(log), "--out", str(tmp_path / "r")], tmp_path)
    assert "ragged.csv is empty or corrupt" in message and "line 52" in message


def test_replay_of_a_log_with_an_absurd_value(tmp_path: Path) -> None:
    """An altitude of 1e300 m: a damaged log (the simulation started from it diverged at
    0.01 s and the replay ended with exit 0)."""
    log = log_copy(tmp_path, "huge.csv", lambda h, r: _cell(h, r, 0, "alt_m", "1e300"))
    message = refused(["replay", str(log), "--out", str(tmp_path / "r")], tmp_path)
    assert "'alt_m' holds 1e+300 at row 1" in message and "damaged" in message


def test_a_replay_whose_simulation_diverges_is_a_failure_with_its_reason(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from harness.runs import replay as replay_module

    real = replay_module.replay

    def diverging(*args, **kwargs):
        rp = real(*args, **kwargs)
        result = dataclasses.replace(rp.result, success=False, reason="diverged: at t = 0.01 s")
        return dataclasses.replace(rp, result=result)

    monkeypatch.setattr(replay_module, "replay", diverging)
    result = runner.invoke(app, ["replay", str(SAMPLE_LOG), "--out", str(tmp_path / "r")])
    assert result.exit_code == 1, result.output
    assert result.stderr.strip().endswith("the simulation diverged: at t = 0.01 s")


@pytest.mark.parametrize("command", ["tune", "run-drop", "replay"])
def test_an_output_name_longer_than_the_file_system_allows(tmp_path: Path, command: str) -> None:
    args = {"tune": ["tune", "--pop", "8", "--gens", "1"], "run-drop": ["run-drop"],
            "replay": ["replay", str(SAMPLE_LOG)]}[command]  # fmt: skip
    message = refused([*args, "--out", str(tmp_path / ("x" * 300))], tmp_path)
    assert "is too long" in message and "(300 characters)" in message


def test_a_long_value_is_cut_in_the_sentence(tmp_path: Path) -> None:
    message = refused(["run-drop", "--case", "y" * 10_000, "--out", str(tmp_path / "d")], tmp_path)
    assert "unknown case" in message and "characters)" in message and "y" * 200 not in message


def test_a_refused_run_leaves_no_empty_parent_folder(tmp_path: Path) -> None:
    gains = tmp_path / "far.json"
    gains.write_text(json.dumps({"kp": 9, "ki": 0.001, "kd": 0.01, "ka": 0, "kb": 30, "kc": 1}))
    out = tmp_path / "new" / "deeper" / "drop"
    assert "outside its bounds" in refused(["run-drop", "--gains", str(gains), "--out", str(out)],
                                           tmp_path)  # fmt: skip


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["tune", "--workers", "100000"], "--workers must lie in [1, 256], not 100000"),
        (["monte-carlo", "-n", "4", "--workers", "100000"], "--workers must lie in [1, 256]"),
        (["monte-carlo", "-n", str(10**12)], "runs must lie in [1, 100000], not 1000000000000"),
    ],
)
def test_worker_and_run_counts_are_bounded(tmp_path: Path, args: list[str], fragment: str) -> None:
    assert fragment in refused([*args, "--out", str(tmp_path / "o")], tmp_path)


# -- view of files that are not a valid run ------------------------------------------------------


def damaged_copy(source: Path, tmp_path: Path, file: str, change) -> Path:
    folder = tmp_path / source.name
    shutil.copytree(source, folder)
    path = folder / file
    path.write_text(change(path.read_text(encoding="utf-8")), encoding="utf-8")
    return folder


def _cut(text: str) -> str:
    return text[: len(text) * 2 // 3]  # the last line cut short, as a killed writer leaves it


def _text_in(column: str):
    """A change putting text into the number column `column` of a CSV's second row."""

    def change(text: str) -> str:
        lines = text.splitlines(keepends=True)
        cells = lines[2].split(",")
        cells[lines[0].rstrip().split(",").index(column)] = "abc"
        return "".join([*lines[:2], ",".join(cells), *lines[3:]])

    return change


@pytest.mark.parametrize(
    ("kind", "file", "change", "fragment"),
    [
        ("drop", "timeseries.csv", _cut, "truncated"),
        ("drop", "timeseries.csv", _text_in("alt_m"), "not a number"),
        ("drop", "summary.json", lambda t: json.dumps({"success": "maybe"}), "summary.json"),
        ("mc", "samples.csv", _cut, "truncated"),
        ("mc", "summary.json", lambda t: "{}", "has no 'runs'"),
        ("tune", "history.csv", _cut, "truncated"),
        ("tune", "history.csv", _text_in("rank"), "not a number"),
        ("replay", "fit.csv", _cut, "truncated"),
        ("replay", "fit.csv", _text_in("rmse"), "not a number"),
    ],
    ids=lambda v: v if isinstance(v, str) else "",
)
def test_view_of_a_damaged_file_is_not_drawn_as_a_run(
    runs, tmp_path: Path, kind: str, file: str, change, fragment: str
) -> None:
    """On tests/conftest.py's run folders of each kind view draws."""
    source = {"drop": runs.drop, "mc": runs.monte_carlo, "tune": runs.tune, "replay": runs.replay}
    folder = damaged_copy(source[kind], tmp_path, file, change)
    message = refused(["view", str(folder), "--out", str(tmp_path / "page.html")], tmp_path)
    assert fragment in message and file in message


# -- aircraft adapt and aircraft new -------------------------------------------------------------


def c172x_copy(tmp_path: Path, change) -> Path:
    import jsbsim

    folder = tmp_path / "src" / "c172x"
    shutil.copytree(Path(jsbsim.get_default_root_dir()) / "aircraft" / "c172x", folder)
    main = folder / "c172x.xml"
    main.write_text(change(main.read_text(encoding="utf-8")), encoding="utf-8")
    return folder


def _declare(doctype: str):
    return lambda text: text.replace("?>", f"?>\n{doctype}", 1)


@pytest.mark.parametrize(
    ("change", "fragment"),
    [
        (_declare("<!DOCTYPE fdm_config [ <!ELEMENT fdm_config ANY> ]>"), "DTDs and entities"),
        (_declare('<!DOCTYPE f [ <!ENTITY x SYSTEM "file:///etc/passwd"> ]>'), "DTDs"),
        (_declare('<!DOCTYPE f [<!ENTITY a "aa"><!ENTITY b "&a;&a;&a;&a;&a;">]>'), "DTDs"),
        (lambda text: text[: len(text) // 2], "cannot be read: no element found"),
        (lambda text: "", "line 1 cannot be read"),
    ],
    ids=["dtd", "external-entity", "entity-bomb", "truncated", "empty"],
)
def test_adapt_of_unsafe_or_broken_xml(tmp_path: Path, change, fragment: str) -> None:
    folder = c172x_copy(tmp_path, change)
    message = refused(["aircraft", "adapt", str(folder), "--out", str(tmp_path / "o")], tmp_path)
    assert message.startswith("error: c172x.xml") and fragment in message


@pytest.mark.skipif(not HAS_AEROGEN, reason="needs the aerogen extra")
@pytest.mark.parametrize(
    ("old", "new", "fragment"),
    [
        ('airfoil = "mh45"', 'airfoil = "zz45"', "'zz45' is not an airfoil AeroSandbox knows"),
        ("span_m = 1.50", "span_m = 200.0", "span_m = 200.0 must lie in (0, 20.0]"),
        ("root_chord_m = 0.320", "root_chord_m = 100000.0", "must lie in (0, 5.0]"),
    ],
    ids=["unknown-airfoil", "200-m-span", "100-km-chord"],
)
def test_aircraft_new_with_an_impossible_geometry(
    tmp_path: Path, old: str, new: str, fragment: str
) -> None:
    geometry = tmp_path / "geo.toml"
    assert old in FLYING_WING
    geometry.write_text(FLYING_WING.replace(old, new, 1), encoding="utf-8")
    out = tmp_path / "made" / "flying_wing"
    message = refused(["aircraft", "new", "--geometry", str(geometry), "--out", str(out)],
                      tmp_path)  # fmt: skip
    assert fragment in message
