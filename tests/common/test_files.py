"""Output folders (harness/common/files.py): checked writable before the work, written whole or
not at all, an earlier run replaced only when asked; user JSON without duplicate keys; float
CSVs and mixed CSV rows written without pandas as pandas writes them."""

from __future__ import annotations

import json
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from harness.common.errors import UserError
from harness.common.files import (
    MARKER,
    OutputError,
    check_writable,
    claim_output,
    csv_lines,
    marked_command,
    parse_json,
    staged_output,
    write_csv_atomic,
    write_rows_csv_atomic,
)


def test_a_staged_folder_appears_whole_at_the_end(tmp_path: Path) -> None:
    out = tmp_path / "run"
    with staged_output(out, "run-drop") as stage:
        (stage.path / "a.csv").write_text("1\n")
        assert not out.exists()  # nothing at OUT while the work runs
        written = stage.final([stage.path / "a.csv"])
    assert written == [out / "a.csv"] and (out / "a.csv").read_text() == "1\n"
    assert marked_command(out) == "run-drop"
    assert [p.name for p in tmp_path.iterdir()] == ["run"]  # no temporary folder left


@pytest.mark.parametrize("failure", [RuntimeError, KeyboardInterrupt])
def test_a_failed_or_interrupted_run_leaves_the_earlier_one(tmp_path: Path, failure) -> None:
    out = tmp_path / "run"
    with staged_output(out, "replay") as stage:
        (stage.path / "old.csv").write_text("old\n")
    with pytest.raises(failure), staged_output(out, "replay", force=True) as stage:
        (stage.path / "new.csv").write_text("new\n")
        raise failure()
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "old.csv"]
    assert [p.name for p in tmp_path.iterdir()] == ["run"]


def test_force_replaces_the_whole_earlier_run(tmp_path: Path) -> None:
    out = tmp_path / "run"
    with staged_output(out, "export-fcs") as stage:
        (stage.path / "stale.csv").write_text("stale\n")
    with (
        pytest.raises(OutputError, match="already holds a run of export-fcs; pass --force"),
        staged_output(out, "export-fcs"),
    ):
        pass
    with staged_output(out, "export-fcs", force=True) as stage:
        (stage.path / "fresh.csv").write_text("fresh\n")
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "fresh.csv"]  # no stale file


def test_foreign_or_other_commands_folders_are_never_replaced(tmp_path: Path) -> None:
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "thesis.tex").write_text("years of work")
    with (
        pytest.raises(OutputError, match="holds no pullup-jsb run"),
        staged_output(mine, "run-drop", force=True),
    ):
        pass
    mc = tmp_path / "mc"
    claim_output(mc, "monte-carlo")
    with pytest.raises(OutputError, match="holds a run of monte-carlo"):
        claim_output(mc, "tune", force=True)
    assert (mine / "thesis.tex").read_text() == "years of work"


def test_an_empty_existing_folder_is_used(tmp_path: Path) -> None:
    out = tmp_path / "empty"
    out.mkdir()
    with staged_output(out, "run-drop") as stage:
        (stage.path / "x").write_text("x")
    assert (out / "x").exists()


def test_claim_with_force_empties_an_earlier_run_of_the_command(tmp_path: Path) -> None:
    out = claim_output(tmp_path / "t", "tune")
    (out / "checkpoint.json").write_text("{}")
    with pytest.raises(OutputError, match="--force to replace it, --resume"):
        claim_output(out, "tune", also=", --resume to continue it")
    claim_output(out, "tune", force=True)
    assert [p.name for p in out.iterdir()] == [MARKER]


def _read_only_folder(tmp_path: Path) -> tuple[Path, object]:
    """A folder no file can be written into: a read-only bind mount as root (root ignores
    permission bits), a chmod 555 folder otherwise; skipped when neither can be made."""
    folder = tmp_path / "ro"
    folder.mkdir()
    if os.geteuid() != 0:
        folder.chmod(0o555)
        return folder, lambda: folder.chmod(0o755)
    done = subprocess.run(["mount", "--bind", "-o", "ro", str(folder), str(folder)],
                          capture_output=True)  # fmt: skip
    if done.returncode != 0:
        pytest.skip("root without the right to mount: no folder is read-only to this process")
    return folder, lambda: subprocess.run(["umount", str(folder)], check=True)


def test_a_read_only_out_is_said_before_the_work(tmp_path: Path) -> None:
    folder, undo = _read_only_folder(tmp_path)
    try:
        with pytest.raises(OutputError, match="cannot write into"):
            check_writable(folder)
        worked = []
        with (
            pytest.raises(OutputError, match="cannot write into"),
            staged_output(folder, "monte-carlo"),
        ):
            worked.append(True)
        assert not worked
    finally:
        undo()


