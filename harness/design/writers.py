"""Text of the generated airframe files: tidy CSV tables, geometry.json, aerodynamics.xml and the
generated <metrics> / <mass_balance> blocks of the main aircraft file.

The files depend on the geometry file and the pinned tools only, not on the machine (CPU, BLAS
kernel, thread count), whose round-off differs in the last bits (measured: up to 4e-14 of a
table's largest entry between two machines; 3e-17 in a table that is zero in exact
arithmetic; the last digits of an increment fading out past the stall). The write rule,
stated here and in docs/aircraft-interface.md:

- Coefficient tables (`quantized_tables`, one table = one coefficient over all its alpha and
  deflection breakpoints, a CSV column): every entry is rounded to TABLE_DIGITS significant
  digits at the table's scale S (its largest |entry|), i.e. to a multiple of
  10**(floor(log10 S) - TABLE_DIGITS + 1). That step, 1e-6..1e-5 of S, is three orders below
  what the buildup resolves (NeuralFoil and AVL agree with each other to ~1e-3) and seven
  above the round-off, so a regeneration elsewhere lands on the same step but with a
  probability below 1e-7 an entry. An entry below half a step is written 0 (the round-off-zero
  tolerance, 5e-7..5e-6 S); a table with S below TABLE_FLOOR is round-off in full and all 0.
  The rounded tables are the ones every file (CSV, aerodynamics.xml, the margins of
  geometry.json) is written from, so they agree with each other exactly.
- geometry.json's numbers (`_rounded`): SCALAR_DIGITS significant digits, |v| < SCALAR_FLOOR
  written 0 (a trim residual of 1e-12 is the Newton iteration's round-off).
- Every other number (breakpoints, geometry, masses, the main file's blocks) passes through
  `fmt`: 9 significant digits, no -0.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import asdict
from pathlib import Path

import numpy as np

from harness.common.files import write_text_atomic
from harness.design.airframe import (
    AXES6,
    BETA_CLAMP_RAD,
    BETA_STEP_DEG,
    DAMPING_KEYS,
    ELEVON_BREAKPOINTS_DEG,
    EPS_FADE_DEG,
    SM_FIT_ALPHA_DEG,
    Design,
    Tables,
    groups,
    point_mass_offsets,
    static_margin,
)
from harness.design.geometry import Geometry
from harness.model.factors import CM_OFFSET, factor_named, term_factor

TOOLS = {"aerosandbox": "4.2.10", "neuralfoil": "0.3.3", "optvl": "2.5.0"}
AXIS_OF = {"CD": "DRAG", "CY": "SIDE", "CL": "LIFT", "Cl": "ROLL", "Cm": "PITCH", "Cn": "YAW"}
LENGTH_OF = {
    "CD": None,
    "CY": None,
    "CL": None,
    "Cl": "metrics/bw-ft",
    "Cm": "metrics/cbarw-ft",
    "Cn": "metrics/bw-ft",
}
RATE_OF = {
    "p": ("aero/bi2vel", "velocities/p-aero-rad_sec"),
    "q": ("aero/ci2vel", "velocities/q-aero-rad_sec"),
    "r": ("aero/bi2vel", "velocities/r-aero-rad_sec"),
}
IND = "          "
#: Significant digits of a coefficient table at its own scale (module docstring): the step
#: 1e-6..1e-5 of the table's largest |entry| is far below the buildup's ~1e-3 accuracy and far
#: above the machines' round-off (4e-14 of it).
TABLE_DIGITS = 6
#: A coefficient table whose largest |entry| [-] is below this is round-off in full, written 0
#: and, in aerodynamics.xml, not written at all (it adds nothing but a lookup per step): a
#: symmetric aircraft's CY, Cl, Cn at beta = 0 come out of the buildup at about 1e-17, the
#: smallest real table of the shipped aircraft has entries of 1e-2.
TABLE_FLOOR = 1e-9
#: Significant digits of geometry.json's numbers: the geometry file's values and the reference
#: values the main file repeats to 1e-6 relative, trim, stall and AVL figures to 1e-7.
SCALAR_DIGITS = 7
#: A geometry.json number below this (in its SI unit or dimensionless) is round-off: the trim's
#: Cm residual (1e-12 after the Newton iteration); every real figure is above 1e-4.
SCALAR_FLOOR = 1e-9


def fmt(v: float) -> str:
    """Fixed float format for every generated number (9 significant digits, no -0)."""
    s = f"{float(v):.9g}"
    return "0" if s in ("-0", "0") else s


def quantize(values: np.ndarray) -> np.ndarray:
    """One coefficient table [-] on its resolution step: TABLE_DIGITS significant digits at its
    largest |entry| S (entries below half a step become 0), all 0 when S < TABLE_FLOOR.
    Python's `round` rounds the binary value correctly to the decimal step, so the result
    prints back exactly and symmetric tables stay symmetric (round(-x) = -round(x))."""
    v = np.asarray(values, dtype=float)
    scale = float(np.max(np.abs(v), initial=0.0))
    if scale < TABLE_FLOOR:
        return np.zeros_like(v)
    decimals = TABLE_DIGITS - 1 - math.floor(math.log10(scale))
    return np.array([round(float(x), decimals) + 0.0 for x in v.ravel()]).reshape(v.shape)


def _quantize_columns(table: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Each column of a 1-D table family on its own step."""
    return {k: quantize(v) for k, v in table.items()}


