"""The JSBSim boundary: the only module that knows JSBSim's English units and property names.

One `JSBSimAircraft` holds one reusable `FGFDMExec` (loading one costs about 15 ms and prints a
banner, so a process keeps one and resets it between runs, bit-identically to a fresh one).
Everything that crosses this boundary is SI and degrees.
"""

from __future__ import annotations

import math
import os
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import defusedxml.ElementTree as SafeET

from harness.common.errors import UserError
from harness.common.paths import jsbsim_root
from harness.model.factors import FACTORS, factor_named
from harness.model.signals import (
    EXTRA,
    FRAME,
    SENSED_FIELDS,
    SIGNALS,
    SignalError,
    check_declared,
)

if TYPE_CHECKING:
    import pandas

os.environ.setdefault("JSBSIM_DEBUG", "0")  # silence the constructor banner in every process
import jsbsim

FT = 0.3048  # metres per foot
LBF = 4.4482216152605  # newtons per pound-force
SLUG = 14.593902937206  # kilograms per slug
G0 = 9.80665  # standard gravity, m/s²

POINT_MASSES = 6  # the aircraft carries all its mass in six inertia point masses

# The frame's sensed signals (SI already, computed by Systems/sensors.xml from the signal
# table, harness/model/signals.py), in this order.
SENSED = tuple(s.prop for s in FRAME)

# True state read each step, with the factor that turns it into SI / degrees.
TRUTH = (
    ("simulation/sim-time-sec", 1.0),
    ("position/h-sl-ft", FT),
    ("velocities/vc-fps", FT),
    ("velocities/vt-fps", FT),
    ("attitude/theta-deg", 1.0),
    ("attitude/phi-deg", 1.0),
    ("attitude/psi-deg", 1.0),
    ("velocities/q-rad_sec", math.degrees(1.0)),
    ("velocities/p-rad_sec", math.degrees(1.0)),
    ("velocities/r-rad_sec", math.degrees(1.0)),
    ("aero/alpha-deg", 1.0),
    ("aero/beta-deg", 1.0),
    ("accelerations/Nx", G0),
    ("accelerations/Ny", G0),
    ("accelerations/Nz", -G0),
    ("velocities/v-north-fps", FT),
    ("velocities/v-east-fps", FT),
    ("velocities/v-down-fps", FT),
    ("velocities/h-dot-fps", FT),
    ("velocities/vg-fps", FT),
    ("fcs/elevon-left-pos-deg", 1.0),
    ("fcs/elevon-right-pos-deg", 1.0),
    ("propulsion/engine[0]/propeller-rpm", 1.0),
)
TRUTH_NAMES = (
    "t_s",
    "alt_m",
    "ias_mps",
    "tas_mps",
    "theta_deg",
    "phi_deg",
    "psi_deg",
    "q_dps",
    "p_dps",
    "r_dps",
    "alpha_deg",
    "beta_deg",
    "ax_mps2",
    "ay_mps2",
    "az_mps2",
    "vn_mps",
    "ve_mps",
    "vd_mps",
    "climb_rate_mps",
    "ground_speed_mps",
    "elevon_left_deg",
    "elevon_right_deg",
    "prop_rpm",
)

# The few true values the runner folds into the metrics every step, in this order:
# altitude (ft), IAS (ft/s), alpha (deg), body-z load factor (g); `observe` returns them as m,
# m/s, deg and m/s² (specific force).
WATCHED = (
    "position/h-sl-ft",
    "velocities/vc-fps",
    "aero/alpha-deg",
    "accelerations/Nz",
)
# The sensed signals the controller reads every step (the fields of `Sensed`, in its order).
LOOP_SENSED = tuple(SIGNALS[name].prop for name in SENSED_FIELDS)
# The signals with a noise channel, in table order (the fields of `SensorNoise`).
NOISY = tuple(s for s in SIGNALS.values() if s.noise)


# The integrator switches of the equations of motion (0 = off freezes the state).
INTEGRATORS = tuple(
    f"simulation/integrator/{a}/{b}"
    for a in ("rate", "position")
    for b in ("rotational", "translational")
)


ELEVATOR_DEG = "fcs/elevator-cmd-deg"  # the elevon mixer's elevator command, deg


