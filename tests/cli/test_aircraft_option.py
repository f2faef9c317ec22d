"""`--aircraft DIR`: an aircraft folder anywhere flies with the study, exactly as the same files
shipped do, and a wrong value is one sentence."""

from __future__ import annotations

import json
import shutil

from typer.testing import CliRunner

from harness.cli import app
from harness.common.paths import aircraft_dir

runner = CliRunner()


def test_a_copy_of_the_shipped_aircraft_anywhere_flies_the_same_drop(tmp_path):
    """The shipped tandem UAV copied to another folder under another name: the same metrics,
    and the run folder's resolved study names the copy by its absolute path."""
    copy = tmp_path / "fleet" / "my_uav"
    shutil.copytree(aircraft_dir("tandem_uav"), copy)
    (copy / "tandem_uav.xml").rename(copy / "my_uav.xml")
    summaries = []
    for name, extra in (("shipped", []), ("copy", ["--aircraft", str(copy)])):
        out = tmp_path / name
        result = runner.invoke(app, ["run-drop", "--json", "--no-plot", "--out", str(out), *extra])
        assert result.exit_code == 0, result.output
        summaries.append(json.loads((out / "summary.json").read_text()))
    inputs = [summary.pop("inputs") for summary in summaries]
    assert summaries[0] == summaries[1]  # the same drop; its inputs name each aircraft
    assert inputs[0]["aircraft"] == "tandem_uav" and inputs[1]["aircraft"] == str(copy)
    resolved = (tmp_path / "copy" / "study.resolved.toml").read_text()
    assert f'[aircraft]\nname = "{copy}"' in resolved


def test_a_wrong_aircraft_option_is_one_sentence(tmp_path):
    result = runner.invoke(app, ["run-drop", "--aircraft", "nope", "--out", str(tmp_path / "o")])
    assert result.exit_code == 2
    assert "--aircraft 'nope' is neither an aircraft folder nor a shipped aircraft" in (
        result.output.replace("\n", " ")
    )
    assert not (tmp_path / "o").exists()