def _quantize_group(inc: dict[float, dict[str, np.ndarray]]) -> dict[float, dict[str, np.ndarray]]:
    """A control group's increments: each coefficient's 2-D table (alpha x deflection) on one
    step."""
    cols = list(inc)
    out: dict[float, dict[str, np.ndarray]] = {d: {} for d in cols}
    for key in next(iter(inc.values())):
        q = quantize(np.array([inc[d][key] for d in cols]))
        for i, d in enumerate(cols):
            out[d][key] = q[i]
    return out


def quantized_tables(tab: Tables) -> Tables:
    """The tables as every file writes them: each coefficient table on its resolution step
    (`quantize`); the alpha breakpoints as they are."""
    return Tables(
        alpha=tab.alpha,
        static=_quantize_columns(tab.static),
        beta=_quantize_columns(tab.beta),
        controls={g: _quantize_group(inc) for g, inc in tab.controls.items()},
        damping=_quantize_columns(tab.damping),
    )


def write(path: Path, text: str) -> Path:
    """Write text atomically (LF line endings), creating parent directories."""
    write_text_atomic(path, text)
    return path


def _csv(path: Path, header: list[str], rows: list[list[float]]) -> Path:
    """Tidy CSV: one header line of unit-suffixed names, one row per record."""
    lines = [",".join(header)] + [",".join(fmt(v) for v in r) for r in rows]
    return write(path, "\n".join(lines) + "\n")


def static_columns(geo: Geometry) -> list[str]:
    """Columns of static.csv after alpha: six coefficients, the downwash, each surface's CL."""
    cl = [f"CL_{s.name}" for s in geo.surfaces if not s.vertical]
    return [*AXES6, *(["eps_deg"] if geo.downwash else []), *cl]


def write_csvs(geo: Geometry, folder: Path, tab: Tables) -> list[Path]:
    """static.csv, beta.csv, one CSV per control group, damping.csv under `folder`."""
    a = tab.alpha
    st = static_columns(geo)
    out = [
        _csv(
            folder / "static.csv",
            ["alpha_deg", *[f"{k}_1" if k != "eps_deg" else k for k in st]],
            [[a[i], *[tab.static[k][i] for k in st]] for i in range(a.size)],
        )
    ]
    bk = ["CY_beta", "Cl_beta", "Cn_beta"]
    out.append(
        _csv(
            folder / "beta.csv",
            ["alpha_deg", *[f"{k}_per_rad" for k in bk]],
            [[a[i], *[tab.beta[k][i] for k in bk]] for i in range(a.size)],
        )
    )
    for name, inc in tab.controls.items():
        rows = [
            [a[i], dd, *[inc[dd][k][i] for k in AXES6]]
            for dd in ELEVON_BREAKPOINTS_DEG
            for i in range(a.size)
        ]
        out.append(
            _csv(
                folder / f"{name}.csv",
                ["alpha_deg", "delta_deg", *[f"d{k}_1" for k in AXES6]],
                rows,
            )
        )
    out.append(
        _csv(
            folder / "damping.csv",
            ["alpha_deg", *[f"{k}_per_hat" for k in DAMPING_KEYS]],
            [[a[i], *[tab.damping[k][i] for k in DAMPING_KEYS]] for i in range(a.size)],
        )
    )
    return out