class AircraftFileError(UserError):
    """An aircraft folder without what the harness reads from it."""


CHECK_IT = "; `pullup-jsb aircraft check %s` lists what is wrong"  # a folder's path


def elevon_norm_deg(systems: Path) -> float:
    """Elevon deflection (deg) of a unit `fcs/elevator-cmd-norm`: the gain of
    `fcs/elevator-cmd-deg` in the aircraft's Systems/elevons.xml, its servo travel (the one
    place of the aircraft's elevon limit; docs/aircraft-interface.md)."""
    path = systems / "elevons.xml"
    try:
        root = SafeET.parse(path).getroot()
    except (OSError, SafeET.ParseError) as exc:
        raise AircraftFileError(
            f"{path} cannot be read ({exc}): the harness reads the elevon travel there"
        ) from None
    for gain in root.iter("pure_gain"):
        if gain.get("name") == ELEVATOR_DEG:
            return float(gain.findtext("gain"))
    raise AircraftFileError(f"{path} has no pure_gain {ELEVATOR_DEG} (the elevon travel)")


@dataclass(frozen=True)
class InitialState:
    """Release state: position, attitude (deg), body velocity (m/s) and rates (deg/s).

    JSBSim starts the propeller at rest and a resting JSBSim propeller never starts to windmill:
    the controller idles the motor while the UAV hangs (stage 1) to spin it up."""

    altitude_m: float
    phi_deg: float
    theta_deg: float
    psi_deg: float
    u_mps: float = 0.0
    v_mps: float = 0.0
    w_mps: float = 0.0
    p_dps: float = 0.0
    q_dps: float = 0.0
    r_dps: float = 0.0
    ground_alt_m: float = 0.0


@dataclass(frozen=True)
class Atmosphere:
    """Steady wind (speed m/s, coming FROM `wind_from_deg` true) and Dryden turbulence."""

    wind_speed_mps: float = 0.0
    wind_from_deg: float = 0.0
    turbulence_mps: float = 0.0  # reference wind at 20 ft (6 m) above ground; 0 = calm


@dataclass(frozen=True)
class Scales:
    """Perturbation multipliers applied to the loaded aircraft (1 = nominal), and calibration
    factors: (factor name, value) pairs (harness/model/factors.py) overriding the aircraft's
    own values of Systems/calibration.xml for this run."""

    aero: float = 1.0
    mass_inertia: float = 1.0
    thrust: float = 1.0
    deadzone_deg: float = 0.5
    factors: tuple[tuple[str, float], ...] = ()


@dataclass(frozen=True)
class SensorNoise:
    """Standard deviations of the zero-mean Gaussian noise on each sensed signal that has a
    noise channel (harness/model/signals.py), in the signal's unit; the fields are those
    signals' names, in table order."""

    ax_mps2: float = 0.0
    az_mps2: float = 0.0
    theta_deg: float = 0.0
    phi_deg: float = 0.0
    q_dps: float = 0.0
    p_dps: float = 0.0
    ias_mps: float = 0.0
    ay_mps2: float = 0.0
    r_dps: float = 0.0
    psi_deg: float = 0.0
    alpha_deg: float = 0.0
    beta_deg: float = 0.0
    tas_mps: float = 0.0
    qbar_pa: float = 0.0
    alt_m: float = 0.0
    hagl_m: float = 0.0


@dataclass(frozen=True)
class FrozenFlight:
    """One frozen-state evaluation: body accelerations (m/s², deg/s²), aerodynamic lift and
    drag (N, wind axes), aerodynamic pitching and rolling moments about the CG (N·m, body
    axes), elevon deflections (deg, + = trailing edge down), dynamic pressure (Pa), mass (kg)."""

    udot_mps2: float
    wdot_mps2: float
    pdot_dps2: float
    qdot_dps2: float
    lift_n: float
    drag_n: float
    pitch_moment_nm: float
    roll_moment_nm: float
    elevon_left_deg: float
    elevon_right_deg: float
    qbar_pa: float
    mass_kg: float


# The initial conditions every reset starts from (see the file).
CANONICAL_IC = Path(__file__).with_name("canonical_ic.xml")
CONTACT_PROPERTY_PREFIXES = ("gear/", "contact/")  # JSBSim's properties of the contacts


