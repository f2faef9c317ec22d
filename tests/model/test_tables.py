"""Airframe tables: committed files are well-formed, consistent, and match a fresh regeneration."""

from __future__ import annotations

import csv
import importlib.util
import json
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from tests.model.regeneration import BLAS_VARIANTS, assert_same_file, environment

REPO = Path(__file__).resolve().parents[2]
AERO_XML = REPO / "aircraft" / "tandem_uav" / "aerodynamics.xml"
MAIN_XML = REPO / "aircraft" / "tandem_uav" / "tandem_uav.xml"
GEOMETRY = REPO / "data" / "aero" / "geometry.json"


def _alpha_rows(table: ET.Element) -> np.ndarray:
    """Alpha breakpoints [deg] of a JSBSim 1-D or 2-D table."""
    lines = [ln.split() for ln in table.findtext("tableData").strip().splitlines()]
    two_d = len(table.findall("independentVar")) == 2
    return np.array([float(ln[0]) for ln in (lines[1:] if two_d else lines)])


def test_aero_tables_span_full_alpha_range() -> None:
    """Every table spans exactly -180..180 deg with strictly increasing alpha breakpoints."""
    root = ET.parse(AERO_XML).getroot()
    tables = root.findall(".//table")
    assert len(tables) > 20
    for t in tables:
        assert t.find("independentVar").text.strip() == "aero/alpha-deg"
        a = _alpha_rows(t)
        assert a[0] == -180.0 and a[-1] == 180.0
        assert np.all(np.diff(a) > 0)


def _reads(fn: ET.Element, shared: dict[str, ET.Element]) -> list[str]:
    """Every property a function reads, the shared pre-functions it reads expanded [-]."""
    out = []
    for p in fn.iter("property"):
        name = p.text.strip()
        out += _reads(shared[name], shared) if name in shared else [name]
    return out


def test_every_function_scaled_and_axes_complete() -> None:
    """Six axes are present and each coefficient is scaled by pullup/scale/aero exactly once
    (through the shared products computed before the axes), and by the dynamic pressure."""
    root = ET.parse(AERO_XML).getroot()
    names = [ax.get("name") for ax in root.findall("axis")]
    assert sorted(names) == sorted(["DRAG", "SIDE", "LIFT", "ROLL", "PITCH", "YAW"])
    shared = {fn.get("name"): fn for fn in root.findall("function")}
    assert shared
    coefficients = [fn for ax in root.findall("axis") for fn in ax.findall("function")]
    # CD, CL, Cm (alpha), 3 beta terms, 9 rate-damping terms, one increment per elevon on each
    # axis but the side force, and the calibration's Cm_offset. On a symmetric aircraft CY, Cl,
    # Cn at beta = 0 are the buildup's rounding noise and a symmetric elevon's side force is
    # zero: those tables are not written.
    names = {fn.get("name").removeprefix("aero/coefficient/") for fn in coefficients}
    assert len(coefficients) == len(names) == 3 + 3 + 9 + 2 * 5 + 1
    assert (
        root.find("axis[@name='PITCH']").findall("function")[-1].get("name").endswith("Cm_offset")
    )
    assert not names & {"CY_alpha", "Cl_alpha", "Cn_alpha", "CY_elevon_left", "CY_elevon_right"}
    static = np.genfromtxt(REPO / "data" / "aero" / "static.csv", delimiter=",", names=True)
    assert all(np.abs(static[f"{k}_1"]).max() < 1e-15 for k in ("CY", "Cl", "Cn"))
    assert np.abs(static["CL_1"]).max() > 1.0  # the threshold is far below a real coefficient
    for fn in coefficients:
        reads = _reads(fn, shared)
        assert reads.count("pullup/scale/aero") == 1, fn.get("name")
        assert reads.count("aero/qbar-psf") == 1, fn.get("name")


