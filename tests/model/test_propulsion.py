"""Physics tests of the propulsion model (APC 14x8.5E on an A4130-360 brushless motor).

The propeller is run in a "wind tunnel": JSBSim's four integrators are switched off
(``simulation/integrator/*`` = 0), so the aircraft keeps its initial airspeed while the
propeller-rpm state still integrates. Expectations are computed by hand from the CSV table.
"""

from __future__ import annotations

import csv
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

os.environ["JSBSIM_DEBUG"] = "0"
import jsbsim

from tests.model.regeneration import assert_same_file

REPO = Path(__file__).resolve().parents[2]
AIRCRAFT = REPO / "aircraft" / "tandem_uav"
TABLE = REPO / "data" / "aero" / "propeller.csv"
DT = 1.0 / 240.0
LBF = 4.448222  # N per lbf
FPS = 0.3048  # m/s per ft/s
SLUG_FT3 = 515.3788  # kg/m^3 per slug/ft^3
D = 14.0 * 0.0254  # propeller diameter, m
KV, VMAX = 360.0, 22.2  # motor rpm/V and full-throttle volts (Engines/a4130_360kv.xml)
FREEZE = [
    "simulation/integrator/rate/rotational",
    "simulation/integrator/rate/translational",
    "simulation/integrator/position/rotational",
    "simulation/integrator/position/translational",
]
MINIMAL_AERO = """<?xml version="1.0"?>
<aerodynamics>
  <axis name="DRAG">
    <function name="aero/coefficient/CD_test">
      <product> <property>aero/qbar-psf</property> <value>0.0</value> </product>
    </function>
  </axis>
</aerodynamics>
"""


