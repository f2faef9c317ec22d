"""A user's own aircraft flies from where it was written, from an installed wheel: the wheel is
built and installed into a fresh virtual environment in a temporary folder, then, outside any
checkout, `aircraft new` -> `aircraft check` -> `run-drop` -> `tune` (a tiny budget) on it."""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
AEROGEN = ("aerosandbox", "optvl", "pythrust", "hatchling")

pytestmark = [
    pytest.mark.slow,
    pytest.mark.aerogen,
    pytest.mark.skipif(
        not all(importlib.util.find_spec(m) for m in AEROGEN),
        reason="needs [aerogen] and hatchling (the build backend)",
    ),
]


def _run(args: list[str], cwd: Path, env: dict[str, str]) -> subprocess.CompletedProcess:
    return subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True, timeout=900)


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, str]]:
    """A fresh venv holding the wheel of this checkout; its dependencies are this test
    environment's (a .pth line, so that no index is needed)."""
    tmp = tmp_path_factory.mktemp("wheel")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    built = _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                  "-w", str(tmp / "dist"), str(REPO)], tmp, env)  # fmt: skip
    assert built.returncode == 0, built.stderr
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    site = next((venv / "lib").glob("python*/site-packages"))
    (site / "deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    wheel = next((tmp / "dist").glob("pullup_jsb-*.whl"))
    done = _run([sys.executable, "-m", "pip", "--python", str(venv / "bin" / "python"),
                 "install", "--no-deps", str(wheel)], tmp, env)  # fmt: skip
    assert done.returncode == 0, done.stderr
    return venv / "bin", env


def test_an_aircraft_written_anywhere_flies_from_the_wheel(installed, tmp_path) -> None:
    bin_dir, env = installed
    work = tmp_path / "user"
    work.mkdir()
    geometry = work / "my_geometry.toml"
    geometry.write_text((REPO / "data/geometry/wingtail_uav.toml").read_text())
    cli = str(bin_dir / "pullup-jsb")
    where = _run([str(bin_dir / "python"), "-c", "import harness; print(harness.__file__)"],
                 work, env)  # fmt: skip
    assert "site-packages" in where.stdout and str(REPO) not in where.stdout
    new = _run([cli, "aircraft", "new", "--geometry", str(geometry), "--out", "ac/wingtail_uav"],
               work, env)  # fmt: skip
    assert new.returncode == 0, new.stdout + new.stderr
    assert "pullup-jsb run-drop --study ac/wingtail_uav/study.toml" in new.stdout
    check = _run([cli, "aircraft", "check", "ac/wingtail_uav"], work, env)
    assert check.returncode == 0, check.stdout + check.stderr
    study = "ac/wingtail_uav/study.toml"
    drop = _run([cli, "run-drop", "--study", study, "--json", "--no-plot", "--out", "drop"],
                work, env)  # fmt: skip
    assert drop.returncode in (0, 1), drop.stderr  # 1: ran, the pull-up failed
    assert f"aircraft {work / 'ac/wingtail_uav'}" in drop.stderr
    summary = json.loads((work / "drop" / "summary.json").read_text())
    assert summary["t_end_s"] > 1.0  # flown for more than a second after release
    resolved = (work / "drop" / "study.resolved.toml").read_text()
    assert f'name = "{work / "ac/wingtail_uav"}"' in resolved
    tune = _run([cli, "tune", "--study", study, "--pop", "4", "--gens", "2", "--workers", "1",
                 "--out", "tune"], work, env)  # fmt: skip
    assert tune.returncode in (0, 1), tune.stdout + tune.stderr
    history = (work / "tune" / "history.csv").read_text().splitlines()
    assert len(history) == 1 + 2 * 4
