"""examples/: the quickstart notebook runs top to bottom in a fresh kernel (nbclient) within two
minutes and is kept without outputs in git; the PID policy template is a module that loads."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK = ROOT / "examples" / "quickstart.ipynb"
BUDGET_S = 120.0


def test_the_quickstart_is_stored_without_outputs() -> None:
    nb = nbformat.read(NOTEBOOK, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(not c.outputs and c.execution_count is None for c in code)


@pytest.mark.slow  # the notebook in a fresh kernel
def test_the_quickstart_runs_in_a_fresh_kernel(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    nb = nbformat.read(NOTEBOOK, as_version=4)
    client = nbclient.NotebookClient(
        nb, timeout=int(BUDGET_S), kernel_name="python3", resources={"metadata": {"path": tmp_path}}
    )
    started = time.perf_counter()
    client.execute()
    took = time.perf_counter() - started
    print(f"quickstart.ipynb: {len(nb.cells)} cells executed in {took:.1f} s")
    assert took < BUDGET_S
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    assert "True pulled up" in text  # the nominal drop with the shipped gains succeeds
    assert "/50 pulled up" in text
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) >= 3  # the drop, the sweep, the Monte Carlo
    assert list(tmp_path.iterdir()) == []  # only the tune wrote, into its own temporary folder