def test_user_json_refuses_a_duplicate_key() -> None:
    assert parse_json('{"a": 1, "b": {"a": 2}}', "x", UserError) == {"a": 1, "b": {"a": 2}}
    with pytest.raises(UserError, match="has the key 'kp' twice"):
        parse_json('{"kp": 1, "kp": 2}', "gains file g.json", UserError)
    with pytest.raises(UserError, match="not valid JSON"):
        parse_json("{", "x", UserError)


def test_the_marker_is_plain_json(tmp_path: Path) -> None:
    claim_output(tmp_path / "o", "tune")
    assert json.loads((tmp_path / "o" / MARKER).read_text()) == {"command": "tune"}


# Values whose text is easy to get wrong: NaN (an empty field), ±inf, −0, subnormal and huge
# magnitudes, exponent thresholds of %g, integers stored as floats, rounding at the 6th digit.
AWKWARD = [
    math.nan, math.inf, -math.inf, -0.0, 0.0, 5e-324, 1e-300, 1.7976931348623157e308,
    1e-5, 1e-4, 0.0001234565, 123456.5, 999999.5, 1e6, 1e16, 3.0, -2.0, 0.1, 1 / 3,
]  # fmt: skip


@pytest.mark.parametrize("float_format", ["%.6g", "%.9g", "%.3f"])
def test_rows_csv_is_pandas_to_csv_byte_for_byte(tmp_path: Path, float_format: str) -> None:
    """`write_rows_csv_atomic` against pandas' own `to_csv` (through `write_csv_atomic`) as the
    reference, on awkward values and on random ones of every magnitude."""
    rng = np.random.default_rng(7)
    noise = rng.standard_normal((50, 3)) * 10.0 ** rng.integers(-12, 12, (50, 3))
    rows = [[a, -a, a * 1e3] for a in AWKWARD] + noise.tolist()
    header = ["t_s", "alt_m", "q_dps"]
    write_rows_csv_atomic(tmp_path / "rows.csv", header, rows, float_format)
    reference = pd.DataFrame(np.asarray(rows), columns=header)
    write_csv_atomic(tmp_path / "pandas.csv", reference, float_format=float_format)
    assert (tmp_path / "rows.csv").read_bytes() == (tmp_path / "pandas.csv").read_bytes()
    assert b",," in (tmp_path / "rows.csv").read_bytes()  # the NaN row is in the comparison


def test_a_one_column_rows_csv_quotes_an_empty_field_as_pandas_does(tmp_path: Path) -> None:
    """csv writes a row of one empty field as `""` (else it would read back as no row)."""
    rows = [[1.5], [math.nan], [-math.inf]]
    write_rows_csv_atomic(tmp_path / "rows.csv", ["x"], rows)
    write_csv_atomic(tmp_path / "pandas.csv", pd.DataFrame(rows, columns=["x"]))
    assert (tmp_path / "rows.csv").read_bytes() == (tmp_path / "pandas.csv").read_bytes()
    assert b'""' in (tmp_path / "rows.csv").read_bytes()


def test_mixed_csv_lines_are_pandas_to_csv_byte_for_byte() -> None:
    """`csv_lines` against pandas' `to_csv` with no float format (as the tune job's history.csv
    was written): ints, strings that need quoting, bools and floats of every magnitude."""
    rng = np.random.default_rng(11)
    floats = rng.standard_normal(40) * 10.0 ** rng.integers(-20, 20, 40)
    values = [*AWKWARD, *floats.tolist()]
    words = ["normal", "a,b", 'say "hi"', "", "0011"]
    rows = [[i, words[i % len(words)], value, -value, i % 2 == 0] for i, value in enumerate(values)]
    frame = pd.DataFrame(rows, columns=["i", "word", "x", "y", "flag"])
    reference = frame.to_csv(index=False, header=False, lineterminator="\n").splitlines()
    assert csv_lines(rows) == reference
    assert any(line.startswith("0,normal,,") for line in reference)  # NaN is an empty field
    assert any('"a,b"' in line for line in reference)  # quoting is in the comparison


def test_a_killed_writers_partial_folder_is_swept_by_the_next_run(tmp_path):
    """A SIGKILLed command leaves `.OUT.PID.*.partial`: the next run removes it when that
    process is gone, and keeps one whose process still runs (a run beside it)."""
    import os
    import subprocess
    import sys

    from harness.common.files import staged_output

    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()  # its pid is free now
    stale = tmp_path / f".out.{gone.pid}.abc.partial"
    live = tmp_path / f".out.{os.getpid()}.def.partial"
    for folder in (stale, live):
        folder.mkdir()
    with staged_output(tmp_path / "out", "run-drop") as stage:
        (stage.path / "x.txt").write_text("x")
    assert not stale.exists() and live.is_dir()
    assert (tmp_path / "out" / "x.txt").read_text() == "x"
