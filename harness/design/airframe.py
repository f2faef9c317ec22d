"""Airframe aerodynamic tables and mass properties generated from a geometry file.

Method (aircraft/tandem_uav/README.md, docs/aircraft-interface.md):

* AeroSandbox ``AeroBuildup`` component models (NeuralFoil sections with AeroSandbox's own
  360-degree flat-plate blending) give full-range forces for every lifting surface and the
  fuselage at the free-stream alpha; the surface behind a wing (tandem rear wing, horizontal
  tail) at ``alpha - eps(alpha)``. Tripped surfaces carry turbulators: NeuralFoil forced
  transition at ``wing_trip_xtr`` of the chord (see ``tripped_airfoil``).
* The balance mass item is placed so that the tables' static margin, -dCm/dCL least squares over
  alpha 0..6 deg at the table speed, is the geometry's target (``neutral_point_m``).
* The downwash ``eps = kappa * CL_wing(alpha) * fade(alpha)`` is calibrated with the
  vortex-lattice code AVL (``optvl``): ``kappa`` [rad per unit wing CL] follows from the
  receiving surface's lift in the full configuration vs. that surface alone. ``fade`` takes eps
  smoothly to 0 between |alpha| = 18 and 35 deg (separated wake, deep stall, reversed flow).
* AVL also gives the rate (damping) derivatives and a neutral-point / control cross-check.
* Forces are summed in the geometry frame, moved to the CG and expressed in JSBSim's wind axes
  (DRAG, SIDE, LIFT) and body axes (ROLL, PITCH, YAW) with JSBSim's Tw2b matrix.

Units: SI internally (m, kg, N, s, deg unless a name says rad). Structural frame: x aft from the
nose tip, y right, z up (equal to AeroSandbox's geometry axes).
"""

from __future__ import annotations

import math
import tempfile
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from harness.design.geometry import Control, Geometry, GeometryError, MassItem, Surface
from harness.design.tools import require

RHO_SL = 1.225  # sea-level density [kg/m^3]
G0 = 9.80665  # gravity [m/s^2]
ELEVON_BREAKPOINTS_DEG = (-30.0, -20.0, -10.0, -5.0, 0.0, 5.0, 10.0, 20.0, 30.0)
BETA_STEP_DEG = 2.0  # central-difference step for the beta derivatives [deg]
BETA_CLAMP_RAD = 0.35  # beta used by the linear beta terms is clamped to +-this [rad]
EPS_FADE_DEG = (18.0, 35.0)  # downwash faded from full (first) to zero (second) in |alpha| [deg]
RATE_FADE_DEG = (15.0, 35.0)  # p and r damping faded from AVL value to POST_STALL_RATE_FACTOR
POST_STALL_RATE_FACTOR = 0.4  # fraction of the AVL p/r damping kept in deep stall [-]
SM_FIT_ALPHA_DEG = (0.0, 6.0)  # static margin = -dCm/dCL, least squares over these breakpoints
DOWNWASH_X_REF_M = 0.35  # AVL moment reference of the downwash runs (forces do not depend on it)
AXES6 = ("CD", "CY", "CL", "Cl", "Cm", "Cn")
DAMPING_KEYS = ("CD_q", "CL_q", "Cm_q", "CY_p", "Cl_p", "Cn_p", "CY_r", "Cl_r", "Cn_r")
RIGHT_SIGN = {"CD": 1.0, "CY": -1.0, "CL": 1.0, "Cl": -1.0, "Cm": 1.0, "Cn": -1.0}

#: (sym_deg, anti_deg) per control name: right half = sym + anti, left = sym - anti [deg, +TED].
Deflections = dict[str, tuple[float, float]]


def alpha_breakpoints_deg() -> np.ndarray:
    """Alpha breakpoints [deg]: 1 deg in |alpha|<=20, 2 deg to 30, 5 deg to 60, 10 deg beyond."""
    pos = np.concatenate(
        [
            np.arange(0, 20, 1.0),
            np.arange(20, 30, 2.0),
            np.arange(30, 60, 5.0),
            np.arange(60, 181, 10.0),
        ]
    )
    return np.unique(np.concatenate([-pos, pos]))


# -- control groups: the JSBSim table families of the control surfaces -------------------------


@dataclass(frozen=True)
class Group:
    """One JSBSim control-table family: `name` (file and function name), the position property
    it is looked up in [rad], a label for descriptions, its control and how it deflects it:
    `left` / `right` (that half alone), `both` (both halves TED) or `anti` (left TED, right TEU).
    """

    name: str
    prop: str
    label: str
    control: Control
    side: str


