"""The README's promises: CI runs exactly the README's test command, and every `pullup-jsb`
line of the README runs, in order, in a fresh clone, with the exit code the README gives it.

A README line is a line of a ```sh block that starts with `pullup-jsb` (a trailing `\\`
continues it). Its comment may name a quick size, `quick: OPTIONS` (appended to the command:
the last value of an option wins), and an expected exit code, `exit N` (default 0). Nothing
else is special: a new README section is run as it is written.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

from tests.conftest import REPO

README = REPO / "README.md"
LINE_TIMEOUT_S = 900  # the longest quick line (`aircraft new`) takes about a minute


@dataclass(frozen=True)
class ReadmeLine:
    """One `pullup-jsb` line of the README: the command as written, its quick options and
    the exit code it is documented to end with."""

    command: str
    quick: str = ""
    exit_code: int = 0

    @property
    def shell(self) -> str:
        """The command the test runs: the line with its quick options appended."""
        return f"{self.command} {self.quick}".strip()


def _split_comment(line: str) -> tuple[str, str]:
    """The line's command and its trailing comment (a `#` after a blank, outside quotes)."""
    quote = ""
    for k, char in enumerate(line):
        if quote:
            quote = "" if char == quote else quote
        elif char in "'\"":
            quote = char
        elif char == "#" and (k == 0 or line[k - 1].isspace()):
            return line[:k].rstrip(), line[k + 1 :].strip()
    return line.rstrip(), ""


def readme_lines(text: str) -> list[ReadmeLine]:
    """Every `pullup-jsb` line of the ```sh blocks of `text`, in order."""
    lines: list[ReadmeLine] = []
    for block in re.findall(r"```sh\n(.*?)\n```", text, flags=re.S):
        joined, parts = [], []
        for raw in block.splitlines():
            command, comment = _split_comment(raw)
            parts.append((command.removesuffix("\\").strip(), comment))
            if not command.endswith("\\"):
                joined.append(parts)
                parts = []
        for group in joined:
            command = " ".join(c for c, _ in group if c)
            if not command.startswith("pullup-jsb "):
                continue
            comment = " ".join(c for _, c in group if c)
            quick = re.search(r"quick: ([^;)]*)", comment)
            code = re.search(r"\bexit (\d+)", comment)
            lines.append(
                ReadmeLine(
                    command,
                    quick.group(1).strip() if quick else "",
                    int(code.group(1)) if code else 0,
                )
            )
    return lines


def test_ci_runs_the_readme_test_command():
    readme = README.read_text(encoding="utf-8")
    blocks = re.findall(r"```sh\n(.*?)\n```", readme, flags=re.S)
    test_command = next(b for b in blocks if "pytest" in b)
    ci = (REPO / ".ci" / "run").read_text(encoding="utf-8")
    assert test_command in ci.replace("--quiet -e", "-e")
    assert any("pullup-jsb run-drop" in b and "pip install -e ." in b for b in blocks)


def test_ci_installs_debian_chromium_for_the_browser_tests():
    ci = (REPO / ".ci" / "run").read_text(encoding="utf-8")
    install = ci.index("apt-get install -y chromium")
    assert ci.index("command -v chromium") < install < ci.index(".venv/bin/pytest")


def test_readme_lines_are_read_as_written():
    text = (
        "```sh\n"
        "pullup-jsb run-drop --out runs/a            # the nominal case\n"
        "pullup-jsb tune --out runs/t \\\n"
        "    --seed 1                                # paper scale; quick: --pop 8 --gens 2\n"
        "python3 -m venv .venv && .venv/bin/pullup-jsb run-drop\n"
        "pullup-jsb run-drop --study 'a # b.toml'    # exit 1: fails on a_z\n"
        "```\n"
        "pullup-jsb view runs/a (prose, not run)\n"
    )
    assert readme_lines(text) == [
        ReadmeLine("pullup-jsb run-drop --out runs/a"),
        ReadmeLine("pullup-jsb tune --out runs/t --seed 1", "--pop 8 --gens 2"),
        ReadmeLine("pullup-jsb run-drop --study 'a # b.toml'", "", 1),
    ]
    assert readme_lines(text)[1].shell == "pullup-jsb tune --out runs/t --seed 1 --pop 8 --gens 2"


