"""The geometry file of `pullup-jsb aircraft new` (TOML, SI and degrees), read and validated.

Structural frame: x aft from the nose tip, y right, z up (AeroSandbox's geometry axes), metres.
Any number of `[[surface]]` lifting surfaces (horizontal, or `vertical = true` fins), each with
optional `[[surface.control]]` control surfaces whose `role` says how the pilot commands drive
them: `elevon` (left and right halves, elevator +- aileron: paper Eq. 10), `elevator` (both
halves together) or `aileron` (left trailing edge down for a right roll). A surface may sit in
the `downwash_from` of a wing ahead of it (tandem rear wing, horizontal tail). `[reference]`
names the surfaces whose planforms make S_ref and c_ref and the one whose span is b_ref;
`[fuselage]` is a body of revolution; `[[mass]]` the mass build-up (one item is moved to balance
the aircraft at the target static margin, one may take the remainder of the total mass);
`[aircraft] release_x_m` is where the carrier's release fitting holds the aircraft (default
the propeller nut); `[propeller]` an APC propeller of the setuav-pythrust data,
`[motor]` a motor of its database and `[servo]` the servo of every control surface.
docs/aircraft-interface.md describes every key; data/geometry/ holds examples.
Every mistake is a GeometryError naming the key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from harness.common.errors import UserError
from harness.common.files import read_user_toml

ROLES = ("elevon", "elevator", "aileron")
MASS_KINDS = ("point", "tube", "plate", "rod_z", "propeller", "box")


class GeometryError(UserError):
    """A geometry file that cannot be used; the message names the file and the key."""


@dataclass(frozen=True)
class Control:
    """A control surface from |y| = y_inner_m to y_outer_m on both halves of its surface; hinge
    at `hinge` of the local chord; `role` elevon, elevator or aileron."""

    name: str
    role: str
    y_inner_m: float
    y_outer_m: float
    hinge: float

    def covers(self, y: float) -> bool:
        """True when the station |y| [m] lies on this control's span."""
        return self.y_inner_m - 1e-12 <= abs(y) <= self.y_outer_m + 1e-12


@dataclass(frozen=True)
class Surface:
    """A lifting surface: trapezoidal half-planform (root at y = 0), incidence and dihedral [deg];
    a vertical surface (fin) stands `span_m` high from (x_le_m, 0, z_m)."""

    name: str
    title: str
    span_m: float
    root_chord_m: float
    tip_chord_m: float
    x_le_m: float
    z_m: float
    sweep_x_m: float
    incidence_deg: float
    dihedral_deg: float
    airfoil: str
    tripped: bool
    vertical: bool
    downwash_from: str | None
    avl_panels: tuple[int, int]
    controls: tuple[Control, ...] = ()

    @property
    def half_span_m(self) -> float:
        """Half span [m] (the full height of a vertical surface)."""
        return self.span_m if self.vertical else self.span_m / 2

    @property
    def mean_chord_m(self) -> float:
        """Mean geometric chord [m]."""
        return (self.root_chord_m + self.tip_chord_m) / 2

    @property
    def area_m2(self) -> float:
        """Planform area [m^2]."""
        return self.span_m * self.mean_chord_m

    def stations_m(self) -> list[float]:
        """Section stations y >= 0 [m]: root, control ends, tip."""
        ys = {0.0, self.half_span_m}
        for c in self.controls:
            ys |= {c.y_inner_m, c.y_outer_m}
        return sorted(ys)

    def section(self, y: float) -> tuple[float, float, float, float]:
        """(x_le, |y|, z, chord) [m] of the section at station |y| (linear taper and sweep)."""
        t = abs(y) / self.half_span_m
        chord = self.root_chord_m + (self.tip_chord_m - self.root_chord_m) * t
        x = self.x_le_m + self.sweep_x_m * t
        z = self.z_m + abs(y) * math.tan(math.radians(self.dihedral_deg))
        return x, abs(y), z, chord


