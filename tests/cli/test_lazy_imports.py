"""The command line answers at once: importing it loads none of the heavy libraries."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
HEAVY = ("matplotlib", "pandas", "jsbsim", "lxml", "numpy")


def _loaded_after(code: str) -> dict[str, bool]:
    """Which HEAVY modules a fresh interpreter has loaded after running `code`."""
    report = f"print(json.dumps({{m: m in sys.modules for m in {HEAVY!r}}}))"
    probe = f"{code}\nimport json, sys\n{report}"
    out = subprocess.run(
        [sys.executable, "-c", probe], cwd=REPO, capture_output=True, text=True, check=True
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_importing_the_cli_loads_no_heavy_library() -> None:
    """`import harness.cli` (what `pullup-jsb --help` needs) loads no plotting, table or
    simulation library; each command imports its own when it runs."""
    assert _loaded_after("import harness.cli") == {m: False for m in HEAVY}


def test_help_lists_every_command_without_heavy_libraries() -> None:
    """`pullup-jsb --help` renders every command while loading none of them."""
    code = (
        "import contextlib, io\nfrom typer.testing import CliRunner\nfrom harness.cli import app\n"
        "r = CliRunner().invoke(app, ['--help'])\nassert r.exit_code == 0, r.output\n"
        "for name in ('run-drop', 'tune', 'monte-carlo', 'replay', 'aircraft', 'export-fcs', "
        "'study'):\n    assert name in r.output, name"
    )
    assert _loaded_after(code) == {m: False for m in HEAVY}


def test_the_probe_sees_a_heavy_import() -> None:
    """The probe itself is not blind: a module that imports the simulation loads JSBSim."""
    loaded = _loaded_after("import harness.flight.simulation")
    assert loaded["jsbsim"] and loaded["pandas"]


def test_run_drop_no_plot_skips_the_figure_and_matplotlib(tmp_path: Path) -> None:
    """`run-drop --json --no-plot` writes the time series and the summary (the same summary as
    with the figure) but no drop.png, and never loads matplotlib."""
    code = (
        "from typer.testing import CliRunner\nfrom harness.cli import app\n"
        f"args = ['run-drop', '--json', '--no-plot', '--out', {str(tmp_path)!r}]\n"
        "r = CliRunner().invoke(app, args)\nassert r.exit_code == 0, r.output\n"
        f"open({str(tmp_path / 'stdout.json')!r}, 'w').write(r.stdout)"
    )
    loaded = _loaded_after(code)
    assert not loaded["matplotlib"] and loaded["jsbsim"]
    assert not (tmp_path / "drop.png").exists()
    assert (tmp_path / "timeseries.csv").stat().st_size > 10_000
    summary = json.loads((tmp_path / "summary.json").read_text())
    printed = json.loads((tmp_path / "stdout.json").read_text())
    assert summary["success"] is True and summary["hd_max_m"] == printed["hd_max_m"]
