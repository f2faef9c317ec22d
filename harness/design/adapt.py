"""`pullup-jsb aircraft adapt`: a copy of an existing JSBSim aircraft that satisfies the aircraft
interface (docs/aircraft-interface.md), the user's files otherwise as they were.

Every change is an insertion or a small text edit of the copy, listed in the returned `changes`:
the engine and system files the model pulls from its JSBSim root copied in (self-contained
folder), the harness's systems added (perturbation, release fitting, sensors) with an
`elevons` system that logs the model's own surfaces as the equivalent elevons, every
aerodynamic function multiplied by `pullup/scale/aero`, the thrust-scale force and the release
fitting's tether at the empty CG, the empty mass and inertia moved into six point masses (the
mass-and-inertia perturbation scales them), <output> elements moved to directive files.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path
from xml.etree.ElementTree import Element

from harness.common.errors import UserError
from harness.config.study import ServoConfig
from harness.design.folder import (
    HARNESS_SYSTEMS,
    REFERENCE_AIRCRAFT,
    copy_harness_files,
)
from harness.design.writers import fmt, harness_reactions_xml, point_masses_xml
from harness.model.aircraft_check import check_aircraft, model_folder, parse_or_refuse
from harness.model.factors import CM_OFFSET, factor_named, term_factor, term_kind
from harness.model.interface import function_reads, unscaled_functions
from harness.model.jsbsim_adapter import si_value

SCALE = "<property>pullup/scale/aero</property>"


class AdaptError(UserError):
    """An aircraft that cannot be adapted."""


ELEVONS = """<?xml version="1.0" encoding="utf-8"?>
<!--
  The harness's view of this aircraft's control surfaces (pullup-jsb aircraft adapt).
  The harness commands fcs/elevator-cmd-norm and fcs/aileron-cmd-norm (the model's own flight
  control turns them into surface deflections), reads the unit command's degrees from
  fcs/elevator-cmd-deg and logs fcs/elevon-left-pos-deg / fcs/elevon-right-pos-deg, here the
  equivalent elevons of the model's surfaces: elevator + aileron, elevator - aileron.
  The unit command's degrees are the study's servo travel; pullup/servo/deadzone-deg (the study's
  nominal width) is declared for the perturbation cases but acts on nothing: the model's own
  actuators have no dead zone.
-->
<system name="elevons">
  <property value="{deadzone}"> pullup/servo/deadzone-deg </property>
  <channel name="pullup-jsb interface">
    <pure_gain name="fcs/elevator-cmd-deg">
      <input>fcs/elevator-cmd-norm</input>
      <gain>{travel}</gain>
    </pure_gain>
    <summer name="fcs/elevon-left-pos-deg">
      <input>fcs/elevator-pos-deg</input>
      <input>{left}</input>
    </summer>
    <summer name="fcs/elevon-right-pos-deg">
      <input>fcs/elevator-pos-deg</input>
      <input>{right}</input>
    </summer>
  </channel>
