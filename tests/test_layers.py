"""The library's layers (`harness.LAYERS`, the one map): each subpackage imports only the
layers the map allows, read from every `harness.X` import in its source files, and its module
docstring's "May import" list is the map's."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

from harness import LAYERS

HARNESS = Path(__file__).resolve().parents[1] / "harness"
ALLOWED = {layer: set(allowed) for layer, allowed in LAYERS.items()}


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


@pytest.mark.parametrize("layer", sorted(ALLOWED))
def test_each_layer_docstring_lists_the_maps_layers(layer: str) -> None:
    """The docstring's "May import: `a`, `b`." paragraph names exactly the map's layers."""
    doc = ast.get_docstring(ast.parse((HARNESS / layer / "__init__.py").read_text())) or ""
    assert "May import" in doc, layer
    paragraph = doc[doc.index("May import") :].split("\n\n")[0]
    named = set(re.findall(r"`(?:harness\.)?(\w+)`", paragraph)) - {"LAYERS"}
    assert named == ALLOWED[layer]


def test_no_runtime_layer_imports_the_offline_design_layer() -> None:
    flying = [k for k, v in ALLOWED.items() if "design" not in v and k != "design"]
    assert {"model", "flight", "runs", "tuning", "studies", "api"} <= set(flying)
