"""The command line answers at once: `--help` loads none of the library, and `run-drop --json
--no-plot` flies and writes its files without pandas or matplotlib. Behaviour, not timing: each
case runs in a fresh interpreter and reports which modules it loaded."""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
import typer

REPO = Path(__file__).resolve().parents[2]
HEAVY = ("matplotlib", "pandas", "jsbsim", "lxml", "numpy", "scipy", "pydantic")
RENDER = ("rich",)  # imported by the functions that print through it, on first use
# What `pullup-jsb --help` may load of ours: the command modules, their shared options and the
# two small modules whose names they offer as choices and defaults.
HELP_MODULES = {
    "harness",
    "harness.common",
    "harness.common.errors",
    "harness.common.limits",
    "harness.common.paths",
    "harness.config",
    "harness.config.noise_mode",
    "harness.studies",
}  # fmt: skip  (the study registry: names and help texts)
HELP_CODE = (
    "from typer.testing import CliRunner\nfrom harness.cli import app\n"
    "r = CliRunner().invoke(app, {args!r})\nassert r.exit_code == 0, r.output\n"
    "for name in {names!r}:\n    assert name in r.output, name"
)
COMMANDS = ("run-drop", "tune", "monte-carlo", "replay", "aircraft", "export-fcs", "study", "view")


def _loaded_after(code: str, cwd: Path = REPO) -> set[str]:
    """The modules a fresh interpreter has loaded after running `code`."""
    probe = f"{code}\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))"
    out = subprocess.run(
        [sys.executable, "-c", probe], cwd=cwd, capture_output=True, text=True, check=True
    )
    return set(json.loads(out.stdout.strip().splitlines()[-1]))


def _present(loaded: set[str], names: tuple[str, ...]) -> set[str]:
    return {n for n in names if n in loaded}


def _ours(loaded: set[str]) -> set[str]:
    """The harness modules loaded, the command modules aside."""
    return {m for m in loaded if m.split(".")[0] == "harness" and not m.startswith("harness.cli")}


def test_importing_the_cli_loads_neither_library_nor_renderers() -> None:
    """`import harness.cli` loads no plotting or numeric module, not rich (the consoles,
    tables and progress bars are made on first use), and none of the library beyond the names
    the options offer."""
    loaded = _loaded_after("import harness.cli")
    assert _present(loaded, HEAVY + RENDER) == set()
    assert _ours(loaded) == HELP_MODULES


@pytest.mark.parametrize(
    ("args", "names"),
    [(["--help"], COMMANDS), (["run-drop", "--help"], ("--mc-noise", "--no-plot", "--json"))],
)
def test_help_loads_none_of_the_library(args: list[str], names: tuple[str, ...]) -> None:
    """`pullup-jsb --help` lists every command, `run-drop --help` its options, and neither
    loads the simulation, pandas or matplotlib (only typer's own help page: rich)."""
    loaded = _loaded_after(HELP_CODE.format(args=args, names=names))
    assert _present(loaded, ("matplotlib", "pandas", "jsbsim", "lxml", "numpy", "scipy")) == set()
    assert _ours(loaded) == HELP_MODULES


def _commands(group: typer.Typer) -> Iterator[Callable[..., object]]:
    """Every command function registered on `group` and on the groups added to it."""
    yield from (info.callback for info in group.registered_commands if info.callback)
    for sub in group.registered_groups:
        if sub.typer_instance is not None:
            yield from _commands(sub.typer_instance)


def test_command_signatures_are_evaluated_once_at_import() -> None:
    """No command parameter is annotated by a string (what `from __future__ import
    annotations` makes of them all), which typer would compile and evaluate again on every
    invocation, `--help` included."""
    from harness.cli import app

    commands = list(_commands(app))
    assert len(commands) >= len(COMMANDS)
    strings = {
        f"{f.__module__}.{f.__name__}({name})"
        for f in commands
        for name, annotation in f.__annotations__.items()
        if isinstance(annotation, str)
    }
    assert strings == set()


def test_the_probe_sees_the_heavy_imports(tmp_path: Path) -> None:
    """The probe is not blind: `run-drop` with its figure loads matplotlib and pandas (the
    figure draws the time series' DataFrame)."""
    loaded = _loaded_after(_cli_drop(tmp_path, []))
    assert _present(loaded, ("matplotlib", "pandas", "jsbsim")) == {
        "matplotlib", "pandas", "jsbsim",
    }  # fmt: skip
    assert (tmp_path / "drop.png").stat().st_size > 10_000


def _cli_drop(out: Path, options: list[str]) -> str:
    """Code running `pullup-jsb run-drop --json OPTIONS --out OUT` in-process, its stdout saved
    as OUT.json (exit 0 or 1: the drop ran, whatever its verdict)."""
    args = ["run-drop", "--json", *options, "--out", str(out)]
    return (
        "from typer.testing import CliRunner\nfrom harness.cli import app\n"
        f"r = CliRunner().invoke(app, {args!r})\nassert r.exit_code in (0, 1), r.output\n"
        f"open({str(out) + '.json'!r}, 'w').write(r.stdout)"
    )


@pytest.mark.parametrize("options", [[], ["--mc-seed", "3", "--mc-index", "5"]])
def test_run_drop_no_plot_loads_neither_pandas_nor_matplotlib(
    tmp_path: Path, options: list[str]
) -> None:
    """`run-drop --json --no-plot` (also re-flying a Monte Carlo sample) writes the time series,
    its sidecar and the summary (the object it prints) but no figure, flying JSBSim without
    loading pandas, matplotlib, lxml, scipy, pydantic or rich (its lines to stderr are plain
    text)."""
    out = tmp_path / "drop"
    loaded = _loaded_after(_cli_drop(out, ["--no-plot", *options]))
    assert _present(loaded, HEAVY + RENDER) == {"jsbsim", "numpy"}
    assert sorted(p.name for p in out.iterdir()) == [
        ".pullup-jsb.json", "study.resolved.toml", "summary.json", "timeseries.csv",
        "timeseries.meta.json",
    ]  # fmt: skip
    assert (out / "timeseries.csv").stat().st_size > 10_000
    summary = json.loads((out / "summary.json").read_text())
    printed = json.loads(Path(f"{out}.json").read_text())
    assert {k: summary[k] for k in printed} == printed


def test_the_drop_library_path_loads_only_jsbsim_and_numpy(tmp_path: Path) -> None:
    """The library side of `run-drop --no-plot` (load, fly, write) loads JSBSim and the numpy
    it needs, and nothing else heavy."""
    code = (
        "from pathlib import Path\n"
        "from harness.runs.drop import DropJob, run_drop_job, write_drop_outputs\n"
        f"write_drop_outputs(run_drop_job(DropJob()), Path({str(tmp_path)!r}), 'drop', plot=False)"
    )
    loaded = _loaded_after(code)
    assert _present(loaded, HEAVY) == {"jsbsim", "numpy"}
    assert (tmp_path / "timeseries.csv").exists()