def groups(geo: Geometry) -> list[Group]:
    """The control groups of a geometry, in file order (an elevon gives a left and a right)."""
    out = []
    for _, c in geo.controls:
        if c.role == "elevon":
            out += [
                Group(
                    f"{c.name}_{side}",
                    f"fcs/{c.name}-{side}-pos-rad",
                    f"{side} {c.name} alone (+TED)",
                    c,
                    side,
                )
                for side in ("left", "right")
            ]
        elif c.role == "elevator":
            out.append(
                Group(c.name, f"fcs/{c.name}-pos-rad", f"{c.name}, both halves (+TED)", c, "both")
            )
        else:
            out.append(
                Group(
                    c.name,
                    f"fcs/{c.name}-pos-rad",
                    f"{c.name}, left trailing edge down and right up",
                    c,
                    "anti",
                )
            )
    return out


def pitch_deflections(geo: Geometry, delta_deg: float) -> Deflections:
    """A symmetric pitch-control deflection [deg, +TED] of every elevon and elevator."""
    return {c.name: (delta_deg, 0.0) for _, c in geo.controls if c.role != "aileron"}


# -- AeroSandbox component model ---------------------------------------------------------------


_TRIPPED_AIRFOIL_CLASS = None


def tripped_airfoil(name: str, xtr: float):
    """Section with turbulators: NeuralFoil forced transition at `xtr` of the chord, both sides.

    At the wings' Re ~ 1e5 free transition (n_crit 9) gives NeuralFoil's SD7037 a laminar
    separation bubble whose growth and collapse make the lift slope swing from ~0.18/deg near
    alpha = 0 to ~0.09/deg at 5 deg (and Cm_ac by 0.04); a trip ahead of the bubble is standard
    practice on small low-Re wings and leaves a near-linear ~0.11/deg attached range with the
    same CL_max (AeroBuildup passes no transition arguments, hence the subclass).
    """
    global _TRIPPED_AIRFOIL_CLASS
    asb = require("aerosandbox")
    if _TRIPPED_AIRFOIL_CLASS is None:

        class TrippedAirfoil(asb.Airfoil):
            """asb.Airfoil whose NeuralFoil analysis defaults to forced transition."""

            xtr = 0.3

            def get_aero_from_neuralfoil(self, *args, **kwargs):
                kwargs.setdefault("xtr_upper", self.xtr)
                kwargs.setdefault("xtr_lower", self.xtr)
                return super().get_aero_from_neuralfoil(*args, **kwargs)

        _TRIPPED_AIRFOIL_CLASS = TrippedAirfoil
    foil = _TRIPPED_AIRFOIL_CLASS(name)
    foil.xtr = xtr
    return foil


def _control_surfaces(surface: Surface, y0: float, y1: float, defl: Deflections) -> list:
    """AeroSandbox control surfaces of the panel y0..y1 [m]: each control's symmetric and
    antisymmetric parts, deflected where the control covers the panel, else 0."""
    asb = require("aerosandbox")
    out = []
    for c in surface.controls:
        sym, anti = defl.get(c.name, (0.0, 0.0)) if c.covers(y0) and c.covers(y1) else (0.0, 0.0)
        out += [
            asb.ControlSurface(
                name=f"{c.name}_sym", symmetric=True, hinge_point=c.hinge, deflection=sym
            ),
            asb.ControlSurface(
                name=f"{c.name}_anti", symmetric=False, hinge_point=c.hinge, deflection=anti
            ),
        ]
    return out


def check_airfoils(geo: Geometry) -> None:
    """GeometryError naming the first surface whose airfoil AeroSandbox does not know (a NACA
    four-digit name or a section of its UIUC database), before any table is generated."""
    asb = require("aerosandbox")
    for k, s in enumerate(geo.surfaces):
        with warnings.catch_warnings():  # its own warning says what the sentence below says
            warnings.simplefilter("ignore")
            known = asb.Airfoil(s.airfoil).coordinates is not None
        if not known:
            raise GeometryError(
                f"surface[{k}].airfoil = {s.airfoil[:40]!r} is not an airfoil AeroSandbox knows "
                "(a NACA four-digit name such as naca0012, or a section of the UIUC database "
                "such as sd7037)"
            )


def build_surface(geo: Geometry, s: Surface, defl: Deflections | None = None):
    """One lifting surface as an AeroSandbox Wing (a symmetric half-planform, or a fin)."""
    asb = require("aerosandbox")
    af = tripped_airfoil(s.airfoil, geo.wing_trip_xtr) if s.tripped else asb.Airfoil(s.airfoil)
    ys = s.stations_m()
    xs = []
    for y in ys:
        x, _, z, chord = section(s, y)
        if s.vertical:
            xs.append(asb.WingXSec(xyz_le=[x, 0, s.z_m + y], chord=chord, airfoil=af))
        else:
            xs.append(
                asb.WingXSec(xyz_le=[x, y, z], chord=chord, twist=s.incidence_deg, airfoil=af)
            )
    if s.controls:
        for i in range(len(ys) - 1):
            xs[i].control_surfaces = _control_surfaces(s, ys[i], ys[i + 1], defl or {})
    return asb.Wing(name=s.name, symmetric=not s.vertical, xsecs=xs)


