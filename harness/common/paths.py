"""Where the shipped aircraft and data live, in a source checkout and in an installed wheel."""

from __future__ import annotations

from pathlib import Path

_PACKAGE_DIR = Path(__file__).resolve().parents[1]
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


def shipped_aircraft() -> list[str]:
    """The names of the aircraft the package ships (its aircraft/ folders)."""
    root = resource_root() / "aircraft"
    return sorted(p.name for p in root.iterdir() if (p / f"{p.name}.xml").is_file())


def data_dir() -> Path:
    """The shipped data folder (studies, gains, aerodynamic tables, sample logs)."""
    return resource_root() / "data"


def default_study_path() -> Path:
    """The study file holding the paper's defaults."""
    return data_dir() / "studies" / "paper.toml"


def default_gains_path() -> Path:
    """The shipped default gains."""
    return data_dir() / "gains" / "default.json"


def checkout_root(start: Path) -> Path | None:
    """The pullup-jsb source checkout holding `start` (a folder with pyproject.toml, harness/
    and data/), or None."""
    for folder in (start, *start.parents):
        project = folder / "pyproject.toml"
        layout = (folder / "harness").is_dir() and (folder / "data").is_dir()
        if layout and project.is_file() and 'name = "pullup-jsb"' in project.read_text("utf-8"):
            return folder
    return None


def shadowed_checkout_note(study_path: Path, cwd: Path | None = None) -> str | None:
    """When an installed (non-editable) copy's data is in use and the working folder is in a
    checkout whose study or aircraft differ from it, one sentence saying so; else None."""
    root = resource_root()
    checkout = checkout_root((cwd or Path.cwd()).resolve())
    if checkout is None or checkout.resolve() == root.resolve():
        return None
    if not Path(study_path).resolve().is_relative_to(root.resolve()):
        return None  # the user named their own study file
    edited = [
        rel
        for rel in ("data", "aircraft")
        if tree_digest(checkout / rel) != tree_digest(root / rel)
    ]
    if not edited:
        return None
    folders = " and ".join(f"{e}/" for e in edited)
    return (
        f"the installed copy's data is used, but {checkout} has its own ({folders} "
        f"{'differ' if len(edited) > 1 else 'differs'} from it); pass --study "
        f"{checkout / 'data/studies/paper.toml'} or install with pip install -e {checkout}"
    )


def tree_digest(folder: Path, pattern: str = "*") -> str:
    """SHA-256 over the relative names and bytes of every file under `folder` whose name
    matches `pattern` (all by default)."""
    import hashlib  # only when a digest is asked for (not for --help)

    digest = hashlib.sha256()
    for path in sorted(p for p in folder.rglob(pattern) if p.is_file()):
        digest.update(str(path.relative_to(folder)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()
