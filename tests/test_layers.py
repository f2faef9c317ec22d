"""The library's layers (harness/__init__.py): each subpackage imports only the layers its
docstring allows, read from every `harness.X` import in its source files."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

HARNESS = Path(__file__).resolve().parents[1] / "harness"

ALLOWED = {
    "common": set(),
    "nsga2": set(),
    "config": {"common"},
    "model": {"common", "config"},
    "logs": {"common"},
    "flight": {"common", "config", "model"},
    "runs": {"common", "config", "model", "flight", "logs"},
    "calibration": {"common", "config", "model", "flight", "logs", "runs"},
    "tuning": {"common", "config", "model", "flight", "runs", "nsga2"},
    "studies": {
        "common",
        "config",
        "model",
        "flight",
        "logs",
        "runs",
        "nsga2",
        "tuning",
        "calibration",
    },
    "view": {
        "common",
        "config",
        "model",
        "flight",
        "logs",
        "runs",
        "nsga2",
        "tuning",
        "studies",
        "calibration",
    },
    "gym": {"common", "config", "model", "flight", "runs"},
    "api": {
        "common",
        "config",
        "model",
        "flight",
        "logs",
        "runs",
        "nsga2",
        "tuning",
        "calibration",
    },
    "cli": {
        "common",
        "config",
        "model",
        "flight",
        "logs",
        "runs",
        "nsga2",
        "tuning",
        "studies",
        "view",
        "api",
        "calibration",
    },
}


def imported_layers(path: Path) -> set[str]:
    """The `harness.X` subpackages a source file imports (at any depth of the file)."""
    layers: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        names = []
        if isinstance(node, ast.ImportFrom) and node.module:
            names = [node.module]
        elif isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        layers |= {n.split(".")[1] for n in names if n.startswith("harness.")}
    return layers


def test_every_subpackage_is_a_known_layer() -> None:
    found = {p.name for p in HARNESS.iterdir() if (p / "__init__.py").exists()}
    assert found == set(ALLOWED)
    assert not [p.name for p in HARNESS.glob("*.py") if p.name != "__init__.py"]


@pytest.mark.parametrize("layer", sorted(ALLOWED))
def test_layer_imports_only_the_layers_below(layer: str) -> None:
    bad = {
        str(path.relative_to(HARNESS)): sorted(imported_layers(path) - ALLOWED[layer] - {layer})
        for path in (HARNESS / layer).rglob("*.py")
    }
    assert {k: v for k, v in bad.items() if v} == {}


def test_the_check_sees_an_upward_import(tmp_path: Path) -> None:
    source = tmp_path / "x.py"
    source.write_text("def f():\n    from harness.tuning.job import TuneJob\n")
    assert imported_layers(source) == {"tuning"}