def section(s: Surface, y: float) -> tuple[float, float, float, float]:
    """(x_le, |y|, z, chord) [m] of a surface's section at station y; the tip chord exactly at
    the tip."""
    x, ay, z, chord = s.section(y)
    return x, ay, z, s.tip_chord_m if ay == s.half_span_m else chord


def build_fuselage(geo: Geometry):
    """Fuselage body of revolution (AeroSandbox Fuselage)."""
    asb = require("aerosandbox")
    return asb.Fuselage(
        name="fuselage",
        xsecs=[asb.FuselageXSec(xyz_c=[x, 0, 0], radius=r) for x, r in geo.fuselage.stations],
    )


def _airplane(geo: Geometry, wings: list):
    """AeroSandbox Airplane holding all components and the reference values."""
    asb = require("aerosandbox")
    return asb.Airplane(
        name=geo.name,
        xyz_ref=[0, 0, 0],
        wings=wings,
        fuselages=[build_fuselage(geo)],
        s_ref=geo.s_ref,
        c_ref=geo.c_ref,
        b_ref=geo.b_ref,
    )


def _op(alpha_deg: np.ndarray, beta_deg: float, speed: float):
    """Sea-level operating point, vectorised in alpha."""
    asb = require("aerosandbox")
    return asb.OperatingPoint(
        atmosphere=asb.Atmosphere(altitude=0.0),
        velocity=speed,
        alpha=np.asarray(alpha_deg, dtype=float),
        beta=beta_deg,
    )


def _wing_forces(plane, wing, op) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Geometry-axes force [N] and moment about the nose [N m] of one wing, induced drag included.

    Induced drag L^2 / (q pi b_eff^2 e) acts along that wing's own local free stream.
    Returns (F_g (3, n), M_g (3, n), lift (n,) [N]).
    """
    asb = require("aerosandbox")
    res = asb.AeroBuildup(plane, op, xyz_ref=[0, 0, 0]).wing_aerodynamics(
        wing, include_induced_drag=False
    )
    n = np.size(op.alpha)
    f = np.array([np.broadcast_to(c, (n,)) for c in res.F_g], dtype=float)
    m = np.array([np.broadcast_to(c, (n,)) for c in res.M_g], dtype=float)
    fw = op.convert_axes(*f, from_axes="geometry", to_axes="wind")
    lift, side = -np.asarray(fw[2]), np.asarray(fw[1])
    q = op.dynamic_pressure()
    d_ind = (lift**2 + side**2) / (q * np.pi * res.span_effective**2 * res.oswalds_efficiency)
    f += np.array(
        op.convert_axes(-d_ind, 0 * d_ind, 0 * d_ind, from_axes="wind", to_axes="geometry"),
        dtype=float,
    )
    return f, m, lift


def _fuselage_forces(plane, op) -> tuple[np.ndarray, np.ndarray]:
    """Geometry-axes force [N] and moment about the nose [N m] of the fuselage."""
    asb = require("aerosandbox")
    res = asb.AeroBuildup(plane, op, xyz_ref=[0, 0, 0]).fuselage_aerodynamics(
        plane.fuselages[0], include_induced_drag=False
    )
    n = np.size(op.alpha)
    f = np.array([np.broadcast_to(c, (n,)) for c in res.F_g], dtype=float)
    m = np.array([np.broadcast_to(c, (n,)) for c in res.M_g], dtype=float)
    return f, m


def smoothstep_fade(x: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """1 for x <= lo, 0 for x >= hi, cubic smoothstep in between [-]."""
    t = np.clip((np.asarray(x) - lo) / (hi - lo), 0.0, 1.0)
    return 1.0 - t * t * (3.0 - 2.0 * t)


def downwash_deg(alpha_deg: np.ndarray, cl_wing: np.ndarray, kappa: float) -> np.ndarray:
    """Wing downwash at the surface behind it [deg]: kappa * CL_wing, faded out beyond stall."""
    fade = smoothstep_fade(np.abs(alpha_deg), *EPS_FADE_DEG)
    return np.degrees(kappa * cl_wing) * fade


@dataclass
class Buildup:
    """Total geometry-axes force [N] and moment about the nose [N m], plus diagnostics: the
    downwash [deg] and each horizontal surface's lift coefficient on its own area."""

    force: np.ndarray
    moment: np.ndarray
    eps_deg: np.ndarray
    cl: dict[str, np.ndarray]
    qbar: float


