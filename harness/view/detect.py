"""Which run a folder holds, recognised by the files its command writes."""

from __future__ import annotations

from pathlib import Path

from harness.common.errors import UserError


class ViewError(UserError):
    """A folder or file `view` cannot show; the message names the problem."""


#: (kind, files it must hold), tried in order: a Monte Carlo folder also holds a summary.json,
#: so it is tried before the drop; a sensitivity folder holds samples.csv and summary.json too.
KINDS = (
    ("study", ("REPORT.md", "runs")),
    ("sensitivity", ("indices.csv", "samples.csv")),
    ("tune", ("history.csv",)),
    ("monte-carlo", ("samples.csv", "summary.json")),
    ("calibration", ("calibration.json", "fit.csv")),
    ("replay", ("comparison.csv", "fit.csv")),
    ("drop", ("timeseries.csv", "summary.json")),
)

EXPECTED = (
    "a drop (timeseries.csv, summary.json), a tune (history.csv), a Monte Carlo (samples.csv, "
    "summary.json), a replay (comparison.csv, fit.csv), a sensitivity analysis (indices.csv, "
    "samples.csv) or a study (REPORT.md, runs/)"
)


def detect_kind(folder: Path) -> str:
    """The kind of run in `folder`: 'drop', 'tune', 'monte-carlo', 'calibration', 'replay',
    'sensitivity' or 'study'."""
    folder = Path(folder)
    if not folder.exists():
        raise ViewError(f"{folder} does not exist")
    if not folder.is_dir():
        raise ViewError(f"{folder} is not a folder: view takes a run folder, {EXPECTED}")
    if not any(folder.iterdir()):
        raise ViewError(f"{folder} is empty: it holds no run")
    for kind, names in KINDS:
        if all((folder / name).exists() for name in names):
            return kind
    raise ViewError(f"{folder} holds no run that view knows: {EXPECTED}")
