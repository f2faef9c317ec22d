"""Level-flight trim: α, elevator and throttle that zero the body accelerations.

JSBSim's own `do_trim` fails with electric motors, so this solves the three balance equations
(u̇ = ẇ = q̇ = 0 in wings-level flight along the horizon) by Newton's method with finite
differences, each evaluation a frozen-state run of the JSBSim model itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from harness.common.errors import UserError
from harness.model.jsbsim_adapter import JSBSimAircraft


class TrimError(UserError):
    """No level-flight trim found (the message says where the search ended)."""


@dataclass(frozen=True)
class Trim:
    """A level-flight trim point: speed m/s, α deg, elevator deg (+ = TE down), throttle 0..1,
    and the residual accelerations (m/s², m/s², deg/s²)."""

    tas_mps: float
    alpha_deg: float
    elevator_deg: float
    throttle: float
    residual: tuple[float, float, float]


def trim_level(
    aircraft: JSBSimAircraft,
    tas_mps: float,
    altitude_m: float = 0.0,
    tolerance: float = 1e-3,
    max_iterations: int = 30,
) -> Trim:
    """Trim wings-level, unaccelerated flight at `tas_mps`; raise TrimError if none exists with
    the elevator inside its travel and the throttle in 0..1."""
    x = np.array([3.0, 0.0, 0.8])  # alpha deg, elevator deg, throttle
    max_step = np.array([3.0, 3.0, 0.1])
    steps = np.array([0.05, 0.05, 0.005])

    def residual(v: np.ndarray) -> np.ndarray:
        f = aircraft.frozen_flight(tas_mps, v[0], v[1], v[2], altitude_m)
        return np.array([f.udot_mps2, f.wdot_mps2, f.qdot_dps2])

    r = residual(x)
    for _ in range(max_iterations):
        if np.max(np.abs(r)) < tolerance:
            break
        jac = np.column_stack([(residual(x + np.eye(3)[i] * steps[i]) - r) / steps[i]
                               for i in range(3)])  # fmt: skip
        step = np.linalg.lstsq(jac, r, rcond=None)[0]
        x = x - step * min(1.0, float(np.min(max_step / np.maximum(np.abs(step), 1e-12))))
        x[2] = min(max(x[2], 0.01), 1.0)
        r = residual(x)
    limit = aircraft.surface_limit_deg
    if np.max(np.abs(r)) >= tolerance or abs(x[1]) > limit or not 0.0 < x[2] < 1.0:
        raise TrimError(
            f"no level trim at {tas_mps:g} m/s: ended at alpha {x[0]:.2f} deg, elevator "
            f"{x[1]:.2f} deg, throttle {x[2]:.3f}, residual {np.max(np.abs(r)):.2g}"
        )
    return Trim(tas_mps, float(x[0]), float(x[1]), float(x[2]), tuple(float(v) for v in r))