# -- aerodynamics.xml --------------------------------------------------------------------------


def _table_1d(alpha: np.ndarray, values: np.ndarray) -> str:
    """A JSBSim 1-D table in aero/alpha-deg."""
    rows = "\n".join(f"{IND}  {fmt(a):>6} {fmt(v)}" for a, v in zip(alpha, values, strict=True))
    return (
        f'{IND}<table>\n{IND}  <independentVar lookup="row">aero/alpha-deg</independentVar>\n'
        f"{IND}  <tableData>\n{rows}\n{IND}  </tableData>\n{IND}</table>\n"
    )


def _table_2d(
    alpha: np.ndarray, inc: dict[float, dict[str, np.ndarray]], key: str, col_prop: str
) -> str:
    """A JSBSim 2-D table: rows aero/alpha-deg, columns control deflection [rad]."""
    cols = ELEVON_BREAKPOINTS_DEG
    head = f"{IND}  {'':>6} " + " ".join(fmt(math.radians(d)) for d in cols)
    rows = "\n".join(
        f"{IND}  {fmt(a):>6} " + " ".join(fmt(inc[d][key][i]) for d in cols)
        for i, a in enumerate(alpha)
    )
    return (
        f'{IND}<table>\n{IND}  <independentVar lookup="row">aero/alpha-deg</independentVar>\n'
        f'{IND}  <independentVar lookup="column">{col_prop}</independentVar>\n'
        f"{IND}  <tableData>\n{head}\n{rows}\n{IND}  </tableData>\n{IND}</table>\n"
    )


# Products shared by the coefficient terms, evaluated once a step before the axes (JSBSim runs
# the <function> elements of <aerodynamics> first and caches them). Each is the leading part of
# the product the terms used to spell out, in the same order, so every term is bit-identical.
SCALE_OF = {
    None: ("pullup/aero/qS-lbs", "qbar S k_aero [lbf per unit coefficient]"),
    "metrics/bw-ft": ("pullup/aero/qSb-lbsft", "qbar S b k_aero [lbf ft]"),
    "metrics/cbarw-ft": ("pullup/aero/qSc-lbsft", "qbar S c k_aero [lbf ft]"),
}
BETA_CLAMPED = "pullup/aero/beta-clamped-rad"
BETA_CLAMP_XML = (
    f"    <max>\n      <value>{-BETA_CLAMP_RAD}</value>\n      <min>\n"
    f"        <value>{BETA_CLAMP_RAD}</value>\n"
    "        <property>aero/beta-rad</property>\n      </min>\n    </max>\n"
)


def _product_xml(name: str, desc: str, props: list[str]) -> str:
    """One pre-function: the product of `props`."""
    lines = "".join(f"      <property>{p}</property>\n" for p in props)
    return (
        f'  <function name="{name}">\n    <description>{desc}</description>\n'
        f"    <product>\n{lines}    </product>\n  </function>\n"
    )


def _shared_products() -> str:
    """The pre-functions: qbar S [length] k_aero per axis family and the clamped beta. (The
    rate terms' c/2V and b/2V are computed by JSBSim's aerodynamics after its pre-functions, so
    they stay in the terms.)"""
    out = []
    for length, (name, desc) in SCALE_OF.items():
        props = [
            "aero/qbar-psf",
            "metrics/Sw-sqft",
            *([length] if length else []),
            "pullup/scale/aero",
        ]
        out.append(_product_xml(name, desc, props))
    out.append(
        f'  <function name="{BETA_CLAMPED}">\n    <description>beta clamped to '
        f"+-{BETA_CLAMP_RAD} rad</description>\n{BETA_CLAMP_XML}  </function>\n"
    )
    return "".join(out)


