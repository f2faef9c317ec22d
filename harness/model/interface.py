"""The aircraft interface: what the harness needs from a JSBSim aircraft
(docs/aircraft-interface.md).

`REQUIREMENTS` lists each property the harness reads or writes, what it is for and which system
file the harness can supply (`pullup-jsb aircraft adapt` adds those); `check_interface` reports
what a loaded aircraft lacks against it, each finding naming file and line.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from xml.etree.ElementTree import Element

import jsbsim

from harness.model.factors import FACTORS
from harness.model.jsbsim_adapter import POINT_MASSES
from harness.model.signals import FRAME


@dataclass(frozen=True)
class Requirement:
    """A property of the interface: its name, what the harness does with it, and the system
    file (under Systems/) that provides it, or "" when the aircraft itself must."""

    prop: str
    purpose: str
    system: str = ""


REQUIREMENTS = (
    Requirement("fcs/elevator-cmd-norm", "pitch command the harness writes (+1 = 30 deg TED)"),
    Requirement("fcs/aileron-cmd-norm", "roll command the harness writes (+1 = roll right)"),
    Requirement("fcs/throttle-cmd-norm", "throttle command the harness writes (0..1)"),
    Requirement(
        "fcs/elevator-cmd-deg",
        "degrees of a unit pitch command (export-fcs reads its gain)",
        "elevons",
    ),
    Requirement(
        "fcs/elevon-left-pos-deg",
        "left surface deflection the harness logs (elevator + aileron)",
        "elevons",
    ),
    Requirement(
        "fcs/elevon-right-pos-deg",
        "right surface deflection the harness logs (elevator - aileron)",
        "elevons",
    ),
    Requirement(
        "pullup/servo/deadzone-deg", "servo dead zone the perturbation cases scale", "elevons"
    ),
    Requirement(
        "pullup/scale/aero",
        "factor on every aerodynamic coefficient (perturbation)",
        "perturbation",
    ),
    Requirement(
        "pullup/scale/thrust", "factor on the propeller thrust (perturbation)", "perturbation"
    ),
    *(Requirement(f.prop, f"calibration factor: {f.what}", "calibration") for f in FACTORS),
    Requirement("pullup/tether/engaged", "release fitting of the hang phase (1 = held)", "tether"),
    Requirement("pullup/tether/anchor-alt-ft", "release fitting's anchor altitude", "tether"),
    Requirement("pullup/tether/theta-rad", "release fitting's hold pitch", "tether"),
    Requirement("pullup/tether/phi-rad", "release fitting's hold roll", "tether"),
    *(Requirement(s.prop, "sensed signal the pull-up logic flies on", "sensors") for s in FRAME),
    *(
        Requirement(s.noise_property, "sensor noise standard deviation the harness sets", "sensors")
        for s in FRAME
    ),
    Requirement(
        "propulsion/engine[0]/propeller-rpm", "propeller speed (logged; the ESC freewheels on it)"
    ),
)
#: Only for an electric engine 0 (JSBSim's brushless_dc_motor shorts its coil at throttle 0).
ESC = Requirement(
    "fcs/esc-throttle-norm", "zero-throttle ESC: the motor freewheels instead of braking", "esc"
)
ELECTRIC = ("brushless_dc_motor", "electric_engine")


@dataclass(frozen=True)
class Gap:
    """One thing an aircraft lacks: the file and line to look at, and what is missing."""

    path: Path
    line: int | None
    message: str


def _line(element: Element | None) -> int | None:
    return getattr(element, "sourceline", None) if element is not None else None


def missing_properties(fdm: jsbsim.FGFDMExec, electric: bool) -> list[Requirement]:
    """The requirements whose property the loaded model lacks (the ESC's only when the engine
    is `electric`)."""
    pm = fdm.get_property_manager()
    return [r for r in (*REQUIREMENTS, *([ESC] if electric else ())) if not pm.hasNode(r.prop)]


def function_reads(fn: Element, shared: dict[str, Element]) -> set[str]:
    """Every property a function reads, the pre-functions it reads expanded."""
    out: set[str] = set()
    for p in fn.iter("property"):
        name = (p.text or "").strip()
        nested = name in shared and shared[name] is not fn
        out |= function_reads(shared[name], shared) if nested else {name}
    return out


def unscaled_functions(aero: Element) -> list[Element]:
    """The coefficient functions of an <aerodynamics> element that do not read
    pullup/scale/aero (directly or through a pre-function)."""
    shared = {fn.get("name"): fn for fn in aero.findall("function")}
    return [
        fn
        for axis in aero.findall("axis")
        for fn in axis.findall("function")
        if "pullup/scale/aero" not in function_reads(fn, shared)
    ]


def check_interface(
    main: Path, main_root: Element, trees: dict[Path, Element], fdm: jsbsim.FGFDMExec | None
) -> list[Gap]:
    """What the aircraft lacks against the interface: properties (at the main file's <system>
    list, naming the system the harness would add), unscaled aerodynamic functions (their own
    line), the six point masses, the sensors include that export-fcs needs."""
    gaps = []
    systems = main_root.findall("system")
    anchor = _line(systems[-1] if systems else main_root)
    electric = any(t.tag in ELECTRIC for t in trees.values())
    if fdm is not None:
        for r in missing_properties(fdm, electric):
            fix = f" (the harness's Systems/{r.system}.xml provides it)" if r.system else ""
            gaps.append(Gap(main, anchor, f"no {r.prop}: {r.purpose}{fix}"))
    for path, root in trees.items():
        aero = root if root.tag == "aerodynamics" else root.find("aerodynamics")
        if aero is not None:
            gaps += [
                Gap(
                    path,
                    _line(fn),
                    f"function {fn.get('name')} is not multiplied by "
                    "pullup/scale/aero (the aerodynamic perturbation)",
                )
                for fn in unscaled_functions(aero)
            ]
    mb = main_root.find("mass_balance")
    masses = main_root.findall("mass_balance/pointmass")
    empty = float(mb.findtext("emptywt") or 0) if mb is not None else 0.0
    if len(masses) < POINT_MASSES or empty != 0.0:
        gaps.append(
            Gap(
                main,
                _line(mb),
                f"the empty mass is not carried by the first "
                f"{POINT_MASSES} point masses (emptywt {empty:g}, {len(masses)} point "
                "masses): the mass-and-inertia perturbation scales those six",
            )
        )
    if not any(s.get("file") == "sensors" for s in systems):
        gaps.append(
            Gap(
                main,
                anchor,
                'no <system file="sensors"/> (export-fcs puts the controller just before it)',
            )
        )
    return gaps