def buildup(
    geo: Geometry,
    alpha_deg: np.ndarray,
    beta_deg: float,
    speed: float,
    kappa: float,
    defl: Deflections | None = None,
) -> Buildup:
    """Component buildup, the downwash receiver at alpha - eps(alpha) [deg]; forces at `speed`
    [m/s]; control deflections `defl`."""
    alpha_deg = np.asarray(alpha_deg, dtype=float)
    wings = [build_surface(geo, s, defl) for s in geo.surfaces]
    plane = _airplane(geo, wings)
    op = _op(alpha_deg, beta_deg, speed)
    q = op.dynamic_pressure()
    pair = geo.downwash
    forces, cl = {}, {}
    eps = np.zeros_like(alpha_deg)
    if pair is not None:
        i = geo.surfaces.index(pair[0])
        forces[pair[0].name] = _wing_forces(plane, wings[i], op)
        eps = downwash_deg(alpha_deg, forces[pair[0].name][2] / (q * pair[0].area_m2), kappa)
    for s, wing in zip(geo.surfaces, wings, strict=True):
        if s.name not in forces:
            behind = pair is not None and s is pair[1]
            forces[s.name] = _wing_forces(
                plane, wing, _op(alpha_deg - eps, beta_deg, speed) if behind else op
            )
        if not s.vertical:
            cl[s.name] = forces[s.name][2] / (q * s.area_m2)
    f_b, m_b = _fuselage_forces(plane, op)
    force, moment = forces[geo.surfaces[0].name][:2]
    for s in geo.surfaces[1:]:
        force, moment = force + forces[s.name][0], moment + forces[s.name][1]
    return Buildup(force=force + f_b, moment=moment + m_b, eps_deg=eps, cl=cl, qbar=float(q))


def coefficients(
    geo: Geometry,
    bu: Buildup,
    alpha_deg: np.ndarray,
    beta_deg: float,
    xyz_cg: tuple[float, float, float],
) -> dict[str, np.ndarray]:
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
    qs = bu.qbar * geo.s_ref
    return {
        "CD": -fw_x / qs,
        "CY": fw_y / qs,
        "CL": -fw_z / qs,
        "Cl": mb[0] / (qs * geo.b_ref),
        "Cm": mb[1] / (qs * geo.c_ref),
        "Cn": mb[2] / (qs * geo.b_ref),
    }


def _coeffs(
    geo: Geometry,
    alpha: np.ndarray,
    beta: float,
    speed: float,
    kappa: float,
    cg: tuple,
    defl: Deflections | None = None,
) -> dict[str, np.ndarray]:
    """`coefficients` of a fresh buildup."""
    return coefficients(geo, buildup(geo, alpha, beta, speed, kappa, defl), alpha, beta, cg)


# -- AVL (optvl) vortex-lattice model: downwash calibration, damping, neutral point ------------


def _avl_section(
    x: float, y: float, z: float, chord: float, inc: float, controls: list[tuple[str, float]] = ()
) -> str:
    """One AVL SECTION block [m, deg]; a CONTROL line (gain 1, +TED) per (name, hinge)."""
    out = f"SECTION\n{x:.6f} {y:.6f} {z:.6f} {chord:.6f} {inc:.6f}\n"
    for name, hinge in controls:
        out += f"CONTROL\n{name} 1.0 {hinge:.3f} 0 0 0 1.0\n"
    return out


def avl_control(c: Control, side: str) -> str:
    """AVL name of one half of a control: its first four letters and l or r."""
    return f"{c.name[:4]}_{side}"


def _avl_half(s: Surface, side: str) -> str:
    """One half of a surface with controls as its own AVL surface (sections ordered -y to +y)."""
    sgn = -1.0 if side == "L" else 1.0
    ys = s.stations_m()
    if side == "L":
        ys = ys[::-1]
    body = ""
    for y in ys:
        x, _, z, chord = section(s, y)
        ctl = [(avl_control(c, side.lower()), c.hinge) for c in s.controls if c.covers(y)]
        body += _avl_section(x, sgn * y, z, chord, s.incidence_deg, ctl)
    nc, ns = s.avl_panels
    return f"SURFACE\n{s.name.capitalize()}{side}\n{nc} 1.0 {ns} 1.0\n{body}"


def _avl_surface(s: Surface) -> str:
    """AVL text of one surface: mirrored (YDUPLICATE), split in halves (controls) or a fin."""
    if s.controls:
        return _avl_half(s, "L") + _avl_half(s, "R")
    nc, ns = s.avl_panels
    head = f"SURFACE\n{s.name.capitalize()}\n{nc} 1.0 {ns} 1.0\n"
    if s.vertical:
        x0, _, _, c0 = section(s, 0.0)
        x1, _, _, c1 = section(s, s.span_m)
        return (
            head
            + _avl_section(x0, 0, s.z_m, c0, s.incidence_deg)
            + _avl_section(x1, 0, s.z_m + s.span_m, c1, s.incidence_deg)
        )
    body = "".join(_avl_section(*section(s, y), s.incidence_deg) for y in s.stations_m())
    return head + "YDUPLICATE\n0.0\n" + body


def avl_names(s: Surface) -> list[str]:
    """The AVL surface names that make up one surface."""
    name = s.name.capitalize()
    if s.controls:
        return [f"{name}L", f"{name}R"]
    return [name] if s.vertical else [name, f"{name} (YDUP)"]


def avl_geometry(geo: Geometry, x_ref: float, only: tuple[str, ...] | None = None) -> str:
    """AVL input text: thin flat-plate lifting surfaces (camber is irrelevant for derivatives)."""
    txt = (
        f"{geo.name}\n0.0\n0 0 0.0\n{geo.s_ref:.6f} {geo.c_ref:.6f} {geo.b_ref:.6f}\n"
        f"{x_ref:.6f} 0.0 0.0\n0.0\n"
    )
    return txt + "".join(_avl_surface(s) for s in geo.surfaces if only is None or s.name in only)