def _function(
    name: str,
    desc: str,
    scale: str,
    body: str,
    factor: str = "",
    rate: tuple[str, ...] = (),
    calib: str = "",
) -> str:
    """One coefficient function: its shared product `scale` [x rate factors] x table
    [x factor] [x calibration factor `calib`, last: neutral at 1 bit for bit]."""
    lines = "".join(f"{IND}<property>{p}</property>\n" for p in (scale, *rate))
    tail = "".join(f"{IND}<property>{p}</property>\n" for p in (factor, calib) if p)
    return (
        f'    <function name="aero/coefficient/{name}">\n'
        f"      <description>{desc}</description>\n      <product>\n{lines}{body}{tail}"
        f"      </product>\n    </function>\n"
    )


def source_text(geo: Geometry) -> str:
    """Where the coefficient tables come from, for their descriptions."""
    src = (
        f"AeroSandbox AeroBuildup {TOOLS['aerosandbox']} (NeuralFoil {TOOLS['neuralfoil']}, "
        f"wings tripped at {geo.wing_trip_xtr:g} chord)"
    )
    return src + (f", {geo.downwash[1].title} at alpha-eps" if geo.downwash else "")


def _negligible(values: np.ndarray) -> bool:
    """True when a (quantized) table is zero throughout: its scale was below TABLE_FLOOR."""
    return not np.any(values)


def _axis_functions(geo: Geometry, key: str, tab: Tables) -> str:
    """All functions summed on the axis of coefficient `key`, each but those whose table is
    negligible (a symmetric aircraft's CY, Cl, Cn at beta = 0, a symmetric elevator's side
    force)."""
    a, terms, scale = tab.alpha, [], SCALE_OF[LENGTH_OF[key]][0]
    calib = {
        kind: getattr(term_factor(AXIS_OF[key], kind), "prop", "")
        for kind in ("static", "beta", "control", "p", "q", "r")
    }
    src, speed = source_text(geo), geo.table_speed_mps
    clean = "elevons" if all(c.role == "elevon" for _, c in geo.controls) else "controls"
    terms.append(
        (
            tab.static[key],
            _function(
                f"{key}_alpha",
                f"{key}(alpha), beta=0, {clean} 0. Source: {src}, V={speed:g} m/s sea level.",
                scale,
                _table_1d(a, tab.static[key]),
                calib=calib["static"],
            ),
        )
    )
    if key in ("CY", "Cl", "Cn"):
        beta = tab.beta[f"{key}_beta"]
        terms.append(
            (
                beta,
                _function(
                    f"{key}_beta",
                    f"d{key}/dbeta [1/rad] x beta clamped to +-{BETA_CLAMP_RAD} rad. "
                    f"Source: {src}, central difference beta=+-{BETA_STEP_DEG:g} deg.",
                    scale,
                    _table_1d(a, beta),
                    BETA_CLAMPED,
                    calib=calib["beta"],
                ),
            )
        )
    for g in groups(geo):
        values = np.array([tab.controls[g.name][d][key] for d in ELEVON_BREAKPOINTS_DEG])
        terms.append(
            (
                values,
                _function(
                    f"{key}_{g.name}",
                    f"{key} increment, {g.label} [rad]. Source: {src}, deflections "
                    f"{ELEVON_BREAKPOINTS_DEG[0]:g}..{ELEVON_BREAKPOINTS_DEG[-1]:g} deg.",
                    scale,
                    _table_2d(a, tab.controls[g.name], key, g.prop),
                    calib=calib["control"],
                ),
            )
        )
    for dk in DAMPING_KEYS:
        if dk.split("_")[0] == key:
            rate = dk.split("_")[1]
            terms.append(
                (
                    tab.damping[dk],
                    _function(
                        f"{dk}",
                        f"{key} per unit {rate}-hat ({rate}*len/2V). Source: AVL (optvl "
                        f"{TOOLS['optvl']}) vortex lattice, stability axes at alpha=2 deg, faded "
                        "post-stall as documented.",
                        scale,
                        _table_1d(a, tab.damping[dk]),
                        rate=RATE_OF[rate],
                        calib=calib[rate],
                    ),
                )
            )
    text = "".join(text for values, text in terms if not _negligible(np.asarray(values)))
    return text + (cm_offset_xml(scale) if key == "Cm" else "")