def test_every_readme_line_writes_its_own_folder():
    """The examples chain only when no two lines write the same --out (the second would be
    refused: an earlier run is replaced only with --force); `--resume` continues its own."""
    outs = [
        m.group(1)
        for line in readme_lines(README.read_text(encoding="utf-8"))
        for m in [re.search(r"--out (\S+)", line.command)]
        if m and "--resume" not in line.command
    ]
    assert outs and len(outs) == len(set(outs)), outs


def _fresh_clone(destination: Path) -> Path:
    """The checkout's tracked files as they are now (a clone of the working tree)."""
    listed = subprocess.run(
        ["git", "-C", str(REPO), "ls-files", "-z"], capture_output=True, check=True
    ).stdout.decode()
    for name in filter(None, listed.split("\0")):
        source = REPO / name
        if source.is_file():
            target = destination / name
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, target)
    return destination


def _tracked_digests(clone: Path) -> dict[str, str]:
    return {
        str(p.relative_to(clone)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(clone.rglob("*"))
        if p.is_file()
    }


def _shims(folder: Path) -> dict[str, str]:
    """`pullup-jsb` and `python` as the README's reader has them, on the test's interpreter,
    importing the clone's harness."""
    folder.mkdir()
    for name, body in (
        ("pullup-jsb", f'exec "{sys.executable}" -m harness.cli "$@"'),
        ("python", f'exec "{sys.executable}" "$@"'),
    ):
        shim = folder / name
        shim.write_text(f"#!/bin/sh\n{body}\n", encoding="utf-8")
        shim.chmod(0o755)
    return {"PATH": f"{folder}{os.pathsep}{os.environ.get('PATH', '')}"}


@pytest.mark.aerogen
def test_the_readme_runs_top_to_bottom_in_a_fresh_clone(tmp_path: Path) -> None:
    """Every `pullup-jsb` line of the README, in order, at its quick size, ends with the exit
    code the README gives it, and leaves every committed file (docs/reproduction's reports
    among them) byte for byte as it was. Set README_TRANSCRIPT=FILE to keep the transcript."""
    if shutil.which("git") is None or not (REPO / ".git").exists():
        pytest.skip("needs a git checkout")
    for module in ("aerosandbox", "optvl", "pythrust", "pymoo"):
        pytest.importorskip(module, reason="the README's lines need every extra of the tests")
    clone = _fresh_clone(tmp_path / "clone")
    before = _tracked_digests(clone)
    env = os.environ | _shims(tmp_path / "bin") | {"PYTHONPATH": str(clone), "MPLBACKEND": "Agg"}
    env.pop("COLUMNS", None)
    transcript: list[str] = []
    for line in readme_lines(README.read_text(encoding="utf-8")):
        start = time.monotonic()
        done = subprocess.run(
            ["bash", "-c", line.shell],
            cwd=clone,
            env=env,
            capture_output=True,
            text=True,
            timeout=LINE_TIMEOUT_S,
        )
        transcript += [
            f"$ {line.shell}",
            done.stdout.rstrip(),
            done.stderr.rstrip(),
            f"[exit {done.returncode}, expected {line.exit_code}, "
            f"{time.monotonic() - start:.1f} s]",
            "",
        ]
        if os.environ.get("README_TRANSCRIPT"):
            Path(os.environ["README_TRANSCRIPT"]).write_text("\n".join(transcript), "utf-8")
        assert done.returncode == line.exit_code, "\n".join(transcript[-5:])
    changed = [name for name, digest in _tracked_digests(clone).items()
               if name in before and before[name] != digest]  # fmt: skip
    assert not changed, f"README lines changed committed files: {changed}"


def _slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, blanks as hyphens."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def test_the_contents_and_the_links_of_the_readme_lead_somewhere():
    """Every entry of the table of contents is a heading of the README; every file it links
    exists; the README stays short (details belong in docs/)."""
    text = README.read_text(encoding="utf-8")
    anchors = {_slug(h) for h in re.findall(r"^#{2,3} (.+)$", text, flags=re.M)}
    for anchor in re.findall(r"\]\(#([^)]+)\)", text):
        assert anchor in anchors, anchor
    for target in re.findall(r"\]\((?!#|https?:)([^)]+)\)", text):
        assert (REPO / target).exists(), target
    assert len(text.splitlines()) <= 350