def _avl_solver(geo: Geometry, text: str):
    """An optvl solver loaded from AVL input text (via a temporary file)."""
    optvl = require("optvl")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{geo.name}.avl"
        path.write_text(text)
        return optvl.OVLSolver(geo_file=str(path))


def _avl_run(solver, alpha_deg: float) -> None:
    """Run one AVL case at alpha [deg], zero beta and rates."""
    solver.set_variable("alpha", float(alpha_deg))
    solver.execute_run()


def _avl_cl(forces: dict, s: Surface) -> float:
    """CL (on S_ref) of one surface from AVL's surface forces."""
    return sum(forces[n]["CL"] for n in avl_names(s))


def avl_downwash_kappa(geo: Geometry, x_ref: float) -> dict[str, float]:
    """Downwash per unit wing CL, kappa [rad], from the receiving surface's CL with vs. without
    the rest of the aircraft.

    eps(alpha) = alpha - alpha_alone, where the isolated receiver at alpha_alone gives the same
    lift as in the full configuration at alpha. kappa = least-squares eps / CL_wing.
    """
    wing, tail = geo.downwash
    full = _avl_solver(geo, avl_geometry(geo, x_ref))
    alone = _avl_solver(geo, avl_geometry(geo, x_ref, only=(tail.name,)))
    alphas = np.array([-2.0, 2.0, 6.0])
    cl_tail_alone, cl_tail_full, cl_wing = [], [], []
    for a in alphas:
        _avl_run(alone, a)
        cl_tail_alone.append(_avl_cl(alone.get_surface_forces(), tail))
        _avl_run(full, a)
        sf = full.get_surface_forces()
        cl_tail_full.append(_avl_cl(sf, tail))
        cl_wing.append(_avl_cl(sf, wing) * geo.s_ref / wing.area_m2)
    slope, icpt = np.polyfit(alphas, cl_tail_alone, 1)
    alpha_alone = (np.array(cl_tail_full) - icpt) / slope
    eps = np.radians(alphas - alpha_alone)
    clw = np.array(cl_wing)
    kappa = float(np.dot(eps, clw) / np.dot(clw, clw))
    return {"kappa_rad": kappa, "deps_dalpha": float(np.polyfit(alphas, np.degrees(eps), 1)[0])}


def avl_derivatives(geo: Geometry, x_ref: float, alpha_deg: float) -> dict[str, float]:
    """AVL stability-axis derivatives at alpha [deg] about x_ref [m]; controls per rad, keyed
    `<coefficient>_d<first letter of the control><l|r>`."""
    s = _avl_solver(geo, avl_geometry(geo, x_ref))
    _avl_run(s, alpha_deg)
    sd, cd = s.get_stab_derivs(), s.get_control_stab_derivs()
    deg = 180.0 / math.pi
    out = {
        "CL_q": sd["dCL/dq'"],
        "Cm_q": sd["dCm/dq'"],
        "CD_q": sd["dCD/dq'"],
        "CY_p": sd["dCY/dp'"],
        "Cl_p": sd["dCl'/dp'"],
        "Cn_p": sd["dCn'/dp'"],
        "CY_r": sd["dCY/dr'"],
        "Cl_r": sd["dCl'/dr'"],
        "Cn_r": sd["dCn'/dr'"],
        "CL_alpha": sd["dCL/dalpha"],
        "Cm_alpha": sd["dCm/dalpha"],
        "CY_beta": sd["dCY/dbeta"],
        "Cl_beta": sd["dCl'/dbeta"],
        "Cn_beta": sd["dCn'/dbeta"],
        "x_np_m": sd["neutral point"],
    }
    for _, c in geo.controls:
        for side in ("l", "r"):
            name, key = avl_control(c, side), f"d{c.name[0]}{side}"
            for k in ("CL", "CD", "Cm"):
                out[f"{k}_{key}"] = cd[f"d{k}/d{name}"] * deg
            for k in ("Cl", "Cn"):
                out[f"{k}_{key}"] = cd[f"d{k}'/d{name}"] * deg
            out[f"CY_{key}"] = cd[f"dCY/d{name}"] * deg
    return {k: float(v) for k, v in out.items()}


# -- calibration: neutral point, CG, trim, stall -----------------------------------------------


def sm_fit_mask(alpha_deg: np.ndarray) -> np.ndarray:
    """Breakpoints inside the static-margin fit range SM_FIT_ALPHA_DEG (inclusive) [-]."""
    a = np.asarray(alpha_deg)
    return (a >= SM_FIT_ALPHA_DEG[0] - 1e-9) & (a <= SM_FIT_ALPHA_DEG[1] + 1e-9)


