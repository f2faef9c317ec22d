"""Unit and frame conversions used by the log readers (all vectorised over numpy arrays)."""

from __future__ import annotations

import numpy as np


def quat_to_euler_deg(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hamilton quaternions (N, 4) as (w, x, y, z), body FRD -> NED, to ZYX Euler angles.

    Returns (phi, theta, psi) in degrees: roll right-wing-down positive, pitch nose-up positive,
    heading 0..360 from north.
    """
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    phi = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    theta = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    psi = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return np.rad2deg(phi), np.rad2deg(theta), wrap_heading_deg(np.rad2deg(psi))


def euler_deg_to_quat(phi: np.ndarray, theta: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """ZYX Euler angles (deg) to Hamilton quaternions (N, 4) as (w, x, y, z), FRD -> NED."""
    hr, ht, hp = (np.deg2rad(np.asarray(a, dtype=float)) / 2.0 for a in (phi, theta, psi))
    cr, sr, ct, st, cp, sp = np.cos(hr), np.sin(hr), np.cos(ht), np.sin(ht), np.cos(hp), np.sin(hp)
    return np.column_stack(
        [
            cr * ct * cp + sr * st * sp,
            sr * ct * cp - cr * st * sp,
            cr * st * cp + sr * ct * sp,
            cr * ct * sp - sr * st * cp,
        ]
    )


def wrap_heading_deg(psi: np.ndarray) -> np.ndarray:
    """Wrap headings (deg) into [0, 360)."""
    return np.mod(np.asarray(psi, dtype=float), 360.0)


def ground_track_to_ned(speed: np.ndarray, course_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Horizontal ground speed (m/s) and course over ground (deg from north) to (vn, ve) m/s."""
    c = np.deg2rad(np.asarray(course_deg, dtype=float))
    s = np.asarray(speed, dtype=float)
    return s * np.cos(c), s * np.sin(c)


def pwm_to_unit(pwm: np.ndarray, pwm_min: float, pwm_trim: float, pwm_max: float) -> np.ndarray:
    """Servo pulse width (µs) to -1..1: -1 at pwm_min, 0 at pwm_trim, +1 at pwm_max (clipped)."""
    pwm = np.asarray(pwm, dtype=float)
    up = (pwm - pwm_trim) / (pwm_max - pwm_trim)
    down = (pwm - pwm_trim) / (pwm_trim - pwm_min)
    return np.clip(np.where(pwm >= pwm_trim, up, down), -1.0, 1.0)


def pwm_to_throttle(pwm: np.ndarray, pwm_min: float, pwm_max: float) -> np.ndarray:
    """Throttle pulse width (µs) to 0..1 between pwm_min and pwm_max (clipped)."""
    pwm = np.asarray(pwm, dtype=float)
    return np.clip((pwm - pwm_min) / (pwm_max - pwm_min), 0.0, 1.0)


def unit_to_deg(u: np.ndarray, deflection_deg: tuple[float, float]) -> np.ndarray:
    """Normalised command -1..1 to degrees: -1 -> deflection_deg[0], +1 -> deflection_deg[1]."""
    u = np.asarray(u, dtype=float)
    lo, hi = deflection_deg
    return np.where(u >= 0.0, u * hi, -u * lo)
