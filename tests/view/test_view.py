"""`harness.view` without a browser: kinds, what the pages embed, and bad input."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from harness.common.files import OutputError
from harness.view import ViewError, detect_kind, write_view
from harness.view.tune import final_ps_of, read_history
from tests.conftest import REPO

VARIABLE = ("kp", "ki", "kd", "ka", "kb", "kc")


def test_the_tune_page_of_the_fixed_law_shows_its_genes(study, tmp_path):
    """A tune of the fixed-gain law: its records hold its three genes and its name (so the
    saved JSON re-flies with run-drop --gains), its parallel coordinates its genes."""
    from harness.runs.farm import make_farm
    from harness.tuning.job import TuneConfig, TuneJob

    folder = tmp_path / "tune-fixed"
    with make_farm(study, 1) as farm:
        TuneJob(study, TuneConfig("B", "paper", 6, 2, 2, law="fixed-pid"), farm, folder).run()
    out = tmp_path / "tune.html"
    write_view(folder, out)
    data = embedded(out, "view-data")
    assert data["records"]
    for record in data["records"].values():
        gains = json.loads(record["json"])
        assert gains.keys() == {"law", "kp", "ki", "kd"} and gains["law"] == "fixed-pid"
    text = out.read_text(encoding="utf-8")
    assert '"label":"kd"' in text.replace(" ", "") and '"label":"ka"' not in text.replace(" ", "")


def embedded(path, element_id: str) -> dict:
    """The JSON of one <script type="application/json"> element of a page."""
    text = path.read_text(encoding="utf-8")
    found = re.search(rf'<script type="application/json" id="{element_id}">(.*?)</script>', text,
                      flags=re.S)  # fmt: skip
    assert found, element_id
    return json.loads(found.group(1).replace("<\\/", "</"))


def test_each_folder_is_recognised_by_its_files(runs):
    kinds = {
        runs.drop: "drop", runs.tune: "tune", runs.monte_carlo: "monte-carlo",
        runs.replay: "replay", runs.study: "study",
    }  # fmt: skip
    for folder, kind in kinds.items():
        assert detect_kind(folder) == kind


def test_a_page_is_one_self_contained_file(runs, tmp_path):
    out = tmp_path / "drop.html"
    result = write_view(runs.drop, out)
    text = out.read_text(encoding="utf-8")
    assert result.size_bytes == out.stat().st_size
    assert not re.search(r"<script[^>]+src=|<link[^>]+href=\"(?!data:)", text)
    assert "Plotly.newPlot" in text and len(re.findall(r"<script>", text)) == 2  # plotly, wiring
    summary = json.loads((runs.drop / "summary.json").read_text())
    assert f"{summary['hd_max_m']:.2f}" in text  # the metrics table


def test_the_tune_page_flies_each_final_ps_member_to_its_history_objectives(runs, tmp_path):
    """The drop view embeds for a member is that member's nominal drop: the metrics view's own
    flight gives are the objectives the tuning recorded for it (same gains, same study)."""
    out = tmp_path / "tune.html"
    write_view(runs.tune, out)
    data = embedded(out, "view-data")
    ps = final_ps_of(read_history(runs.tune / "history.csv", VARIABLE))
    passing = ps[ps["rp"] < 100]
    assert len(passing) >= 2
    for row in passing.itertuples():
        key = f"{row.generation}-{row.individual}"
        record = data["records"][key]
        assert json.loads(record["json"]) == {"law": "variable-pid"} | {
            g: getattr(row, g) for g in VARIABLE
        }
        assert f"--gains {record['jsonName']}" in record["command"]
        hd = float(re.search(r"H_d ([0-9.]+) m", record["note"]).group(1))
        assert hd == pytest.approx(row.hd_max_m, abs=1e-3)
        series = data["series"][key]
        t = series["t_s"]
        assert np.diff(t).min() >= 0.02 - 1e-9  # at most 50 Hz
        assert 620 - min(series["alt_m"]) == pytest.approx(row.hd_max_m, abs=0.2)
    history = pd.read_csv(runs.tune / "history.csv")
    shown = history[history["rp"] < 100]  # every individual the scatter shows can be selected
    assert {f"{r.generation}-{r.individual}" for r in shown.itertuples()} <= set(data["records"])


def test_the_monte_carlo_page_embeds_each_saved_trajectory(runs, tmp_path):
    out = tmp_path / "mc.html"
    write_view(runs.monte_carlo, out)
    data = embedded(out, "view-data")
    samples = pd.read_csv(runs.monte_carlo / "samples.csv")
    assert set(data["records"]) == {str(i) for i in samples["index"]}
    for row in samples.itertuples():
        series = data["series"][str(row.index)]
        assert max(series["ias_mps"]) == pytest.approx(row.vi_max_mps, abs=0.3)
        assert (
            f"--mc-seed 0 --mc-noise mems --mc-index {row.index}"
            in (data["records"][str(row.index)]["command"])
        )


def test_the_study_index_links_every_sub_run_page(runs, tmp_path):
    study = tmp_path / "study"
    shutil.copytree(runs.study, study)
    result = write_view(study)
    assert result.path == study / "index.html"
    assert {p.kind for p in result.pages} == {"tune", "monte-carlo", "replay"}
    text = result.path.read_text(encoding="utf-8")
    for name in ("tune-B-paper-seed3", "monte-carlo-mems", "replay-closed"):
        assert f'href="runs/{name}/view.html"' in text
        assert (study / "runs" / name / "view.html").is_file()
    assert "replay-open" in text and "is empty" in text  # listed with why it has no page
    assert 'href="REPORT.md"' in text


def test_a_study_folder_holds_plotly_once(runs, tmp_path):
    """The sub-run pages load the one plotly.min.js beside the index (each embedded its own
    4.6 MB: a study's 13 pages were 71 MB); all of it together stays under 15 MB."""
    from plotly.offline import get_plotlyjs

    study = tmp_path / "study"
    shutil.copytree(runs.study, study)
    result = write_view(study)
    plotly = study / "plotly.min.js"
    assert plotly.read_text(encoding="utf-8") == get_plotlyjs()
    for page in result.pages:
        text = page.path.read_text(encoding="utf-8")
        assert '<script src="../../plotly.min.js"></script>' in text
        assert get_plotlyjs()[:2000] not in text
    total = sum(p.stat().st_size for p in (plotly, result.path, *(p.path for p in result.pages)))
    assert total < 15e6, total


# -- bad input: one sentence each -------------------------------------------------------------
def _message(folder, **kwargs) -> str:
    with pytest.raises((ViewError, OutputError)) as caught:
        write_view(folder, **kwargs)
    message = str(caught.value)
    assert "\n" not in message
    return message


def test_a_folder_that_is_no_run_is_refused(tmp_path):
    (tmp_path / "notes.txt").write_text("hello")
    assert "holds no run that view knows" in _message(tmp_path)
    assert "does not exist" in _message(tmp_path / "nothing")
    assert "is not a folder" in _message(tmp_path / "notes.txt")


def test_an_empty_folder_is_refused(tmp_path):
    assert "is empty" in _message(tmp_path)


def test_a_truncated_history_is_refused(runs, tmp_path):
    cut = tmp_path / "cut"
    shutil.copytree(runs.tune, cut)
    history = cut / "history.csv"
    text = history.read_text()
    history.write_text(text[: len(text) - 60])  # the last row cut in its middle
    assert "truncated" in _message(cut)
    lines = text.splitlines(keepends=True)
    history.write_text("".join(lines[:-3]))  # whole rows of the last generation missing
    assert "truncated: generation 2 has 5 rows" in _message(cut)
    history.write_text("")
    assert "is empty" in _message(cut)


def test_an_unwritable_out_is_refused_before_any_work(runs, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert "cannot use" in _message(runs.drop, out=blocker / "page.html")
    assert "is a folder" in _message(runs.drop, out=tmp_path)


def test_a_tune_is_flown_with_its_own_study_only(runs, tmp_path):
    other = tmp_path / "other.toml"
    text = (REPO / "data" / "studies" / "paper.toml").read_text()
    other.write_text(text.replace("altitude_m = 620.0", "altitude_m = 600.0"))
    assert text != other.read_text()
    assert "was tuned with another study" in _message(runs.tune, study=other)


def test_the_command_line_does_not_import_plotly():
    code = "import sys, harness.cli; print('plotly' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO)
    assert out.stdout.strip() == "False", out.stderr


def test_the_tune_page_opens_on_the_member_best_gains_json_holds(runs, tmp_path):
    """The page's first selection is the run's choice (best_gains.json), not the first Ps
    member (which may have failed its drop): here best_gains.json names the last member that
    passed (its source, as tune writes it), and the page opens on it."""
    from harness.view.tune import build

    folder = tmp_path / "tune"
    shutil.copytree(runs.tune, folder)
    history = pd.read_csv(folder / "history.csv")
    last = history[history.generation == history.generation.max()]
    ps = last[last.ps_position >= 0].sort_values("ps_position")
    passed = ps[ps.rp < 100]
    assert len(passed) >= 2 and passed.index[-1] != ps.index[0]
    member = passed.iloc[-1]
    genes = ("kp", "ki", "kd", "ka", "kb", "kc")
    source = f"pullup-jsb tune (generation {member.generation}, individual {member.individual})"
    chosen = {"law": "variable-pid", "source": source} | {g: float(member[g]) for g in genes}
    (folder / "best_gains.json").write_text(json.dumps(chosen))
    initial = build(folder, None).selection.data()["initial"]
    assert initial == f"{int(member.generation)}-{int(member.individual)}"


def test_a_tune_made_with_another_study_is_drawn_with_the_study_its_checkpoint_names(
    runs, tmp_path
):
    """No --study needed: the checkpoint names the study file, whose values match its digest."""
    from harness.config.study import load_study, study_digest
    from harness.view.tune import read_run

    study_file = tmp_path / "robust-copy.toml"
    study_file.write_text((REPO / "data" / "studies" / "robust.toml").read_text())
    folder = tmp_path / "tune"
    shutil.copytree(runs.tune, folder)
    checkpoint = json.loads((folder / "checkpoint.json").read_text())
    checkpoint |= {"study_source": str(study_file), "study_sha256": study_digest(
        load_study(study_file))}  # fmt: skip
    (folder / "checkpoint.json").write_text(json.dumps(checkpoint))
    run = read_run(folder, None)
    assert run.study.source == str(study_file)
    assert run.study_option == f" --study {study_file}"