def static_margin(alpha_deg: np.ndarray, cl: np.ndarray, cm: np.ndarray) -> float:
    """Static margin [-] = -dCm/dCL, least-squares slope over the SM_FIT_ALPHA_DEG breakpoints.

    Cm about the CG, controls 0, beta 0 (the static table); this is the arm
    (x_np - x_cg) / c_ref JSBSim flies, as -dM/dL in a frozen-state run at fixed controls.
    """
    m = sm_fit_mask(alpha_deg)
    return float(-np.polyfit(np.asarray(cl)[m], np.asarray(cm)[m], 1)[0])


def neutral_point_m(
    geo: Geometry, kappa: float, speed: float, z_ref: float, margin: float = 0.0
) -> float:
    """x [m] of the moment reference (at height z_ref) whose static margin is `margin` [-].

    margin = 0 gives the stick-fixed neutral point. Cm about (x, 0, z_ref) is affine in x (the
    transfer adds x/c * normal-force coefficient), so is its least-squares slope dCm/dCL over the
    SM_FIT_ALPHA_DEG breakpoints; solve slope(x) = -margin exactly. Same speed (Reynolds number)
    and same alpha points as the tables.
    """
    a = alpha_breakpoints_deg()
    a = a[sm_fit_mask(a)]
    bu = buildup(geo, a, 0.0, speed, kappa)
    c0 = coefficients(geo, bu, a, 0.0, (0.0, 0.0, z_ref))
    c1 = coefficients(geo, bu, a, 0.0, (1.0, 0.0, z_ref))
    s0 = -static_margin(a, c0["CL"], c0["Cm"])
    s1 = -static_margin(a, c1["CL"], c1["Cm"])
    return float((-margin - s0) / (s1 - s0))


def _trim_residual(
    geo: Geometry,
    x: np.ndarray,
    speed: float,
    kappa: float,
    cg: tuple[float, float, float],
    cl_req: float,
) -> np.ndarray:
    """Residual (CL - CL_req, Cm) at x = (alpha [deg], symmetric pitch control [deg]).

    `speed` [m/s] only sets the Reynolds number of the coefficients (pass the table speed to
    reproduce the JSBSim tables).
    """
    a = np.array([x[0]])
    c = _coeffs(geo, a, 0.0, speed, kappa, cg, pitch_deflections(geo, float(x[1])))
    return np.array([c["CL"][0] - cl_req, c["Cm"][0]])


def trim_level(
    geo: Geometry, speed: float, kappa: float, cg: tuple[float, float, float]
) -> dict[str, float]:
    """Level 1-g trim with thrust along body x (T = D): alpha [deg], pitch control [deg], drag [N].

    Dynamic pressure at `speed`, coefficients at the Reynolds number of the table speed (the
    coefficients JSBSim flies). Newton iteration with a forward-difference Jacobian on the full
    buildup.
    """
    re_speed = geo.table_speed_mps
    q = 0.5 * RHO_SL * speed**2
    cl_req = geo.mass_kg * G0 / (q * geo.s_ref)
    x = np.array([2.0, 0.0])
    for _ in range(8):
        r0 = _trim_residual(geo, x, re_speed, kappa, cg, cl_req)
        jac = np.empty((2, 2))
        for j, h in enumerate((0.1, 0.2)):
            dx = x.copy()
            dx[j] += h
            jac[:, j] = (_trim_residual(geo, dx, re_speed, kappa, cg, cl_req) - r0) / h
        x = x - np.linalg.solve(jac, r0)
        if np.max(np.abs(r0)) < 1e-7:
            break
    a = np.array([x[0]])
    chk = _coeffs(geo, a, 0.0, re_speed, kappa, cg, pitch_deflections(geo, float(x[1])))
    return {
        "speed_m_s": speed,
        "CL": float(chk["CL"][0]),
        "CL_required": cl_req,
        "alpha_deg": float(x[0]),
        "elevon_deg": float(x[1]),
        "Cm_residual": float(chk["Cm"][0]),
        "CD": float(chk["CD"][0]),
        "drag_N": float(chk["CD"][0] * q * geo.s_ref),
    }


def trimmed_cl_max(
    geo: Geometry, speed: float, kappa: float, cg: tuple[float, float, float]
) -> dict[str, float]:
    """Maximum trimmed (Cm = 0) lift coefficient at `speed` [m/s] and its alpha/pitch control
    [deg]."""
    alpha = np.arange(4.0, 22.0001, 0.25)
    c0 = _coeffs(geo, alpha, 0.0, speed, kappa, cg)
    c1 = _coeffs(geo, alpha, 0.0, speed, kappa, cg, pitch_deflections(geo, -10.0))
    dcm, dcl = (c1["Cm"] - c0["Cm"]) / -10.0, (c1["CL"] - c0["CL"]) / -10.0
    d_trim = np.clip(-c0["Cm"] / dcm, -30.0, 30.0)
    cl = c0["CL"] + dcl * d_trim
    i = int(np.argmax(cl))
    return {
        "CL_max_trimmed": float(cl[i]),
        "alpha_deg": float(alpha[i]),
        "elevon_deg": float(d_trim[i]),
        "CL_max_untrimmed": float(np.max(c0["CL"])),
    }


