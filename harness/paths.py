"""Where the shipped aircraft and data live, in a source checkout and in an installed wheel."""

from __future__ import annotations

from pathlib import Path

_PACKAGE_DIR = Path(__file__).resolve().parent
_INSTALLED_RESOURCES = _PACKAGE_DIR / "_resources"


def resource_root() -> Path:
    """The folder holding `aircraft/` and `data/`: the wheel's copy, else the repository top."""
    if _INSTALLED_RESOURCES.is_dir():
        return _INSTALLED_RESOURCES
    return _PACKAGE_DIR.parent


def jsbsim_root() -> Path:
    """The JSBSim root folder: it holds `aircraft/<name>/<name>.xml`."""
    return resource_root()


def aircraft_dir(name: str = "tandem_uav") -> Path:
    """The self-contained folder of one aircraft."""
    return resource_root() / "aircraft" / name


def data_dir() -> Path:
    """The shipped data folder (studies, gains, aerodynamic tables, sample logs)."""
    return resource_root() / "data"


def default_study_path() -> Path:
    """The study file holding the paper's defaults."""
    return data_dir() / "studies" / "paper.toml"


def default_gains_path() -> Path:
    """The shipped default gains."""
    return data_dir() / "gains" / "default.json"
