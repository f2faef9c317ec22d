"""Every extra a command needs is checked before any work (harness/common/extras.py): with the
extra's module hidden, the command exits 2 at once with one sentence naming the extra and its
`pip install`, and writes nothing (no sub-run flown, no output folder)."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from harness.cli import app
from harness.common import extras
from harness.common.paths import data_dir
from tests.cli.test_bad_inputs import assert_one_sentence
from tests.conftest import REPO

runner = CliRunner()
GEOMETRY = str(data_dir() / "geometry" / "flying_wing.toml")

# (command line, the extra, the module hidden)
CASES = [
    (["study", "priority", "--quick"], "study", "pymoo"),
    (["tune", "--pop", "8", "--gens", "2", "--scheduler", "tcp://127.0.0.1:8786"], "dask",
     "distributed"),
    (["monte-carlo", "-n", "2", "--scheduler", "tcp://127.0.0.1:8786"], "dask", "distributed"),
    (["replay", "@flight.ulg"], "logs", "pyulog"),
    (["replay", "@flight.bin"], "logs", "pymavlink"),
    (["aircraft", "check", "--schema", "@schemas"], "schema", "lxml"),
    (["aircraft", "new", "--geometry", GEOMETRY], "aerogen", "aerosandbox"),
    (["sensitivity", "--method", "sobol"], "sensitivity", "SALib"),
]  # fmt: skip


@pytest.mark.parametrize(("args", "extra", "module"), CASES, ids=[c[2] for c in CASES])
def test_a_missing_extra_is_named_before_any_work(
    args: list[str], extra: str, module: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    (tmp_path / "flight.ulg").write_bytes(b"ULog\x01\x12\x35" + bytes(64))
    (tmp_path / "flight.bin").write_bytes(b"\xa3\x95\x80" + bytes(64))
    (tmp_path / "schemas").mkdir()
    real = extras.find_spec
    monkeypatch.setattr(extras, "find_spec", lambda name: None if name == module else real(name))
    argv = [str(tmp_path / a[1:]) if a.startswith("@") else a for a in args]
    out = tmp_path / ("flying_wing" if "new" in args else "out")
    if args[:2] != ["aircraft", "check"]:
        argv += ["--out", str(out)]
    start = time.monotonic()
    message = assert_one_sentence(runner.invoke(app, argv))
    assert f"needs the '{extra}' extra" in message
    assert f"pip install 'pullup-jsb[{extra}]'" in message
    assert time.monotonic() - start < 10, "the check came after some work"
    assert not out.exists(), "a refused command wrote its output folder"


def test_the_extras_name_what_pyproject_installs() -> None:
    """Each extra of the check is an extra of pyproject.toml that lists each package."""
    try:
        import tomllib
    except ImportError:  # Python 3.10
        import tomli as tomllib

    pyproject = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))
    declared = pyproject["project"]["optional-dependencies"]
    for extra, modules in extras.EXTRAS.items():
        text = " ".join(declared[extra])
        assert all(package.split("[")[0] in text for package in modules.values()), extra
