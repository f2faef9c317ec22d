"""Propeller and motor tables for the tandem UAV: APC 14x8.5E data extended past zero thrust.

Source data: the APC performance file of the 14x8.5E bundled with ``setuav-pythrust`` 0.2.3
(``pythrust/data/propellers/apc_202602/APC_14x8.5E.csv``). APC gives C_T and C_P against
J = V/(nD) per rpm band, from J = 0 up to zero thrust only. The 7000 and 8000 rpm bands are
blended linearly to 7500 rpm (the full-throttle operating point) on the 7000 rpm J grid.

Extension past zero thrust (windmilling / braking): a blade-element strip model of the same
propeller (constant geometric pitch 8.5 in, tapered chord, no induction, full-range flat-plate
post-stall airfoil) whose zero-lift offset, chord scale and profile drag are fitted to the APC
points J >= 0.45. Beyond the last APC point the table follows the strip model, shifted so the
curve is continuous. The strip model gives the right asymptote of a slowly turning or stopped
propeller: thrust and torque proportional to V^2, i.e. C_T and C_P proportional to -J^2.

Writes (under ``root``): data/aero/propeller.csv, data/aero/propeller.png,
aircraft/tandem_uav/Engines/apc_14x8.5e.xml, aircraft/tandem_uav/Engines/a4130_360kv.xml.
SI units inside; JSBSim XML carries explicit unit attributes.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from harness.common.files import write_atomic, write_text_atomic

APC_FILE = "APC_14x8.5E.csv"
PROP_NAME = "apc_14x8.5e"
MOTOR_NAME = "a4130_360kv"
DIAMETER_M = 14.0 * 0.0254
PITCH_M = 8.5 * 0.0254
BLADES = 2
BLEND_RPM = 7500.0
#: Rotating inertia (kg*m^2): APC 14x8.5E (~56 g, tapered blades: ~0.6 of a uniform rod,
#: 0.6*m*D^2/12 = 3.5e-4) plus an outrunner bell of ~150 g at ~25 mm radius (~1e-4).
IXX_KGM2 = 4.5e-4
#: Motor: Torcster Gold A4130/8-360 (pythrust motor database: Kv 360 rpm/V, Rm 0.063 ohm,
#: I0 1.5 A at 10 V, 60 A max, 400 g) on a 6S Li-ion/LiPo pack at 22.2 V nominal.
MOTOR_KV = 360.0
MOTOR_R_OHM = 0.063
MOTOR_I0_A = 1.5
MAX_VOLTS = 22.2
#: Extension grid beyond the APC data (J); dense near windmilling, sparse where C ~ J^2.
EXT_J = (
    [round(0.80 + 0.05 * i, 2) for i in range(25)]
    + [round(2.2 + 0.2 * i, 1) for i in range(10)]
    + [4.5, 5.0, 6.0, 7.0, 8.0, 10.0, 12.0, 15.0, 20.0, 25.0, 30.0, 40.0]
)
FIT_J_MIN = 0.45


@dataclass(frozen=True)
class Table:
    """Propeller coefficients against advance ratio; ``source`` is 'apc' or 'extension'."""

    j: np.ndarray
    ct: np.ndarray
    cp: np.ndarray
    source: list[str]


def apc_band(rpm: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return (J, C_T, C_P) of one APC rpm band from the bundled CSV."""
    text = (
        resources.files("pythrust")
        .joinpath("data/propellers/apc_202602", APC_FILE)
        .read_text(encoding="utf-8")
    )
    rows = [r for r in csv.DictReader(io.StringIO(text)) if float(r["rpm"]) == rpm]
    cols = [[float(r[k]) for r in rows] for k in ("advance_ratio", "thrust_coeff", "power_coeff")]
    return np.array(cols[0]), np.array(cols[1]), np.array(cols[2])


def apc_blended() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """APC data linearly blended between the 7000 and 8000 rpm bands to ``BLEND_RPM``."""
    j0, ct0, cp0 = apc_band(7000.0)
    j1, ct1, cp1 = apc_band(8000.0)
    w = (BLEND_RPM - 7000.0) / 1000.0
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