def stall_speed(geo: Geometry, kappa: float, cg: tuple[float, float, float]) -> dict[str, float]:
    """1-g sea-level stall speed [m/s] from the trimmed CL_max of the tables (table-speed Re)."""
    st = trimmed_cl_max(geo, geo.table_speed_mps, kappa, cg)
    v = math.sqrt(2 * geo.mass_kg * G0 / (RHO_SL * geo.s_ref * st["CL_max_trimmed"]))
    return {"stall_speed_m_s": v, **st}


# -- mass build-up (component point masses and their own inertia about their centroids) --------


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


def component(
    geo: Geometry, item: MassItem, mass: float | None = None, x: float | None = None
) -> Component:
    """A mass item's component: its own inertia by kind (thin tube about x, plate in the x-y
    plane of its surface, rod along z, two-blade propeller along y averaged over a turn, solid
    box); `mass` and `x` override the item's (remainder and balance items)."""
    m = item.mass_kg if mass is None else mass
    x = item.x_m if x is None else x
    size = item.size_m
    if item.kind == "tube":
        length, r = size
        return Component(
            item.name,
            m,
            x,
            item.z_m,
            m * r**2,
            m * (r**2 / 2 + length**2 / 12),
            m * (r**2 / 2 + length**2 / 12),
        )
    if item.kind == "plate":
        s = geo.surface(item.surface)
        span, chord = s.span_m, s.mean_chord_m
        return Component(
            item.name,
            m,
            s.x_le_m + item.chord_fraction * chord,
            s.z_m,
            m * span**2 / 12,
            m * chord**2 / 12,
            m * (span**2 + chord**2) / 12,
        )
    if item.kind == "rod_z":
        return Component(
            item.name, m, x, item.z_m, m * size[0] ** 2 / 12, m * size[0] ** 2 / 12, 0.0
        )
    if item.kind == "propeller":
        return Component(
            item.name,
            m,
            x,
            item.z_m,
            m * size[0] ** 2 / 12,
            m * size[0] ** 2 / 24,
            m * size[0] ** 2 / 24,
        )
    if item.kind == "box":
        a, b, c = size
        return Component(
            item.name,
            m,
            x,
            item.z_m,
            m * (b**2 + c**2) / 12,
            m * (a**2 + c**2) / 12,
            m * (a**2 + b**2) / 12,
        )
    return Component(item.name, m, x, item.z_m)


def mass_components(geo: Geometry, x_cg_target: float) -> list[Component]:
    """The mass build-up; the balance item's x is solved so the CG lands on x_cg_target [m],
    the remainder item takes the mass the others leave of the total."""
    fixed = [component(geo, m) for m in geo.masses if not (m.balance or m.remainder)]
    bal = next(m for m in geo.masses if m.balance)
    rem = next((m for m in geo.masses if m.remainder), None)
    moment = sum(c.mass * c.x for c in fixed)
    extra = {}
    if rem is not None:
        payload = geo.mass_kg - bal.mass_kg - sum(c.mass for c in fixed)
        moment = moment + payload * rem.x_m
        extra[rem.name] = component(geo, rem, mass=payload)
    x_bal = (geo.mass_kg * x_cg_target - moment) / bal.mass_kg
    extra[bal.name] = component(geo, bal, x=x_bal)
    it = iter(fixed)
    return [extra[m.name] if m.name in extra else next(it) for m in geo.masses]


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
    return (
        math.sqrt(k * (iyy + izz - ixx)),
        math.sqrt(k * (ixx + izz - iyy)),
        math.sqrt(k * (ixx + iyy - izz)),
    )


# -- design and tables -------------------------------------------------------------------------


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


def _check_balance(geo: Geometry, comps: list[Component]) -> None:
    """GeometryError when the balance item would sit outside the fuselage."""
    bal = next(m for m in geo.masses if m.balance)
    x = next(c.x for c in comps if c.name == bal.name)
    if not 0.0 <= x <= geo.fuselage.length_m:
        raise GeometryError(
            f"aircraft.static_margin = {geo.static_margin:g} is unreachable: it needs mass item "
            f"{bal.name!r} at x = {x:.3f} m, outside the fuselage (0..{geo.fuselage.length_m:g} m)"
        )