@contextmanager
def airborne_aircraft(folder: Path) -> Iterator[Path]:
    """The aircraft folder a drop loads from while the context lasts (JSBSim reads the files at
    load): the aircraft without its ground contacts, when its main file has some and no file of
    the aircraft names a contact's property (a gear-retraction system, say); else as it is.

    A drop ends when the CG reaches the ground (harness/flight/simulation.py): the contacts
    exist for JSBSim's own tools (landing, resting). Airborne, they add no force, but JSBSim
    still finds each one's height above the ground every step (about 8 % of a drop's step); an
    airborne flight without them is bit for bit the same. A failing drop that hits the ground
    loses the contacts' spring forces over its last steps, when a point of the structure is
    already below the ground and the CG not yet.

    `folder` is the aircraft's own folder (`NAME/NAME.xml`) wherever it is; the context yields
    the folder that holds it, as JSBSim's aircraft path. Without contacts, that is a temporary
    folder holding the main file without them and every other file of the aircraft as a link
    to the original, removed on exit; else `folder`'s parent itself."""
    folder = Path(folder)
    aircraft = folder.name
    main = f"{aircraft}.xml"
    main_xml = _main_without_contacts(folder)
    if main_xml is None:
        yield folder.parent
        return
    with tempfile.TemporaryDirectory(prefix="pullup-airborne-") as tmp:
        copy = Path(tmp) / "aircraft" / aircraft
        copy.mkdir(parents=True)
        for entry in folder.iterdir():
            if entry.name != main:
                (copy / entry.name).symlink_to(entry.resolve(), entry.is_dir())
        (copy / main).write_bytes(main_xml)
        yield copy.parent


def _main_without_contacts(folder: Path) -> bytes | None:
    """The aircraft's main file with its ground reactions emptied (JSBSim requires the element),
    or None when it has no contacts or another part of the aircraft names a contact property."""
    main = folder / f"{folder.name}.xml"
    try:
        tree = SafeET.parse(main)
    except (OSError, SafeET.ParseError) as exc:
        raise AircraftFileError(f"{main} cannot be read ({exc}){CHECK_IT % folder}") from None
    ground = tree.getroot().find("ground_reactions")
    if ground is None or not (len(ground) or ground.get("file")):
        return None
    ground.clear()
    xml = SafeET.tostring(tree.getroot(), encoding="utf-8", xml_declaration=True)
    texts = [xml.decode()] + [
        p.read_text(errors="replace") for p in folder.rglob("*.xml") if p != main
    ]
    if any(prefix in text for text in texts for prefix in CONTACT_PROPERTY_PREFIXES):
        return None
    return xml


QUIET = jsbsim.FGLogger()  # a plain FGLogger drops JSBSim's messages; it lives as long as we do
_LOGGER_SWAP = threading.RLock()  # JSBSim has one logger a process


@contextmanager
def jsbsim_logger(logger: jsbsim.FGLogger) -> Iterator[jsbsim.FGLogger]:
    """JSBSim's messages go to `logger` while the context lasts, then to the logger before.
    One thread at a time: two interleaved swaps (threads loading models at once, as a farm on
    threads does) restore a logger whose context has ended, and JSBSim aborted the process on
    it (tests/runs/test_monte_carlo.py, a sample whose evaluation raises)."""
    with _LOGGER_SWAP:
        previous = jsbsim.get_logger()
        jsbsim.set_logger(logger)
        try:
            yield logger
        finally:
            jsbsim.set_logger(previous)


