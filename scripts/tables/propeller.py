"""The tandem UAV's propeller and motor tables, from data/geometry/tandem_uav.toml.

The generator is the library's (harness/design/propulsion.py: APC 14x8.5E data extended
past zero thrust, the Torcster A4130/8-360 of the setuav-pythrust database); this module writes
data/aero/propeller.csv, data/aero/propeller.png and aircraft/tandem_uav/Engines/.
"""

from __future__ import annotations

from pathlib import Path

from harness.design.folder import generate_propulsion
from tables.airframe import MAIN_XML, geometry


def generate(root: Path) -> list[Path]:
    """Write the propeller CSV, PNG and the two JSBSim engine files under ``root``."""
    root = Path(root)
    return generate_propulsion(
        geometry(), root / "data" / "aero", root / MAIN_XML.parent, "scripts/tables/propeller.py"
    )