def design(geo: Geometry) -> Design:
    """Place the CG so that the tables' static margin is the target; calibrate.

    Static margin and neutral point are those of the tables: -dCm/dCL about the CG, least
    squares over SM_FIT_ALPHA_DEG, at the table speed's Reynolds number. z_cg does not depend on
    the balance item's x, so it is known before the CG x is solved.
    """
    dw = (
        avl_downwash_kappa(geo, DOWNWASH_X_REF_M)
        if geo.downwash
        else {"kappa_rad": 0.0, "deps_dalpha": 0.0}
    )
    kappa = dw["kappa_rad"]
    z_cg = inertia(mass_components(geo, 0.0))["z_cg_m"]
    x_np = neutral_point_m(geo, kappa, geo.table_speed_mps, z_cg)
    x_target = neutral_point_m(geo, kappa, geo.table_speed_mps, z_cg, geo.static_margin)
    comps = mass_components(geo, x_target)
    _check_balance(geo, comps)
    mp = inertia(comps)
    cg = (mp["x_cg_m"], 0.0, mp["z_cg_m"])
    avl = avl_derivatives(geo, cg[0], 2.0)
    return Design(
        kappa=kappa,
        deps_dalpha=dw["deps_dalpha"],
        x_np_m=x_np,
        cg=cg,
        avl=avl,
        trim=trim_level(geo, geo.trim_speed_mps, kappa, cg),
        stall=stall_speed(geo, kappa, cg),
        mass=mp,
        components=comps,
    )


@dataclass
class Tables:
    """All coefficient tables over the alpha breakpoints [deg] (numpy arrays); `controls` per
    group name, per deflection [deg]."""

    alpha: np.ndarray
    static: dict[str, np.ndarray]
    beta: dict[str, np.ndarray]
    controls: dict[str, dict[float, dict[str, np.ndarray]]]
    damping: dict[str, np.ndarray]


def static_table(
    geo: Geometry, alpha: np.ndarray, kappa: float, cg: tuple
) -> dict[str, np.ndarray]:
    """Clean-configuration coefficients (beta = 0, controls 0) plus downwash diagnostics."""
    bu = buildup(geo, alpha, 0.0, geo.table_speed_mps, kappa)
    out = coefficients(geo, bu, alpha, 0.0, cg)
    if geo.downwash:
        out["eps_deg"] = bu.eps_deg
    out.update({f"CL_{k}": v for k, v in bu.cl.items()})
    return out


def beta_table(geo: Geometry, alpha: np.ndarray, kappa: float, cg: tuple) -> dict[str, np.ndarray]:
    """Sideslip derivatives CY_beta, Cl_beta, Cn_beta [1/rad] by central difference in beta."""
    h, v = BETA_STEP_DEG, geo.table_speed_mps
    cp = _coeffs(geo, alpha, h, v, kappa, cg)
    cm = _coeffs(geo, alpha, -h, v, kappa, cg)
    return {f"{k}_beta": (cp[k] - cm[k]) / (2 * math.radians(h)) for k in ("CY", "Cl", "Cn")}


def group_tables(
    geo: Geometry, g: Group, alpha: np.ndarray, kappa: float, cg: tuple, base: dict[str, np.ndarray]
) -> dict[float, dict[str, np.ndarray]]:
    """Increments of the six coefficients due to one control group at each breakpoint [deg].

    Left half alone: CL, CD, Cm are half the increment of a symmetric (both-halves) deflection
    (exact in the section-wise buildup); CY, Cl, Cn come from a left-only deflection built as
    symmetric d/2 plus antisymmetric -d/2 parts. Both halves / ailerons: one deflection.
    """
    v, name, out = geo.table_speed_mps, g.control.name, {}
    for d in ELEVON_BREAKPOINTS_DEG:
        if d == 0.0:
            out[d] = {k: np.zeros_like(alpha) for k in AXES6}
            continue
        if g.side == "left":
            sym = _coeffs(geo, alpha, 0.0, v, kappa, cg, {name: (d, 0.0)})
            one = _coeffs(geo, alpha, 0.0, v, kappa, cg, {name: (d / 2, -d / 2)})
            inc = {k: 0.5 * (sym[k] - base[k]) for k in ("CD", "CL", "Cm")}
            inc.update({k: one[k] - base[k] for k in ("CY", "Cl", "Cn")})
        else:
            defl = (d, 0.0) if g.side == "both" else (0.0, -d)
            run = _coeffs(geo, alpha, 0.0, v, kappa, cg, {name: defl})
            inc = {k: run[k] - base[k] for k in AXES6}
        out[d] = inc
    return out


def mirror(tables: dict[float, dict[str, np.ndarray]]) -> dict[float, dict[str, np.ndarray]]:
    """Right-half increments: mirror image of the left (lateral coefficients change sign)."""
    return {d: {k: RIGHT_SIGN[k] * v for k, v in inc.items()} for d, inc in tables.items()}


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


def make_tables(geo: Geometry, des: Design) -> Tables:
    """Evaluate every table family on the alpha breakpoints."""
    alpha, kappa, cg = alpha_breakpoints_deg(), des.kappa, des.cg
    base = static_table(geo, alpha, kappa, cg)
    controls = {}
    for g in groups(geo):
        if g.side == "right":
            controls[g.name] = mirror(controls[f"{g.control.name}_left"])
        else:
            controls[g.name] = group_tables(geo, g, alpha, kappa, cg, base)
    return Tables(
        alpha=alpha,
        static=base,
        beta=beta_table(geo, alpha, kappa, cg),
        controls=controls,
        damping=damping_table(alpha, des.avl),
    )
