"""Airframe aerodynamic tables and mass properties of the tandem-wing UAV, generated from geometry.

Method (see aircraft/tandem_uav/README.md):

* AeroSandbox ``AeroBuildup`` component models (NeuralFoil sections with AeroSandbox's own
  360-degree flat-plate blending) give full-range forces for the front wing, fuselage and fin at
  the free-stream alpha, and for the rear wing at ``alpha - eps(alpha)``. Both wings carry
  turbulators: NeuralFoil forced transition at 30 % chord (see ``tripped_airfoil``).
* The CG is placed so that the tables' static margin, -dCm/dCL least squares over alpha 0..6 deg
  at the table speed, is STATIC_MARGIN_TARGET (``neutral_point_m``).
* The front-wing downwash ``eps = kappa * CL_front(alpha) * fade(alpha)`` is calibrated with the
  vortex-lattice code AVL (``optvl``): ``kappa`` [rad per unit front-wing CL] follows from the rear
  wing's lift in the full configuration vs. the rear wing alone. ``fade`` takes eps smoothly to 0
  between |alpha| = 18 and 35 deg (separated front-wing wake, deep stall, reversed flow).
* AVL also gives the rate (damping) derivatives and a neutral-point / control cross-check.
* Forces are summed in the geometry frame, moved to the CG and expressed in JSBSim's wind axes
  (DRAG, SIDE, LIFT) and body axes (ROLL, PITCH, YAW) with JSBSim's Tw2b matrix.

Units: SI internally (m, kg, N, s, deg unless a name says rad). Structural frame: x aft from the
nose tip, y right, z up (equal to AeroSandbox's geometry axes).
"""

from __future__ import annotations

import json
import math
import re
import tempfile
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from harness.common.files import write_text_atomic

# ----------------------------------------------------------------------------------------------
# Assumed geometry (every dimension not given by the paper is an assumption; see README.md)
# ----------------------------------------------------------------------------------------------

RHO_SL = 1.225  # sea-level density [kg/m^3]
G0 = 9.80665  # gravity [m/s^2]
MASS_KG = 5.65  # total mass (paper) [kg]
TABLE_SPEED_M_S = 25.0  # airspeed at which the tables are evaluated (sets Reynolds number) [m/s]
TRIM_SPEED_M_S = 28.0  # calibration trim speed [m/s]
STATIC_MARGIN_TARGET = 0.10  # CG placed this fraction of c_ref ahead of the neutral point [-]
ELEVON_BREAKPOINTS_DEG = (-30.0, -20.0, -10.0, -5.0, 0.0, 5.0, 10.0, 20.0, 30.0)
BETA_STEP_DEG = 2.0  # central-difference step for the beta derivatives [deg]
BETA_CLAMP_RAD = 0.35  # beta used by the linear beta terms is clamped to +-this [rad]
EPS_FADE_DEG = (18.0, 35.0)  # downwash faded from full (first) to zero (second) in |alpha| [deg]
RATE_FADE_DEG = (15.0, 35.0)  # p and r damping faded from AVL value to POST_STALL_RATE_FACTOR
POST_STALL_RATE_FACTOR = 0.4  # fraction of the AVL p/r damping kept in deep stall [-]
WING_TRIP_XTR = 0.30  # wing turbulators: forced transition at 30 % chord, both surfaces [x/c]
SM_FIT_ALPHA_DEG = (0.0, 6.0)  # static margin = -dCm/dCL, least squares over these breakpoints


@dataclass(frozen=True)
class Geometry:
    """Assumed airframe dimensions [m, deg]; spans, fuselage length, fin height from the paper."""

    fuselage_length: float = 0.828
    fuselage_radius: float = 0.042
    front_span: float = 1.357
    front_chord: float = 0.070
    front_x_le: float = 0.200
    front_z: float = 0.035
    front_incidence_deg: float = 2.0
    front_dihedral_deg: float = 2.0
    rear_span: float = 0.990
    rear_chord: float = 0.057
    rear_x_le: float = 0.640
    rear_z: float = -0.020
    rear_incidence_deg: float = 1.5
    elevon_y_inner: float = 0.060
    elevon_hinge: float = 0.75  # hinge at 75 % chord: 25 %-chord elevons
    fin_height: float = 0.188
    fin_root_chord: float = 0.100
    fin_tip_chord: float = 0.060
    fin_x_le: float = 0.700
    fin_sweep_x: float = 0.040  # tip leading-edge set-back [m]
    wing_airfoil: str = "sd7037"
    fin_airfoil: str = "naca0009"

    @property
    def s_front(self) -> float:
        """Front-wing planform area [m^2]."""
        return self.front_span * self.front_chord

    @property
    def s_rear(self) -> float:
        """Rear-wing planform area [m^2]."""
        return self.rear_span * self.rear_chord

    @property
    def s_ref(self) -> float:
        """Reference area = front + rear planform [m^2]."""
        return self.s_front + self.s_rear

    @property
    def b_ref(self) -> float:
        """Reference span = front span [m]."""
        return self.front_span

    @property
    def c_ref(self) -> float:
        """Reference chord = area-weighted mean chord of both wings [m]."""
        return (self.s_front * self.front_chord + self.s_rear * self.rear_chord) / self.s_ref


GEOM = Geometry()


def alpha_breakpoints_deg() -> np.ndarray:
    """Alpha breakpoints [deg]: 1 deg in |alpha|<=20, 2 deg to 30, 5 deg to 60, 10 deg beyond."""
    pos = np.concatenate(
        [np.arange(0, 20, 1.0), np.arange(20, 30, 2.0), np.arange(30, 60, 5.0),
         np.arange(60, 181, 10.0)]
    )
    return np.unique(np.concatenate([-pos, pos]))


# ----------------------------------------------------------------------------------------------
# AeroSandbox component model
# ----------------------------------------------------------------------------------------------


def _asb():
    """Import AeroSandbox lazily (only the generator needs it)."""
    import aerosandbox as asb

    return asb


_TRIPPED_AIRFOIL_CLASS = None


def tripped_airfoil(name: str):
    """Wing section with turbulators: NeuralFoil forced transition at WING_TRIP_XTR, both sides.

    At the wings' Re ~ 1e5 free transition (n_crit 9) gives NeuralFoil's SD7037 a laminar
    separation bubble whose growth and collapse make the lift slope swing from ~0.18/deg near
    alpha = 0 to ~0.09/deg at 5 deg (and Cm_ac by 0.04); a trip ahead of the bubble is standard
    practice on small low-Re wings and leaves a near-linear ~0.11/deg attached range with the
    same CL_max (AeroBuildup passes no transition arguments, hence the subclass).
    """
    global _TRIPPED_AIRFOIL_CLASS
    asb = _asb()
    if _TRIPPED_AIRFOIL_CLASS is None:
        class TrippedAirfoil(asb.Airfoil):
            """asb.Airfoil whose NeuralFoil analysis defaults to forced transition."""

            def get_aero_from_neuralfoil(self, *args, **kwargs):
                kwargs.setdefault("xtr_upper", WING_TRIP_XTR)
                kwargs.setdefault("xtr_lower", WING_TRIP_XTR)
                return super().get_aero_from_neuralfoil(*args, **kwargs)

        _TRIPPED_AIRFOIL_CLASS = TrippedAirfoil
    return _TRIPPED_AIRFOIL_CLASS(name)


def _elevon_surfaces(sym_deg: float, anti_deg: float) -> list:
    """Rear-wing control surfaces: symmetric and antisymmetric parts [deg, +TED on the right]."""
    asb = _asb()
    return [
        asb.ControlSurface(name="elevon_sym", symmetric=True, hinge_point=GEOM.elevon_hinge,
                           deflection=sym_deg),
        asb.ControlSurface(name="elevon_anti", symmetric=False, hinge_point=GEOM.elevon_hinge,
                           deflection=anti_deg),
    ]