@dataclass(frozen=True)
class Fuselage:
    """Body of revolution: stations (x [m], radius [m])."""

    length_m: float
    radius_m: float
    stations: tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class MassItem:
    """One mass item [kg, m]; `kind` sets its own inertia (see `mass_inertia` in airframe)."""

    name: str
    kind: str
    mass_kg: float
    x_m: float
    z_m: float
    size_m: tuple[float, ...] = ()
    surface: str | None = None
    chord_fraction: float = 0.0
    balance: bool = False
    remainder: bool = False


@dataclass(frozen=True)
class Propeller:
    """APC propeller (setuav-pythrust file stem), blended to `rpm`; disc at x_m on the axis."""

    apc: str
    jsbsim_name: str
    rpm: float
    ixx_kg_m2: float
    x_m: float
    note: str


@dataclass(frozen=True)
class Motor:
    """Brushless motor (setuav-pythrust database id) on a pack of `volts`."""

    id: str
    jsbsim_name: str
    volts: float
    note: str


@dataclass(frozen=True)
class Servo:
    """Every control surface's servo (paper §2.1, Fig. 2): second order with natural frequency
    [rad/s] and damping ratio, a rate limit [deg/s] and stops at +-travel [deg] (also the
    degrees of a unit pilot command), behind a dead zone of total width [deg]."""

    natural_frequency_rad_s: float
    damping_ratio: float
    rate_limit_dps: float
    travel_deg: float
    deadzone_deg: float


@dataclass(frozen=True)
class Geometry:
    """A whole geometry file."""

    name: str
    title: str
    mass_kg: float
    static_margin: float
    table_speed_mps: float
    trim_speed_mps: float
    wing_trip_xtr: float
    release_x_m: float
    surfaces: tuple[Surface, ...]
    reference_surfaces: tuple[str, ...]
    span_surface: str
    fuselage: Fuselage
    masses: tuple[MassItem, ...]
    propeller: Propeller
    motor: Motor
    servo: Servo
    source: str = ""
    raw: dict = field(default_factory=dict, compare=False, repr=False)

    def surface(self, name: str) -> Surface:
        """The surface called `name`."""
        return next(s for s in self.surfaces if s.name == name)

    @property
    def s_ref(self) -> float:
        """Reference area [m^2]: the planforms of the reference surfaces."""
        return sum(self.surface(n).area_m2 for n in self.reference_surfaces)

    @property
    def b_ref(self) -> float:
        """Reference span [m]: that of the span surface."""
        return self.surface(self.span_surface).span_m

    @property
    def c_ref(self) -> float:
        """Reference chord [m]: area-weighted mean chord of the reference surfaces."""
        refs = [self.surface(n) for n in self.reference_surfaces]
        return sum(s.area_m2 * s.mean_chord_m for s in refs) / self.s_ref

    @property
    def controls(self) -> list[tuple[Surface, Control]]:
        """Every control surface with its lifting surface, in file order."""
        return [(s, c) for s in self.surfaces for c in s.controls]

    @property
    def downwash(self) -> tuple[Surface, Surface] | None:
        """(source wing, receiving surface) when a surface sits in a wing's downwash."""
        for s in self.surfaces:
            if s.downwash_from:
                return self.surface(s.downwash_from), s
        return None


# -- reading -----------------------------------------------------------------------------------


