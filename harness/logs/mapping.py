"""Configurable mapping from logged actuator channels to canonical surface commands."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from harness.logs import convert
from harness.logs.schema import LogError

#: How a raw channel is scaled to -1..1 (surfaces) or 0..1 (throttle).
KINDS = ("unit", "pwm", "centi", "percent", "deg")


@dataclass(frozen=True)
class SurfaceChannel:
    """One logged channel and how to turn it into a canonical command.

    source: "TOPIC.field" (ULog, e.g. "actuator_controls_0.control[1]") or "MSG.Field"
    (DataFlash, e.g. "RCOU.C2") or a CSV column name.
    kind: "unit" (already -1..1, or 0..1 for throttle), "pwm" (µs), "centi" (±4500 full scale,
    ArduPilot AETR), "percent" (0..100, or ±100), "deg" (already degrees).
    sign: +1 or -1, applied to the normalised value so that positive follows the JSBSim sign.
    deflection_deg: surface deflection (deg) at normalised -1 and +1.
    """

    source: str
    kind: str = "unit"
    sign: float = 1.0
    pwm_min: float = 1100.0
    pwm_trim: float = 1500.0
    pwm_max: float = 1900.0
    deflection_deg: tuple[float, float] = (-20.0, 20.0)

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise LogError(f"the surface channel kind '{self.kind}' is not one of {KINDS}.")

    def normalised(self, raw: np.ndarray) -> np.ndarray:
        """Raw values to a signed -1..1 surface command."""
        raw = np.asarray(raw, dtype=float)
        if self.kind == "pwm":
            u = convert.pwm_to_unit(raw, self.pwm_min, self.pwm_trim, self.pwm_max)
        elif self.kind == "centi":
            u = raw / 4500.0
        elif self.kind == "percent":
            u = raw / 100.0
        else:
            u = raw
        return self.sign * u

    def to_deg(self, raw: np.ndarray) -> np.ndarray:
        """Raw values to a surface deflection command in degrees."""
        if self.kind == "deg":
            return self.sign * np.asarray(raw, dtype=float)
        return convert.unit_to_deg(self.normalised(raw), self.deflection_deg)

    def to_throttle(self, raw: np.ndarray) -> np.ndarray:
        """Raw values to a throttle command 0..1 (PWM uses pwm_min..pwm_max)."""
        raw = np.asarray(raw, dtype=float)
        if self.kind == "pwm":
            return convert.pwm_to_throttle(raw, self.pwm_min, self.pwm_max)
        scale = 100.0 if self.kind == "percent" else 1.0
        return np.clip(raw / scale, 0.0, 1.0)


@dataclass(frozen=True)
class SurfaceMapping:
    """Which logged channels feed elevator, aileron and throttle; None leaves that column NaN."""

    elevator: SurfaceChannel | None = None
    aileron: SurfaceChannel | None = None
    throttle: SurfaceChannel | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly form for the metadata sidecar."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, raw: dict[str, Any]) -> SurfaceMapping:
        """Inverse of `to_dict`."""

        def chan(d: dict[str, Any] | None) -> SurfaceChannel | None:
            if d is None:
                return None
            d = dict(d)
            if "deflection_deg" in d:
                d["deflection_deg"] = tuple(d["deflection_deg"])
            return SurfaceChannel(**d)

        return cls(**{k: chan(raw.get(k)) for k in ("elevator", "aileron", "throttle")})


#: PX4 <= 1.13 mixer input: control[0] roll, [1] pitch (+ nose up), [3] throttle 0..1.
PX4_ACTUATOR_CONTROLS = SurfaceMapping(
    elevator=SurfaceChannel("actuator_controls_0.control[1]", sign=-1.0),
    aileron=SurfaceChannel("actuator_controls_0.control[0]"),
    throttle=SurfaceChannel("actuator_controls_0.control[3]"),
)
#: PX4 >= 1.14 control allocation input: normalised torque (+ pitch = nose up) and thrust.
PX4_TORQUE_SETPOINT = SurfaceMapping(
    elevator=SurfaceChannel("vehicle_torque_setpoint.xyz[1]", sign=-1.0),
    aileron=SurfaceChannel("vehicle_torque_setpoint.xyz[0]"),
    throttle=SurfaceChannel("vehicle_thrust_setpoint.xyz[0]"),
)
#: ArduPlane pre-mixer outputs: Elev/Ail ±4500 (+ Elev = nose up), Thr percent.
ARDUPILOT_AETR = SurfaceMapping(
    elevator=SurfaceChannel("AETR.Elev", kind="centi", sign=-1.0),
    aileron=SurfaceChannel("AETR.Ail", kind="centi"),
    throttle=SurfaceChannel("AETR.Thr", kind="percent"),
)
#: ArduPlane default servo functions: SERVO1 aileron, SERVO2 elevator, SERVO3 throttle.
ARDUPILOT_RCOU = SurfaceMapping(
    elevator=SurfaceChannel("RCOU.C2", kind="pwm"),
    aileron=SurfaceChannel("RCOU.C1", kind="pwm"),
    throttle=SurfaceChannel("RCOU.C3", kind="pwm", pwm_min=1000.0, pwm_max=2000.0),
)