@pytest.fixture(scope="module")
def root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Throwaway copy of the aircraft folder, with a zero-force aero file if none exists yet."""
    base = tmp_path_factory.mktemp("jsb")
    dest = base / "aircraft" / "tandem_uav"
    shutil.copytree(AIRCRAFT, dest)
    if not (dest / "aerodynamics.xml").exists():
        (dest / "aerodynamics.xml").write_text(MINIMAL_AERO, encoding="utf-8")
    return base


def table() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(J, C_T, C_P) from the committed CSV."""
    with TABLE.open(encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    return tuple(np.array([float(r[k]) for r in rows]) for k in ("J", "C_T", "C_P"))


def zero_j(j: np.ndarray, c: np.ndarray) -> float:
    """First J at which ``c`` crosses zero going down (linear interpolation)."""
    k = int(np.argmax(c <= 0))
    return float(j[k - 1] + (j[k] - j[k - 1]) * c[k - 1] / (c[k - 1] - c[k]))


def tunnel(
    root: Path,
    v_ms: float,
    throttle: float,
    seconds: float = 2.0,
    spin: float = 0.0,
    freewheel: bool = False,
    h_ft: float = 0.0,
) -> dict[str, float]:
    """Run the engine at a frozen airspeed ``v_ms`` (m/s) and return the final state (SI).

    ``spin`` > 0: throttle ``spin`` for the first 0.25 s (gives the propeller an initial rpm).
    ``freewheel``: an open-coil ESC at zero throttle, throttle-pos = rpm / (Kv * Vmax).
    """
    fdm = jsbsim.FGFDMExec(str(root), None)
    fdm.set_debug_level(0)
    fdm.set_dt(DT)
    fdm.load_model("tandem_uav")
    fdm["ic/h-sl-ft"] = h_ft
    fdm["ic/u-fps"] = v_ms / FPS
    fdm.run_ic()
    for prop in FREEZE:
        fdm[prop] = 0
    while fdm.get_sim_time() < seconds:
        cmd = spin if fdm.get_sim_time() < 0.25 and spin > 0 else throttle
        if freewheel and cmd == 0.0:
            cmd = fdm["propulsion/engine/propeller-rpm"] / (KV * VMAX)
        fdm["fcs/throttle-cmd-norm"] = cmd
        fdm.run()
    return {
        "rpm": fdm["propulsion/engine/propeller-rpm"],
        "thrust": fdm["propulsion/engine/thrust-lbs"] * LBF,
        "J": fdm["propulsion/engine/advance-ratio"],
        "rho": fdm["atmosphere/rho-slugs_ft3"] * SLUG_FT3,
        "v": fdm["velocities/u-aero-fps"] * FPS,
    }


def hand_thrust(state: dict[str, float]) -> float:
    """C_T(J) * rho * n^2 * D^4 (N) from the CSV table at the state's J and rpm."""
    j, ct, _ = table()
    n = state["rpm"] / 60.0
    return float(np.interp(state["J"], j, ct)) * state["rho"] * n**2 * D**4


def test_static_full_throttle(root: Path) -> None:
    """Static, sea level, full throttle: 7500 +- 500 rpm and thrust = C_T(0) rho n^2 D^4."""
    s = tunnel(root, 0.0, 1.0, seconds=1.5)
    assert 7000.0 <= s["rpm"] <= 8000.0
    assert s["thrust"] == pytest.approx(hand_thrust(s), rel=0.01)
    _, ct, _ = table()
    static = ct[0] * 1.225 * (s["rpm"] / 60.0) ** 2 * D**4
    assert s["thrust"] == pytest.approx(static, rel=0.01)
    assert 20.0 < s["thrust"] < 40.0


def test_thrust_falls_with_airspeed_and_crosses_zero_at_table_j(root: Path) -> None:
    """Full-throttle thrust decreases with V and changes sign at the table's zero-thrust J."""
    speeds = [0.0, 10.0, 20.0, 28.0, 32.0, 36.0, 40.0]
    states = [tunnel(root, v, 1.0) for v in speeds]
    thrust = np.array([s["thrust"] for s in states])
    assert np.all(np.diff(thrust) < 0)
    k = int(np.argmax(thrust <= 0))
    assert 0 < k < len(states)
    a, b = states[k - 1], states[k]
    j_cross = a["J"] + (b["J"] - a["J"]) * a["thrust"] / (a["thrust"] - b["thrust"])
    j, ct, _ = table()
    assert j_cross == pytest.approx(zero_j(j, ct), abs=0.02)
    for s in states:
        assert s["thrust"] == pytest.approx(hand_thrust(s), rel=0.02, abs=0.05)


def test_windmilling_prop_drags(root: Path) -> None:
    """Freewheeling at 50 m/s: windmills at about the zero-power J, thrust negative (drag)."""
    s = tunnel(root, 50.0, 0.0, seconds=3.0, spin=0.04, freewheel=True)
    j, _, cp = table()
    assert s["J"] == pytest.approx(zero_j(j, cp), abs=0.05)
    assert s["thrust"] < -1.0
    assert s["thrust"] == pytest.approx(hand_thrust(s), rel=0.02)


def test_zero_throttle_freewheels_then_the_esc_diodes_brake(root: Path) -> None:
    """Throttle 0 through the model's ESC (Systems/esc.xml): below the pack's back-EMF speed
    (Kv·Vmax = 7992 rpm) the propeller windmills freely at C_P = 0 (J = 0.80 in the table);
    faster, the diodes clamp the motor voltage and brake: J rises and the drag grows."""
    j, _, cp = table()
    free = tunnel(root, 30.0, 0.0, seconds=3.0, spin=0.04)
    assert free["rpm"] < KV * VMAX
    assert free["J"] == pytest.approx(zero_j(j, cp), abs=0.02)
    braked = tunnel(root, 50.0, 0.0, seconds=3.0, spin=0.04)
    assert braked["rpm"] > KV * VMAX
    assert braked["J"] > zero_j(j, cp) + 0.1
    assert braked["thrust"] < free["thrust"] - 5.0
    assert braked["thrust"] == pytest.approx(hand_thrust(braked), rel=0.02)


def test_stopped_prop_does_not_start_windmilling(root: Path) -> None:
    """A propeller at 0 rpm stays (almost) stopped in a 40 m/s flow: JSBSim needs an rpm."""
    s = tunnel(root, 40.0, 0.0, seconds=2.0, freewheel=True)
    assert s["rpm"] < 1.0
    assert abs(s["thrust"]) < 0.01


@pytest.mark.slow  # regenerates the committed propeller tables
def test_generator_is_deterministic(tmp_path: Path) -> None:
    """Two regenerations give identical bytes, equal to the committed files (propeller.png by
    its pixels: its bytes depend on the PNG encoder's zlib, tests/model/regeneration.py)."""
    import sys

    sys.path.insert(0, str(REPO / "scripts"))
    from tables import propeller

    first = propeller.generate(tmp_path / "a")
    second = propeller.generate(tmp_path / "b")
    for p, q in zip(first, second, strict=True):
        assert p.read_bytes() == q.read_bytes()
        assert_same_file(REPO / p.relative_to(tmp_path / "a"), p)