def test_geometry_matches_main_xml() -> None:
    """geometry.json agrees with the generated metrics and mass_balance (mass 5.65 kg)."""
    geo = json.loads(GEOMETRY.read_text())
    root = ET.parse(MAIN_XML).getroot()
    met = root.find("metrics")
    assert float(met.findtext("wingarea")) == pytest.approx(geo["S_ref_m2"], rel=1e-6)
    assert float(met.findtext("wingspan")) == pytest.approx(geo["b_ref_m"], rel=1e-6)
    assert float(met.findtext("chord")) == pytest.approx(geo["c_ref_m"], rel=1e-6)
    mb = root.find("mass_balance")
    pts = mb.findall("pointmass")
    assert [p.get("name") for p in pts] == [
        "inertia-fwd",
        "inertia-aft",
        "inertia-left",
        "inertia-right",
        "inertia-down",
        "inertia-up",
    ]
    w = np.array([float(p.findtext("weight")) for p in pts])
    xyz = np.array([[float(p.find("location").findtext(c)) for c in "xyz"] for p in pts])
    assert float(mb.findtext("emptywt")) == 0.0
    assert np.allclose(w, w[0])
    assert w.sum() == pytest.approx(5.65, rel=1e-6) == geo["mass_kg"]
    cg = xyz.T @ w / w.sum()
    assert cg[0] == pytest.approx(geo["x_cg_m"], abs=1e-6)
    r = xyz - cg
    ixx = np.sum(w * (r[:, 1] ** 2 + r[:, 2] ** 2))
    iyy = np.sum(w * (r[:, 0] ** 2 + r[:, 2] ** 2))
    izz = np.sum(w * (r[:, 0] ** 2 + r[:, 1] ** 2))
    assert ixx == pytest.approx(geo["Ixx_kg_m2"], rel=1e-5)
    assert iyy == pytest.approx(geo["Iyy_kg_m2"], rel=1e-5)
    assert izz == pytest.approx(geo["Izz_kg_m2"], rel=1e-5)
    aerorp = [float(x) for x in (met.find("location").findtext(c) for c in "xyz")]
    assert aerorp == pytest.approx(geo["aerorp_m"], abs=1e-6)


def test_calibration_targets() -> None:
    """Stall 22 +- 1.5 m/s, static margin 5-20 % MAC, trim elevon within +-5 deg at 28 m/s."""
    geo = json.loads(GEOMETRY.read_text())
    assert abs(geo["stall_speed_m_s"] - 22.0) <= 1.5
    assert 0.05 <= geo["static_margin_mac"] <= 0.20
    assert abs(geo["trim_28_m_s"]["elevon_deg"]) <= 5.0


def _static_columns() -> dict[str, np.ndarray]:
    """Columns of the committed data/aero/static.csv."""
    with (REPO / "data" / "aero" / "static.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def test_documented_static_margin_is_that_of_the_tables() -> None:
    """static_margin_mac = -dCm/dCL of static.csv, least squares over the documented alpha range.

    The fit range is read from geometry.json; the margin is recomputed from the committed CSV
    (Cm about the CG, elevons 0), so it is the one JSBSim flies. The local (breakpoint to
    breakpoint) margin stays positive over that range (no NeuralFoil laminar-bubble wiggle).
    """
    geo = json.loads(GEOMETRY.read_text())
    lo, hi = geo["static_margin_fit_alpha_deg"]
    st = _static_columns()
    sel = (st["alpha_deg"] >= lo) & (st["alpha_deg"] <= hi)
    assert sel.sum() >= 5
    margin = -np.polyfit(st["CL_1"][sel], st["Cm_1"][sel], 1)[0]
    assert margin == pytest.approx(geo["static_margin_mac"], abs=1e-6)
    assert margin == pytest.approx(0.10, abs=0.005)
    local = -np.diff(st["Cm_1"][sel]) / np.diff(st["CL_1"][sel])
    assert np.all(local > 0.0)
    assert np.all(np.diff(st["CL_1"][sel]) > 0.0)
    assert geo["x_np_m"] > geo["x_cg_m"]


def _generated_files(root: Path) -> list[Path]:
    """Every file scripts/generate_tables.py writes, relative to the root."""
    return sorted(p.relative_to(root) for p in root.rglob("*") if p.is_file())


@pytest.mark.aerogen
@pytest.mark.parametrize("variant", list(BLAS_VARIANTS))
def test_regeneration_matches_committed(tmp_path: Path, variant: str) -> None:
    """Regenerating with scripts/generate_tables.py reproduces every committed table byte for
    byte (propeller.png by its pixels), under the default BLAS and under one thread on another
    kernel: the write rule (harness/design/writers.py) leaves no machine round-off."""
    for mod in ("aerosandbox", "optvl", "pythrust"):
        if importlib.util.find_spec(mod) is None:
            pytest.skip(f"{mod} not installed (pip install .[aerogen])")
    cmd = [sys.executable, str(REPO / "scripts" / "generate_tables.py"), "--out", str(tmp_path)]
    subprocess.run(cmd, check=True, capture_output=True, env=environment(variant))
    written = _generated_files(tmp_path)
    assert Path("data/aero/static.csv") in written and len(written) == 13
    for rel in written:
        assert_same_file(REPO / rel, tmp_path / rel)
