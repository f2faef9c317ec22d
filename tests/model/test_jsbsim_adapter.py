"""The JSBSim boundary's airborne copy: a drop loads the aircraft without its ground contacts
(harness/model/jsbsim_adapter.py `airborne_aircraft`) and flies bit for bit as with them."""

from __future__ import annotations

import shutil
from pathlib import Path

import defusedxml.ElementTree as SafeET
import pytest

from harness.common.errors import UserError
from harness.common.paths import jsbsim_root
from harness.flight.simulation import DropSetup, DropSimulator
from harness.model import jsbsim_adapter
from harness.model.jsbsim_adapter import (
    AircraftFileError,
    InitialState,
    JSBSimAircraft,
    airborne_aircraft,
)

NAME = "tandem_uav"


def _children(main: Path) -> list[str]:
    """The main file's top-level elements as text, but for the ground reactions."""
    top = SafeET.parse(main).getroot()
    return [SafeET.tostring(el) for el in top if el.tag != "ground_reactions"]


def _copy(tmp_path: Path) -> Path:
    folder = tmp_path / "aircraft" / NAME
    shutil.copytree(jsbsim_root() / "aircraft" / NAME, folder)
    return folder


def test_the_airborne_copy_only_empties_the_ground_reactions_and_is_gone_after_load() -> None:
    folder = jsbsim_root() / "aircraft" / NAME
    with airborne_aircraft(folder) as path:
        copy = path / NAME
        assert path != jsbsim_root() / "aircraft"
        ground = SafeET.parse(copy / f"{NAME}.xml").getroot().find("ground_reactions")
        assert ground is not None and len(ground) == 0 and not ground.attrib
        assert _children(copy / f"{NAME}.xml") == _children(folder / f"{NAME}.xml")
        others = sorted(p.name for p in folder.iterdir() if p.name != f"{NAME}.xml")
        assert sorted(p.name for p in copy.iterdir() if p.name != f"{NAME}.xml") == others
        assert all((copy / name).resolve() == (folder / name).resolve() for name in others)
    assert not path.exists()


def test_contacts_stay_when_a_file_of_the_aircraft_names_their_properties(tmp_path) -> None:
    folder = _copy(tmp_path)
    (folder / "Systems" / "gear.xml").write_text(
        '<system name="gear"><fcs_function name="gear/down"><function>'
        "<property>gear/unit[0]/WOW</property></function></fcs_function></system>"
    )
    with airborne_aircraft(tmp_path / "aircraft" / NAME) as path:
        assert path == tmp_path / "aircraft"


def test_an_aircraft_without_contacts_loads_from_its_own_folder(tmp_path) -> None:
    main = _copy(tmp_path) / f"{NAME}.xml"
    text = main.read_text()
    start, end = text.index("<ground_reactions>"), text.index("</ground_reactions>")
    main.write_text(text[:start] + "<ground_reactions/>" + text[end + len("</ground_reactions>") :])
    with airborne_aircraft(tmp_path / "aircraft" / NAME) as path:
        assert path == tmp_path / "aircraft"


@pytest.fixture(scope="module")
def with_contacts(study) -> DropSimulator:
    """A simulator of the aircraft loaded as it is, contacts and all."""
    patch = pytest.MonkeyPatch()
    patch.setattr(jsbsim_adapter, "_main_without_contacts", lambda folder: None)
    sim = DropSimulator(study)
    patch.undo()
    return sim


@pytest.mark.parametrize("factor", [0.0, 0.2, -0.2])
def test_a_drop_flies_bit_for_bit_as_with_the_contacts(
    simulator, with_contacts, default_gains, factor
) -> None:
    assert with_contacts.aircraft.get("gear/num-units") == 4
    assert simulator.aircraft.get("gear/num-units") == 0
    setup = DropSetup(factor=factor)
    lean = simulator.run(default_gains, setup, record=True)
    full = with_contacts.run(default_gains, setup, record=True)
    assert lean.success and full.success
    assert lean.series.rows == full.series.rows
    assert lean.summary() == full.summary()


def test_a_windy_or_moving_start_resets_the_same_instance(simulator, default_gains) -> None:
    """No reload after a steady wind or a moving start: the canonical initial conditions
    (harness/model/canonical_ic.xml) clear what they leave, and the flights that follow stay
    those of a fresh instance (tests/flight/test_simulation.py)."""
    fdm = simulator.aircraft.fdm
    moving = InitialState(600.0, 2.0, -75.0, 80.0, u_mps=3.0, q_dps=5.0)
    for setup in (DropSetup(wind_speed_mps=6.0), DropSetup(initial=moving), DropSetup()):
        simulator.run(default_gains, setup)
        assert simulator.aircraft.fdm is fdm


def test_an_unreadable_main_file_is_one_sentence(tmp_path) -> None:
    main = _copy(tmp_path) / f"{NAME}.xml"
    main.write_text(main.read_text() + "<oops")
    with pytest.raises(AircraftFileError, match=r"cannot be read .*aircraft check") as error:
        JSBSimAircraft(tmp_path / "aircraft" / NAME, 0.005)
    assert isinstance(error.value, UserError) and str(main) in str(error.value)


def test_a_model_jsbsim_cannot_load_is_one_sentence_and_jsbsim_stays_quiet(tmp_path, capfd) -> None:
    """JSBSim's messages would name the airborne copy's temporary file: the sentence points to
    `aircraft check`, which reads the aircraft's own files."""
    main = _copy(tmp_path) / f"{NAME}.xml"
    main.write_text(main.read_text().replace('file="aerodynamics"', 'file="missing"'))
    loads = f"could not load aircraft '{NAME}'.*aircraft check"
    with pytest.raises(AircraftFileError, match=loads):
        JSBSimAircraft(tmp_path / "aircraft" / NAME, 0.005)
    printed = capfd.readouterr()
    assert printed.out == "" and printed.err == ""