class JSBSimAircraft:
    """A loaded aircraft in one reusable FGFDMExec, driven in SI units. `folder` is the
    aircraft's self-contained folder (`NAME/NAME.xml`, anywhere: shipped or a user's)."""

    def __init__(self, folder: Path, dt_s: float) -> None:
        self.folder = Path(folder).absolute()
        self.aircraft = self.folder.name
        self.dt_s = dt_s
        self.root = jsbsim_root()
        self.surface_limit_deg = elevon_norm_deg(self.folder / "Systems")
        self._turbulence_mps = 0.0
        self._load()

    def _load(self) -> None:
        """A fresh FGFDMExec with the aircraft as a drop flies it (`airborne_aircraft`), and
        the property nodes the loop reads."""
        self.fdm = jsbsim.FGFDMExec(str(self.root), None)
        self.fdm.set_debug_level(0)
        self.fdm.set_dt(self.dt_s)  # before load_model: filters are discretised at load
        engines, systems = (str(self.root / folder) for folder in ("engine", "systems"))
        # JSBSim's own messages would name the airborne copy's temporary file and lines:
        # `aircraft check` reports them on the aircraft's own files instead
        with (
            jsbsim_logger(QUIET),
            airborne_aircraft(self.folder) as path,
        ):
            try:
                loaded = self.fdm.load_model_with_paths(self.aircraft, str(path), engines, systems)
            except jsbsim.BaseError:
                loaded = False
        if not loaded:
            raise AircraftFileError(
                f"JSBSim could not load aircraft {self.aircraft!r}{CHECK_IT % self.folder}"
            )
        pm = self.fdm.get_property_manager()
        self._node = lambda name: pm.get_node(name, False)
        self._truth = [(self._node(n).get_double_value, k) for n, k in TRUTH]
        self._throttle = self._node("fcs/throttle-cmd-norm").set_double_value
        self._tether = self._node("pullup/tether/engaged")
        self.signals: tuple[str, ...] = ()  # the extra signals `observe` returns
        self._switches: list[tuple[str, float]] = []  # (property, value) set at each reset
        self._bind_loop()
        self._point_weights_lbs = [
            self.fdm[f"inertia/pointmass-weight-lbs[{i}]"] for i in range(POINT_MASSES)
        ]
        # the aircraft's own calibration values, set again at every reset (a run's factors
        # never carry over into the next run)
        self.factors = {f.name: self.fdm[f.prop] for f in FACTORS if pm.hasNode(f.prop)}

    @property
    def _adapt_hint(self) -> str:
        check = CHECK_IT % self.folder
        return f" (`pullup-jsb aircraft adapt` writes the harness's sensors; {check})"

    def read_signals(self, names: tuple[str, ...], who: str) -> None:
        """From now on `observe` also returns the extra signals `names` (harness/model/
        signals.py; a law's declaration, in its order), their channels of the sensors system
        switched on and every other extra signal's off from the next `reset`. SignalError
        naming the first that is not a signal, or that the aircraft's sensors system lacks
        (`who` reads it)."""
        names = check_declared(tuple(names), who)
        if names == self.signals:
            return
        has = self.fdm.get_property_manager().hasNode
        for name in names:
            s = SIGNALS[name]
            if not (has(s.prop) and (s in FRAME or has(s.switch))):
                raise SignalError(
                    f"{who} reads {name} ({s.what}), which aircraft {self.aircraft}'s "
                    f"Systems/sensors.xml does not sense{self._adapt_hint}"
                )
        self._switches = [(s.switch, float(s.name in names)) for s in EXTRA if has(s.switch)]
        self.signals = names
        self._bind_loop()

    def _bind_loop(self) -> None:
        """The per-step calls of the closed loop, bound to cached property nodes: `step`,
        `observe` and `set_commands` (plain closures, no per-step lookups)."""
        get = [self._node(n).get_double_value for n in (*WATCHED, *LOOP_SENSED)]
        h, vc, alpha, nz, ax, theta, phi, q, p, ias = get
        extra = [self._node(SIGNALS[n].prop).get_double_value for n in self.signals]
        hdot = self._node("velocities/h-dot-fps").get_double_value
        elevator = self._node("fcs/elevator-cmd-norm").set_double_value
        aileron = self._node("fcs/aileron-cmd-norm").set_double_value
        throttle_cmd = self._throttle
        lim = self.surface_limit_deg

        def observe() -> tuple:
            """After a step, in SI and degrees: the values of `WATCHED` (altitude m, IAS m/s,
            alpha deg, body-z specific force m/s²), the sensed signals of `LOOP_SENSED`, then
            the tuple of the extra signals `signals` (empty unless a law declares some).

            The FCS computes the sensed signals at the start of each step from the state the
            previous step left, so after step k they describe the state after step k-1 (one
            step of sensor latency); they are valid only after the first step."""
            return (
                h() * FT, vc() * FT, alpha(), nz() * -G0,
                ax(), theta(), phi(), q(), p(), ias(), (),
            )  # fmt: skip

        def observe_extra() -> tuple:
            return (
                h() * FT, vc() * FT, alpha(), nz() * -G0,
                ax(), theta(), phi(), q(), p(), ias(), tuple([g() for g in extra]),
            )  # fmt: skip

        def climb_rate() -> float:
            """The true climb rate after a step, m/s (read only where the runner needs it)."""
            return hdot() * FT

        def set_commands(elevator_deg: float, aileron_deg: float, throttle: float) -> None:
            """Elevator and aileron commands in degrees (JSBSim signs: + elevator = TE down,
            + aileron = roll right), throttle 0..1."""
            elevator(elevator_deg / lim)
            aileron(aileron_deg / lim)
            throttle_cmd(throttle)

        self.step = self.fdm.run  # advance one time step; False when JSBSim itself stops
        self.observe = observe_extra if extra else observe
        self.climb_rate, self.set_commands = climb_rate, set_commands

    # -- set-up -------------------------------------------------------------------------------
    def reset(
        self,
        initial: InitialState,
        scales: Scales = Scales(),
        atmosphere: Atmosphere = Atmosphere(),
        noise: SensorNoise = SensorNoise(),
        seed: int = 0,
        tethered: bool = False,
    ) -> None:
        """Reset the FDM to `initial` with the given case, weather, noise and random seed: the
        run is bit-identical to one on a fresh instance, whatever ran before."""
        fdm = self.fdm
        # Zero airspeed and ground velocity exactly, as in a fresh instance (CANONICAL_IC):
        # else a steady wind or a moving start leaves a residue in the initial conditions.
        fdm.load_ic(str(CANONICAL_IC), False)
        fdm.reset_to_initial_conditions(2)  # re-initialise models, do not run the IC yet
        self._set_initial(initial)
        self._set_scales(scales)
        self._set_noise(noise)
        for switch, on in self._switches:
            fdm[switch] = on
        fdm["ic/vw-mag-fps"] = atmosphere.wind_speed_mps / FT
        # JSBSim's vw-dir-deg is where the wind blows TO (the NED wind vector's direction).
        fdm["ic/vw-dir-deg"] = (atmosphere.wind_from_deg + 180.0) % 360.0
        fdm["atmosphere/turb-type"] = 0
        self._turbulence_mps = atmosphere.turbulence_mps
        fdm["simulation/randomseed"] = int(seed)
        fdm["atmosphere/randomseed"] = int(seed) + 1
        self.set_commands(0.0, 0.0, 0.0)
        self.set_tether(tethered)
        fdm["pullup/tether/anchor-alt-ft"] = initial.altitude_m / FT
        fdm["pullup/tether/theta-rad"] = math.radians(initial.theta_deg)
        fdm["pullup/tether/phi-rad"] = math.radians(initial.phi_deg)
        # Twice: rescaled point masses move the CG by a rounding error against the previous
        # run, and JSBSim's mass balance carries that step into the first pass of the IC; the
        # second run_ic starts from a settled CG, so a reused instance flies as a fresh one.
        fdm.run_ic()
        fdm.run_ic()

    def _set_initial(self, s: InitialState) -> None:
        fdm = self.fdm
        fdm["ic/terrain-elevation-ft"] = s.ground_alt_m / FT
        fdm["ic/h-sl-ft"] = s.altitude_m / FT
        fdm["ic/lat-geod-deg"] = 0.0
        fdm["ic/long-gc-deg"] = 0.0
        # The IC keeps one quaternion and each Euler setter re-reads the other two angles from
        # it: level it first so that no angle is read at the ±90° pitch singularity.
        fdm["ic/theta-deg"] = 0.0
        fdm["ic/phi-deg"] = s.phi_deg
        fdm["ic/psi-true-deg"] = s.psi_deg
        fdm["ic/theta-deg"] = s.theta_deg
        fdm["ic/u-fps"] = s.u_mps / FT
        fdm["ic/v-fps"] = s.v_mps / FT
        fdm["ic/w-fps"] = s.w_mps / FT
        fdm["ic/p-rad_sec"] = math.radians(s.p_dps)
        fdm["ic/q-rad_sec"] = math.radians(s.q_dps)
        fdm["ic/r-rad_sec"] = math.radians(s.r_dps)

    def _set_scales(self, scales: Scales) -> None:
        fdm = self.fdm
        fdm["pullup/scale/aero"] = scales.aero
        fdm["pullup/scale/thrust"] = scales.thrust
        fdm["pullup/servo/deadzone-deg"] = scales.deadzone_deg
        for i, base in enumerate(self._point_weights_lbs):
            fdm[f"inertia/pointmass-weight-lbs[{i}]"] = base * scales.mass_inertia
        values = {**self.factors, **dict(scales.factors)}
        if len(values) > len(self.factors):
            unknown = sorted(set(values) - set(self.factors))[0]
            raise AircraftFileError(
                f"aircraft {self.aircraft!r} offers no calibration factor "
                f"{unknown!r} (its Systems/calibration.xml)"
            )
        for name, value in values.items():
            fdm[factor_named(name).prop] = value

    def _set_noise(self, noise: SensorNoise) -> None:
        """Each noise channel's standard deviation; an extra signal's only where the aircraft's
        sensors system has it (one without the signal cannot be asked for it: `read_signals`)."""
        fdm, has = self.fdm, self.fdm.get_property_manager().hasNode
        for s in NOISY:
            sd = getattr(noise, s.name)
            if s in FRAME or has(s.noise_property):
                fdm[s.noise_property] = sd
            elif sd != 0.0:
                raise SignalError(
                    f"noise on {s.name} asked for, but aircraft {self.aircraft}'s "
                    f"Systems/sensors.xml has no {s.noise_property}{self._adapt_hint}"
                )

    # -- stepping (step, set_commands: bound by _bind_loop) -----------------------------------
    def set_tether(self, engaged: bool) -> None:
        """Hold (True) or release (False) the aircraft by its propeller nut."""
        self._tether.set_double_value(1.0 if engaged else 0.0)

    def start_turbulence(self) -> None:
        """Switch on the Dryden turbulence configured at reset (MIL-F-8785C, Tustin form)."""
        if self._turbulence_mps <= 0.0:
            return
        fdm = self.fdm
        fdm["atmosphere/turb-type"] = 4
        fdm["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] = self._turbulence_mps / FT
        fdm["atmosphere/turbulence/milspec/severity"] = milspec_severity(self._turbulence_mps)

    def idle_frozen(self, throttle: float, duration_s: float) -> None:
        """Idle the motor at `throttle` (0..1) for `duration_s` with the state frozen (the
        integrators off), as it idles while the UAV hangs on the carrier: a release without a
        hang then starts with the propeller turning (a JSBSim propeller at rest never starts
        to windmill). Call it right after `reset`."""
        with self._frozen():
            self._throttle(throttle)
            for _ in range(round(duration_s / self.dt_s)):
                self.fdm.run()

    @contextmanager
    def _frozen(self) -> Iterator[None]:
        """The equations of motion off inside (every switch of INTEGRATORS at 0), restored
        after."""
        fdm = self.fdm
        saved = {k: fdm[k] for k in INTEGRATORS}
        try:
            for k in INTEGRATORS:
                fdm[k] = 0
            yield
        finally:
            for k, v in saved.items():
                fdm[k] = v

    # -- frozen state (trim, wind-tunnel style) -----------------------------------------------
    def frozen_flight(
        self,
        tas_mps: float,
        alpha_deg: float,
        elevator_deg: float,
        throttle: float,
        altitude_m: float,
        aileron_deg: float = 0.0,
        settle_s: float = 0.5,
    ) -> FrozenFlight:
        """Forces and accelerations in wings-level flight along the horizon (θ = α, no rates)
        with the state frozen: the integrators are switched off while the servos (without dead
        zone) and the propeller settle for `settle_s`. Reset the aircraft before flying again."""
        fdm = self.fdm
        alpha = math.radians(alpha_deg)
        initial = InitialState(
            altitude_m=altitude_m,
            phi_deg=0.0,
            theta_deg=alpha_deg,
            psi_deg=0.0,
            u_mps=tas_mps * math.cos(alpha),
            w_mps=tas_mps * math.sin(alpha),
            ground_alt_m=altitude_m - 1000.0,  # any contacts kept (airborne_aircraft) stay clear
        )
        self.reset(initial, Scales(deadzone_deg=0.0))  # trim the airframe, not the servo
        with self._frozen():
            self.set_commands(elevator_deg, aileron_deg, throttle)
            for _ in range(max(1, round(settle_s / self.dt_s))):
                fdm.run()
            return FrozenFlight(
                udot_mps2=fdm["accelerations/udot-ft_sec2"] * FT,
                wdot_mps2=fdm["accelerations/wdot-ft_sec2"] * FT,
                pdot_dps2=math.degrees(fdm["accelerations/pdot-rad_sec2"]),
                qdot_dps2=math.degrees(fdm["accelerations/qdot-rad_sec2"]),
                lift_n=fdm["forces/fwz-aero-lbs"] * LBF,
                drag_n=fdm["forces/fwx-aero-lbs"] * LBF,
                pitch_moment_nm=fdm["moments/m-aero-lbsft"] * LBF * FT,
                roll_moment_nm=fdm["moments/l-aero-lbsft"] * LBF * FT,
                elevon_left_deg=fdm["fcs/elevon-left-pos-deg"],
                elevon_right_deg=fdm["fcs/elevon-right-pos-deg"],
                qbar_pa=fdm["aero/qbar-psf"] * LBF / FT**2,
                mass_kg=fdm["inertia/mass-slugs"] * SLUG,
            )

    def pitch_effectiveness(
        self,
        alpha_deg: float,
        tas_mps: float,
        altitude_m: float,
        throttle: float,
        step_deg: float = 2.0,
    ) -> float:
        """∂q̇/∂δe per unit dynamic pressure at `alpha_deg` ((deg/s²) per deg of elevator per
        Pa; negative: trailing edge down pitches nose-down): the central difference of two
        frozen-state evaluations (`frozen_flight`) at elevator ±`step_deg`, divided by their
        dynamic pressure. The aircraft's own tables (aerodynamic moment, inertia) at its
        nominal scales. Reset the aircraft before flying again."""
        up, down = (
            self.frozen_flight(tas_mps, alpha_deg, d, throttle, altitude_m)
            for d in (step_deg, -step_deg)
        )
        return (up.qdot_dps2 - down.qdot_dps2) / (2.0 * step_deg) / up.qbar_pa

    # -- reading (observe, climb_rate: bound by _bind_loop) -----------------------------------
    def truth(self) -> list[float]:
        """The true state, in the order of `TRUTH_NAMES` (SI and degrees)."""
        return [get() * k for get, k in self._truth]

    def get(self, name: str) -> float:
        """Any JSBSim property, raw (for tests and diagnostics; English units)."""
        return self.fdm[name]

    def mass_kg(self) -> float:
        """Current total mass, kg."""
        return self.fdm["inertia/mass-slugs"] * SLUG


# MIL-F-8785C low-altitude reference winds (W20) of light, moderate and severe turbulence,
# m/s (15, 30 and 45 kt), and the high-altitude probability-of-exceedance index JSBSim's
# `severity` takes for each band (3: 1e-2, 4: 1e-3, 6: 1e-5).
_MILSPEC_BANDS = ((7.7, 3), (15.4, 4), (math.inf, 6))


def milspec_severity(w20_mps: float) -> int:
    """JSBSim's milspec severity index consistent with a reference wind at 6 m (20 ft)."""
    return next(index for limit, index in _MILSPEC_BANDS if w20_mps <= limit)


def release_properties(
    initial: InitialState, scales: Scales = Scales(), tethered: bool = False
) -> dict[str, float]:
    """The non-`ic/` properties `JSBSimAircraft.reset` sets for a release state and case, in
    JSBSim's units (for scripts that fly without Python; the mass scale needs the loaded point
    masses and is not covered: only `mass_inertia = 1`)."""
    if scales.mass_inertia != 1.0:
        raise ValueError("release_properties covers mass_inertia = 1 only")
    return {
        "pullup/scale/aero": scales.aero,
        "pullup/scale/thrust": scales.thrust,
        "pullup/servo/deadzone-deg": scales.deadzone_deg,
        **{factor_named(name).prop: value for name, value in scales.factors},
        "pullup/tether/engaged": 1.0 if tethered else 0.0,
        "pullup/tether/anchor-alt-ft": initial.altitude_m / FT,
        "pullup/tether/theta-rad": math.radians(initial.theta_deg),
        "pullup/tether/phi-rad": math.radians(initial.phi_deg),
    }


def si_log_frame(raw: pandas.DataFrame, channels: dict[str, str]) -> pandas.DataFrame:
    """A JSBSim CSV log (columns named by property, with or without JSBSim's `/fdm/jsbsim/`
    prefix) in SI: the `TRUTH` properties become the `TRUTH_NAMES` columns, each property of
    `channels` (already SI) is renamed to its value."""
    import pandas

    raw = raw.rename(columns=lambda c: c.strip().removeprefix("/fdm/jsbsim/"))
    out = pandas.DataFrame(index=raw.index)
    for (prop, factor), name in zip(TRUTH, TRUTH_NAMES):
        if prop in raw:
            out[name] = raw[prop] * factor
    for prop, name in channels.items():
        if prop in raw:
            out[name] = raw[prop]
    return out


@dataclass(frozen=True)
class MassProperties:
    """Total mass (kg), CG in the structural frame (m; x aft, y right, z up) and the inertia
    tensor about the CG in body axes (kg·m², with the products' signs: J = [[Ixx, -Ixy, -Ixz],
    [-Ixy, Iyy, -Iyz], [-Ixz, -Iyz, Izz]])."""

    mass_kg: float
    cg_m: tuple[float, float, float]
    inertia_kg_m2: tuple[tuple[float, float, float], ...]


SLUG_FT2 = SLUG * FT * FT  # kg·m² per slug·ft²
INCH = FT / 12.0  # metres per inch
LBM = 0.45359237  # kilograms per pound (mass)
#: SI factor of each JSBSim unit attribute, by quantity (JSBSim's defaults are the English ones).
UNIT_SI = {
    "length": {"IN": INCH, "FT": FT, "M": 1.0},
    "mass": {"LBS": LBM, "KG": 1.0, "SLUG": SLUG},
    "inertia": {"SLUG*FT2": SLUG_FT2, "KG*M2": 1.0},
}


def si_value(value: float, unit: str, quantity: str) -> float:
    """A number of a JSBSim XML element with its unit attribute, in SI (quantity: length,
    mass or inertia); ValueError on a unit JSBSim does not know for it."""
    factors = UNIT_SI[quantity]
    if unit.upper() not in factors:
        raise ValueError(f"unit {unit!r} is not a {quantity} unit ({', '.join(factors)})")
    return value * factors[unit.upper()]


def mass_properties(fdm: jsbsim.FGFDMExec) -> MassProperties:
    """Mass properties of a loaded model (valid after `run_ic`: JSBSim sums them at run time)."""
    i = {k: fdm[f"inertia/i{k}-slugs_ft2"] * SLUG_FT2 for k in ("xx", "yy", "zz", "xy", "xz", "yz")}
    tensor = (
        (i["xx"], -i["xy"], -i["xz"]),
        (-i["xy"], i["yy"], -i["yz"]),
        (-i["xz"], -i["yz"], i["zz"]),
    )
    cg = tuple(fdm[f"inertia/cg-{a}-in"] * INCH for a in "xyz")
    return MassProperties(fdm["inertia/mass-slugs"] * SLUG, cg, tensor)


@dataclass(frozen=True)
class ReferenceGeometry:
    """The model's aerodynamic reference: wing area m², span m, mean chord m, and the
    aerodynamic reference point (m, structural frame)."""

    wing_area_m2: float
    span_m: float
    chord_m: float
    aero_rp_m: tuple[float, float, float]


def reference_geometry(fdm: jsbsim.FGFDMExec) -> ReferenceGeometry:
    """The `<metrics>` of a loaded model, in SI."""
    return ReferenceGeometry(
        fdm["metrics/Sw-sqft"] * FT * FT,
        fdm["metrics/bw-ft"] * FT,
        fdm["metrics/cbarw-ft"] * FT,
        tuple(fdm[f"metrics/aero-rp-{a}-in"] * INCH for a in "xyz"),
    )
