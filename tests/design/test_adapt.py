"""`aircraft adapt` on a model shipped inside the jsbsim wheel (read from the installed package,
never copied into the repository): the copy satisfies the interface, flies the same mass,
CG and inertia, scales its aerodynamics by pullup/scale/aero, and keeps the user's files."""

from __future__ import annotations

import difflib
import re
from pathlib import Path

import jsbsim
import numpy as np
import pytest
from typer.testing import CliRunner

from harness.cli import app
from harness.model.aircraft_check import check_aircraft, load_model
from harness.model.jsbsim_adapter import (
    G0,
    TRUTH_NAMES,
    InitialState,
    JSBSimAircraft,
    mass_properties,
)

WHEEL = Path(jsbsim.get_default_root_dir()) / "aircraft" / "c172x"
pytestmark = pytest.mark.skipif(not WHEEL.is_dir(), reason="the jsbsim wheel has no c172x")


@pytest.fixture(scope="module")
def adapted(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    out = tmp_path_factory.mktemp("adapt") / "root"
    result = CliRunner().invoke(app, ["aircraft", "adapt", str(WHEEL), "--out", str(out)])
    assert result.exit_code == 0, result.output
    return out / "aircraft" / "c172x", result.output


def test_the_copy_satisfies_the_interface_and_the_original_does_not(adapted) -> None:
    folder, output = adapted
    before = [f for f in check_aircraft(WHEEL).findings if f.check == "interface"]
    after = [f for f in check_aircraft(folder).findings if f.check == "interface"]
    assert len(before) >= 20 and after == []
    assert "multiplied 32 aerodynamic functions by pullup/scale/aero" in output
    assert "six point masses" in output


def test_jsbsims_own_systems_are_copied_readable_and_findings_are_said_once(adapted) -> None:
    """systems/Autopilot.xml of JSBSim declares plain entities (`<!ENTITY on "1">`): the copy
    has them written out, so pullup-jsb (which never reads a DTD) checks it like any file; a
    table of several columns is one finding, not one per column."""
    folder, output = adapted
    autopilot = (folder / "Systems" / "Autopilot.xml").read_text(encoding="utf-8")
    assert "<!DOCTYPE" not in autopilot and "&on;" not in autopilot
    assert "plain entities written out" in output and "DTDForbidden" not in output
    todo = [line for line in " ".join(output.split()).split("- ") if line.startswith("still")]
    assert todo and len(todo) == len(set(todo))


def test_only_a_doctype_of_plain_entities_is_written_out() -> None:
    from harness.design.adapt import expand_plain_entities

    text = '<?xml version="1.0"?>\n<!DOCTYPE s [ <!ENTITY on "1"> <!-- c --> ]>\n<s a="&on;"/>\n'
    assert expand_plain_entities(text) == ('<?xml version="1.0"?>\n<s a="1"/>\n', 1)
    bomb = '<!DOCTYPE s [<!ENTITY a "x"><!ENTITY b "&a;&a;">]>\n<s>&b;</s>'
    external = '<!DOCTYPE s [<!ENTITY x SYSTEM "file:///etc/passwd">]>\n<s>&x;</s>'
    for kept in (bomb, external):
        assert expand_plain_entities(kept) == (kept, 0)


def _loaded(folder: Path) -> jsbsim.FGFDMExec:
    """The adapted copy, loaded from its own folder (engines and systems inside it)."""
    fdm, ran, findings = load_model(folder)
    assert ran, findings
    return fdm


def _original() -> jsbsim.FGFDMExec:
    """The wheel's model, loaded from the wheel's JSBSim root."""
    fdm = jsbsim.FGFDMExec(str(WHEEL.parents[1]), None)
    fdm.set_debug_level(0)
    assert fdm.load_model("c172x")
    fdm.run_ic()
    return fdm


def test_mass_cg_and_inertia_are_unchanged(adapted) -> None:
    """The empty mass moved into six point masses: JSBSim's totals are the original's."""
    a, b = mass_properties(_original()), mass_properties(_loaded(adapted[0]))
    assert b.mass_kg == pytest.approx(a.mass_kg, rel=1e-7)
    assert np.allclose(b.cg_m, a.cg_m, atol=1e-6)
    assert np.allclose(b.inertia_kg_m2, a.inertia_kg_m2, rtol=1e-6, atol=1e-6)


def test_aerodynamics_scale_with_the_perturbation_factor(adapted) -> None:
    fdm = _loaded(adapted[0])
    fdm["ic/vc-kts"] = 90.0
    fdm["ic/alpha-deg"] = 4.0
    fdm.run_ic()
    lift = fdm["aero/coefficient/CLwbh"]
    fdm["pullup/scale/aero"] = 0.5
    fdm.run_ic()
    assert lift != 0.0
    assert fdm["aero/coefficient/CLwbh"] == pytest.approx(0.5 * lift, rel=1e-9)


def test_the_users_files_are_otherwise_as_they_were(adapted) -> None:
    """Every file of the original folder is byte-identical in the copy except the main file,
    whose only removed lines are its <output> elements, the four zeroed mass values and the
    opening <product> lines that gained the perturbation factor."""
    folder = adapted[0]
    for path in WHEEL.rglob("*"):
        if path.is_file() and path.name != "c172x.xml":
            assert (folder / path.relative_to(WHEEL)).read_bytes() == path.read_bytes()
    old = (WHEEL / "c172x.xml").read_text().splitlines()
    new = (folder / "c172x.xml").read_text().splitlines()
    removed = [ln for ln in difflib.ndiff(old, new) if ln.startswith("- ")]
    outputs = re.findall(r"<output\b.*?</output>", (WHEEL / "c172x.xml").read_text(), re.S)
    n_output = sum(block.count("\n") + 1 for block in outputs)
    mass = [ln for ln in removed if re.search(r"<(emptywt|ixx|iyy|izz)\b", ln)]
    product = [ln for ln in removed if ln[2:].strip() == "<product>"]
    assert len(mass) == 4 and len(product) == 32
    assert len(removed) == n_output + len(mass) + len(product)


def test_the_release_fitting_holds_the_adapted_copy_until_released(adapted) -> None:
    """Hung nose-down on the fitting at 600 m, the adapted c172x stays put for 2 s (the tether
    force and the holding moment act at its empty CG); released, it falls freely: 1/2 g t^2."""
    ac = JSBSimAircraft(adapted[0], 0.005)
    ac.reset(InitialState(600.0, 0.0, -80.0, 90.0), tethered=True)
    alt, theta = TRUTH_NAMES.index("alt_m"), TRUTH_NAMES.index("theta_deg")
    hanging = []
    for _ in range(400):
        ac.step()
        hanging.append(ac.truth())
    alts = [row[alt] for row in hanging[200:]]
    assert max(alts) - min(alts) < 0.01
    assert all(abs(row[theta] + 80.0) < 0.1 for row in hanging[200:])
    ac.set_tether(False)
    start = ac.truth()[alt]
    for _ in range(100):
        ac.step()
    assert start - ac.truth()[alt] == pytest.approx(0.5 * G0 * 0.5**2, rel=0.1)


def _coefficients(fdm: jsbsim.FGFDMExec, names: tuple[str, ...]) -> dict[str, float]:
    """The coefficients at an initial condition (90 kt, alpha 4 deg, pitching up)."""
    fdm["ic/vc-kts"] = 90.0
    fdm["ic/alpha-deg"] = 4.0
    fdm["ic/q-rad_sec"] = 0.1
    fdm.run_ic()
    return {n: fdm[f"aero/coefficient/{n}"] for n in names}


def test_the_calibration_factors_scale_their_terms_and_are_exact_when_neutral(adapted) -> None:
    """Each factor multiplies its terms (lift: the wing-body-tail CL; pitch_damping: Cm_q;
    pitch_static: Cm(alpha); drag: the wing-body-tail CD),
    the offset adds q S c x increment to the pitching moment, and the neutral values leave
    every coefficient bit for bit as it was."""
    names = ("CLwbh", "Cmq", "Cmalpha", "CDwbh")
    before = _coefficients(_loaded(adapted[0]), names)
    fdm = _loaded(adapted[0])
    fdm["pullup/calib/lift"] = 1.0
    assert _coefficients(fdm, names) == before and fdm["aero/coefficient/Cm_offset"] == 0.0
    for prop in ("lift", "pitch-damping", "pitch-static", "drag"):
        fdm[f"pullup/calib/{prop}"] = 1.5
    fdm["pullup/calib/pitch-offset"] = 0.01
    after = _coefficients(fdm, names)
    assert all(before[n] != 0.0 for n in names)
    assert {n: after[n] / before[n] for n in names} == pytest.approx(dict.fromkeys(names, 1.5))
    qsc = fdm["aero/qbar-psf"] * fdm["metrics/Sw-sqft"] * fdm["metrics/cbarw-ft"]
    assert fdm["aero/coefficient/Cm_offset"] == pytest.approx(0.01 * qsc)