class _Table:
    """One TOML table with the key path for messages; typed getters that raise GeometryError."""

    def __init__(self, raw: object, where: str) -> None:
        if not isinstance(raw, dict):
            raise GeometryError(f"[{where}] must be a table")
        self.raw, self.where, self.used = raw, where, set()

    def key(self, name: str) -> str:
        return f"{self.where}.{name}"

    def _get(self, name: str, default: object):
        self.used.add(name)
        if name not in self.raw:
            if default is _MISSING:
                raise GeometryError(f"missing key {self.key(name)}")
            return default
        return self.raw[name]

    def number(
        self,
        name: str,
        default: object = None,
        lo: float | None = None,
        hi: float | None = None,
        positive: bool = False,
    ) -> float:
        """A finite number [unit in the key name], optionally in [lo, hi] or > 0."""
        v = self._get(name, _MISSING if default is None else default)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise GeometryError(f"{self.key(name)} must be a finite number, not {v!r}")
        if positive and v <= 0:
            raise GeometryError(f"{self.key(name)} = {v} must be > 0")
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            interval = f"(0, {hi}]" if positive and lo is None else f"[{lo}, {hi}]"
            raise GeometryError(f"{self.key(name)} = {v} must lie in {interval}")
        return float(v)

    def text(self, name: str, default: str | None = None) -> str:
        v = self._get(name, _MISSING if default is None else default)
        if not isinstance(v, str) or not v:
            raise GeometryError(f"{self.key(name)} must be a non-empty string, not {v!r}")
        return v

    def flag(self, name: str, default: bool = False) -> bool:
        v = self._get(name, default)
        if not isinstance(v, bool):
            raise GeometryError(f"{self.key(name)} must be true or false, not {v!r}")
        return v

    def numbers(self, name: str, size: int | None = None, default: object = None) -> tuple:
        v = self._get(name, _MISSING if default is None else default)
        ok = (
            isinstance(v, list)
            and v
            and all(
                isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
                for x in v
            )
        )
        if not ok or (size is not None and len(v) != size):
            what = f"{size} numbers" if size else "a non-empty array of numbers"
            raise GeometryError(f"{self.key(name)} must be {what}, not {v!r}")
        return tuple(v)

    def names(self, name: str) -> tuple[str, ...]:
        v = self._get(name, _MISSING)
        if not isinstance(v, list) or not v or not all(isinstance(x, str) for x in v):
            raise GeometryError(f"{self.key(name)} must be a non-empty array of names, not {v!r}")
        return tuple(v)

    def tables(self, name: str) -> list[_Table]:
        v = self._get(name, [])
        if not isinstance(v, list):
            raise GeometryError(f"{self.key(name)} must be an array of tables")
        return [_Table(t, f"{self.key(name)}[{i}]") for i, t in enumerate(v)]

    def done(self) -> None:
        """Raise on the first key nobody asked for."""
        unknown = sorted(set(self.raw) - self.used)
        if unknown:
            raise GeometryError(f"unknown key {self.key(unknown[0])}")


_MISSING = object()


def _control(t: _Table, half: float) -> Control:
    role = t.text("role")
    if role not in ROLES:
        raise GeometryError(f"{t.key('role')} = {role!r} must be one of {', '.join(ROLES)}")
    c = Control(
        name=t.text("name"),
        role=role,
        y_inner_m=t.number("y_inner_m", 0.0, lo=0.0),
        y_outer_m=t.number("y_outer_m", half, lo=0.0),
        hinge=t.number("hinge", lo=0.05, hi=0.95),
    )
    if not c.y_inner_m < c.y_outer_m <= half + 1e-12:
        raise GeometryError(
            f"{t.key('y_outer_m')} = {c.y_outer_m} must lie in "
            f"({c.y_inner_m}, {half}] (the half span)"
        )
    t.done()
    return c


def _servo(t: _Table) -> Servo:
    servo = Servo(
        natural_frequency_rad_s=t.number("natural_frequency_rad_s", lo=1.0, hi=1000.0),
        damping_ratio=t.number("damping_ratio", lo=0.05, hi=5.0),
        rate_limit_dps=t.number("rate_limit_dps", lo=1.0, hi=10000.0),
        travel_deg=t.number("travel_deg", lo=1.0, hi=90.0),
        deadzone_deg=t.number("deadzone_deg", lo=0.0, hi=10.0),
    )
    t.done()
    return servo


MAX_SPAN_M = 20.0
"""The largest span (m) of a surface of `aircraft new`: the generators (AeroBuildup, AVL with
its fixed array sizes) are set up and tested for small UAVs; far beyond, AVL may stop the whole
process instead of answering."""
MAX_CHORD_M = 5.0
"""The largest chord (m) of a surface of `aircraft new`, for the same reason."""


