"""The README's promise: CI runs exactly the README's test command."""

from __future__ import annotations

import re

from tests.conftest import REPO


def test_ci_runs_the_readme_test_command():
    readme = (REPO / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```sh\n(.*?)\n```", readme, flags=re.S)
    test_command = next(b for b in blocks if "pytest" in b)
    ci = (REPO / ".ci" / "run").read_text(encoding="utf-8")
    assert test_command in ci.replace("--quiet -e", "-e")
    assert any("pullup-jsb run-drop" in b and "pip install -e ." in b for b in blocks)


def test_ci_installs_debian_chromium_for_the_browser_tests():
    ci = (REPO / ".ci" / "run").read_text(encoding="utf-8")
    install = ci.index("apt-get install -y chromium")
    assert ci.index("command -v chromium") < install < ci.index(".venv/bin/pytest")
