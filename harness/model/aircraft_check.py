"""`pullup-jsb aircraft check`: validate an aircraft folder; every finding names file and line.

Checks: `schema` (with a schema folder: the main and aerodynamics files against JSBSim.xsd, the
Systems files against JSBSimSystem.xsd, by libxml2 as upstream's `xmllint --schema`), `xml`
(well-formed, no entities), `loads` (JSBSim loads the model and runs its initial conditions),
`properties` (every property a function or component reads exists after the load),
`breakpoints` (table breakpoints strictly increasing), `alpha-range` (α tables span ±180°),
`mass` (mass and inertia positive, principal moments obey the triangle inequalities),
`output` (no `<output>` directive in the model: it belongs in a directive file) and
`interface` (what the harness needs from the aircraft, docs/aircraft-interface.md).
"""

from __future__ import annotations

import itertools
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree.ElementTree import Element, ParseError

import jsbsim
import numpy as np
from defusedxml import DefusedXmlException
from defusedxml.ElementTree import DefusedXMLParser

from harness.common.errors import UserError
from harness.common.extras import require_extra
from harness.model.interface import check_interface
from harness.model.jsbsim_adapter import (  # the adapter also silences the JSBSim banner
    jsbsim_logger,
    mass_properties,
)

SCHEMA_TOP, SCHEMA_SYSTEM = "JSBSim.xsd", "JSBSimSystem.xsd"
ALPHA_SPAN = {"aero/alpha-deg": 180.0, "aero/alpha-rad": math.pi}
# Elements whose <property> children declare properties rather than read them.
DECLARING = {"fdm_config", "system", "channel", "aerodynamics", "propulsion", "flight_control"}
NOT_READ = {"output", "description", "property", "documentation"}
CONDITION_TAGS = {"test", "condition"}
NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


class AircraftCheckError(UserError):
    """An aircraft folder or schema folder that cannot be checked."""


@dataclass(frozen=True)
class Finding:
    """One problem: the file, the line (None when unknown), the check and what is wrong."""

    path: Path
    line: int | None
    check: str
    message: str

    def __str__(self) -> str:
        where = f"{self.path}:{self.line}" if self.line else f"{self.path}"
        return f"{where}: {self.check}: {self.message}"


@dataclass
class CheckReport:
    """The files checked (with their role: main, aerodynamics, system, engine) and findings."""

    folder: Path
    files: dict[Path, str] = field(default_factory=dict)
    findings: list[Finding] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.findings


# -- parsing with line numbers -----------------------------------------------------------------


class _LineParser(DefusedXMLParser):
    """defusedxml's parser (no entities, no DTDs, no network), recording each element's line."""

    def _start(self, *args):  # the pure-Python parser's element hook
        element = super()._start(*args)
        element.sourceline = self.parser.CurrentLineNumber
        return element


def parse(path: Path) -> Element:
    """Parse a model file safely; elements carry `sourceline`. Raises ParseError or
    DefusedXmlException."""
    parser = _LineParser(forbid_dtd=True)
    parser.feed(path.read_bytes())
    return parser.close()


def parse_or_refuse(path: Path, error: type[Exception]) -> Element:
    """`parse`, a file that is not well-formed (empty, cut short) or declares a DTD or
    entities (refused unread) raising `error` with one sentence naming the file and line."""
    try:
        return parse(path)
    except (ParseError, DefusedXmlException) as exc:
        finding = _parse_finding(path, exc)
        where = f" line {finding.line}" if finding.line else ""
        raise error(f"{path.name}{where} cannot be read: {finding.message}") from None


def line(element: Element) -> int | None:
    return getattr(element, "sourceline", None)


# -- the files of a model ----------------------------------------------------------------------


def model_folder(path: Path) -> tuple[Path, Path]:
    """(aircraft folder, main file) of `path` (a folder `<name>/` holding `<name>.xml`)."""
    path = Path(path).resolve()
    if path.is_file():
        path = path.parent
    main = path / f"{path.name}.xml"
    if not path.is_dir():
        raise AircraftCheckError(f"aircraft folder {path} does not exist")
    if not main.is_file():
        raise AircraftCheckError(f"{path} is not an aircraft folder: it has no {main.name}")
    return path, main


def _resolve(folder: Path, element: Element) -> tuple[Path, str]:
    """The file a `file=` attribute of the main file pulls in, and its role."""
    name = element.get("file", "")
    name = name if name.endswith(".xml") else f"{name}.xml"
    if element.tag == "system":
        return folder / "Systems" / name, "system"
    if element.tag in ("engine", "thruster", "tank"):
        return folder / "Engines" / name, "engine"
    return folder / name, element.tag