def cm_offset_xml(scale: str) -> str:
    """The additive pitch_offset term, last on the PITCH axis (0 at the neutral offset, so the
    axis sum is bit-identical): `scale` (qbar S c) x pullup/calib/pitch-offset."""
    offset = factor_named("pitch_offset")
    return (
        f'    <function name="{CM_OFFSET}">\n      <description>Cm increment of the '
        "calibration (pitch_offset, Systems/calibration.xml; 0 as generated).</description>\n"
        f"      <product>\n{IND}<property>{scale}</property>\n"
        f"{IND}<property>{offset.prop}</property>\n      </product>\n    </function>\n"
    )


SIGN_TEXT = {
    "elevon": "Elevon sign: positive = trailing edge down (fcs/{name}-*-pos-rad).",
    "elevator": "Elevator sign: positive = trailing edge down (fcs/{name}-pos-rad).",
    "aileron": "Aileron sign: positive = left trailing edge down, right up (fcs/{name}-pos-rad).",
}


def aerodynamics_xml(geo: Geometry, tab: Tables, generated_by: str) -> str:
    """The complete aerodynamics.xml text."""
    signs = "".join("  " + SIGN_TEXT[c.role].format(name=c.name) + "\n" for _, c in geo.controls)
    head = (
        '<?xml version="1.0" encoding="utf-8"?>\n<!--\n  GENERATED by '
        f"{generated_by}: do not edit by hand.\n"
        "  Coefficients per JSBSim convention, moments about AERORP = CG. Every\n"
        "  coefficient is multiplied by pullup/scale/aero (perturbation factor, default 1)\n"
        "  through the shared products pullup/aero/*, computed once a step before the axes.\n"
        f"{signs}-->\n<aerodynamics>\n"
    )
    body = "".join(
        f'  <axis name="{AXIS_OF[k]}">\n{_axis_functions(geo, k, tab)}  </axis>\n' for k in AXES6
    )
    return head + _shared_products() + body + "</aerodynamics>\n"


# -- main-file blocks --------------------------------------------------------------------------


def location(name: str | None, x: float, y: float, z: float) -> str:
    """A <location> element in metres."""
    attr = f' name="{name}"' if name else ""
    return (
        f'<location{attr} unit="M"> <x> {fmt(x)} </x> <y> {fmt(y)} </y> '
        f"<z> {fmt(z)} </z> </location>"
    )


def metrics_xml(geo: Geometry, cg: tuple[float, float, float]) -> str:
    """The generated <metrics> block (AERORP = CG)."""
    return (
        f'  <metrics>\n    <wingarea unit="M2"> {fmt(geo.s_ref)} </wingarea>\n'
        f'    <wingspan unit="M"> {fmt(geo.b_ref)} </wingspan>\n'
        f'    <chord unit="M"> {fmt(geo.c_ref)} </chord>\n'
        f"    {location('AERORP', *cg)}\n    {location('EYEPOINT', 0.10, 0, 0)}\n"
        f"    {location('VRP', 0, 0, 0)}\n  </metrics>\n"
    )


