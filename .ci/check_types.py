"""mypy on harness/ against the committed baseline (.ci/mypy-baseline.txt, a count of errors
that may only shrink): more errors than the baseline fail; fewer fail too, asking to lower the
baseline to the new count, so that the fixed ones cannot come back unnoticed."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BASELINE = ROOT / ".ci" / "mypy-baseline.txt"


def error_count(output: str) -> int:
    """The number of errors in mypy's summary line (0 on "Success")."""
    found = re.search(r"Found (\d+) errors? in", output)
    if found:
        return int(found.group(1))
    if "Success: no issues found" in output:
        return 0
    raise SystemExit(f"mypy gave no summary line:\n{output}")


def main() -> int:
    run = subprocess.run([sys.executable, "-m", "mypy"], cwd=ROOT, capture_output=True,
                         text=True)  # fmt: skip
    count, baseline = error_count(run.stdout), int(BASELINE.read_text().split()[0])
    print(f"mypy: {count} errors on harness/ (baseline {baseline})")
    if count > baseline:
        print(run.stdout)
        print(f"mypy: {count - baseline} new error(s) above the baseline; fix them")
        return 1
    if count < baseline:
        print(f"mypy: {baseline - count} fewer errors: write {count} into {BASELINE.name}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