def model_files(folder: Path, main: Path, root: Element) -> tuple[dict[Path, str], list[Finding]]:
    """Every file the main file pulls in (role by path), and findings for missing ones."""
    files, missing = {main: "main"}, []
    for element in root.iter():
        if element.get("file") is None:
            continue
        path, role = _resolve(folder, element)
        if path.is_file():
            files.setdefault(path, role)
        else:
            missing.append(Finding(main, line(element), "loads", f"{path.name} does not exist"))
    return files, missing


# -- checks --------------------------------------------------------------------------------------


def check_aircraft(path: Path, schema_dir: Path | None = None) -> CheckReport:
    """Run every check on an aircraft folder; `schema_dir` adds the XSD validation."""
    folder, main = model_folder(path)
    report = CheckReport(folder)
    try:
        main_root = parse(main)
    except (ParseError, DefusedXmlException) as exc:
        report.findings.append(_parse_finding(main, exc))
        return report
    report.files, missing = model_files(folder, main, main_root)
    report.findings += missing
    trees = {main: main_root}
    for file in list(report.files)[1:]:
        try:
            trees[file] = parse(file)
        except (ParseError, DefusedXmlException) as exc:
            report.findings.append(_parse_finding(file, exc))
    if schema_dir is not None:
        report.findings += check_schema(report.files, Path(schema_dir), report.notes)
    fdm, ran, load_findings = load_model(folder)
    report.findings += load_findings
    if fdm is not None:
        report.findings += check_properties(trees, fdm)
    else:
        report.notes.append("the property check needs a model that loads")
    if ran:
        report.findings += check_mass_totals(main, main_root, fdm)
    else:
        report.notes.append("the mass-total check needs a model that runs its initial conditions")
    for file, tree in trees.items():
        report.findings += check_tables(file, tree)
    report.findings += check_mass_values(main, main_root)
    report.findings += check_no_output(main, main_root)
    report.findings += [
        Finding(g.path, g.line, "interface", g.message)
        for g in check_interface(main, main_root, trees, fdm)
    ]
    report.findings.sort(key=lambda f: (str(f.path), f.line or 0))
    return report


def _parse_finding(path: Path, exc: Exception) -> Finding:
    if isinstance(exc, ParseError):
        return Finding(path, exc.position[0], "xml", str(exc))
    text = path.read_text(encoding="utf-8", errors="replace").split("\n")
    where = next(
        (i + 1 for i, row in enumerate(text) if "<!DOCTYPE" in row or "<!ENTITY" in row), None
    )
    what = f"refused ({type(exc).__name__}): DTDs and entities are not read"
    return Finding(path, where, "xml", what)


# schema


def check_schema(files: dict[Path, str], schema_dir: Path, notes: list[str]) -> list[Finding]:
    """Validate each file against the XSD for its role (libxml2, as `xmllint --schema`)."""
    schemas = _load_schemas(schema_dir)
    findings = []
    for path, role in files.items():
        name = SCHEMA_SYSTEM if role == "system" else SCHEMA_TOP
        schema, globals_ = schemas[name]
        doc = _lxml_parse(path)
        if doc is None:
            continue  # not well-formed: reported by the xml check
        tag = doc.getroot().tag
        if tag not in globals_:
            notes.append(f"{path.name}: {name} declares no <{tag}> root; not schema-checked")
            continue
        if not schema.validate(doc):
            findings += [
                Finding(path, e.line, "schema", e.message)
                for e in schema.error_log  # type: ignore[attr-defined]
            ]
    return findings


def _load_schemas(schema_dir: Path) -> dict[str, tuple[object, set[str]]]:
    require_extra("schema", "aircraft check --schema")
    from lxml import etree

    out = {}
    for name in (SCHEMA_TOP, SCHEMA_SYSTEM):
        path = schema_dir / name
        if not path.is_file():
            raise AircraftCheckError(f"schema folder {schema_dir} has no {name}")
        try:
            doc = etree.parse(str(path), _lxml_parser())
            schema = etree.XMLSchema(doc)
        except (etree.XMLSyntaxError, etree.XMLSchemaParseError) as exc:
            raise AircraftCheckError(f"schema {path} cannot be read: {exc}") from None
        xs = "{http://www.w3.org/2001/XMLSchema}element"
        out[name] = (schema, {e.get("name") for e in doc.getroot().findall(xs)})
    return out


def _lxml_parser():
    from lxml import etree

    return etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False)


def _lxml_parse(path: Path):
    from lxml import etree

    try:
        return etree.parse(str(path), _lxml_parser())
    except etree.XMLSyntaxError:
        return None


# loading