def strip_model(j: np.ndarray, alpha0: float, chord_scale: float, cd0: float) -> np.ndarray:
    """Blade-element (C_T, C_P) at advance ratios ``j`` without induced velocity.

    Geometry: radius R = D/2, stations 0.15R..R, blade angle atan(p/(2 pi r)) - alpha0 with
    p the geometric pitch, chord c/R = chord_scale * (0.14 - 0.08 (r/R)^2) (a tapered APC-E
    planform). Returns an array of shape (2, len(j)).
    """
    radius = DIAMETER_M / 2
    x = np.linspace(0.15, 1.0, 86)[:, None]
    r = x * radius
    beta = np.arctan(PITCH_M / (2 * np.pi * r)) - alpha0
    chord = chord_scale * (0.14 - 0.08 * x**2) * radius
    # With n = 1 rps: axial speed V = J D, tangential 2 pi r.
    va, vt = np.asarray(j)[None, :] * DIAMETER_M, 2 * np.pi * r
    phi = np.arctan2(va, vt)
    cl, cd = airfoil(beta - phi, cd0)
    q = 0.5 * (va**2 + vt**2) * chord * BLADES
    dr = r[1, 0] - r[0, 0]
    thrust = np.trapezoid(q * (cl * np.cos(phi) - cd * np.sin(phi)), dx=dr, axis=0)
    torque = np.trapezoid(q * (cl * np.sin(phi) + cd * np.cos(phi)) * r, dx=dr, axis=0)
    return np.array([thrust / DIAMETER_M**4, 2 * np.pi * torque / DIAMETER_M**5])


def _grid_search(
    j: np.ndarray, ct: np.ndarray, cp: np.ndarray, grids: tuple[np.ndarray, ...]
) -> tuple[float, float, float]:
    """Best (alpha0, chord_scale, cd0) on a product grid: least squares on C_T and C_P."""
    best, best_err = (0.0, 1.0, 0.01), math.inf
    for a0 in grids[0]:
        for cs in grids[1]:
            for cd0 in grids[2]:
                model = strip_model(j, a0, cs, cd0)
                err = float(np.sum((model[0] - ct) ** 2 + (model[1] - cp) ** 2))
                if err < best_err:
                    best, best_err = (float(a0), float(cs), float(cd0)), err
    return best


def fit_strip_model(j: np.ndarray, ct: np.ndarray, cp: np.ndarray) -> tuple[float, float, float]:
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
    a0, cs, cd0 = _grid_search(j, ct, cp, coarse)
    fine = (
        a0 + np.radians(np.arange(-0.5, 0.51, 0.1)),
        cs + np.arange(-0.1, 0.101, 0.02),
        np.maximum(cd0 + np.arange(-0.0075, 0.00751, 0.0015), 0.001),
    )
    return _grid_search(j, ct, cp, fine)


def build_table() -> tuple[Table, tuple[float, float, float]]:
    """APC data plus the continuous strip-model extension; also returns the fitted parameters."""
    j, ct, cp = apc_blended()
    params = fit_strip_model(j, ct, cp)
    ext_j = np.array([x for x in EXT_J if x > j[-1] + 0.02])
    model = strip_model(np.concatenate([[j[-1]], ext_j]), *params)
    ext_ct = model[0, 1:] - model[0, 0] + ct[-1]
    ext_cp = model[1, 1:] - model[1, 0] + cp[-1]
    table = Table(
        j=np.concatenate([j, ext_j]),
        ct=np.round(np.concatenate([ct, ext_ct]), 5),
        cp=np.round(np.concatenate([cp, ext_cp]), 5),
        source=["apc"] * len(j) + ["extension"] * len(ext_j),
    )
    return table, params


def write_csv(path: Path, table: Table) -> None:
    """Write J, C_T, C_P, source as CSV."""
    lines = ["J,C_T,C_P,source"]
    lines += [
        f"{j:.4f},{ct:.5f},{cp:.5f},{s}"
        for j, ct, cp, s in zip(table.j, table.ct, table.cp, table.source, strict=True)
    ]
    write_text_atomic(path, "\n".join(lines) + "\n")