def build_front_wing():
    """Front wing (AeroSandbox Wing): straight, untapered, dihedral, incidence."""
    asb, g = _asb(), GEOM
    af = tripped_airfoil(g.wing_airfoil)
    half = g.front_span / 2
    dz = half * math.tan(math.radians(g.front_dihedral_deg))
    return asb.Wing(name="front", symmetric=True, xsecs=[
        asb.WingXSec(xyz_le=[g.front_x_le, 0, g.front_z], chord=g.front_chord,
                     twist=g.front_incidence_deg, airfoil=af),
        asb.WingXSec(xyz_le=[g.front_x_le, half, g.front_z + dz], chord=g.front_chord,
                     twist=g.front_incidence_deg, airfoil=af),
    ])


def build_rear_wing(sym_deg: float = 0.0, anti_deg: float = 0.0):
    """Rear wing with elevons from y = elevon_y_inner to the tip.

    Right elevon deflection = sym + anti, left = sym - anti [deg, positive trailing edge down].
    """
    asb, g = _asb(), GEOM
    af = tripped_airfoil(g.wing_airfoil)
    xs = [
        asb.WingXSec(xyz_le=[g.rear_x_le, y, g.rear_z], chord=g.rear_chord,
                     twist=g.rear_incidence_deg, airfoil=af)
        for y in (0.0, g.elevon_y_inner, g.rear_span / 2)
    ]
    xs[1].control_surfaces = _elevon_surfaces(sym_deg, anti_deg)
    xs[0].control_surfaces = _elevon_surfaces(0.0, 0.0)
    return asb.Wing(name="rear", symmetric=True, xsecs=xs)


def build_fin():
    """Vertical tail on top of the aft fuselage, height 0.188 m (paper)."""
    asb, g = _asb(), GEOM
    af = asb.Airfoil(g.fin_airfoil)
    z0 = g.fuselage_radius
    return asb.Wing(name="fin", symmetric=False, xsecs=[
        asb.WingXSec(xyz_le=[g.fin_x_le, 0, z0], chord=g.fin_root_chord, airfoil=af),
        asb.WingXSec(xyz_le=[g.fin_x_le + g.fin_sweep_x, 0, z0 + g.fin_height],
                     chord=g.fin_tip_chord, airfoil=af),
    ])


def fuselage_stations() -> list[tuple[float, float]]:
    """Fuselage (x [m], radius [m]) stations: ogive nose, cylinder, tapered tail cone."""
    g = GEOM
    r = g.fuselage_radius
    nose = [(0.0, 0.0), (0.02, 0.45 * r), (0.05, 0.72 * r), (0.10, 0.92 * r), (0.15, r)]
    tail = [(0.62, r), (0.72, 0.80 * r), (g.fuselage_length, 0.45 * r)]
    return nose + tail


def build_fuselage():
    """Fuselage body of revolution (AeroSandbox Fuselage)."""
    asb = _asb()
    return asb.Fuselage(name="fuselage", xsecs=[
        asb.FuselageXSec(xyz_c=[x, 0, 0], radius=r) for x, r in fuselage_stations()
    ])


def _airplane(rear=None):
    """AeroSandbox Airplane holding all components and the reference values."""
    asb, g = _asb(), GEOM
    return asb.Airplane(
        name="tandem_uav", xyz_ref=[0, 0, 0],
        wings=[build_front_wing(), rear if rear is not None else build_rear_wing(), build_fin()],
        fuselages=[build_fuselage()], s_ref=g.s_ref, c_ref=g.c_ref, b_ref=g.b_ref,
    )


def _op(alpha_deg: np.ndarray, beta_deg: float, speed: float):
    """Sea-level operating point, vectorised in alpha."""
    asb = _asb()
    return asb.OperatingPoint(atmosphere=asb.Atmosphere(altitude=0.0), velocity=speed,
                              alpha=np.asarray(alpha_deg, dtype=float), beta=beta_deg)