class _CaptureLogger(jsbsim.FGLogger):
    """Collects JSBSim's warnings and errors with their file and line."""

    def __init__(self) -> None:
        super().__init__()
        self.records: list[tuple[int, str | None, int | None, str]] = []
        self._current: list | None = None

    def set_level(self, level) -> None:
        self._current = [int(level), None, None, ""]

    def file_location(self, filename: str, line: int) -> None:
        if self._current is not None:
            self._current[1], self._current[2] = filename, line

    def message(self, message: str) -> None:
        if self._current is not None:
            self._current[3] += message

    def format(self, format) -> None:  # colours mean nothing here
        pass

    def flush(self) -> None:
        if self._current is not None:
            self.records.append(tuple(self._current))
            self._current = None


def load_model(folder: Path) -> tuple[jsbsim.FGFDMExec | None, bool, list[Finding]]:
    """Load the model from its JSBSim root and run its initial conditions: (the FDM if it
    loaded, whether the initial conditions ran, JSBSim's errors as findings)."""
    main = folder / f"{folder.name}.xml"
    fdm, ran, error = None, False, None
    with jsbsim_logger(_CaptureLogger()) as logger:
        try:
            fdm = jsbsim.FGFDMExec(str(folder.parent), None)
            fdm.set_debug_level(0)
            # the folder may sit anywhere: JSBSim is told where the aircraft, engines, systems are
            paths = (str(folder.parent), str(folder / "Engines"), str(folder / "Systems"))
            if not fdm.load_model_with_paths(folder.name, *paths):
                fdm, error = None, "JSBSim could not load the model"
            else:
                fdm.run_ic()
                ran = True
        except jsbsim.BaseError as exc:
            error = " ".join(str(exc).split()) or "JSBSim raised an error"
    errors = [r for r in logger.records if r[0] >= int(jsbsim.LogLevel.ERROR) and r[3].strip()]
    located = [r for r in errors if r[1]]  # JSBSim's unlocated errors only echo these
    findings = [
        Finding(Path(f) if f else main, ln, "loads", " ".join(text.split()))
        for _, f, ln, text in (located or errors)
    ]
    if error and not located and not any(error in f.message for f in findings):
        findings.append(Finding(main, None, "loads", error))
    return fdm, ran, findings


# properties


def property_reads(root: Element) -> list[tuple[str, int | None]]:
    """(property, line) of every property the file's functions and components read."""
    reads: list[tuple[str, int | None]] = []
    parents = {child: parent for parent in root.iter() for child in parent}
    for element in root.iter():
        ln = line(element)
        for attr in ("execute",):
            if element.get(attr):
                reads.append((element.get(attr), ln))
        if element.tag in ("default", "test") and element.get("value") is not None:
            reads += [(element.get("value"), ln)]
        text = (element.text or "").strip()
        if not text:
            continue
        if element.tag in CONDITION_TAGS:
            reads += _condition_reads(element)
        elif element.tag == "property":
            if parents.get(element) is not None and parents[element].tag not in DECLARING:
                reads.append((text, ln))
        elif element.tag not in NOT_READ and len(element) == 0 and " " not in text:
            reads.append((text, ln))
    return [(name.lstrip("-"), ln) for name, ln in reads if _is_property(name)]


def _condition_reads(element: Element) -> list[tuple[str, int | None]]:
    """Both sides of each `A op B` line of a test or condition."""
    out, first = [], line(element) or 0
    for offset, row in enumerate((element.text or "").split("\n")):
        tokens = row.split()
        if len(tokens) == 3:
            out += [(tokens[0], first + offset), (tokens[2], first + offset)]
    return out


def _is_property(token: str) -> bool:
    token = token.lstrip("-")
    return "/" in token and not NUMBER.match(token)


def check_properties(trees: dict[Path, Element], fdm: jsbsim.FGFDMExec) -> list[Finding]:
    """Every property read must exist in the loaded model."""
    pm = fdm.get_property_manager()
    findings = []
    for path, root in trees.items():
        for name, ln in property_reads(root):
            if not pm.hasNode(name):
                findings.append(
                    Finding(path, ln, "properties", f"reads {name}, which does not exist")
                )
    return findings


# tables


def table_axes(table: Element) -> list[tuple[str, list[tuple[float, int]]]]:
    """Each breakpoint axis of a table: (its variable, [(breakpoint, line), ...])."""
    variables = {
        v.get("lookup", "row"): (v.text or "").strip() for v in table.findall("independentVar")
    }
    axes = []
    blocks = table.findall("tableData")
    if len(blocks) > 1:  # 3-D: one 2-D block per breakpoint
        pts = [(float(b.get("breakPoint", "nan")), line(b) or 0) for b in blocks]
        axes.append((variables.get("table", ""), pts))
    for block in blocks:
        rows = _rows(block)
        if not rows:
            continue
        two_d = len(rows) > 1 and len(rows[0][0]) == len(rows[1][0]) - 1
        if two_d:
            axes.append((variables.get("column", ""), [(v, rows[0][1]) for v in rows[0][0]]))
            rows = rows[1:]
        axes.append((variables.get("row", ""), [(r[0], ln) for r, ln in rows]))
    return axes