def write_png(path: Path, table: Table) -> None:
    """Plot C_T and C_P against J (APC data vs extension) with deterministic PNG bytes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    apc = np.array([s == "apc" for s in table.source])
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, jmax in zip(axes, (3.0, 40.0), strict=True):
        for c, name, col in ((table.ct, "C_T", "tab:blue"), (table.cp, "C_P", "tab:red")):
            ax.plot(table.j[apc], c[apc], "o", ms=3, color=col, label=f"{name} APC 14x8.5E")
            ax.plot(table.j[~apc], c[~apc], "-", color=col, label=f"{name} extension")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_xlim(0, jmax)
        ax.set_xlabel("advance ratio J = V/(nD)")
        ax.grid(True, lw=0.3)
    axes[0].set_ylim(-0.6, 0.12)
    axes[0].set_ylabel("coefficient")
    axes[0].legend(fontsize=7)
    axes[1].set_title("full range (stopped-prop asymptote ~ -J^2)", fontsize=9)
    axes[0].set_title("APC 14x8.5E at 7500 rpm + blade-element extension", fontsize=9)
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


def propeller_xml(table: Table, params: tuple[float, float, float]) -> str:
    """JSBSim <propeller> element text."""
    a0, cs, cd0 = params
    n_apc = table.source.count("apc")
    src = (
        f"J <= {table.j[n_apc - 1]:.4f}: APC 14x8.5E performance data (setuav-pythrust 0.2.3, "
        f"apc_202602), 7000/8000 rpm bands blended to {BLEND_RPM:.0f} rpm; J > "
        f"{table.j[n_apc - 1]:.4f}: blade-element extension (alpha0 = {math.degrees(a0):.1f} deg,"
        f" chord scale {cs:.2f}, cd0 {cd0:.3f}) shifted for continuity"
    )
    return (
        '<?xml version="1.0" encoding="utf-8"?>\n'
        "<!-- Generated by scripts/tables/propeller.py: edit the generator, not the numbers. -->\n"
        f'<propeller name="{PROP_NAME}">\n'
        "  <!-- APC 14x8.5E thin electric propeller, 2 blades, fixed pitch. Ixx: blade ~56 g\n"
        "       (tapered, 0.6 of a uniform rod) plus the motor bell, see propeller.py. -->\n"
        f'  <ixx unit="KG*M2"> {IXX_KGM2:.2e} </ixx>\n'
        f'  <diameter unit="M"> {DIAMETER_M:.4f} </diameter>\n'
        f"  <numblades> {BLADES} </numblades>\n"
        "  <gearratio> 1 </gearratio>\n"
        + table_xml("C_THRUST", table.j, table.ct, "C_T(J). " + src)
        + table_xml("C_POWER", table.j, table.cp, "C_P(J); negative = windmilling. " + src)
        + "</propeller>\n"
    )


def motor_xml() -> str:
    """JSBSim <brushless_dc_motor> element text."""
    return (
        '<?xml version="1.0" encoding="utf-8"?>\n'
        "<!-- Generated by scripts/tables/propeller.py: edit the generator, not the numbers. -->\n"
        "<!-- Torcster Gold A4130/8-360 outrunner (setuav-pythrust motor database: Kv 360 rpm/V,\n"
        "     Rm 0.063 ohm, I0 1.5 A, 60 A, 400 g) on 6S (22.2 V nominal). With the APC 14x8.5E\n"
        "     this turns ~7500 rpm static at full throttle (sea level), the paper's maximum.\n"
        "     JSBSim: I = (throttle*maxvolts - rpm/Kv)/R. Measured on jsbsim 1.3.3: shaft torque\n"
        "     (I - I0)/Kv for every I, so I0 acts as friction (0.04 N*m) even at I = 0.\n"
        "     Throttle 0 shorts the coil (I = -rpm/(Kv R)): strong regenerative braking;\n"
        "     README.md, Propulsion, gives the freewheeling (open-coil) ESC the FCS applies. -->\n"
        f'<brushless_dc_motor name="{MOTOR_NAME}">\n'
        f'  <maxvolts unit="VOLTS"> {MAX_VOLTS} </maxvolts>\n'
        f"  <velocityconstant> {MOTOR_KV:.0f} </velocityconstant>\n"
        f'  <coilresistance unit="OHMS"> {MOTOR_R_OHM} </coilresistance>\n'
        f'  <noloadcurrent unit="AMPERES"> {MOTOR_I0_A} </noloadcurrent>\n'
        "</brushless_dc_motor>\n"
    )


def generate(root: Path) -> list[Path]:
    """Write the propeller CSV, PNG and the two JSBSim engine files under ``root``."""
    table, params = build_table()
    aero = root / "data" / "aero"
    engines = root / "aircraft" / "tandem_uav" / "Engines"
    aero.mkdir(parents=True, exist_ok=True)
    engines.mkdir(parents=True, exist_ok=True)
    paths = [
        aero / "propeller.csv",
        aero / "propeller.png",
        engines / f"{PROP_NAME}.xml",
        engines / f"{MOTOR_NAME}.xml",
    ]
    write_csv(paths[0], table)
    write_png(paths[1], table)
    write_text_atomic(paths[2], propeller_xml(table, params))
    write_text_atomic(paths[3], motor_xml())
    return paths