def _wing_forces(plane, wing, op) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Geometry-axes force [N] and moment about the nose [N m] of one wing, induced drag included.

    Induced drag L^2 / (q pi b_eff^2 e) acts along that wing's own local free stream.
    Returns (F_g (3, n), M_g (3, n), lift (n,) [N]).
    """
    asb = _asb()
    res = asb.AeroBuildup(plane, op, xyz_ref=[0, 0, 0]).wing_aerodynamics(
        wing, include_induced_drag=False)
    n = np.size(op.alpha)
    f = np.array([np.broadcast_to(c, (n,)) for c in res.F_g], dtype=float)
    m = np.array([np.broadcast_to(c, (n,)) for c in res.M_g], dtype=float)
    fw = op.convert_axes(*f, from_axes="geometry", to_axes="wind")
    lift, side = -np.asarray(fw[2]), np.asarray(fw[1])
    q = op.dynamic_pressure()
    d_ind = (lift**2 + side**2) / (q * np.pi * res.span_effective**2 * res.oswalds_efficiency)
    f += np.array(op.convert_axes(-d_ind, 0 * d_ind, 0 * d_ind, from_axes="wind",
                                  to_axes="geometry"), dtype=float)
    return f, m, lift


def _fuselage_forces(plane, op) -> tuple[np.ndarray, np.ndarray]:
    """Geometry-axes force [N] and moment about the nose [N m] of the fuselage."""
    asb = _asb()
    res = asb.AeroBuildup(plane, op, xyz_ref=[0, 0, 0]).fuselage_aerodynamics(
        plane.fuselages[0], include_induced_drag=False)
    n = np.size(op.alpha)
    f = np.array([np.broadcast_to(c, (n,)) for c in res.F_g], dtype=float)
    m = np.array([np.broadcast_to(c, (n,)) for c in res.M_g], dtype=float)
    return f, m


def smoothstep_fade(x: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """1 for x <= lo, 0 for x >= hi, cubic smoothstep in between [-]."""
    t = np.clip((np.asarray(x) - lo) / (hi - lo), 0.0, 1.0)
    return 1.0 - t * t * (3.0 - 2.0 * t)


def downwash_deg(alpha_deg: np.ndarray, cl_front: np.ndarray, kappa: float) -> np.ndarray:
    """Front-wing downwash at the rear wing [deg]: kappa * CL_front, faded out beyond stall."""
    fade = smoothstep_fade(np.abs(alpha_deg), *EPS_FADE_DEG)
    return np.degrees(kappa * cl_front) * fade


@dataclass
class Buildup:
    """Total geometry-axes force [N] and moment about the nose [N m], plus diagnostics."""

    force: np.ndarray
    moment: np.ndarray
    eps_deg: np.ndarray
    cl_front: np.ndarray
    cl_rear: np.ndarray
    qbar: float


def buildup(alpha_deg: np.ndarray, beta_deg: float, speed: float, kappa: float,
            sym_deg: float = 0.0, anti_deg: float = 0.0) -> Buildup:
    """Component buildup with the rear wing at alpha - eps(alpha) [deg]; forces at `speed` [m/s]."""
    alpha_deg = np.asarray(alpha_deg, dtype=float)
    rear = build_rear_wing(sym_deg, anti_deg)
    plane = _airplane(rear)
    op = _op(alpha_deg, beta_deg, speed)
    q = op.dynamic_pressure()
    f_f, m_f, l_f = _wing_forces(plane, plane.wings[0], op)
    cl_front = l_f / (q * GEOM.s_front)
    eps = downwash_deg(alpha_deg, cl_front, kappa)
    op_r = _op(alpha_deg - eps, beta_deg, speed)
    f_r, m_r, l_r = _wing_forces(plane, rear, op_r)
    f_v, m_v, _ = _wing_forces(plane, plane.wings[2], op)
    f_b, m_b = _fuselage_forces(plane, op)
    return Buildup(force=f_f + f_r + f_v + f_b, moment=m_f + m_r + m_v + m_b, eps_deg=eps,
                   cl_front=cl_front, cl_rear=l_r / (q * GEOM.s_rear), qbar=float(q))


def coefficients(bu: Buildup, alpha_deg: np.ndarray, beta_deg: float,
                 xyz_cg: tuple[float, float, float]) -> dict[str, np.ndarray]:
    """JSBSim coefficients: CD, CY, CL in wind axes (Tw2b), Cl, Cm, Cn body axes about the CG."""
    r = np.asarray(xyz_cg, dtype=float).reshape(3, 1)
    m_cg = bu.moment - np.cross(np.broadcast_to(r, bu.force.shape), bu.force, axis=0)
    fb = np.array([-bu.force[0], bu.force[1], -bu.force[2]])  # geometry -> body (x fwd, z down)
    mb = np.array([-m_cg[0], m_cg[1], -m_cg[2]])
    a, b = np.radians(alpha_deg), math.radians(beta_deg)
    ca, sa, cb, sb = np.cos(a), np.sin(a), math.cos(b), math.sin(b)
    # wind = Tb2w * body, Tb2w = Tw2b^T (JSBSim FGAuxiliary::UpdateWindMatrices)
    fw_x = ca * cb * fb[0] + sb * fb[1] + sa * cb * fb[2]
    fw_y = -ca * sb * fb[0] + cb * fb[1] - sa * sb * fb[2]
    fw_z = -sa * fb[0] + ca * fb[2]
    qs = bu.qbar * GEOM.s_ref
    return {
        "CD": -fw_x / qs, "CY": fw_y / qs, "CL": -fw_z / qs,
        "Cl": mb[0] / (qs * GEOM.b_ref), "Cm": mb[1] / (qs * GEOM.c_ref),
        "Cn": mb[2] / (qs * GEOM.b_ref),
    }


# ----------------------------------------------------------------------------------------------
# AVL (optvl) vortex-lattice model: downwash calibration, damping, neutral point cross-check
# ----------------------------------------------------------------------------------------------


def _avl_section(x: float, y: float, z: float, chord: float, inc: float,
                 control: str | None = None) -> str:
    """One AVL SECTION block [m, deg]; optional elevon CONTROL line (gain 1, +TED)."""
    out = f"SECTION\n{x:.6f} {y:.6f} {z:.6f} {chord:.6f} {inc:.6f}\n"
    if control:
        out += f"CONTROL\n{control} 1.0 {GEOM.elevon_hinge:.3f} 0 0 0 1.0\n"
    return out


def _avl_rear_half(side: str) -> str:
    """Rear-wing half as its own AVL surface (sections ordered -y to +y) with one elevon."""
    g = GEOM
    sgn = -1.0 if side == "L" else 1.0
    ys = [g.rear_span / 2, g.elevon_y_inner, 0.0]
    ctl = [f"elev_{side.lower()}", f"elev_{side.lower()}", None]
    if side == "R":
        ys, ctl = ys[::-1], [None, ctl[0], ctl[0]]
    body = "".join(_avl_section(g.rear_x_le, sgn * y, g.rear_z, g.rear_chord,
                                g.rear_incidence_deg, c) for y, c in zip(ys, ctl, strict=True))
    return f"SURFACE\nRear{side}\n8 1.0 14 1.0\n{body}"


def avl_geometry(x_ref: float, front: bool = True, rear: bool = True, fin: bool = True) -> str:
    """AVL input text: thin flat-plate lifting surfaces (camber is irrelevant for derivatives)."""
    g = GEOM
    half = g.front_span / 2
    dz = half * math.tan(math.radians(g.front_dihedral_deg))
    txt = (f"tandem_uav\n0.0\n0 0 0.0\n{g.s_ref:.6f} {g.c_ref:.6f} {g.b_ref:.6f}\n"
           f"{x_ref:.6f} 0.0 0.0\n0.0\n")
    if front:
        txt += ("SURFACE\nFront\n10 1.0 28 1.0\nYDUPLICATE\n0.0\n"
                + _avl_section(g.front_x_le, 0, g.front_z, g.front_chord, g.front_incidence_deg)
                + _avl_section(g.front_x_le, half, g.front_z + dz, g.front_chord,
                               g.front_incidence_deg))
    if rear:
        txt += _avl_rear_half("L") + _avl_rear_half("R")
    if fin:
        z0 = g.fuselage_radius
        txt += ("SURFACE\nFin\n8 1.0 10 1.0\n"
                + _avl_section(g.fin_x_le, 0, z0, g.fin_root_chord, 0.0)
                + _avl_section(g.fin_x_le + g.fin_sweep_x, 0, z0 + g.fin_height,
                               g.fin_tip_chord, 0.0))
    return txt


def _avl_solver(text: str):
    """An optvl solver loaded from AVL input text (via a temporary file)."""
    import optvl

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "tandem_uav.avl"
        path.write_text(text)
        return optvl.OVLSolver(geo_file=str(path))


def _avl_run(solver, alpha_deg: float) -> None:
    """Run one AVL case at alpha [deg], zero beta and rates."""
    solver.set_variable("alpha", float(alpha_deg))
    solver.execute_run()


def avl_downwash_kappa(x_ref: float) -> dict[str, float]:
    """Downwash per unit front-wing CL, kappa [rad], from rear-wing CL with vs. without front wing.

    eps(alpha) = alpha - alpha_alone, where the isolated rear wing at alpha_alone gives the same
    rear-wing lift as in the full configuration at alpha. kappa = least-squares eps / CL_front.
    """
    full = _avl_solver(avl_geometry(x_ref))
    alone = _avl_solver(avl_geometry(x_ref, front=False, fin=False))
    alphas = np.array([-2.0, 2.0, 6.0])
    cl_rear_alone, cl_rear_full, cl_front = [], [], []
    for a in alphas:
        _avl_run(alone, a)
        sf = alone.get_surface_forces()
        cl_rear_alone.append(sf["RearL"]["CL"] + sf["RearR"]["CL"])
        _avl_run(full, a)
        sf = full.get_surface_forces()
        cl_rear_full.append(sf["RearL"]["CL"] + sf["RearR"]["CL"])
        cl_front.append((sf["Front"]["CL"] + sf["Front (YDUP)"]["CL"]) * GEOM.s_ref / GEOM.s_front)
    slope, icpt = np.polyfit(alphas, cl_rear_alone, 1)
    alpha_alone = (np.array(cl_rear_full) - icpt) / slope
    eps = np.radians(alphas - alpha_alone)
    clf = np.array(cl_front)
    kappa = float(np.dot(eps, clf) / np.dot(clf, clf))
    return {"kappa_rad": kappa, "deps_dalpha": float(np.polyfit(alphas, np.degrees(eps), 1)[0])}


def avl_derivatives(x_ref: float, alpha_deg: float) -> dict[str, float]:
    """AVL stability-axis derivatives at alpha [deg] about x_ref [m]; controls per rad."""
    s = _avl_solver(avl_geometry(x_ref))
    _avl_run(s, alpha_deg)
    sd, cd = s.get_stab_derivs(), s.get_control_stab_derivs()
    deg = 180.0 / math.pi
    out = {
        "CL_q": sd["dCL/dq'"], "Cm_q": sd["dCm/dq'"], "CD_q": sd["dCD/dq'"],
        "CY_p": sd["dCY/dp'"], "Cl_p": sd["dCl'/dp'"], "Cn_p": sd["dCn'/dp'"],
        "CY_r": sd["dCY/dr'"], "Cl_r": sd["dCl'/dr'"], "Cn_r": sd["dCn'/dr'"],
        "CL_alpha": sd["dCL/dalpha"], "Cm_alpha": sd["dCm/dalpha"],
        "CY_beta": sd["dCY/dbeta"], "Cl_beta": sd["dCl'/dbeta"], "Cn_beta": sd["dCn'/dbeta"],
        "x_np_m": sd["neutral point"],
    }
    for side in ("l", "r"):
        for c in ("CL", "CD", "Cm"):
            out[f"{c}_de{side}"] = cd[f"d{c}/delev_{side}"] * deg
        for c in ("Cl", "Cn"):
            out[f"{c}_de{side}"] = cd[f"d{c}'/delev_{side}"] * deg
        out[f"CY_de{side}"] = cd[f"dCY/delev_{side}"] * deg
    return {k: float(v) for k, v in out.items()}


# ----------------------------------------------------------------------------------------------
# Calibration: neutral point, CG, trim, stall
# ----------------------------------------------------------------------------------------------


def sm_fit_mask(alpha_deg: np.ndarray) -> np.ndarray:
    """Breakpoints inside the static-margin fit range SM_FIT_ALPHA_DEG (inclusive) [-]."""
    a = np.asarray(alpha_deg)
    return (a >= SM_FIT_ALPHA_DEG[0] - 1e-9) & (a <= SM_FIT_ALPHA_DEG[1] + 1e-9)


def static_margin(alpha_deg: np.ndarray, cl: np.ndarray, cm: np.ndarray) -> float:
    """Static margin [-] = -dCm/dCL, least-squares slope over the SM_FIT_ALPHA_DEG breakpoints.

    Cm about the CG, elevons 0, beta 0 (the committed static table); this is the arm
    (x_np - x_cg) / c_ref JSBSim flies, as -dM/dL in a frozen-state run at fixed elevon.
    """
    m = sm_fit_mask(alpha_deg)
    return float(-np.polyfit(np.asarray(cl)[m], np.asarray(cm)[m], 1)[0])


def neutral_point_m(kappa: float, speed: float, z_ref: float,
                    margin: float = 0.0) -> float:
    """x [m] of the moment reference (at height z_ref) whose static margin is `margin` [-].

    margin = 0 gives the stick-fixed neutral point. Cm about (x, 0, z_ref) is affine in x (the
    transfer adds x/c * normal-force coefficient), so is its least-squares slope dCm/dCL over the
    SM_FIT_ALPHA_DEG breakpoints; solve slope(x) = -margin exactly. Same speed (Reynolds number)
    and same alpha points as the committed tables.
    """
    a = alpha_breakpoints_deg()
    a = a[sm_fit_mask(a)]
    bu = buildup(a, 0.0, speed, kappa)
    c0 = coefficients(bu, a, 0.0, (0.0, 0.0, z_ref))
    c1 = coefficients(bu, a, 0.0, (1.0, 0.0, z_ref))
    s0 = -static_margin(a, c0["CL"], c0["Cm"])
    s1 = -static_margin(a, c1["CL"], c1["Cm"])
    return float((-margin - s0) / (s1 - s0))


def _sym_grid(alpha: np.ndarray, speed: float, kappa: float, cg: tuple[float, float, float],
              delta_deg: float) -> tuple[dict, dict]:
    """Coefficients at zero and at `delta_deg` symmetric elevon (both TED) over alpha [deg]."""
    c0 = coefficients(buildup(alpha, 0.0, speed, kappa), alpha, 0.0, cg)
    c1 = coefficients(buildup(alpha, 0.0, speed, kappa, sym_deg=delta_deg), alpha, 0.0, cg)
    return c0, c1


def _trim_residual(x: np.ndarray, speed: float, kappa: float, cg: tuple[float, float, float],
                   cl_req: float) -> np.ndarray:
    """Residual (CL - CL_req, Cm) at x = (alpha [deg], symmetric elevon [deg]).

    `speed` [m/s] only sets the Reynolds number of the coefficients (pass TABLE_SPEED_M_S to
    reproduce the JSBSim tables).
    """
    a = np.array([x[0]])
    c = coefficients(buildup(a, 0.0, speed, kappa, sym_deg=float(x[1])), a, 0.0, cg)
    return np.array([c["CL"][0] - cl_req, c["Cm"][0]])


def trim_level(speed: float, kappa: float, cg: tuple[float, float, float],
               re_speed: float = TABLE_SPEED_M_S) -> dict[str, float]:
    """Level 1-g trim with thrust along body x (T = D): alpha [deg], elevon [deg], drag [N].

    Dynamic pressure at `speed`, coefficients at the Reynolds number of `re_speed` [m/s] (default
    the table speed: the coefficients JSBSim flies). Newton iteration with a forward-difference
    Jacobian on the full buildup.
    """
    q = 0.5 * RHO_SL * speed**2
    cl_req = MASS_KG * G0 / (q * GEOM.s_ref)
    x = np.array([2.0, 0.0])
    for _ in range(8):
        r0 = _trim_residual(x, re_speed, kappa, cg, cl_req)
        jac = np.empty((2, 2))
        for j, h in enumerate((0.1, 0.2)):
            dx = x.copy()
            dx[j] += h
            jac[:, j] = (_trim_residual(dx, re_speed, kappa, cg, cl_req) - r0) / h
        x = x - np.linalg.solve(jac, r0)
        if np.max(np.abs(r0)) < 1e-7:
            break
    a = np.array([x[0]])
    chk = coefficients(buildup(a, 0.0, re_speed, kappa, sym_deg=float(x[1])), a, 0.0, cg)
    return {"speed_m_s": speed, "CL": float(chk["CL"][0]), "CL_required": cl_req,
            "alpha_deg": float(x[0]), "elevon_deg": float(x[1]),
            "Cm_residual": float(chk["Cm"][0]), "CD": float(chk["CD"][0]),
            "drag_N": float(chk["CD"][0] * q * GEOM.s_ref)}


def trimmed_cl_max(speed: float, kappa: float, cg: tuple[float, float, float]) -> dict[str, float]:
    """Maximum trimmed (Cm = 0) lift coefficient at `speed` [m/s] and its alpha/elevon [deg]."""
    alpha = np.arange(4.0, 22.0001, 0.25)
    c0, c1 = _sym_grid(alpha, speed, kappa, cg, -10.0)
    dcm, dcl = (c1["Cm"] - c0["Cm"]) / -10.0, (c1["CL"] - c0["CL"]) / -10.0
    d_trim = np.clip(-c0["Cm"] / dcm, -30.0, 30.0)
    cl = c0["CL"] + dcl * d_trim
    i = int(np.argmax(cl))
    return {"CL_max_trimmed": float(cl[i]), "alpha_deg": float(alpha[i]),
            "elevon_deg": float(d_trim[i]), "CL_max_untrimmed": float(np.max(c0["CL"]))}


def stall_speed(kappa: float, cg: tuple[float, float, float]) -> dict[str, float]:
    """1-g sea-level stall speed [m/s] from the trimmed CL_max of the tables (table-speed Re)."""
    st = trimmed_cl_max(TABLE_SPEED_M_S, kappa, cg)
    v = math.sqrt(2 * MASS_KG * G0 / (RHO_SL * GEOM.s_ref * st["CL_max_trimmed"]))
    return {"stall_speed_m_s": v, **st}


# ----------------------------------------------------------------------------------------------
# Mass buildup (component point masses and their own inertia about their centroids)
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Component:
    """A mass item: mass [kg], centroid [m] (structural frame), own inertia [kg m^2]."""

    name: str
    mass: float
    x: float
    z: float
    ixx: float = 0.0
    iyy: float = 0.0
    izz: float = 0.0


def _plate(name: str, mass: float, x: float, z: float, span: float, chord: float) -> Component:
    """Thin wing plate (span along y, chord along x)."""
    return Component(name, mass, x, z, mass * span**2 / 12, mass * chord**2 / 12,
                     mass * (span**2 + chord**2) / 12)


def mass_components(x_cg_target: float) -> list[Component]:
    """Assumed component masses [kg]; the battery x is solved so the CG lands on x_cg_target."""
    g = GEOM
    r, length = g.fuselage_radius, g.fuselage_length
    fixed = [
        Component("fuselage_shell", 0.75, length / 2, 0.0, 0.75 * r**2,
                  0.75 * (r**2 / 2 + length**2 / 12), 0.75 * (r**2 / 2 + length**2 / 12)),
        _plate("front_wing", 0.70, g.front_x_le + 0.42 * g.front_chord, g.front_z,
               g.front_span, g.front_chord),
        _plate("rear_wing_with_servos", 0.45, g.rear_x_le + 0.45 * g.rear_chord, g.rear_z,
               g.rear_span, g.rear_chord),
        Component("fin", 0.06, g.fin_x_le + 0.06, r + 0.08, 0.06 * g.fin_height**2 / 12,
                  0.06 * g.fin_height**2 / 12, 0.0),
        Component("motor_and_esc", 0.40, 0.79, 0.0),
        Component("propeller_14x8_and_spinner", 0.06, 0.845, 0.0, 0.06 * 0.36**2 / 12,
                  0.06 * 0.36**2 / 24, 0.06 * 0.36**2 / 24),
        Component("avionics_gps_receiver", 0.35, 0.10, 0.0),
        Component("wiring_misc", 0.20, 0.45, 0.0),
    ]
    battery_mass, payload_x = 1.50, 0.30
    payload = MASS_KG - battery_mass - sum(c.mass for c in fixed)
    moment = sum(c.mass * c.x for c in fixed) + payload * payload_x
    x_batt = (MASS_KG * x_cg_target - moment) / battery_mass
    box = (0.15, 0.05, 0.05)  # battery length, width, height [m]
    bat = Component("battery_6s", battery_mass, x_batt, 0.0,
                    battery_mass * (box[1] ** 2 + box[2] ** 2) / 12,
                    battery_mass * (box[0] ** 2 + box[2] ** 2) / 12,
                    battery_mass * (box[0] ** 2 + box[1] ** 2) / 12)
    return [*fixed, Component("payload", payload, payload_x, 0.0), bat]


def inertia(components: list[Component]) -> dict[str, float]:
    """Mass [kg], CG [m] and Ixx, Iyy, Izz [kg m^2] about the CG (parallel-axis theorem)."""
    m = sum(c.mass for c in components)
    x = sum(c.mass * c.x for c in components) / m
    z = sum(c.mass * c.z for c in components) / m
    ixx = sum(c.ixx + c.mass * (c.z - z) ** 2 for c in components)
    iyy = sum(c.iyy + c.mass * ((c.x - x) ** 2 + (c.z - z) ** 2) for c in components)
    izz = sum(c.izz + c.mass * (c.x - x) ** 2 for c in components)
    return {"mass_kg": m, "x_cg_m": x, "z_cg_m": z, "ixx": ixx, "iyy": iyy, "izz": izz}


def point_mass_offsets(mass: float, ixx: float, iyy: float, izz: float) -> tuple[float, ...]:
    """Half-spacings (a, b, c) [m] of six equal point masses reproducing Ixx, Iyy, Izz.

    Six masses m/6 at (+-a, 0, 0), (0, +-b, 0), (0, 0, +-c) about the CG give
    Ixx = m(b^2+c^2)/3, Iyy = m(a^2+c^2)/3, Izz = m(a^2+b^2)/3, hence a^2 = 3/(2m)(Iyy+Izz-Ixx).
    """
    k = 3.0 / (2.0 * mass)
    return (math.sqrt(k * (iyy + izz - ixx)), math.sqrt(k * (ixx + izz - iyy)),
            math.sqrt(k * (ixx + iyy - izz)))


# ----------------------------------------------------------------------------------------------
# Tables
# ----------------------------------------------------------------------------------------------

AXES6 = ("CD", "CY", "CL", "Cl", "Cm", "Cn")
DAMPING_KEYS = ("CD_q", "CL_q", "Cm_q", "CY_p", "Cl_p", "Cn_p", "CY_r", "Cl_r", "Cn_r")


@dataclass
class Tables:
    """All coefficient tables over the alpha breakpoints [deg] (numpy arrays)."""

    alpha: np.ndarray
    static: dict[str, np.ndarray]
    beta: dict[str, np.ndarray]
    elevon_left: dict[float, dict[str, np.ndarray]]
    damping: dict[str, np.ndarray]


def static_table(alpha: np.ndarray, kappa: float, cg: tuple) -> dict[str, np.ndarray]:
    """Clean-configuration coefficients (beta = 0, elevons 0) plus downwash diagnostics."""
    bu = buildup(alpha, 0.0, TABLE_SPEED_M_S, kappa)
    out = coefficients(bu, alpha, 0.0, cg)
    out.update(eps_deg=bu.eps_deg, CL_front=bu.cl_front, CL_rear=bu.cl_rear)
    return out


def beta_table(alpha: np.ndarray, kappa: float, cg: tuple) -> dict[str, np.ndarray]:
    """Sideslip derivatives CY_beta, Cl_beta, Cn_beta [1/rad] by central difference in beta."""
    h = BETA_STEP_DEG
    cp = coefficients(buildup(alpha, h, TABLE_SPEED_M_S, kappa), alpha, h, cg)
    cm = coefficients(buildup(alpha, -h, TABLE_SPEED_M_S, kappa), alpha, -h, cg)
    return {f"{k}_beta": (cp[k] - cm[k]) / (2 * math.radians(h)) for k in ("CY", "Cl", "Cn")}


def elevon_left_tables(alpha: np.ndarray, kappa: float, cg: tuple,
                       base: dict[str, np.ndarray]) -> dict[float, dict[str, np.ndarray]]:
    """Increments of the six coefficients due to the LEFT elevon alone at each breakpoint [deg].

    CL, CD, Cm: half the increment of a symmetric (both-elevon) deflection (exact in the
    section-wise buildup). CY, Cl, Cn: a left-only deflection built as symmetric d/2 plus
    antisymmetric -d/2 parts (right elevon sees d/2 - d/2 = 0).
    """
    out = {}
    for d in ELEVON_BREAKPOINTS_DEG:
        if d == 0.0:
            out[d] = {k: np.zeros_like(alpha) for k in AXES6}
            continue
        sym = coefficients(buildup(alpha, 0.0, TABLE_SPEED_M_S, kappa, sym_deg=d), alpha, 0.0, cg)
        one = coefficients(buildup(alpha, 0.0, TABLE_SPEED_M_S, kappa, sym_deg=d / 2,
                                   anti_deg=-d / 2), alpha, 0.0, cg)
        inc = {k: 0.5 * (sym[k] - base[k]) for k in ("CD", "CL", "Cm")}
        inc.update({k: one[k] - base[k] for k in ("CY", "Cl", "Cn")})
        out[d] = inc
    return out


def damping_table(alpha: np.ndarray, avl: dict[str, float]) -> dict[str, np.ndarray]:
    """Rate derivatives per unit qc/2V, pb/2V, rb/2V from AVL, faded beyond stall for p and r.

    q terms (CL_q, Cm_q) keep the AVL value at all alpha (the rotating wings keep producing
    normal force); CD_q and the p, r terms fade to POST_STALL_RATE_FACTOR of it.
    """
    fade = smoothstep_fade(np.abs(alpha), *RATE_FADE_DEG)
    lateral = POST_STALL_RATE_FACTOR + (1 - POST_STALL_RATE_FACTOR) * fade
    out = {}
    for k in DAMPING_KEYS:
        scale = np.ones_like(alpha) if k in ("CL_q", "Cm_q") else lateral
        out[k] = avl[k] * scale
    return out


def make_tables(kappa: float, cg: tuple, avl: dict[str, float]) -> Tables:
    """Evaluate every table family on the alpha breakpoints."""
    alpha = alpha_breakpoints_deg()
    base = static_table(alpha, kappa, cg)
    return Tables(alpha=alpha, static=base, beta=beta_table(alpha, kappa, cg),
                  elevon_left=elevon_left_tables(alpha, kappa, cg, base),
                  damping=damping_table(alpha, avl))


# ----------------------------------------------------------------------------------------------
# Writers (fixed float formatting => byte-identical output)
# ----------------------------------------------------------------------------------------------


def fmt(v: float) -> str:
    """Fixed float format for every generated number (9 significant digits, no -0)."""
    s = f"{float(v):.9g}"
    return "0" if s in ("-0", "0") else s


def _write(path: Path, text: str) -> Path:
    """Write text atomically (LF line endings), creating parent directories."""
    write_text_atomic(path, text)
    return path


def _csv(path: Path, header: list[str], rows: list[list[float]]) -> Path:
    """Tidy CSV: one header line of unit-suffixed names, one row per record."""
    lines = [",".join(header)] + [",".join(fmt(v) for v in r) for r in rows]
    return _write(path, "\n".join(lines) + "\n")


RIGHT_SIGN = {"CD": 1.0, "CY": -1.0, "CL": 1.0, "Cl": -1.0, "Cm": 1.0, "Cn": -1.0}


def elevon_right(tab: Tables) -> dict[float, dict[str, np.ndarray]]:
    """Right-elevon increments: mirror image of the left (lateral coefficients change sign)."""
    return {d: {k: RIGHT_SIGN[k] * v for k, v in inc.items()} for d, inc in tab.elevon_left.items()}


def write_csvs(root: Path, tab: Tables) -> list[Path]:
    """data/aero/*.csv: static, beta, elevon_left, elevon_right, damping."""
    d = root / "data" / "aero"
    a = tab.alpha
    st = ["CD", "CY", "CL", "Cl", "Cm", "Cn", "eps_deg", "CL_front", "CL_rear"]
    out = [_csv(d / "static.csv", ["alpha_deg", *[f"{k}_1" if k != "eps_deg" else k for k in st]],
                [[a[i], *[tab.static[k][i] for k in st]] for i in range(a.size)])]
    bk = ["CY_beta", "Cl_beta", "Cn_beta"]
    out.append(_csv(d / "beta.csv", ["alpha_deg", *[f"{k}_per_rad" for k in bk]],
                    [[a[i], *[tab.beta[k][i] for k in bk]] for i in range(a.size)]))
    for side, inc in (("left", tab.elevon_left), ("right", elevon_right(tab))):
        rows = [[a[i], dd, *[inc[dd][k][i] for k in AXES6]]
                for dd in ELEVON_BREAKPOINTS_DEG for i in range(a.size)]
        out.append(_csv(d / f"elevon_{side}.csv",
                        ["alpha_deg", "delta_deg", *[f"d{k}_1" for k in AXES6]], rows))
    out.append(_csv(d / "damping.csv", ["alpha_deg", *[f"{k}_per_hat" for k in DAMPING_KEYS]],
                    [[a[i], *[tab.damping[k][i] for k in DAMPING_KEYS]] for i in range(a.size)]))
    return out


# ----------------------------------------------------------------------------------------------
# JSBSim XML
# ----------------------------------------------------------------------------------------------

AXIS_OF = {"CD": "DRAG", "CY": "SIDE", "CL": "LIFT", "Cl": "ROLL", "Cm": "PITCH", "Cn": "YAW"}
LENGTH_OF = {"CD": None, "CY": None, "CL": None, "Cl": "metrics/bw-ft",
             "Cm": "metrics/cbarw-ft", "Cn": "metrics/bw-ft"}
RATE_OF = {"p": ("aero/bi2vel", "velocities/p-aero-rad_sec"),
           "q": ("aero/ci2vel", "velocities/q-aero-rad_sec"),
           "r": ("aero/bi2vel", "velocities/r-aero-rad_sec")}
ELEVON_PROP = {"left": "fcs/elevon-left-pos-rad", "right": "fcs/elevon-right-pos-rad"}
IND = "          "


def _table_1d(alpha: np.ndarray, values: np.ndarray) -> str:
    """A JSBSim 1-D table in aero/alpha-deg."""
    rows = "\n".join(f"{IND}  {fmt(a):>6} {fmt(v)}" for a, v in zip(alpha, values, strict=True))
    return (f"{IND}<table>\n{IND}  <independentVar lookup=\"row\">aero/alpha-deg</independentVar>\n"
            f"{IND}  <tableData>\n{rows}\n{IND}  </tableData>\n{IND}</table>\n")


def _table_2d(alpha: np.ndarray, inc: dict[float, dict[str, np.ndarray]], key: str,
              col_prop: str) -> str:
    """A JSBSim 2-D table: rows aero/alpha-deg, columns elevon deflection [rad]."""
    cols = ELEVON_BREAKPOINTS_DEG
    head = f"{IND}  {'':>6} " + " ".join(fmt(math.radians(d)) for d in cols)
    rows = "\n".join(f"{IND}  {fmt(a):>6} " + " ".join(fmt(inc[d][key][i]) for d in cols)
                     for i, a in enumerate(alpha))
    return (f"{IND}<table>\n{IND}  <independentVar lookup=\"row\">aero/alpha-deg</independentVar>\n"
            f"{IND}  <independentVar lookup=\"column\">{col_prop}</independentVar>\n"
            f"{IND}  <tableData>\n{head}\n{rows}\n{IND}  </tableData>\n{IND}</table>\n")


# Products shared by the coefficient terms, evaluated once a step before the axes (JSBSim runs
# the <function> elements of <aerodynamics> first and caches them). Each is the leading part of
# the product the terms used to spell out, in the same order, so every term is bit-identical.
SCALE_OF = {None: ("pullup/aero/qS-lbs", "qbar S k_aero [lbf per unit coefficient]"),
            "metrics/bw-ft": ("pullup/aero/qSb-lbsft", "qbar S b k_aero [lbf ft]"),
            "metrics/cbarw-ft": ("pullup/aero/qSc-lbsft", "qbar S c k_aero [lbf ft]")}
BETA_CLAMPED = "pullup/aero/beta-clamped-rad"
BETA_CLAMP_XML = (f"    <max>\n      <value>{-BETA_CLAMP_RAD}</value>\n      <min>\n"
                  f"        <value>{BETA_CLAMP_RAD}</value>\n"
                  "        <property>aero/beta-rad</property>\n      </min>\n    </max>\n")


def _scale_name(key: str) -> str:
    """The shared product the terms of coefficient `key` are multiplied by."""
    return SCALE_OF[LENGTH_OF[key]][0]


def _product_xml(name: str, desc: str, props: list[str]) -> str:
    """One pre-function: the product of `props`."""
    lines = "".join(f"      <property>{p}</property>\n" for p in props)
    return (f"  <function name=\"{name}\">\n    <description>{desc}</description>\n"
            f"    <product>\n{lines}    </product>\n  </function>\n")


def _shared_products() -> str:
    """The pre-functions: qbar S [length] k_aero per axis family and the clamped beta. (The
    rate terms' c/2V and b/2V are computed by JSBSim's aerodynamics after its pre-functions, so
    they stay in the terms.)"""
    out = []
    for length, (name, desc) in SCALE_OF.items():
        props = ["aero/qbar-psf", "metrics/Sw-sqft", *([length] if length else []),
                 "pullup/scale/aero"]
        out.append(_product_xml(name, desc, props))
    out.append(f"  <function name=\"{BETA_CLAMPED}\">\n    <description>beta clamped to "
               f"+-{BETA_CLAMP_RAD} rad</description>\n{BETA_CLAMP_XML}  </function>\n")
    return "".join(out)


def _function(
    name: str, desc: str, scale: str, body: str, factor: str = "", rate: tuple[str, ...] = ()
) -> str:
    """One coefficient function: its shared product `scale` [x rate factors] x table
    [x factor]."""
    lines = "".join(f"{IND}<property>{p}</property>\n" for p in (scale, *rate))
    tail = f"{IND}<property>{factor}</property>\n" if factor else ""
    return (f"    <function name=\"aero/coefficient/{name}\">\n"
            f"      <description>{desc}</description>\n      <product>\n{lines}{body}{tail}"
            f"      </product>\n    </function>\n")


def _axis_functions(key: str, tab: Tables) -> str:
    """All functions summed on the axis of coefficient `key`."""
    a, out, scale = tab.alpha, [], _scale_name(key)
    src = ("AeroSandbox AeroBuildup 4.2.10 (NeuralFoil 0.3.3, wings tripped at "
           f"{WING_TRIP_XTR:g} chord), rear wing at alpha-eps")
    out.append(_function(f"{key}_alpha", f"{key}(alpha), beta=0, elevons 0. Source: {src}, "
                         f"V={TABLE_SPEED_M_S:g} m/s sea level.", scale,
                         _table_1d(a, tab.static[key])))
    if key in ("CY", "Cl", "Cn"):
        out.append(_function(f"{key}_beta", f"d{key}/dbeta [1/rad] x beta clamped to "
                             f"+-{BETA_CLAMP_RAD} rad. Source: {src}, central difference "
                             f"beta=+-{BETA_STEP_DEG:g} deg.", scale,
                             _table_1d(a, tab.beta[f"{key}_beta"]), BETA_CLAMPED))
    for side, inc in (("left", tab.elevon_left), ("right", elevon_right(tab))):
        out.append(_function(f"{key}_elevon_{side}", f"{key} increment, {side} elevon alone "
                             f"(+TED) [rad]. Source: {src}, deflections "
                             f"{ELEVON_BREAKPOINTS_DEG[0]:g}..{ELEVON_BREAKPOINTS_DEG[-1]:g} deg.",
                             scale, _table_2d(a, inc, key, ELEVON_PROP[side])))
    for dk in DAMPING_KEYS:
        if dk.split("_")[0] == key:
            rate = dk.split("_")[1]
            out.append(_function(f"{dk}", f"{key} per unit {rate}-hat ({rate}*len/2V). Source: "
                                 "AVL (optvl 2.5.0) vortex lattice, stability axes at alpha=2 deg,"
                                 " faded post-stall as documented.", scale,
                                 _table_1d(a, tab.damping[dk]), rate=RATE_OF[rate]))
    return "".join(out)


def aerodynamics_xml(tab: Tables) -> str:
    """The complete aerodynamics.xml text."""
    head = ('<?xml version="1.0" encoding="utf-8"?>\n<!--\n  GENERATED by '
            'scripts/generate_tables.py (scripts/tables/airframe.py): do not edit by hand.\n'
            '  Coefficients per JSBSim convention, moments about AERORP = CG. Every\n'
            '  coefficient is multiplied by pullup/scale/aero (perturbation factor, default 1)\n'
            '  through the shared products pullup/aero/*, computed once a step before the axes.\n'
            '  Elevon sign: positive = trailing edge down (fcs/elevon-*-pos-rad).\n-->\n'
            "<aerodynamics>\n")
    body = "".join(f'  <axis name="{AXIS_OF[k]}">\n{_axis_functions(k, tab)}  </axis>\n'
                   for k in AXES6)
    return head + _shared_products() + body + "</aerodynamics>\n"


def _loc(name: str | None, x: float, y: float, z: float) -> str:
    """A <location> element in metres."""
    attr = f' name="{name}"' if name else ""
    return (f'<location{attr} unit="M"> <x> {fmt(x)} </x> <y> {fmt(y)} </y> '
            f"<z> {fmt(z)} </z> </location>")


def metrics_xml(cg: tuple[float, float, float]) -> str:
    """The generated <metrics> block (AERORP = CG)."""
    g = GEOM
    return (f"  <metrics>\n    <wingarea unit=\"M2\"> {fmt(g.s_ref)} </wingarea>\n"
            f"    <wingspan unit=\"M\"> {fmt(g.b_ref)} </wingspan>\n"
            f"    <chord unit=\"M\"> {fmt(g.c_ref)} </chord>\n"
            f"    {_loc('AERORP', *cg)}\n    {_loc('EYEPOINT', 0.10, 0, 0)}\n"
            f"    {_loc('VRP', 0, 0, 0)}\n  </metrics>\n")


def mass_balance_xml(mp: dict[str, float]) -> str:
    """The generated <mass_balance>: six equal point masses about the CG carry all mass."""
    m, x, z = mp["mass_kg"], mp["x_cg_m"], mp["z_cg_m"]
    a, b, c = point_mass_offsets(m, mp["ixx"], mp["iyy"], mp["izz"])
    pts = [("inertia-fwd", x - a, 0, z), ("inertia-aft", x + a, 0, z),
           ("inertia-left", x, -b, z), ("inertia-right", x, b, z),
           ("inertia-down", x, 0, z - c), ("inertia-up", x, 0, z + c)]
    body = "".join(f'    <pointmass name="{n}"> <weight unit="KG"> {fmt(m / 6)} </weight>\n'
                   f"      {_loc(None, px, py, pz)} </pointmass>\n" for n, px, py, pz in pts)
    return ("  <mass_balance>\n"
            "    <!-- Six equal point masses (+-a, +-b, +-c about the CG) carry ALL the mass and\n"
            f"         reproduce Ixx={fmt(mp['ixx'])}, Iyy={fmt(mp['iyy'])}, "
            f"Izz={fmt(mp['izz'])} kg m2 (Ixz = 0,\n"
            "         symmetric-distribution assumption). Scaling every\n"
            "         inertia/pointmass-weight-lbs[i] by k scales mass and inertia by k. -->\n"
            '    <ixx unit="KG*M2"> 0 </ixx>\n    <iyy unit="KG*M2"> 0 </iyy>\n'
            '    <izz unit="KG*M2"> 0 </izz>\n    <emptywt unit="KG"> 0 </emptywt>\n'
            f"    {_loc('CG', x, 0, z)}\n{body}  </mass_balance>\n")


def replace_block(text: str, name: str, block: str) -> str:
    """Replace the text between the BEGIN/END GENERATED `name` marker comments."""
    pat = re.compile(rf"(<!-- BEGIN GENERATED {name} -->\n).*?(\s*<!-- END GENERATED {name} -->)",
                     re.S)
    if not pat.search(text):
        raise ValueError(f"marker comments for {name} not found")
    return pat.sub(lambda mo: mo.group(1) + block.rstrip("\n") + mo.group(2), text, count=1)


# ----------------------------------------------------------------------------------------------
# Design summary and entry point
# ----------------------------------------------------------------------------------------------

REPO = Path(__file__).resolve().parents[2]
MAIN_XML = Path("aircraft") / "tandem_uav" / "tandem_uav.xml"


@dataclass
class Design:
    """Calibrated design: downwash, CG, AVL derivatives, trim, stall and mass properties."""

    kappa: float
    deps_dalpha: float
    x_np_m: float
    cg: tuple[float, float, float]
    avl: dict[str, float]
    trim: dict[str, float]
    stall: dict[str, float]
    mass: dict[str, float]
    components: list[Component]


def design() -> Design:
    """Place the CG so that the tables' static margin is STATIC_MARGIN_TARGET; calibrate.

    Static margin and neutral point are those of the committed tables: -dCm/dCL about the CG,
    least squares over SM_FIT_ALPHA_DEG, at the table speed's Reynolds number. z_cg does not
    depend on the battery x, so it is known before the CG x is solved.
    """
    dw = avl_downwash_kappa(0.35)
    kappa = dw["kappa_rad"]
    z_cg = inertia(mass_components(0.0))["z_cg_m"]
    x_np = neutral_point_m(kappa, TABLE_SPEED_M_S, z_cg)
    x_target = neutral_point_m(kappa, TABLE_SPEED_M_S, z_cg, STATIC_MARGIN_TARGET)
    comps = mass_components(x_target)
    mp = inertia(comps)
    cg = (mp["x_cg_m"], 0.0, mp["z_cg_m"])
    avl = avl_derivatives(cg[0], 2.0)
    return Design(kappa=kappa, deps_dalpha=dw["deps_dalpha"], x_np_m=x_np, cg=cg, avl=avl,
                  trim=trim_level(TRIM_SPEED_M_S, kappa, cg), stall=stall_speed(kappa, cg),
                  mass=mp, components=comps)


def geometry_json(des: Design, tab: Tables) -> str:
    """data/aero/geometry.json text: every dimension and derived figure."""
    g = GEOM
    mp = des.mass
    st = tab.static
    doc = {
        "units": "SI: m, m^2, kg, kg*m^2, deg, N, m/s; frame x aft from nose tip, y right, z up",
        "geometry": asdict(g),
        "S_ref_m2": g.s_ref, "b_ref_m": g.b_ref, "c_ref_m": g.c_ref,
        "S_front_m2": g.s_front, "S_rear_m2": g.s_rear,
        "fuselage_stations_x_r_m": [list(s) for s in fuselage_stations()],
        "x_cg_m": des.cg[0], "z_cg_m": des.cg[2], "aerorp_m": list(des.cg),
        "x_np_m": des.x_np_m, "x_np_avl_m": des.avl["x_np_m"],
        "static_margin_mac": static_margin(tab.alpha, st["CL"], st["Cm"]),
        "static_margin_definition": (
            f"-dCm/dCL of static.csv (Cm about the CG, elevons 0), least squares over alpha "
            f"{SM_FIT_ALPHA_DEG[0]:g}..{SM_FIT_ALPHA_DEG[1]:g} deg; x_np_m: the x (at z_cg) "
            "about which that slope is 0"),
        "static_margin_fit_alpha_deg": list(SM_FIT_ALPHA_DEG),
        "local_static_margin_mac": _local_margins(tab),
        "static_margin_avl_mac": (des.avl["x_np_m"] - des.cg[0]) / g.c_ref,
        "downwash": {"kappa_rad_per_CL_front": des.kappa, "deps_dalpha_avl": des.deps_dalpha,
                     "fade_abs_alpha_deg": list(EPS_FADE_DEG)},
        "stall": des.stall, "CL_max": des.stall["CL_max_trimmed"],
        "stall_speed_m_s": des.stall["stall_speed_m_s"],
        "trim_28_m_s": des.trim,
        "avl_derivatives_alpha2deg": des.avl,
        "mass_kg": mp["mass_kg"], "Ixx_kg_m2": mp["ixx"], "Iyy_kg_m2": mp["iyy"],
        "Izz_kg_m2": mp["izz"], "Ixz_kg_m2": 0.0,
        "point_mass_offsets_m": list(point_mass_offsets(mp["mass_kg"], mp["ixx"], mp["iyy"],
                                                        mp["izz"])),
        "mass_components": [asdict(c) for c in des.components],
        "table_speed_m_s": TABLE_SPEED_M_S,
        "wing_trip_xtr": WING_TRIP_XTR,
        "tools": {"aerosandbox": "4.2.10", "neuralfoil": "0.3.3", "optvl": "2.5.0"},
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
    """Recursively pass floats through fmt() so the JSON is byte-stable."""
    if isinstance(obj, float):
        return float(fmt(obj))
    if isinstance(obj, dict):
        return {k: _rounded(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_rounded(v) for v in obj]
    return obj


DATA_README = """# data/aero: generated airframe tables (scripts/tables/airframe.py)

All files are regenerated by `scripts/generate_tables.py`; do not edit. Column suffixes give units:
`_deg` degrees, `_1` dimensionless coefficient, `_per_rad` per radian, `_per_hat` per unit of the
non-dimensional rate (p-hat = p b/2V, q-hat = q c/2V, r-hat = r b/2V, b = b_ref, c = c_ref).
Coefficients follow JSBSim: CD, CY, CL in wind axes (JSBSim Tw2b), Cl, Cm, Cn in body axes
about the CG (= AERORP); reference values S_ref, b_ref, c_ref are in geometry.json.

- `static.csv`: alpha_deg; CD, CY, CL, Cl, Cm, Cn at beta = 0 and both elevons 0; eps_deg is the
  front-wing downwash applied to the rear wing; CL_front_1 / CL_rear_1 are each wing's lift on
  its own area.
- `beta.csv`: alpha_deg; CY_beta, Cl_beta, Cn_beta [1/rad] (central difference, beta = +-2 deg).
- `elevon_left.csv`, `elevon_right.csv`: alpha_deg, delta_deg (that elevon alone, positive
  trailing edge down); dCD..dCn increments over the clean values. Right = mirror of left.
- `damping.csv`: alpha_deg; CD_q, CL_q, Cm_q, CY_p, Cl_p, Cn_p, CY_r, Cl_r, Cn_r per hat-rate.
- `geometry.json`: every dimension, reference value, CG, neutral point, stall, trim, inertia.
  `static_margin_mac` is -dCm/dCL of `static.csv` (least squares over
  `static_margin_fit_alpha_deg`); `local_static_margin_mac` the breakpoint-to-breakpoint value.
"""


def _main_xml_text(root: Path) -> str:
    """Current main aircraft file under root (or the repository's copy if root has none)."""
    path = root / MAIN_XML
    return (path if path.exists() else REPO / MAIN_XML).read_text(encoding="utf-8")


def generate(root: Path) -> list[Path]:
    """Write data/aero/*, aerodynamics.xml and the generated blocks of tandem_uav.xml under root."""
    root = Path(root)
    des = design()
    tab = make_tables(des.kappa, des.cg, des.avl)
    written = write_csvs(root, tab)
    written.append(_write(root / "data" / "aero" / "geometry.json", geometry_json(des, tab)))
    written.append(_write(root / "data" / "aero" / "README.md", DATA_README))
    acdir = root / "aircraft" / "tandem_uav"
    written.append(_write(acdir / "aerodynamics.xml", aerodynamics_xml(tab)))
    text = replace_block(_main_xml_text(root), "metrics", metrics_xml(des.cg))
    text = replace_block(text, "mass_balance", mass_balance_xml(des.mass))
    written.append(_write(root / MAIN_XML, text))
    return written