def _surface(t: _Table) -> Surface:
    vertical = t.flag("vertical")
    span = t.number("span_m", positive=True, hi=MAX_SPAN_M)
    root = t.number("root_chord_m", positive=True, hi=MAX_CHORD_M)
    half = span if vertical else span / 2
    default_panels = [8, 10] if vertical else [10, 28]
    controls = tuple(_control(c, half) for c in t.tables("control"))
    if controls:
        default_panels = [8, 14]
    panels = t.numbers("avl_panels", 2, default_panels)
    s = Surface(
        name=t.text("name"),
        title=t.text("title", t.raw.get("name", "surface")),
        span_m=span,
        root_chord_m=root,
        tip_chord_m=t.number("tip_chord_m", root, positive=True, hi=MAX_CHORD_M),
        x_le_m=t.number("x_le_m"),
        z_m=t.number("z_m", 0.0),
        sweep_x_m=t.number("sweep_x_m", 0.0),
        incidence_deg=t.number("incidence_deg", 0.0, lo=-15.0, hi=15.0),
        dihedral_deg=t.number("dihedral_deg", 0.0, lo=-30.0, hi=30.0),
        airfoil=t.text("airfoil"),
        tripped=t.flag("tripped", not vertical),
        vertical=vertical,
        downwash_from=t.raw.get("downwash_from") and t.text("downwash_from"),
        avl_panels=(int(panels[0]), int(panels[1])),
        controls=controls,
    )
    t.used.add("downwash_from")
    if vertical and (controls or s.downwash_from):
        raise GeometryError(
            f"{t.key('control')}: a vertical surface carries no pitch or roll "
            "control and sits in no downwash"
        )
    t.done()
    return s


def _mass(t: _Table) -> MassItem:
    kind = t.text("kind", "point")
    if kind not in MASS_KINDS:
        raise GeometryError(f"{t.key('kind')} = {kind!r} must be one of {', '.join(MASS_KINDS)}")
    sizes = {"tube": 2, "rod_z": 1, "propeller": 1, "box": 3}
    size = t.numbers("size_m", sizes[kind]) if kind in sizes else ()
    if any(v <= 0 for v in size):
        raise GeometryError(f"{t.key('size_m')} must be positive")
    plate = kind == "plate"
    item = MassItem(
        name=t.text("name"),
        kind=kind,
        balance=t.flag("balance"),
        remainder=t.flag("remainder"),
        mass_kg=0.0 if t.raw.get("remainder") else t.number("mass_kg", positive=True),
        x_m=0.0 if plate else t.number("x_m", 0.0),
        z_m=0.0 if plate else t.number("z_m", 0.0),
        size_m=size,
        surface=t.text("surface") if plate else None,
        chord_fraction=t.number("chord_fraction", lo=0.0, hi=1.0) if plate else 0.0,
    )
    t.done()
    return item


def _check_surfaces(surfaces: tuple[Surface, ...], refs: tuple[str, ...], span: str) -> None:
    names = [s.name for s in surfaces]
    if not any(not s.vertical for s in surfaces):
        raise GeometryError("surface: the geometry needs at least one horizontal lifting surface")
    if len(set(names)) != len(names):
        raise GeometryError(f"surface.name: two surfaces are called {names[0]!r}")
    receivers = [s for s in surfaces if s.downwash_from]
    if len(receivers) > 1:
        raise GeometryError("surface.downwash_from: at most one surface sits in a downwash")
    for s in receivers:
        if s.downwash_from not in names or s.downwash_from == s.name:
            raise GeometryError(
                f"surface.downwash_from = {s.downwash_from!r} of {s.name!r} is not another surface"
            )
    pitch = [c for s in surfaces for c in s.controls if c.role in ("elevon", "elevator")]
    roll = [c for s in surfaces for c in s.controls if c.role in ("elevon", "aileron")]
    if not pitch or not roll:
        raise GeometryError(
            "surface.control: the geometry needs a pitch control (role elevon or "
            "elevator) and a roll control (elevon or aileron)"
        )
    for key, wanted in (("surfaces", refs), ("span_surface", (span,))):
        for n in wanted:
            if n not in names:
                raise GeometryError(
                    f"reference.{key}: {n!r} is not a surface (surfaces: {', '.join(names)})"
                )


