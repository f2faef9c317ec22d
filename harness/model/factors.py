"""The calibration factors of the aircraft interface (docs/aircraft-interface.md,
docs/calibration.md): bounded multipliers on the aerodynamic coefficient groups and the thrust,
and one additive pitching-moment increment, each a JSBSim property that
`Systems/calibration.xml` declares with the aircraft's own value (1 or 0 leave it as generated).

The generator (harness/design/writers.py) multiplies each coefficient term by its
factor's property as the last item of the term's product, and appends the Cm_offset term last
on the PITCH axis, so that at the neutral values every term and every axis sum is bit-identical
(x * 1.0 and x + 0.0 are exact); `aircraft adapt` does the same to an existing model
(harness/design/adapt.py). The thrust factors act through the thrust-scale force of the
main file: (pullup/scale/thrust x factor - 1) x thrust, the factor `thrust` when the propeller
pushes, `windmill_drag` when it brakes.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass


@dataclass(frozen=True)
class Factor:
    """A calibration factor of the aircraft (`pullup-jsb calibrate`, docs/calibration.md): its
    name, its JSBSim property, what it multiplies (or, `additive`, adds to: a coefficient
    increment, neutral at 0) and the terms it acts on, as (axis, kind) pairs: kind `static` (the
    α table), `control` (a control surface's increment) or a rate `p`/`q`/`r` (damping)."""

    name: str
    prop: str
    what: str
    terms: tuple[tuple[str, str], ...] = ()
    additive: bool = False

    @property
    def neutral(self) -> float:
        """The value that leaves the aircraft as it is (0 for an offset, else 1)."""
        return 0.0 if self.additive else 1.0


FACTORS = (
    Factor("lift", "pullup/calib/lift", "CL(alpha), the lift's alpha table", (("LIFT", "static"),)),
    Factor("drag", "pullup/calib/drag", "CD(alpha), the drag's alpha table", (("DRAG", "static"),)),
    Factor(
        "pitch_static",
        "pullup/calib/pitch-static",
        "Cm(alpha), the pitching moment's alpha table",
        (("PITCH", "static"),),
    ),
    Factor(
        "pitch_damping", "pullup/calib/pitch-damping", "Cm_q, the pitch damping", (("PITCH", "q"),)
    ),
    Factor(
        "elevon_pitch",
        "pullup/calib/elevon-pitch",
        "the control surfaces' Cm",
        (("PITCH", "control"),),
    ),
    Factor(
        "elevon_lift",
        "pullup/calib/elevon-lift",
        "the control surfaces' CL",
        (("LIFT", "control"),),
    ),
    Factor(
        "elevon_roll",
        "pullup/calib/elevon-roll",
        "the control surfaces' Cl (roll)",
        (("ROLL", "control"),),
    ),
    Factor("roll_damping", "pullup/calib/roll-damping", "Cl_p, the roll damping", (("ROLL", "p"),)),
    Factor("thrust", "pullup/calib/thrust", "the propeller's positive thrust"),
    Factor(
        "windmill_drag",
        "pullup/calib/windmill-drag",
        "the propeller's negative thrust (windmilling at low throttle in the dive)",
    ),
    Factor(
        "pitch_offset",
        "pullup/calib/pitch-offset",
        "a Cm increment to the pitching moment (aero/coefficient/Cm_offset)",
        additive=True,
    ),
)
FACTOR_NAMES = tuple(f.name for f in FACTORS)
#: The pitching-moment term of the additive pitch_offset factor.
CM_OFFSET = "aero/coefficient/Cm_offset"


def factor_named(name: str) -> Factor:
    """The factor called `name` (KeyError when there is none)."""
    return {f.name: f for f in FACTORS}[name]


def term_factor(axis: str, kind: str) -> Factor | None:
    """The scale factor acting on a coefficient term of `axis` (DRAG, LIFT, PITCH, ...) and
    `kind` (static, control, p, q, r, beta), or None."""
    return next((f for f in FACTORS if (axis, kind) in f.terms), None)


CONTROL_WORDS = ("elev", "aileron")  # elevator, elevon, aileron position properties


def term_kind(reads: set[str]) -> str:
    """The kind of a coefficient term from the properties it reads: a pitch or roll control
    surface's position (elevator, elevon, aileron; flaps are part of the static terms), a body
    rate (damping), sideslip, else the static alpha table."""
    if any(
        p.startswith("fcs/") and "pos" in p and any(s in p for s in CONTROL_WORDS) for p in reads
    ):
        return "control"
    for rate in "pqr":
        if any(p.startswith(f"velocities/{rate}-") for p in reads):
            return rate
    return "beta" if any("beta" in p for p in reads) else "static"


def calibration_xml(values: Mapping[str, float] | None = None, note: str = "") -> str:
    """Systems/calibration.xml: every factor's property with its value (`values` by factor
    name; the neutral value for the rest), `note` a comment line on where the values come
    from."""
    values = values or {}
    lines = []
    for f in FACTORS:
        lines.append(f"  <!-- {f.name}: {'adds' if f.additive else 'multiplies'} {f.what} -->\n")
        lines.append(
            f'  <property value="{values.get(f.name, f.neutral)!r}"> {f.prop} </property>\n'
        )
    source = note or "the aircraft as generated: every factor neutral (1, the offset 0)"
    return (
        '<?xml version="1.0" encoding="utf-8"?>\n<!--\n  Calibration factors (pullup-jsb, '
        f'docs/calibration.md).\n  Values: {source}.\n-->\n<system name="calibration">\n'
        + "".join(lines)
        + "</system>\n"
    )