def _rows(block: Element) -> list[tuple[list[float], int]]:
    """The numeric rows of a tableData block with their line numbers."""
    first, out = line(block) or 0, []
    for offset, text in enumerate((block.text or "").split("\n")):
        try:
            values = [float(t) for t in text.split()]
        except ValueError:
            continue
        if values:
            out.append((values, first + offset))
    return out


def check_tables(path: Path, root: Element) -> list[Finding]:
    """Breakpoints strictly increasing; α axes spanning ±180°."""
    findings = []
    parents = {child: parent for parent in root.iter() for child in parent}
    for table in root.iter("table"):
        name = _table_name(table, parents)
        for variable, points in table_axes(table):
            findings += _increasing(path, name, variable, points)
            span = ALPHA_SPAN.get(variable)
            if span is not None and points:
                lo, hi = min(p[0] for p in points), max(p[0] for p in points)
                if lo > -span * (1 - 1e-9) or hi < span * (1 - 1e-9):
                    unit = "deg" if variable.endswith("deg") else "rad"
                    findings.append(
                        Finding(path, line(table), "alpha-range",
                                f"{name}: {variable} spans [{lo:g}, {hi:g}] {unit}, not ±180°")
                    )  # fmt: skip
    return list(dict.fromkeys(findings))  # a table of several columns: one finding, said once


def _table_name(table: Element, parents: dict[Element, Element]) -> str:
    """The table's own name, else that of the function holding it."""
    element: Element | None = table
    while element is not None:
        if element.get("name"):
            return element.get("name")
        element = parents.get(element)
    return "table"


def _increasing(path: Path, name: str, variable: str, points) -> list[Finding]:
    for (a, _), (b, ln) in itertools.pairwise(points):
        if not b > a:
            what = variable or "breakpoints"
            return [Finding(path, ln, "breakpoints", f"{name}: {what} {b:g} after {a:g}")]
    return []


# mass


MASS_TAGS = ("ixx", "iyy", "izz", "emptywt", "weight")


def check_mass_values(path: Path, root: Element) -> list[Finding]:
    """No negative moment of inertia, empty weight or point-mass weight in the XML."""
    findings = []
    for balance in root.iter("mass_balance"):
        for element in balance.iter():
            if element.tag not in MASS_TAGS:
                continue
            try:
                value = float((element.text or "").strip())
            except ValueError:
                findings.append(
                    Finding(path, line(element), "mass", f"<{element.tag}> is not a number")
                )
                continue
            if value < 0.0 or not math.isfinite(value):
                findings.append(
                    Finding(path, line(element), "mass", f"<{element.tag}> is {value:g}")
                )
    return findings


def check_mass_totals(path: Path, root: Element, fdm: jsbsim.FGFDMExec) -> list[Finding]:
    """The loaded totals: positive mass, positive principal moments, triangle inequalities."""
    balance = root.find("mass_balance")
    ln = line(balance) if balance is not None else None
    props = mass_properties(fdm)
    problems = mass_problems(props.mass_kg, np.array(props.inertia_kg_m2))
    return [Finding(path, ln, "mass", p) for p in problems]


def mass_problems(mass_kg: float, inertia_kg_m2: np.ndarray, rel_tol: float = 1e-9) -> list[str]:
    """What is physically wrong with a total mass and inertia tensor (kg, kg·m²)."""
    if not mass_kg > 0.0:
        return [f"total mass is {mass_kg:g} kg"]
    if not np.allclose(inertia_kg_m2, inertia_kg_m2.T):
        return ["the inertia tensor is not symmetric"]
    moments = np.sort(np.linalg.eigvalsh(inertia_kg_m2))
    if not moments[0] > 0.0:
        return [f"principal moments of inertia {_fmt(moments)} kg·m² are not all positive"]
    if moments[0] + moments[1] < moments[2] * (1.0 - rel_tol):
        return [
            f"principal moments {_fmt(moments)} kg·m² break the triangle inequality "
            f"I1 + I2 >= I3 (no mass distribution has them)"
        ]
    return []


def _fmt(values: np.ndarray) -> str:
    return ", ".join(f"{v:.4g}" for v in values)


# output


def check_no_output(path: Path, root: Element) -> list[Finding]:
    """An `<output>` directive in the model makes every instance write the same file."""
    return [
        Finding(path, line(e), "output", "<output> directive in the model; use an output "
                "directive file (aircraft/<name>/output/) instead")
        for e in root.findall("output")
    ]  # fmt: skip