def point_masses_xml(
    mass_kg: float, cg_m: tuple[float, float, float], inertia_kg_m2: tuple[float, float, float]
) -> str:
    """Six equal <pointmass> elements, +-a, +-b, +-c about `cg_m` [m] along x, y, z, that carry
    `mass_kg` and reproduce its (Ixx, Iyy, Izz) `inertia_kg_m2` [kg m2]."""
    x, y, z = cg_m
    a, b, c = point_mass_offsets(mass_kg, *inertia_kg_m2)
    pts = [
        ("inertia-fwd", x - a, y, z),
        ("inertia-aft", x + a, y, z),
        ("inertia-left", x, y - b, z),
        ("inertia-right", x, y + b, z),
        ("inertia-down", x, y, z - c),
        ("inertia-up", x, y, z + c),
    ]
    return "".join(
        f'    <pointmass name="{n}"> <weight unit="KG"> {fmt(mass_kg / 6)} </weight>\n'
        f"      {location(None, px, py, pz)} </pointmass>\n"
        for n, px, py, pz in pts
    )


def mass_balance_xml(mp: dict[str, float]) -> str:
    """The generated <mass_balance>: six equal point masses about the CG carry all mass."""
    m, x, z = mp["mass_kg"], mp["x_cg_m"], mp["z_cg_m"]
    body = point_masses_xml(m, (x, 0, z), (mp["ixx"], mp["iyy"], mp["izz"]))
    return (
        "  <mass_balance>\n"
        "    <!-- Six equal point masses (+-a, +-b, +-c about the CG) carry ALL the mass and\n"
        f"         reproduce Ixx={fmt(mp['ixx'])}, Iyy={fmt(mp['iyy'])}, "
        f"Izz={fmt(mp['izz'])} kg m2 (Ixz = 0,\n"
        "         symmetric-distribution assumption). Scaling every\n"
        "         inertia/pointmass-weight-lbs[i] by k scales mass and inertia by k. -->\n"
        '    <ixx unit="KG*M2"> 0 </ixx>\n    <iyy unit="KG*M2"> 0 </iyy>\n'
        '    <izz unit="KG*M2"> 0 </izz>\n    <emptywt unit="KG"> 0 </emptywt>\n'
        f"    {location('CG', x, 0, z)}\n{body}  </mass_balance>\n"
    )


HARNESS_REACTIONS = """\
    <!-- The carrier's release fitting during the hang phase (Systems/tether.xml): the tether's
         pull at the fitting (LOCAL north, east, down) and the fitting's holding moment (BODY
         l, m, n). The system writes their components external_reactions/tether/x, y, z and
         external_reactions/tether-hold/l, m, n while the UAV hangs; their magnitude is
         pullup/tether/engaged, so both are zero once released. -->
    <force name="tether" frame="LOCAL">
      <function> <property>pullup/tether/engaged</property> </function>
      {fitting}
      <direction> <x> 0 </x> <y> 0 </y> <z> -1 </z> </direction>
    </force>
    <moment name="tether-hold" frame="BODY">
      <function> <property>pullup/tether/engaged</property> </function>
      <direction> <x> 1 </x> <y> 0 </y> <z> 0 </z> </direction>
    </moment>
    <!-- Thrust perturbation and calibration: adds (pullup/scale/thrust x k - 1) times the
         thrust of engine 0 along body x, at its propeller, k the calibration factor
         pullup/calib/thrust while the propeller pushes and pullup/calib/windmill-drag while it
         brakes (Systems/calibration.xml): a scaled-thrust case needs no edit of the engine
         files, and at k = 1 the force is the perturbation's alone, bit for bit. -->
    <force name="thrust-scale" frame="BODY">
      <function>
        <product>
          <difference>
            <product>
              <property>pullup/scale/thrust</property>
              <ifthen>
                <lt> <property>propulsion/engine[0]/thrust-lbs</property> <value>0</value> </lt>
                <property>pullup/calib/windmill-drag</property>
                <property>pullup/calib/thrust</property>
              </ifthen>
            </product>
            <value>1</value>
          </difference>
          <property>propulsion/engine[0]/thrust-lbs</property>
        </product>
      </function>
      {propeller}
      <direction> <x> 1 </x> <y> 0 </y> <z> 0 </z> </direction>
    </force>
"""


def harness_reactions_xml(
    fitting_m: tuple[float, float, float], propeller_m: tuple[float, float, float]
) -> str:
    """The external forces every harness aircraft carries: the release fitting's tether and
    holding moment at `fitting_m` and the thrust-scale force at `propeller_m` [m, structural]."""
    return HARNESS_REACTIONS.format(
        fitting=location(None, *fitting_m), propeller=location(None, *propeller_m)
    )