</system>
"""

ADAPT_NOTE = (
    "    <!-- pullup-jsb aircraft adapt: the release fitting at the empty CG, the "
    "thrust-scale force at engine 0's propeller. -->\n"
)


def _text_with_lines(path: Path) -> list[str]:
    return path.read_text("utf-8").splitlines(keepends=True)


def _multiply(lines: list[str], fn: Element, prop: str) -> None:
    """Multiply one function by `prop`, in place: a property line after the function's first
    <product> tag, or its body put in a <product>."""
    tag = f"<property>{prop}</property>"
    i = fn.sourceline - 1
    body = [c for c in fn if c.tag != "description"]
    if body and body[0].tag == "product":
        j = body[0].sourceline - 1
        lines[j] = re.sub(r"(<product\s*>)", rf"\1 {tag}", lines[j], count=1)
    else:
        k = next(n for n in range(i, len(lines)) if "</function>" in lines[n])
        lines[k] = lines[k].replace("</function>", "</product></function>", 1)
        j = body[0].sourceline - 1
        lines[j] = re.sub(r"(\s*)<", rf"\1<product> {tag} <", lines[j], count=1)


def wrap_aero_functions(lines: list[str], aero: Element) -> int:
    """Multiply every unscaled coefficient function by pullup/scale/aero, in place
    (`_multiply`). Returns the number of functions changed."""
    todo = sorted(unscaled_functions(aero), key=lambda fn: fn.sourceline, reverse=True)
    for fn in todo:
        _multiply(lines, fn, "pullup/scale/aero")
    return len(todo)


def add_factors(lines: list[str], aero: Element) -> tuple[list[str], tuple[int, str] | None]:
    """Multiply each coefficient function by its calibration factor (harness/model/factors.py:
    by the function's axis and the kind of term read from its properties), in place; return
    the factor names used and the insertion (line index, text) of the Cm_offset term at the
    end of the PITCH axis (None without one). A product with a factor of 1 and a sum with a
    term of 0 are exact: the model flies as before."""
    shared = {fn.get("name"): fn for fn in aero.findall("function")}
    used = []
    for axis in aero.findall("axis"):
        for fn in axis.findall("function"):
            reads = function_reads(fn, shared)
            factor = term_factor(axis.get("name", "").upper(), term_kind(reads))
            if factor is not None and factor.prop not in reads:
                _multiply(lines, fn, factor.prop)
                used.append(factor.name)
    pitch = next((a for a in aero.findall("axis") if a.get("name", "").upper() == "PITCH"), None)
    if pitch is None or CM_OFFSET in {fn.get("name") for fn in pitch.iter("function")}:
        return sorted(set(used)), None
    end = next(n for n in range(pitch.sourceline - 1, len(lines)) if "</axis>" in lines[n])
    return sorted({*used, "pitch_offset"}), (end, CM_OFFSET_ADAPTED)


CM_OFFSET_ADAPTED = f"""    <!-- pullup-jsb aircraft adapt: the calibration's Cm increment (0) -->
    <function name="{CM_OFFSET}">
      <product>
        <property>aero/qbar-psf</property> <property>metrics/Sw-sqft</property>
        <property>metrics/cbarw-ft</property> <property>pullup/scale/aero</property>
        <property>{factor_named("pitch_offset").prop}</property>
      </product>
    </function>
"""


def _value(el: Element | None, default_unit: str, kind: str) -> float:
    if el is None or not (el.text or "").strip():
        return 0.0
    return si_value(float(el.text), el.get("unit", default_unit), kind)


def six_point_masses(mb: Element) -> tuple[str, dict[str, float]]:
    """Six equal point masses at the empty CG reproducing the empty mass and Ixx, Iyy, Izz
    (SI) of a <mass_balance>: the pointmass XML and the figures."""
    m = _value(mb.find("emptywt"), "LBS", "mass")
    ixx, iyy, izz = (_value(mb.find(k), "SLUG*FT2", "inertia") for k in ("ixx", "iyy", "izz"))
    loc = mb.find("location")
    unit = loc.get("unit", "IN") if loc is not None else "M"
    x, y, z = (
        si_value(float(loc.findtext(c) or 0), unit, "length") if loc is not None else 0.0
        for c in "xyz"
    )
    if m <= 0 or min(iyy + izz - ixx, ixx + izz - iyy, ixx + iyy - izz) <= 0:
        raise AdaptError(
            "mass_balance: the empty mass and inertia cannot be carried by six "
            "point masses (a positive emptywt and a physical Ixx, Iyy, Izz needed)"
        )
    xml = (
        "    <!-- pullup-jsb aircraft adapt: the empty mass and its Ixx, Iyy, Izz as six equal "
        "point masses\n         (the mass-and-inertia perturbation scales them). -->\n"
    )
    xml += point_masses_xml(m, (x, y, z), (ixx, iyy, izz))
    return xml, {"mass_kg": m, "ixx": ixx, "iyy": iyy, "izz": izz, "x": x, "y": y, "z": z}


def _zero(lines: list[str], el: Element | None) -> None:
    """Set a one-line element's value to 0."""
    if el is not None:
        i = el.sourceline - 1
        lines[i] = re.sub(rf"(<{el.tag}[^>]*>)[^<]*(</{el.tag}>)", r"\g<1> 0 \g<2>", lines[i])


def _line_of(lines: list[str], pattern: str) -> int | None:
    rx = re.compile(pattern)
    return next((i for i, ln in enumerate(lines) if rx.search(ln)), None)


def _copy_pulled_files(root: Element, src: Path, out: Path, changes: list[str]) -> None:
    """Engine, thruster and system files the model takes from its JSBSim root, copied in."""
    jsb_root = src.parents[1]
    for el in root.iter():
        name = el.get("file")
        if name is None or el.tag not in ("engine", "thruster", "system"):
            continue
        sub, shared = ("Systems", "systems") if el.tag == "system" else ("Engines", "engine")
        file = name if name.endswith(".xml") else f"{name}.xml"
        if (out / sub / file).is_file():
            continue
        origin = jsb_root / shared / file
        if not origin.is_file():
            raise AdaptError(
                f"{src.name}.xml pulls in {file}, found neither in {src / sub} nor "
                f"in {jsb_root / shared}"
            )
        (out / sub).mkdir(exist_ok=True)
        text, expanded = expand_plain_entities(origin.read_text(encoding="utf-8"))
        (out / sub / file).write_text(text, encoding="utf-8")
        note = f", its {expanded} plain entities written out" if expanded else ""
        changes.append(
            f"copied {shared}/{file} of the JSBSim root into {sub}/ (self-contained{note})"
        )


_DOCTYPE = re.compile(r"<!DOCTYPE\s+\w+\s*\[(?P<body>.*?)\]\s*>\s*\n?", re.S)
_PLAIN_ENTITY = re.compile(r'<!ENTITY\s+(?P<name>[\w.-]+)\s+"(?P<value>[^"&<%]*)"\s*>')
_COMMENT = re.compile(r"<!--.*?-->", re.S)


def expand_plain_entities(text: str) -> tuple[str, int]:
    """`text` without its DOCTYPE when that declares only plain text entities (JSBSim's own
    systems/Autopilot.xml: `<!ENTITY on "1">`), each `&name;` replaced by its value, and the
    number of entities; any other DTD is left as it is (and refused where the file is read:
    pullup-jsb never reads DTDs or entities)."""
    doctype = _DOCTYPE.search(text)
    if doctype is None:
        return text, 0
    body = _COMMENT.sub("", doctype.group("body"))
    entities = {m["name"]: m["value"] for m in _PLAIN_ENTITY.finditer(body)}
    if not entities or _PLAIN_ENTITY.sub("", body).strip():
        return text, 0  # something besides plain entities: not ours to rewrite
    rest = text[: doctype.start()] + text[doctype.end() :]
    for name, value in entities.items():
        rest = rest.replace(f"&{name};", value)
    return rest, len(entities)


def _move_outputs(lines: list[str], out: Path, changes: list[str]) -> list[str]:
    """<output> elements of the main file moved to output/model-N.xml directive files."""
    text = "".join(lines)
    found = list(re.finditer(r"[ \t]*<output\b[^>]*?(/>|>.*?</output>)[ \t]*\n?", text, re.S))
    for n, m in enumerate(found):
        directive = out / "output" / f"model-{n}.xml"
        directive.parent.mkdir(exist_ok=True)
        directive.write_text(
            '<?xml version="1.0" encoding="utf-8"?>\n' + m.group(0).strip() + "\n", encoding="utf-8"
        )
        changes.append(
            f"moved an <output> element of the main file to {directive.name} "
            "(an output inside the model makes a farm's instances collide)"
        )
    for m in reversed(found):
        text = text[: m.start()] + text[m.end() :]
    return text.splitlines(keepends=True)


def _aileron_inputs(root: Element) -> tuple[str, str]:
    """(left, right) aileron position inputs of the equivalent elevons (deg)."""
    outputs = {(o.text or "").strip() for o in root.iter("output")}
    if {"fcs/left-aileron-pos-rad", "fcs/right-aileron-pos-rad"} <= outputs:
        return "fcs/left-aileron-pos-deg", "fcs/right-aileron-pos-deg"
    return "fcs/left-aileron-pos-deg", "-fcs/left-aileron-pos-deg"


def _adapt_aerodynamics(
    root: Element, out: Path, lines: list[str], changes: list[str]
) -> list[tuple[int, str]]:
    """Every coefficient function scaled by pullup/scale/aero and its calibration factor (in
    the main file's `lines` or the aerodynamics file the main file names, written here); the
    Cm_offset insertion the main file still needs (empty when none or in another file)."""
    aero = root.find("aerodynamics")
    if aero is None:
        return []
    path = out / f"{aero.get('file').removesuffix('.xml')}.xml" if aero.get("file") else None
    text = _text_with_lines(path) if path else lines
    tree = parse_or_refuse(path, AdaptError) if path else aero
    n = wrap_aero_functions(text, tree)
    used, offset = add_factors(text, tree)
    changes.append(
        f"multiplied {n} aerodynamic functions{f' of {path.name}' if path else ''} "
        "by pullup/scale/aero"
    )
    changes.append(
        "added the calibration factors " + ", ".join(used) + " (Systems/"
        "calibration.xml; neutral: the model flies as before)"
    )
    if path is None:
        return [offset] if offset else []
    if offset:
        text.insert(*offset)
    path.write_text("".join(text), encoding="utf-8")
    return []


def adapt(path: Path, out: Path, servo: ServoConfig) -> list[str]:
    """Write the adapted copy of the aircraft at `path` into `out` (named after the aircraft),
    its elevons system declaring the study's `servo` travel and dead zone; return what was
    changed, one sentence each."""
    folder, main = model_folder(path)
    out = Path(out)
    if out.name != folder.name:
        raise AdaptError(
            f"--out {out} must be a folder named {folder.name!r} (JSBSim loads <name>/<name>.xml)"
        )
    root = parse_or_refuse(main, AdaptError)
    mb = root.find("mass_balance")
    if mb is None:
        raise AdaptError(f"{main.name} has no <mass_balance>")
    points, figures = six_point_masses(mb)
    shutil.copytree(folder, out, dirs_exist_ok=True)
    changes: list[str] = [f"copied {folder} to {out}"]
    _copy_pulled_files(root, folder, out, changes)
    lines = _text_with_lines(out / main.name)
    # in-place edits first (the parsed line numbers hold), insertions last, from the bottom up
    inline_offset = _adapt_aerodynamics(root, out, lines, changes)
    for tag in ("emptywt", "ixx", "iyy", "izz"):
        _zero(lines, mb.find(tag))
    anchor = _line_of(lines, r"<flight_control\b|<autopilot\b|<system\b|<aerodynamics\b")
    inserts = [
        (
            anchor,
            "".join(
                f'  <system file="{s}"/>  <!-- pullup-jsb aircraft adapt -->\n'
                for s in (*HARNESS_SYSTEMS, "elevons")
            ),
        ),
        *inline_offset,
    ]
    changes.append(
        "added the harness's systems "
        + ", ".join(f"Systems/{s}.xml" for s in HARNESS_SYSTEMS)
        + " and Systems/elevons.xml (logged equivalent elevons, the "
        "unit command's degrees, the dead-zone property)"
    )
    cg = (figures["x"], figures["y"], figures["z"])
    thruster = root.find("propulsion/engine/thruster/location")
    prop = (
        tuple(
            si_value(float(thruster.findtext(c) or 0), thruster.get("unit", "IN"), "length")
            for c in "xyz"
        )
        if thruster is not None
        else cg
    )
    ext = root.find("external_reactions")
    block = ADAPT_NOTE + harness_reactions_xml(cg, prop)
    if ext is not None:
        inserts.append((ext.sourceline, block))
    else:
        at = _line_of(lines, r"<propulsion\b") or anchor
        inserts.append((at, f"  <external_reactions>\n{block}  </external_reactions>\n"))
    changes.append(
        "added the release fitting's tether force and holding moment at the empty "
        f"CG ({', '.join(f'{v:.3f}' for v in cg)} m) and the thrust-scale force of "
        "engine 0"
    )
    inserts.append((mb.sourceline, points))
    changes.append(
        f"mass_balance: the empty mass {figures['mass_kg']:.2f} kg and Ixx, Iyy, Izz "
        f"({figures['ixx']:.1f}, {figures['iyy']:.1f}, {figures['izz']:.1f} kg m2) "
        "moved into six point masses first in the list (emptywt and Ixx..Izz set to "
        "0, Ixz and the other point masses kept)"
    )
    for at, text in sorted(inserts, key=lambda t: t[0], reverse=True):
        lines.insert(at, text)
    lines = _move_outputs(lines, out, changes)
    (out / main.name).write_text("".join(lines), encoding="utf-8")
    left, right = _aileron_inputs(root)
    (out / "Systems").mkdir(exist_ok=True)
    elevons = ELEVONS.format(
        left=left, right=right, travel=fmt(servo.elevon_limit_deg), deadzone=fmt(servo.deadzone_deg)
    )
    (out / "Systems" / "elevons.xml").write_text(elevons, encoding="utf-8")
    copy_harness_files(out, folder.name)
    changes.append(
        "copied the harness's output directives output/csv.xml and "
        f"output/flightgear.xml (as {REFERENCE_AIRCRAFT} ships them)"
    )
    report = check_aircraft(out)
    changes += [f"still to do: {f}" for f in report.findings]
    return changes
