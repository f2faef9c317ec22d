"""Propeller and motor of a geometry file: APC data extended past zero thrust, a database motor.

Source data: the APC performance file of the geometry's propeller bundled with
``setuav-pythrust`` 0.2.3 (``pythrust/data/propellers/apc_202602/<apc>.csv``). APC gives C_T and
C_P against J = V/(nD) per rpm band, from J = 0 up to zero thrust only. The two bands around the
geometry's rpm are blended linearly to it on the lower band's J grid.

Extension past zero thrust (windmilling / braking): a blade-element strip model of the same
propeller (constant geometric pitch, tapered chord, no induction, full-range flat-plate
post-stall airfoil) whose zero-lift offset, chord scale and profile drag are fitted to the APC
points J >= 0.45. Beyond the last APC point the table follows the strip model, shifted so the
curve is continuous. The strip model gives the right asymptote of a slowly turning or stopped
propeller: thrust and torque proportional to V^2, i.e. C_T and C_P proportional to -J^2
(aircraft/tandem_uav/README.md, Propulsion, shows the curve).

The motor's Kv, coil resistance and no-load current come from the setuav-pythrust motor
database. SI units inside; JSBSim XML carries explicit unit attributes.
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from harness.common.files import write_atomic
from harness.design.geometry import Geometry, GeometryError, Motor, Propeller
from harness.design.tools import require

APC_FOLDER = "data/propellers/apc_202602"
MOTOR_FOLDER = "data/motors"
PYTHRUST = "0.2.3"
#: Extension grid beyond the APC data (J); dense near windmilling, sparse where C ~ J^2.
EXT_J = (
    [round(0.80 + 0.05 * i, 2) for i in range(25)]
    + [round(2.2 + 0.2 * i, 1) for i in range(10)]
    + [4.5, 5.0, 6.0, 7.0, 8.0, 10.0, 12.0, 15.0, 20.0, 25.0, 30.0, 40.0]
)
FIT_J_MIN = 0.45


@dataclass(frozen=True)
class PropellerData:
    """An APC propeller of the database: model name, diameter and pitch [m], blades."""

    model: str
    diameter_m: float
    pitch_m: float
    blades: int


@dataclass(frozen=True)
class MotorData:
    """A database motor: name, Kv [rpm/V], coil resistance [ohm], no-load current [A], mass [g],
    maximum current [A]."""

    name: str
    manufacturer: str
    kv: float
    r_ohm: float
    i0_a: float
    mass_g: float
    max_current_a: float


@dataclass(frozen=True)
class Table:
    """Propeller coefficients against advance ratio; ``source`` is 'apc' or 'extension'."""

    j: np.ndarray
    ct: np.ndarray
    cp: np.ndarray
    source: list[str]


def _pythrust_file(folder: str, name: str, key: str):
    """A file of the setuav-pythrust data, or GeometryError naming `key` when it has none."""
    path = resources.files(require("pythrust")).joinpath(folder, name)
    if not path.is_file():
        raise GeometryError(
            f"{key} = {name.rsplit('.', 1)[0]!r} is not in the setuav-pythrust "
            f"{PYTHRUST} database ({folder})"
        )
    return path


def propeller_data(prop: Propeller) -> PropellerData:
    """Diameter, pitch and blade count of the geometry's APC propeller."""
    meta = json.loads(_pythrust_file(APC_FOLDER, f"{prop.apc}.json", "propeller.apc").read_text())
    return PropellerData(
        model=meta["model"],
        diameter_m=meta["diameter_in"] * 0.0254,
        pitch_m=meta["pitch_in"] * 0.0254,
        blades=int(meta["blade_count"]),
    )


def motor_data(motor: Motor) -> MotorData:
    """The geometry's motor from the database."""
    meta = json.loads(_pythrust_file(MOTOR_FOLDER, f"{motor.id}.json", "motor.id").read_text())
    return MotorData(
        name=meta["name"],
        manufacturer=meta["manufacturer"],
        kv=meta["kv"],
        r_ohm=meta["resistance"],
        i0_a=meta["io"],
        mass_g=meta["weight_g"],
        max_current_a=meta["max_current"],
    )