def external_reactions_xml(
    fitting_m: tuple[float, float, float], propeller_m: tuple[float, float, float]
) -> str:
    """The generated <external_reactions> block (`harness_reactions_xml`)."""
    return (
        "  <external_reactions>\n"
        + harness_reactions_xml(fitting_m, propeller_m)
        + "  </external_reactions>\n"
    )


def replace_block(text: str, name: str, block: str) -> str:
    """Replace the text between the BEGIN/END GENERATED `name` marker comments."""
    pat = re.compile(
        rf"(<!-- BEGIN GENERATED {name} -->\n).*?(\s*<!-- END GENERATED {name} -->)", re.S
    )
    if not pat.search(text):
        raise ValueError(f"marker comments for {name} not found")
    return pat.sub(lambda mo: mo.group(1) + block.rstrip("\n") + mo.group(2), text, count=1)


# -- geometry.json and the tables' README -----------------------------------------------------


def geometry_json(geo: Geometry, des: Design, tab: Tables) -> str:
    """geometry.json text: the geometry file's content and every derived figure."""
    mp, st = des.mass, tab.static
    pair = geo.downwash
    doc = {
        "units": "SI: m, m^2, kg, kg*m^2, deg, N, m/s; frame x aft from nose tip, y right, z up",
        "geometry": geo.raw,
        "S_ref_m2": geo.s_ref,
        "b_ref_m": geo.b_ref,
        "c_ref_m": geo.c_ref,
        **{f"S_{n}_m2": geo.surface(n).area_m2 for n in geo.reference_surfaces},
        "fuselage_stations_x_r_m": [list(s) for s in geo.fuselage.stations],
        "x_cg_m": des.cg[0],
        "z_cg_m": des.cg[2],
        "aerorp_m": list(des.cg),
        "x_np_m": des.x_np_m,
        "x_np_avl_m": des.avl["x_np_m"],
        "static_margin_mac": static_margin(tab.alpha, st["CL"], st["Cm"]),
        "static_margin_definition": (
            f"-dCm/dCL of static.csv (Cm about the CG, elevons 0), least squares over alpha "
            f"{SM_FIT_ALPHA_DEG[0]:g}..{SM_FIT_ALPHA_DEG[1]:g} deg; x_np_m: the x (at z_cg) "
            "about which that slope is 0"
        ),
        "static_margin_fit_alpha_deg": list(SM_FIT_ALPHA_DEG),
        "local_static_margin_mac": _local_margins(tab),
        "static_margin_avl_mac": (des.avl["x_np_m"] - des.cg[0]) / geo.c_ref,
        "downwash": (
            {
                f"kappa_rad_per_CL_{pair[0].name}": des.kappa,
                "deps_dalpha_avl": des.deps_dalpha,
                "fade_abs_alpha_deg": list(EPS_FADE_DEG),
            }
            if pair
            else None
        ),
        "stall": des.stall,
        "CL_max": des.stall["CL_max_trimmed"],
        "stall_speed_m_s": des.stall["stall_speed_m_s"],
        f"trim_{geo.trim_speed_mps:g}_m_s": des.trim,
        "avl_derivatives_alpha2deg": des.avl,
        "mass_kg": mp["mass_kg"],
        "Ixx_kg_m2": mp["ixx"],
        "Iyy_kg_m2": mp["iyy"],
        "Izz_kg_m2": mp["izz"],
        "Ixz_kg_m2": 0.0,
        "point_mass_offsets_m": list(
            point_mass_offsets(mp["mass_kg"], mp["ixx"], mp["iyy"], mp["izz"])
        ),
        "mass_components": [asdict(c) for c in des.components],
        "table_speed_m_s": geo.table_speed_mps,
        "wing_trip_xtr": geo.wing_trip_xtr,
        "tools": TOOLS,
    }
    return json.dumps(_rounded(doc), indent=2, sort_keys=False) + "\n"