def parse_geometry(raw: dict, source: str = "") -> Geometry:
    """A Geometry from the parsed TOML document (GeometryError names the first bad key)."""
    top = _Table(raw, "top level")
    top.where = ""
    top.key = lambda name: name  # top-level keys are table names
    ac = _Table(top._get("aircraft", _MISSING), "aircraft")
    surfaces = tuple(_surface(t) for t in top.tables("surface"))
    if not surfaces:
        raise GeometryError("missing key surface (an array of [[surface]] tables)")
    ref = _Table(top._get("reference", _MISSING), "reference")
    refs, span = ref.names("surfaces"), ref.text("span_surface")
    _check_surfaces(surfaces, refs, span)
    fus = _Table(top._get("fuselage", _MISSING), "fuselage")
    radius = fus.number("radius_m", positive=True)
    stations = fus.raw.get("stations")
    if not isinstance(stations, list) or len(stations) < 3:
        raise GeometryError("fuselage.stations must be at least 3 [x_m, radius_fraction] pairs")
    fus.used.add("stations")
    pairs = [_Table({"s": s}, "fuselage").numbers("s", 2) for s in stations]
    fuselage = Fuselage(
        length_m=fus.number("length_m", positive=True),
        radius_m=radius,
        stations=tuple((x, f * radius) for x, f in pairs),
    )
    fus.done()
    masses = tuple(_mass(t) for t in top.tables("mass"))
    for i, m in enumerate(masses):
        if m.surface is not None and m.surface not in [s.name for s in surfaces]:
            raise GeometryError(f"mass[{i}].surface = {m.surface!r} is not a surface")
    if sum(m.balance for m in masses) != 1 or sum(m.remainder for m in masses) > 1:
        raise GeometryError(
            "mass: exactly one item needs balance = true (it is moved to set the "
            "static margin) and at most one remainder = true"
        )
    prop_t = _Table(top._get("propeller", _MISSING), "propeller")
    prop = Propeller(
        apc=prop_t.text("apc"),
        jsbsim_name=prop_t.text("jsbsim_name"),
        rpm=prop_t.number("rpm", positive=True),
        ixx_kg_m2=prop_t.number("ixx_kg_m2", positive=True),
        x_m=prop_t.number("x_m"),
        note=prop_t.text("note"),
    )
    prop_t.done()
    mot_t = _Table(top._get("motor", _MISSING), "motor")
    motor = Motor(
        id=mot_t.text("id"),
        jsbsim_name=mot_t.text("jsbsim_name"),
        volts=mot_t.number("volts", positive=True),
        note=mot_t.text("note"),
    )
    mot_t.done()
    servo = _servo(_Table(top._get("servo", _MISSING), "servo"))
    geo = Geometry(
        name=ac.text("name"),
        title=ac.text("title"),
        mass_kg=ac.number("mass_kg", positive=True),
        static_margin=ac.number("static_margin", lo=0.0, hi=0.5),
        table_speed_mps=ac.number("table_speed_mps", lo=5.0, hi=100.0),
        trim_speed_mps=ac.number("trim_speed_mps", lo=5.0, hi=100.0),
        wing_trip_xtr=ac.number("wing_trip_xtr", 0.30, lo=0.0, hi=1.0),
        release_x_m=ac.number("release_x_m", prop.x_m),
        surfaces=surfaces,
        reference_surfaces=refs,
        span_surface=span,
        fuselage=fuselage,
        masses=masses,
        propeller=prop,
        motor=motor,
        servo=servo,
        source=source,
        raw=raw,
    )
    for t in (ac, ref, top):
        t.done()
    if not geo.name.replace("_", "").replace("-", "").isalnum():
        raise GeometryError(f"aircraft.name = {geo.name!r} must be letters, digits, _ or -")
    fixed = sum(m.mass_kg for m in masses if not m.remainder)
    if fixed > geo.mass_kg + 1e-12:
        raise GeometryError(
            f"mass: the items weigh {fixed:g} kg, more than aircraft.mass_kg = {geo.mass_kg:g}"
        )
    return geo


def load_geometry(path: str | Path) -> Geometry:
    """Read and validate a geometry file."""
    path = Path(path)
    raw = read_user_toml(path, "geometry file", GeometryError)
    try:
        return parse_geometry(raw, str(path))
    except GeometryError as exc:
        raise GeometryError(f"geometry file {path}: {exc}") from None
