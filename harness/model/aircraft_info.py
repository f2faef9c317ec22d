"""`pullup-jsb aircraft info`: what the JSBSim model itself says about the aircraft.

Everything is measured on the loaded model (frozen-state evaluations, `JSBSimAircraft.
frozen_flight`, at a table speed, sea level, elevons without dead zone): mass properties,
reference geometry, the 1-g stall speed from the trimmed CL_max, the neutral point and static
margin (−dCm/dCL, least squares over α 0–6°, elevons 0), a level-flight trim table, and the
figure `aero.png` (CL, CD, Cm against α; control derivatives; damping derivatives read from the
model's aerodynamic tables).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from harness.common.errors import UserError, check_number
from harness.common.figures import save_figure
from harness.config.study import ReleaseConfig, SimulationConfig, field_range
from harness.model.aircraft_check import check_aircraft, model_folder, parse
from harness.model.jsbsim_adapter import (
    G0,
    InitialState,
    JSBSimAircraft,
    MassProperties,
    ReferenceGeometry,
    mass_properties,
    reference_geometry,
)
from harness.model.trim import TrimError, trim_level

SWEEP_SPEED_MPS = 25.0  # speed of the frozen-state evaluations (the coefficients' table speed)
COARSE_ALPHA_DEG = np.arange(-180.0, 180.1, 5.0)
FINE_ALPHA_DEG = np.arange(-20.0, 25.1, 1.0)
STALL_ALPHA_DEG = np.arange(0.0, 20.01, 0.25)
SM_ALPHA_DEG = (0.0, 6.0)  # the static margin's least-squares window
CONTROL_STEP_DEG = 2.0
TRIM_TOP_OVER_STALL = 2.0  # the default trim table ends at twice the stall speed
TRIM_ALTITUDE_M = (  # from the study's lowest ground to its highest release, m
    field_range(SimulationConfig, "ground_alt_m")[0],
    field_range(ReleaseConfig, "altitude_m")[1],
)
MAX_TRIM_ROWS = 1000  # a trim table longer than this is a mistyped step


class InfoError(UserError):
    """A request `aircraft info` cannot carry out as given."""


def trim_speeds(v_min: float, v_max: float, step: float) -> tuple[float, ...]:
    """The trim-table speeds v_min, v_min + step, ... up to v_max (m/s)."""
    _check_trim_range(v_min, v_max, step)
    count = math.floor((v_max - v_min) / step + 1e-9) + 1
    if count > MAX_TRIM_ROWS:
        raise InfoError(f"trim speeds {v_min:g} to {v_max:g} by {step:g} m/s make {count} rows, "
                        f"more than {MAX_TRIM_ROWS}")  # fmt: skip
    return tuple(v_min + i * step for i in range(count))


def _check_trim_range(v_min: float, v_max: float, step: float) -> None:
    finite = all(map(math.isfinite, (v_min, v_max, step)))
    if not (finite and 0.0 < v_min <= v_max and step > 0.0):
        raise InfoError(f"trim speeds need 0 < v_min <= v_max and step > 0, not {v_min:g}, "
                        f"{v_max:g}, {step:g}")  # fmt: skip


@dataclass(frozen=True)
class TrimSpeeds:
    """The trim table's speeds, m/s: v_min, v_min + step, ... up to v_max. A bound left None
    comes from the measured 1-g stall speed: the whole m/s at or below it, and the whole m/s at
    or above `TRIM_TOP_OVER_STALL` times it. The given numbers are checked at once."""

    v_min_mps: float | None = None
    v_max_mps: float | None = None
    step_mps: float = 1.0

    def __post_init__(self) -> None:
        # a bound left None stands in as the other one (or as 1 m/s): only given numbers count
        low, high = self.v_min_mps, self.v_max_mps
        low = low if low is not None else (high if high is not None else 1.0)
        _check_trim_range(low, high if high is not None else low, self.step_mps)

    def at_stall(self, stall_mps: float) -> tuple[float, ...]:
        """The speeds for an aircraft whose 1-g stall speed is `stall_mps`; InfoError naming
        the derived bound when it conflicts with the given one."""
        low = self.v_min_mps if self.v_min_mps is not None else math.floor(stall_mps)
        high = self.v_max_mps
        if high is None:
            high = math.ceil(TRIM_TOP_OVER_STALL * stall_mps)
        if low > high:  # one bound is derived: two given ones were checked when made
            stall_text = f"the stall speed {stall_mps:.2f} m/s"
            if self.v_max_mps is None:
                raise InfoError(f"trim speeds: v_min {low:g} m/s is above the default v_max, "
                                f"{high:g} m/s ({TRIM_TOP_OVER_STALL:g} × {stall_text}); give "
                                "v_max as well")  # fmt: skip
            raise InfoError(
                f"trim speeds: v_max {high:g} m/s is below the default v_min, "
                f"{low:g} m/s ({stall_text}, rounded down); give v_min as well"
            )
        return trim_speeds(low, high, self.step_mps)


@dataclass(frozen=True)
class TrimRow:
    """One row of the trim table; `alpha_deg` etc. are NaN where no trim exists."""

    tas_mps: float
    alpha_deg: float
    elevator_deg: float
    throttle: float
    note: str = ""


@dataclass(frozen=True)
class AircraftInfo:
    """The model's figures (SI, degrees); `sweep` holds the α sweep, `damping` the damping
    derivative tables (per unit of p b/2V, q c/2V, r b/2V)."""

    name: str
    mass: MassProperties
    geometry: ReferenceGeometry
    cl_max_trimmed: float
    alpha_stall_deg: float
    stall_speed_mps: float
    static_margin_mac: float
    neutral_point_x_m: float
    trim: tuple[TrimRow, ...]
    sweep: pd.DataFrame
    damping: pd.DataFrame


class _Tunnel:
    """Coefficients of the frozen model at one speed, sea level, wings level along the horizon."""

    def __init__(self, aircraft: JSBSimAircraft, geometry: ReferenceGeometry) -> None:
        self.aircraft, self.geometry = aircraft, geometry

    def coefficients(self, alpha_deg: float, elevator_deg: float = 0.0, aileron_deg: float = 0.0):
        """(CL, CD, Cm, Cl) at α (deg) with the given symmetric and differential elevon (deg)."""
        f = self.aircraft.frozen_flight(
            SWEEP_SPEED_MPS, alpha_deg, elevator_deg, 0.0, 0.0, aileron_deg=aileron_deg
        )
        g = self.geometry
        qs = f.qbar_pa * g.wing_area_m2
        return (f.lift_n / qs, f.drag_n / qs, f.pitch_moment_nm / (qs * g.chord_m),
                f.roll_moment_nm / (qs * g.span_m))  # fmt: skip

    def rho_kg_m3(self) -> float:
        f = self.aircraft.frozen_flight(SWEEP_SPEED_MPS, 0.0, 0.0, 0.0, 0.0)
        return 2.0 * f.qbar_pa / SWEEP_SPEED_MPS**2


def aero_sweep(tunnel: _Tunnel) -> pd.DataFrame:
    """CL, CD, Cm against α, and the control derivatives (per deg) by central differences."""
    rows, h = [], CONTROL_STEP_DEG
    for alpha in np.union1d(COARSE_ALPHA_DEG, FINE_ALPHA_DEG):
        cl, cd, cm, _ = tunnel.coefficients(alpha)
        up, down = tunnel.coefficients(alpha, h), tunnel.coefficients(alpha, -h)
        right, left = tunnel.coefficients(alpha, 0.0, h), tunnel.coefficients(alpha, 0.0, -h)
        rows.append({
            "alpha_deg": alpha, "CL": cl, "CD": cd, "Cm": cm,
            "CL_de_per_deg": (up[0] - down[0]) / (2 * h),
            "Cm_de_per_deg": (up[2] - down[2]) / (2 * h),
            "Cl_da_per_deg": (right[3] - left[3]) / (2 * h),
        })  # fmt: skip
    return pd.DataFrame(rows)


def trimmed_cl(tunnel: _Tunnel, alpha_deg: float, limit_deg: float) -> float:
    """CL at α with the elevator that zeroes Cm (secant on the elevator); NaN outside the
    elevon travel."""
    d0, d1 = 0.0, -5.0
    c0, c1 = tunnel.coefficients(alpha_deg, d0), tunnel.coefficients(alpha_deg, d1)
    for _ in range(4):
        if c1[2] == c0[2]:
            break
        d2 = d1 - c1[2] * (d1 - d0) / (c1[2] - c0[2])
        d0, c0 = d1, c1
        d1, c1 = min(limit_deg, max(-limit_deg, d2)), tunnel.coefficients(alpha_deg, d2)
    return c1[0] if abs(c1[2]) < 1e-4 and abs(d1) < limit_deg else math.nan


def stall(tunnel: _Tunnel, mass_kg: float, limit_deg: float) -> tuple[float, float, float]:
    """(trimmed CL_max, its α deg, the 1-g stall speed m/s at sea level); InfoError when no α
    of the sweep trims with lift (the model cannot fly level at any speed)."""
    cls = np.array([trimmed_cl(tunnel, a, limit_deg) for a in STALL_ALPHA_DEG])
    if not np.any(cls > 0.0):  # NaN: no trim inside the elevon travel
        raise InfoError(
            f"the model trims with positive lift at no α from {STALL_ALPHA_DEG[0]:g}° to "
            f"{STALL_ALPHA_DEG[-1]:g}° within the elevon travel ±{limit_deg:g}°, so it has no "
            "stall speed and cannot fly level"
        )
    i = int(np.nanargmax(cls))
    v = math.sqrt(2.0 * mass_kg * G0 / (tunnel.rho_kg_m3() * tunnel.geometry.wing_area_m2 * cls[i]))
    return float(cls[i]), float(STALL_ALPHA_DEG[i]), v


def static_margin(sweep: pd.DataFrame) -> float:
    """−dCm/dCL (fraction of the mean chord), least squares over the α window, elevons 0."""
    lo, hi = SM_ALPHA_DEG
    window = sweep[(sweep["alpha_deg"] >= lo) & (sweep["alpha_deg"] <= hi)]
    return float(-np.polyfit(window["CL"], window["Cm"], 1)[0])


def trim_table(aircraft: JSBSimAircraft, speeds: Sequence[float], altitude_m: float):
    """Level-flight trims; a speed without trim is a row with NaNs and the reason."""
    rows = []
    for v in speeds:
        try:
            t = trim_level(aircraft, v, altitude_m)
            rows.append(TrimRow(v, t.alpha_deg, t.elevator_deg, t.throttle))
        except TrimError:
            rows.append(TrimRow(v, math.nan, math.nan, math.nan, "no trim"))
    return tuple(rows)


def damping_tables(folder: Path) -> pd.DataFrame:
    """The rate-derivative tables (names ending _p, _q, _r) of the model's aerodynamics file
    against α, per unit of the normalised rate."""
    path = folder / "aerodynamics.xml"
    columns: dict[str, pd.Series] = {}
    for fn in parse(path).iter("function"):
        name = fn.get("name", "").rsplit("/", 1)[-1]
        table = fn.find(".//table")
        if name[-2:] not in ("_p", "_q", "_r") or table is None:
            continue
        if (table.findtext("independentVar") or "").strip() != "aero/alpha-deg":
            continue
        data = np.array([row.split() for row in table.findtext("tableData").split("\n")
                         if row.strip()], dtype=float)  # fmt: skip
        columns[name] = pd.Series(data[:, 1], index=data[:, 0])
    return pd.DataFrame(columns).rename_axis("alpha_deg").reset_index()


def aircraft_info(
    path: Path,
    dt_s: float,
    limit_deg: float,
    speeds: Sequence[float] | TrimSpeeds = TrimSpeeds(),
    altitude_m: float = 0.0,
) -> AircraftInfo:
    """Measure an aircraft folder's model (dt_s the JSBSim step, limit_deg the elevon travel),
    its trim table at `speeds` (m/s, or a range from its stall speed); a folder that `aircraft
    check` refuses is refused here too, with its first finding."""
    check_number(altitude_m, "trim altitude", TRIM_ALTITUDE_M, " m")
    folder, _ = model_folder(path)
    report = check_aircraft(folder)
    if not report.ok:
        first = str(report.findings[0]).splitlines()[0]
        raise InfoError(
            f"{folder} does not pass `pullup-jsb aircraft check` ({len(report.findings)} "
            f"finding(s), the first: {first})"
        )
    aircraft = JSBSimAircraft(folder, dt_s)
    aircraft.reset(InitialState(altitude_m=1000.0, phi_deg=0.0, theta_deg=0.0, psi_deg=0.0))
    mass, geometry = mass_properties(aircraft.fdm), reference_geometry(aircraft.fdm)
    tunnel = _Tunnel(aircraft, geometry)
    sweep = aero_sweep(tunnel)
    cl_max, alpha_stall, v_stall = stall(tunnel, mass.mass_kg, limit_deg)
    if isinstance(speeds, TrimSpeeds):
        speeds = speeds.at_stall(v_stall)
    sm = static_margin(sweep)
    return AircraftInfo(
        name=folder.name,
        mass=mass,
        geometry=geometry,
        cl_max_trimmed=cl_max,
        alpha_stall_deg=alpha_stall,
        stall_speed_mps=v_stall,
        static_margin_mac=sm,
        neutral_point_x_m=mass.cg_m[0] + sm * geometry.chord_m,
        trim=trim_table(aircraft, speeds, altitude_m),
        sweep=sweep,
        damping=damping_tables(folder),
    )


def aero_figure(info: AircraftInfo) -> plt.Figure:
    """CL, CD, Cm against α (full range and −20…25°), control and damping derivatives."""
    fig, axes = plt.subplots(2, 3, figsize=(15, 8.5))
    s = info.sweep
    fine = s[(s["alpha_deg"] >= -20) & (s["alpha_deg"] <= 25)]
    for ax, frame, title in ((axes[0, 0], s, "full range"), (axes[0, 1], fine, "−20° to 25°")):
        for col in ("CL", "CD", "Cm"):
            ax.plot(frame["alpha_deg"], frame[col], label=col)
        ax.set_title(f"static coefficients, {title}")
    axes[0, 2].plot(fine["CL"], fine["Cm"], ".-")
    axes[0, 2].set_xlabel("CL")
    axes[0, 2].set_ylabel("Cm")
    axes[0, 2].set_title(f"Cm–CL (static margin {100 * info.static_margin_mac:.1f} % MAC)")
    for col, label in (("CL_de_per_deg", "∂CL/∂δe"), ("Cm_de_per_deg", "∂Cm/∂δe"),
                       ("Cl_da_per_deg", "∂Cl/∂δa")):  # fmt: skip
        axes[1, 0].plot(fine["alpha_deg"], fine[col], label=label)
    axes[1, 0].set_title("control derivatives (per deg of elevon)")
    lateral = ("Cl_p", "Cn_p", "Cl_r", "Cn_r", "CY_p", "CY_r")
    damping = (
        (axes[1, 1], ("CL_q", "Cm_q"), "pitch damping: CL_q, Cm_q (per unit q·c/2V)"),
        (axes[1, 2], lateral, "lateral damping: roll and yaw rate (per unit p·b/2V, r·b/2V)"),
    )
    for ax, names, title in damping:
        for name in names:
            if name in info.damping:
                ax.plot(info.damping["alpha_deg"], info.damping[name], label=name)
        ax.set_title(title)
    for ax in axes.ravel():
        ax.grid(True, alpha=0.3)
        if ax is not axes[0, 2]:
            ax.legend(fontsize=8)
            ax.set_xlabel("α (deg)")
    fig.suptitle(
        f"{info.name}: aerodynamics as JSBSim flies it ({SWEEP_SPEED_MPS:g} m/s, sea level)"
    )
    fig.tight_layout()
    return fig


def write_aero_figure(info: AircraftInfo, out: Path) -> Path:
    """Write `out/aero.png`; return its path."""
    path = Path(out) / "aero.png"
    save_figure(aero_figure(info), path)
    return path