def _local_margins(tab: Tables) -> dict[str, float]:
    """-dCm/dCL between consecutive breakpoints -2..10 deg, keyed by the mid alpha [deg]."""
    a, st = tab.alpha, tab.static
    out = {}
    for i in range(a.size - 1):
        if -2.0 <= a[i] < 10.0:
            slope = (st["Cm"][i + 1] - st["Cm"][i]) / (st["CL"][i + 1] - st["CL"][i])
            out[f"{0.5 * (a[i] + a[i + 1]):g}"] = float(-slope)
    return out


def _rounded(obj):
    """Recursively round floats to SCALAR_DIGITS significant digits, those below SCALAR_FLOOR
    to 0, so the JSON is byte-stable."""
    if isinstance(obj, float):
        return 0.0 if abs(obj) < SCALAR_FLOOR else float(f"{obj:.{SCALAR_DIGITS}g}")
    if isinstance(obj, dict):
        return {k: _rounded(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_rounded(v) for v in obj]
    return obj


CONTROL_README = {
    "elevon": "- `{name}_left.csv`, `{name}_right.csv`: alpha_deg, delta_deg (that {name} alone, "
    "positive\n  trailing edge down); dCD..dCn increments over the clean values. Right "
    "= mirror of left.\n",
    "elevator": "- `{name}.csv`: alpha_deg, delta_deg (both halves, positive trailing edge down); "
    "dCD..dCn\n  increments over the clean values.\n",
    "aileron": "- `{name}.csv`: alpha_deg, delta_deg (left trailing edge down, right up); "
    "dCD..dCn\n  increments over the clean values.\n",
}


DAMPING_README = (
    "- `damping.csv`: alpha_deg; CD_q, CL_q, Cm_q, CY_p, Cl_p, Cn_p, CY_r, Cl_r, Cn_r per hat-rate."
)


def tables_readme(geo: Geometry, generated_by: str) -> str:
    """README.md of the tables folder."""
    controls = "".join(CONTROL_README[c.role].format(name=c.name) for _, c in geo.controls)
    cl = ", ".join(f"CL_{s.name}_1" for s in geo.surfaces if not s.vertical)
    eps = (
        f" eps_deg is the {geo.downwash[0].title} downwash applied to the {geo.downwash[1].title};"
        if geo.downwash
        else ""
    )
    return f"""# Generated airframe tables of {geo.name}

All files are regenerated by `{generated_by}`; do not edit. Column suffixes give units:
`_deg` degrees, `_1` dimensionless coefficient, `_per_rad` per radian, `_per_hat` per unit of the
non-dimensional rate (p-hat = p b/2V, q-hat = q c/2V, r-hat = r b/2V, b = b_ref, c = c_ref).
Coefficients follow JSBSim: CD, CY, CL in wind axes (JSBSim Tw2b), Cl, Cm, Cn in body axes
about the CG (= AERORP); reference values S_ref, b_ref, c_ref are in geometry.json.

- `static.csv`: alpha_deg; CD, CY, CL, Cl, Cm, Cn at beta = 0 and every control surface 0;{eps}
  {cl}: each surface's lift on its own area.
- `beta.csv`: alpha_deg; CY_beta, Cl_beta, Cn_beta [1/rad] (central difference, beta = +-2 deg).
{controls}{DAMPING_README}
- `geometry.json`: the geometry file, every reference value, CG, neutral point, stall, trim,
  inertia. `static_margin_mac` is -dCm/dCL of `static.csv` (least squares over
  `static_margin_fit_alpha_deg`); `local_static_margin_mac` the breakpoint-to-breakpoint value.
- `propeller.csv`, `propeller.png`: the propeller's C_T and C_P against J (APC data and the
  extension past zero thrust).

Numbers: each coefficient table (column) has {TABLE_DIGITS} significant digits at its own scale
(its largest |entry|); entries below half that step are round-off and written 0, a column
whose largest entry is below {TABLE_FLOOR:g} is 0 throughout (docs/aircraft-interface.md).
"""
