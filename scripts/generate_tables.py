"""Regenerate every generated aircraft table: airframe aerodynamics and mass, propeller.

Needs the pinned tools of the `aerogen` extra: `pip install -e ".[aerogen]"`.
Writes CSV under `data/aero/` and XML under `aircraft/tandem_uav/` (or under `--out DIR`,
which then receives `data/aero/...` and `aircraft/tandem_uav/...` so the committed files can be
compared with a fresh regeneration).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "scripts"))

from tables import airframe, propeller  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--out", type=Path, default=REPO, help="root to write data/ and aircraft/ under"
    )
    args = parser.parse_args(argv)
    written = airframe.generate(args.out) + propeller.generate(args.out)
    for path in written:
        print(path.relative_to(args.out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
