"""The tandem UAV's airframe tables, from data/geometry/tandem_uav.toml.

The generator is the library's (harness/design/airframe.py, the method in
aircraft/tandem_uav/README.md); this module writes its output where the repository keeps the
tandem UAV: data/aero/ and aircraft/tandem_uav/ (aerodynamics.xml and the generated blocks of
tandem_uav.xml).
"""

from __future__ import annotations

from pathlib import Path

from harness.design.folder import generate_airframe, update_main_file
from harness.design.geometry import Geometry, load_geometry
from harness.design.writers import write

REPO = Path(__file__).resolve().parents[2]
GEOMETRY = REPO / "data" / "geometry" / "tandem_uav.toml"
MAIN_XML = Path("aircraft") / "tandem_uav" / "tandem_uav.xml"
GENERATED_BY = "scripts/generate_tables.py (scripts/tables/airframe.py)"


def geometry() -> Geometry:
    """The tandem UAV's geometry file."""
    return load_geometry(GEOMETRY)


def _main_xml_text(root: Path) -> str:
    """Current main aircraft file under root (or the repository's copy if root has none)."""
    path = root / MAIN_XML
    return (path if path.exists() else REPO / MAIN_XML).read_text(encoding="utf-8")


def generate(root: Path) -> list[Path]:
    """Write data/aero/*, aerodynamics.xml and the generated blocks of tandem_uav.xml under root."""
    root = Path(root)
    geo = geometry()
    gen = generate_airframe(geo, root / "data" / "aero", root / MAIN_XML.parent, GENERATED_BY)
    text = update_main_file(_main_xml_text(root), geo, gen.design)
    return [*gen.files, write(root / MAIN_XML, text)]
