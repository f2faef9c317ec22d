"""Where a bare JSBSim step of the aircraft goes: the model with each part removed in turn.

Builds, in a temporary JSBSim root, copies of the aircraft with one system, the external
reactions, the ground contacts, the propulsion or one group of aerodynamic terms removed (what
the removed part computed and others read is declared as a constant instead, so the copy still
loads), and measures every copy and JSBSim's own c172p (read from the installed jsbsim package)
from the same initial condition (2000 ft, 60 kt, level), interleaved, best of the repeats.
Used by `scripts/bench.py --breakdown`.
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
import time
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path

os.environ.setdefault("JSBSIM_DEBUG", "0")
import jsbsim

from harness.common.paths import aircraft_dir
from harness.model.jsbsim_adapter import airborne_aircraft

NAME = "tandem_uav"
IC = {"ic/h-sl-ft": 2000.0, "ic/vt-kts": 60.0, "ic/theta-deg": 0.0, "ic/psi-true-deg": 0.0}
DT_S = 1.0 / 200.0
# c172p's bare step (µs) on the machine the speed targets were set on: the unit that carries a
# target in seconds over to this machine (scaled by c172p's step measured here, same run)
TARGETS_C172P_US = 5.3
AS_FLOWN = "(as a drop flies it)"  # the model without its contacts (airborne_aircraft)

# Aerodynamic term groups: a term is a <product> holding a coefficient table.
AERO_GROUPS: dict[str, Callable[[ET.Element], bool]] = {
    "aero: alpha tables": lambda p: _kind(p) == "alpha",
    "aero: beta terms": lambda p: _kind(p) == "beta",
    "aero: elevon tables": lambda p: _kind(p) == "elevon",
    "aero: rate damping": lambda p: _kind(p) == "damping",
}


def _kind(product: ET.Element) -> str:
    """The group of one coefficient term (a <product> with a table), or '' for other products."""
    table = product.find("table")
    if table is None:
        return ""
    if len(table.findall("independentVar")) == 2:
        return "elevon"
    if product.find("max") is not None or product.find("min") is not None:
        return "beta"
    props = " ".join(p.text.strip() for p in product.iter("property"))
    return "damping" if "i2vel" in props or "damping" in props else "alpha"


@dataclass(frozen=True)
class Variant:
    """One model to time: its label, JSBSim root and aircraft name."""

    label: str
    root: Path
    aircraft: str


C172P = Variant("c172p", Path(jsbsim.get_default_root_dir()), "c172p")


def _declared(system: ET.Element) -> dict[str, str]:
    """Properties a system file computes or declares, with their declared (or zero) value."""
    out = {}
    for el in system.iter():
        if el.tag == "property" and el.get("value") is not None:
            out[el.text.strip()] = el.get("value")
        elif el.tag not in ("system", "channel") and el.get("name", "").count("/"):
            out.setdefault(el.get("name"), "0")
    return out


def _stub_system(props: dict[str, str]) -> ET.Element:
    """A system that only declares constant properties."""
    system = ET.Element("system", name="breakdown-stub")
    for name, value in props.items():
        ET.SubElement(system, "property", value=value).text = name
    return system


def _strip_aero(aero: ET.Element, drop: Callable[[ET.Element], bool]) -> None:
    """Remove the matching terms, then functions left empty and pre-functions no one reads."""
    for parent in list(aero.iter()):
        for child in list(parent):
            if child.tag == "product" and drop(child):
                parent.remove(child)
    for parent in list(aero.iter()):
        for child in list(parent):
            empty = child.tag in ("function", "sum") and not list(child.iter("table"))
            if empty and (child.tag == "sum" or parent.tag == "axis"):
                parent.remove(child)
    read = {p.text.strip() for p in aero.iter("property")}
    for fn in aero.findall("function"):
        if fn.get("name") not in read:
            aero.remove(fn)


class _Copy:
    """An editable copy of the aircraft folder under a temporary root."""

    def __init__(self, root: Path, name: str) -> None:
        self.name = name
        self.dir = root / "aircraft" / name
        shutil.copytree(aircraft_dir(NAME), self.dir)
        (self.dir / f"{NAME}.xml").rename(self.dir / f"{name}.xml")
        self.main = ET.parse(self.dir / f"{name}.xml")
        self.aero = ET.parse(self.dir / "aerodynamics.xml")
        self.stubs: dict[str, str] = {}

    def remove(self, tag: str) -> None:
        root = self.main.getroot()
        root.remove(root.find(tag))

    def empty(self, tag: str) -> None:
        """Keep the element (JSBSim requires it), drop its content."""
        self.main.getroot().find(tag).clear()

    def remove_system(self, file: str) -> None:
        root = self.main.getroot()
        el = next(s for s in root.findall("system") if s.get("file") == file)
        root.remove(el)
        self.stubs.update(_declared(ET.parse(self.dir / "Systems" / f"{file}.xml").getroot()))

    def save(self) -> None:
        root = self.main.getroot()
        if self.stubs:
            root.insert(list(root).index(root.find("aerodynamics")), _stub_system(self.stubs))
        self.main.write(self.dir / f"{self.name}.xml", encoding="utf-8", xml_declaration=True)
        self.aero.write(self.dir / "aerodynamics.xml", encoding="utf-8", xml_declaration=True)


def _removals() -> Iterator[tuple[str, Callable[[_Copy], None]]]:
    """(label, edit) of every part removed in turn."""
    main = ET.parse(aircraft_dir(NAME) / f"{NAME}.xml").getroot()
    for system in main.findall("system"):
        file = system.get("file")
        yield f"system: {file}", lambda c, f=file: c.remove_system(f)
    yield "external reactions", lambda c: c.remove("external_reactions")
    yield f"ground contacts {AS_FLOWN}", lambda c: c.empty("ground_reactions")

    def no_propulsion(c: _Copy) -> None:
        c.remove("propulsion")
        c.stubs.update(
            {
                "propulsion/engine[0]/propeller-rpm": "0",
                "propulsion/engine[0]/thrust-lbs": "0",
                "fcs/throttle-cmd-norm": "0",
            }
        )

    yield "propulsion (motor, propeller)", no_propulsion
    for label, drop in AERO_GROUPS.items():
        yield label, lambda c, d=drop: _strip_aero(c.aero.getroot(), d)


@contextmanager
def variants() -> Iterator[list[Variant]]:
    """The full model, every copy with one part removed, and c172p, in a temporary root."""
    with tempfile.TemporaryDirectory(prefix="pullup-breakdown-") as tmp:
        root = Path(tmp)
        shutil.copytree(aircraft_dir(NAME), root / "aircraft" / NAME)
        out = [Variant("full model (as JSBSim's tools load it)", root, NAME)]
        edits = list(_removals())
        for i, (label, edit) in enumerate(edits):
            copy = _Copy(root, f"variant{i}")
            edit(copy)
            copy.save()
            out.append(Variant(f"without {label}", root, copy.name))
        core = _Copy(root, "core")
        for _, edit in edits:
            edit(core)
        core.save()
        out.append(Variant("without all of the above", root, core.name))
        out.append(replace(C172P, label="c172p (JSBSim's own)"))
        yield out


def load(variant: Variant) -> jsbsim.FGFDMExec:
    """A loaded FDM of the variant at the common initial condition."""
    fdm = jsbsim.FGFDMExec(str(variant.root), None)
    fdm.set_debug_level(0)
    fdm.set_dt(DT_S)
    if not fdm.load_model(variant.aircraft):
        raise RuntimeError(f"JSBSim could not load {variant.label}")
    return fdm


def start(fdm: jsbsim.FGFDMExec) -> None:
    """Reset to the common initial condition."""
    fdm.reset_to_initial_conditions(0)
    for key, value in IC.items():
        fdm[key] = value
    fdm.run_ic()


def measure(
    models: list[Variant], steps: int = 2000, repeats: int = 15, chunk: int = 20
) -> list[tuple[str, float]]:
    """(label, CPU µs per bare `run()`) of every variant over the same `steps` from the common
    initial condition. The flights advance in lockstep, `chunk` steps of each variant in turn,
    so that a disturbance from other processes on a shared machine hits them alike (in a rotating
    order, so that none always runs first, after Python's own work); each chunk
    keeps its fastest repeat, and a variant's figure is the sum of those over the flight."""
    fdms = [load(v) for v in models]
    n = steps // chunk
    best = [[math.inf] * n for _ in fdms]
    clock = time.process_time_ns
    for rep in range(repeats):
        for fdm in fdms:
            start(fdm)
        for k in range(n):
            first = (rep + k) % len(fdms)  # rotate the order: no variant always runs first
            for i in (*range(first, len(fdms)), *range(first)):
                run = fdms[i].run
                t0 = clock()
                for _ in range(chunk):
                    run()
                best[i][k] = min(best[i][k], clock() - t0)
    return [(v.label, sum(b) / (n * chunk) * 1e-3) for v, b in zip(models, best)]


def breakdown(**kwargs: int) -> list[tuple[str, float]]:
    """`measure` of the full model, each copy with a part removed, and c172p."""
    with variants() as models:
        return measure(models, **kwargs)


def versus_c172p(**kwargs: int) -> tuple[float, float]:
    """µs/step of the shipped model as a drop loads it (`airborne_aircraft`) and of c172p,
    measured interleaved (`measure`)."""
    with airborne_aircraft(aircraft_dir(NAME)) as aircraft_path:
        models = [Variant(f"model {AS_FLOWN}", aircraft_path.parent, NAME), C172P]
        (_, ours), (_, c172p) = measure(models, **kwargs)
    return ours, c172p


def c172p_us(**kwargs: int) -> float:
    """µs/step of c172p alone (`measure`): this machine's speed now."""
    return measure([C172P], **kwargs)[0][1]


def table(rows: list[tuple[str, float]]) -> str:
    """The breakdown as text: µs/step of each variant and the share the removed part costs."""
    full = rows[0][1]
    lines = [f"{'component removed':46}{'µs/step':>9}{'share':>8}"]
    for label, us in rows:
        share = "" if label.startswith(("c172p", "full")) else f"{1 - us / full:8.1%}"
        lines.append(f"{label:46}{us:9.2f}{share:>8}")
    return "\n".join(lines)