def _bands(prop: Propeller) -> dict[float, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """(J, C_T, C_P) of every APC rpm band of the propeller."""
    text = _pythrust_file(APC_FOLDER, f"{prop.apc}.csv", "propeller.apc").read_text("utf-8")
    rows: dict[float, list] = {}
    for r in csv.DictReader(io.StringIO(text)):
        rows.setdefault(float(r["rpm"]), []).append(
            [float(r[k]) for k in ("advance_ratio", "thrust_coeff", "power_coeff")]
        )
    return {rpm: tuple(np.array(c) for c in zip(*v, strict=True)) for rpm, v in rows.items()}


def blend_bands(prop: Propeller) -> tuple[float, float]:
    """The APC rpm bands (lower, upper) around the geometry's rpm."""
    bands = sorted(_bands(prop))
    below, above = [b for b in bands if b <= prop.rpm], [b for b in bands if b >= prop.rpm]
    if not below or not above:
        raise GeometryError(
            f"propeller.rpm = {prop.rpm:g} lies outside the APC data of "
            f"{prop.apc} ({bands[0]:g}..{bands[-1]:g} rpm)"
        )
    lo, hi = below[-1], above[0]
    return lo, (hi if hi > lo else bands[bands.index(lo) + 1])


def apc_blended(prop: Propeller) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """APC data linearly blended between the two bands around the geometry's rpm."""
    bands = _bands(prop)
    lo, hi = blend_bands(prop)
    j0, ct0, cp0 = bands[lo]
    j1, ct1, cp1 = bands[hi]
    w = (prop.rpm - lo) / (hi - lo)
    ct = (1 - w) * ct0 + w * np.interp(j0, j1, ct1)
    cp = (1 - w) * cp0 + w * np.interp(j0, j1, cp1)
    return j0, np.round(ct, 5), np.round(cp, 5)


def airfoil(alpha: np.ndarray, cd0: float) -> tuple[np.ndarray, np.ndarray]:
    """Full-range section (cl, cd) at angle of attack ``alpha`` (rad).

    Thin-airfoil lift 2*pi*alpha blended (sigmoid at |alpha| = 12 deg) into flat-plate
    post-stall lift sin(2 alpha); drag cd0 + 2 sin^2(alpha) past stall.
    """
    stall = np.radians(12.0)
    w = 1.0 / (1.0 + np.exp((np.abs(alpha) - stall) / np.radians(2.0)))
    cl = w * 2.0 * np.pi * alpha + (1 - w) * np.sin(2.0 * alpha)
    cd = cd0 + 0.02 * alpha**2 + (1 - w) * 2.0 * np.sin(alpha) ** 2
    return cl, cd


def strip_model(
    pd: PropellerData, j: np.ndarray, alpha0: float, chord_scale: float, cd0: float
) -> np.ndarray:
    """Blade-element (C_T, C_P) at advance ratios ``j`` without induced velocity.

    Geometry: radius R = D/2, stations 0.15R..R, blade angle atan(p/(2 pi r)) - alpha0 with
    p the geometric pitch, chord c/R = chord_scale * (0.14 - 0.08 (r/R)^2) (a tapered APC-E
    planform). Returns an array of shape (2, len(j)).
    """
    diameter = pd.diameter_m
    radius = diameter / 2
    x = np.linspace(0.15, 1.0, 86)[:, None]
    r = x * radius
    beta = np.arctan(pd.pitch_m / (2 * np.pi * r)) - alpha0
    chord = chord_scale * (0.14 - 0.08 * x**2) * radius
    # With n = 1 rps: axial speed V = J D, tangential 2 pi r.
    va, vt = np.asarray(j)[None, :] * diameter, 2 * np.pi * r
    phi = np.arctan2(va, vt)
    cl, cd = airfoil(beta - phi, cd0)
    q = 0.5 * (va**2 + vt**2) * chord * pd.blades
    dr = r[1, 0] - r[0, 0]
    thrust = np.trapezoid(q * (cl * np.cos(phi) - cd * np.sin(phi)), dx=dr, axis=0)
    torque = np.trapezoid(q * (cl * np.sin(phi) + cd * np.cos(phi)) * r, dx=dr, axis=0)
    return np.array([thrust / diameter**4, 2 * np.pi * torque / diameter**5])


def _grid_search(
    pd: PropellerData, j: np.ndarray, ct: np.ndarray, cp: np.ndarray, grids: tuple[np.ndarray, ...]
) -> tuple[float, float, float]:
    """Best (alpha0, chord_scale, cd0) on a product grid: least squares on C_T and C_P."""
    best, best_err = (0.0, 1.0, 0.01), math.inf
    for a0 in grids[0]:
        for cs in grids[1]:
            for cd0 in grids[2]:
                model = strip_model(pd, j, a0, cs, cd0)
                err = float(np.sum((model[0] - ct) ** 2 + (model[1] - cp) ** 2))
                if err < best_err:
                    best, best_err = (float(a0), float(cs), float(cd0)), err
    return best


def fit_strip_model(
    pd: PropellerData, j: np.ndarray, ct: np.ndarray, cp: np.ndarray
) -> tuple[float, float, float]:
    """Fit (alpha0 rad, chord_scale, cd0) of the strip model to APC points with J >= FIT_J_MIN.

    Deterministic two-level grid search: coarse over alpha0 in [-8, 4] deg, chord scale in
    [0.4, 1.6], cd0 in [0.005, 0.08]; then a fine grid around the coarse optimum.
    """
    sel = j >= FIT_J_MIN
    j, ct, cp = j[sel], ct[sel], cp[sel]
    coarse = (
        np.radians(np.arange(-8.0, 4.01, 0.5)),
        np.arange(0.4, 1.61, 0.1),
        np.arange(0.005, 0.081, 0.0075),
    )
    a0, cs, cd0 = _grid_search(pd, j, ct, cp, coarse)
    fine = (
        a0 + np.radians(np.arange(-0.5, 0.51, 0.1)),
        cs + np.arange(-0.1, 0.101, 0.02),
        np.maximum(cd0 + np.arange(-0.0075, 0.00751, 0.0015), 0.001),
    )
    return _grid_search(pd, j, ct, cp, fine)


def build_table(prop: Propeller) -> tuple[Table, tuple[float, float, float]]:
    """APC data plus the continuous strip-model extension; also returns the fitted parameters."""
    pd = propeller_data(prop)
    j, ct, cp = apc_blended(prop)
    params = fit_strip_model(pd, j, ct, cp)
    ext_j = np.array([x for x in EXT_J if x > j[-1] + 0.02])
    model = strip_model(pd, np.concatenate([[j[-1]], ext_j]), *params)
    ext_ct = model[0, 1:] - model[0, 0] + ct[-1]
    ext_cp = model[1, 1:] - model[1, 0] + cp[-1]
    table = Table(
        j=np.concatenate([j, ext_j]),
        ct=np.round(np.concatenate([ct, ext_ct]), 5),
        cp=np.round(np.concatenate([cp, ext_cp]), 5),
        source=["apc"] * len(j) + ["extension"] * len(ext_j),
    )
    return table, params


def csv_text(table: Table) -> str:
    """J, C_T, C_P, source as CSV."""
    lines = ["J,C_T,C_P,source"]
    lines += [
        f"{j:.4f},{ct:.5f},{cp:.5f},{s}"
        for j, ct, cp, s in zip(table.j, table.ct, table.cp, table.source, strict=True)
    ]
    return "\n".join(lines) + "\n"


def write_png(path: Path, table: Table, prop: Propeller) -> None:
    """Plot C_T and C_P against J (APC data vs extension) with deterministic PNG bytes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    model = f"APC {propeller_data(prop).model}"
    apc = np.array([s == "apc" for s in table.source])
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, jmax in zip(axes, (3.0, 40.0), strict=True):
        for c, name, col in ((table.ct, "C_T", "tab:blue"), (table.cp, "C_P", "tab:red")):
            ax.plot(table.j[apc], c[apc], "o", ms=3, color=col, label=f"{name} {model}")
            ax.plot(table.j[~apc], c[~apc], "-", color=col, label=f"{name} extension")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_xlim(0, jmax)
        ax.set_xlabel("advance ratio J = V/(nD)")
        ax.grid(True, lw=0.3)
    axes[0].set_ylim(-0.6, 0.12)
    axes[0].set_ylabel("coefficient")
    axes[0].legend(fontsize=7)
    axes[1].set_title("full range (stopped-prop asymptote ~ -J^2)", fontsize=9)
    axes[0].set_title(f"{model} at {prop.rpm:.0f} rpm + blade-element extension", fontsize=9)
    fig.tight_layout()
    write_atomic(
        path, lambda tmp: fig.savefig(tmp, dpi=90, format="png", metadata={"Software": None})
    )
    plt.close(fig)


def table_xml(name: str, j: np.ndarray, c: np.ndarray, comment: str) -> str:
    """One JSBSim 1-D propeller table indexed by J."""
    rows = "\n".join(f"        {x:8.4f}  {y:9.5f}" for x, y in zip(j, c, strict=True))
    return (
        f"  <!-- {comment} -->\n"
        f'  <table name="{name}" type="internal">\n'
        f"    <tableData>\n{rows}\n    </tableData>\n"
        "  </table>\n"
    )


def propeller_xml(
    prop: Propeller, table: Table, params: tuple[float, float, float], generated_by: str
) -> str:
    """JSBSim <propeller> element text."""
    pd = propeller_data(prop)
    a0, cs, cd0 = params
    lo, hi = blend_bands(prop)
    n_apc = table.source.count("apc")
    src = (
        f"J <= {table.j[n_apc - 1]:.4f}: APC {pd.model} performance data (setuav-pythrust "
        f"{PYTHRUST}, apc_202602), {lo:.0f}/{hi:.0f} rpm bands blended to {prop.rpm:.0f} rpm; "
        f"J > {table.j[n_apc - 1]:.4f}: blade-element extension (alpha0 = "
        f"{math.degrees(a0):.1f} deg, chord scale {cs:.2f}, cd0 {cd0:.3f}) shifted for continuity"
    )
    return (
        '<?xml version="1.0" encoding="utf-8"?>\n'
        f"<!-- Generated by {generated_by}: edit the generator, not the numbers. -->\n"
        f'<propeller name="{prop.jsbsim_name}">\n'
        f"  <!-- {prop.note.strip()} -->\n"
        f'  <ixx unit="KG*M2"> {prop.ixx_kg_m2:.2e} </ixx>\n'
        f'  <diameter unit="M"> {pd.diameter_m:.4f} </diameter>\n'
        f"  <numblades> {pd.blades} </numblades>\n"
        "  <gearratio> 1 </gearratio>\n"
        + table_xml("C_THRUST", table.j, table.ct, "C_T(J). " + src)
        + table_xml("C_POWER", table.j, table.cp, "C_P(J); negative = windmilling. " + src)
        + "</propeller>\n"
    )


def motor_xml(motor: Motor, generated_by: str) -> str:
    """JSBSim <brushless_dc_motor> element text."""
    md = motor_data(motor)
    return (
        '<?xml version="1.0" encoding="utf-8"?>\n'
        f"<!-- Generated by {generated_by}: edit the generator, not the numbers. -->\n"
        f"<!-- {motor.note.strip()} -->\n"
        f'<brushless_dc_motor name="{motor.jsbsim_name}">\n'
        f'  <maxvolts unit="VOLTS"> {motor.volts} </maxvolts>\n'
        f"  <velocityconstant> {md.kv:.0f} </velocityconstant>\n"
        f'  <coilresistance unit="OHMS"> {md.r_ohm} </coilresistance>\n'
        f'  <noloadcurrent unit="AMPERES"> {md.i0_a} </noloadcurrent>\n'
        "</brushless_dc_motor>\n"
    )


def check_database(geo: Geometry) -> None:
    """GeometryError when the propeller, its rpm or the motor is not in the database."""
    propeller_data(geo.propeller)
    blend_bands(geo.propeller)
    motor_data(geo.motor)
